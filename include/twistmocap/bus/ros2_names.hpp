#pragma once
// ROS 2 names on the DDS wire (ROS2-NOTES.md "Names"): a ROS topic `/ns/name` is the DDS topic
// `rt/ns/name`; tf frame ids are the namespace without its leading slash. One place for the
// rules, so every ROS-facing node names things alike.

#include <optional>
#include <string>
#include <string_view>

namespace twistmocap::bus {

/// Checks a fully qualified ROS name (topic or namespace): starts with '/', tokens of
/// [A-Za-z0-9_] not starting with a digit, separated by single '/', no trailing '/'
/// ("/" alone is the root namespace). Throws BusError naming the offending character and
/// its position.
void validate_ros2_name(std::string_view name, std::string_view what = "ROS name");

/// "/twistmocap/subject1" + "joint_states" → "/twistmocap/subject1/joint_states"; the
/// namespace "/" gives "/joint_states". Validates the result.
std::string ros2_join(std::string_view ros_namespace, std::string_view relative_name);

/// "/tf" → "rt/tf". Validates the name.
std::string ros2_dds_topic(std::string_view ros_topic);

/// The tf frame prefix of a namespace: "/twistmocap/subject1" → "twistmocap/subject1/",
/// "/" → "" (tf2 frame ids carry no leading slash).
std::string ros2_frame_prefix(std::string_view ros_namespace);

/// ROS_DOMAIN_ID if set to an integer 0..232, nullopt if unset or empty; throws BusError for
/// any other value (a typo must not silently join domain 0).
std::optional<int> ros_domain_id_from_environment();

}  // namespace twistmocap::bus
