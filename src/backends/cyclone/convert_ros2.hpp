#pragma once
// Private to the Cyclone backend: bus::ros2 values <-> the idlc C structs of idl/ros2.
//
// Writing: the C struct points into the bus value's own buffers (strings, double arrays) and
// into `scratch` (the char* / struct arrays C needs): nothing is copied and nothing freed,
// and the struct is valid only while both live — long enough for dds_write.
// Reading: from a sample Cyclone owns (a loan); a null string reads as "".

#include <array>
#include <vector>

#include "ImuSample.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/ros2_messages.hpp"

namespace twistmocap::backends::cyclone {

/// The arrays an outgoing C struct points into (filled by to_wire).
struct WriteScratch {
  std::vector<char*> strings;
  std::vector<geometry_msgs_msg_dds__TransformStamped_> transforms;
  /// ImuHubSample's elements (convert.hpp): on the stack, no allocation per hub write; left
  /// uninitialised until to_wire fills the ones in use.
  std::array<twistmocap_msg_ImuSample, bus::kMaxHubSamples> hub_samples;
};

void to_wire(const bus::ros2::TFMessage& in, tf2_msgs_msg_dds__TFMessage_& out, WriteScratch& scratch);
void to_wire(const bus::ros2::JointState& in, sensor_msgs_msg_dds__JointState_& out, WriteScratch& scratch);
void to_wire(const bus::ros2::String& in, std_msgs_msg_dds__String_& out, WriteScratch& scratch);
void to_wire(const bus::ros2::Imu& in, sensor_msgs_msg_dds__Imu_& out, WriteScratch& scratch);

void from_wire(const tf2_msgs_msg_dds__TFMessage_& in, bus::ros2::TFMessage& out);
void from_wire(const sensor_msgs_msg_dds__JointState_& in, bus::ros2::JointState& out);
void from_wire(const std_msgs_msg_dds__String_& in, bus::ros2::String& out);
void from_wire(const sensor_msgs_msg_dds__Imu_& in, bus::ros2::Imu& out);

}  // namespace twistmocap::backends::cyclone
