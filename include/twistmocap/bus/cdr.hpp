#pragma once
// Our messages and the ROS 2 ones as CDR bytes, without a vendor: what `twistmocap record`
// stores in MCAP and `replay` / `process SESSION` read back. The bytes are exactly what both
// backends put on the wire (XCDR1 little endian, plain CDR encapsulation header 00 01 00 00,
// every type @final: idl/ and idl/ros2/), so any CDR reader with the schema decodes them.
//
// Schemas are ros2msg text (the MCAP "ros2" profile): the ROS types under their own names
// ("tf2_msgs/msg/TFMessage"), ours as the package twistmocap_msgs ("twistmocap_msgs/msg/ImuSample",
// enums as uint8, fixed arrays as Type[15], the IDL's field names in lower case as ROS 2 requires:
// earth_r_sensor), each followed by its dependencies in the
// "================================================================================\nMSG: pkg/Type\n"
// form rosbag2 writes.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/ros2_messages.hpp"

namespace twistmocap::bus::cdr {

/// Defined for ImuSample, ImuHubSample, Skeleton, Calibration, Command, Status and ros2::TFMessage,
/// ros2::JointState, ros2::String, ros2::Imu.
template <class T>
std::vector<std::byte> encode(const T& message);
/// Appends to `out` (no allocation once `out` has grown).
template <class T>
void encode_into(const T& message, std::vector<std::byte>& out);

/// Throws BusError (bus/error.hpp) on a short buffer, an unknown encapsulation (only CDR_LE and
/// CDR_BE plain), a string or sequence length beyond the buffer, a hub sample of more than
/// kMaxHubSamples elements, or an enum value out of range. encode throws BusError for such a hub
/// sample too (it has no wire form).
template <class T>
T decode(std::span<const std::byte> bytes);

/// "twistmocap_msgs/msg/ImuSample", "twistmocap_msgs/msg/ImuHubSample", …, "tf2_msgs/msg/TFMessage", "sensor_msgs/msg/JointState",
/// "std_msgs/msg/String", "sensor_msgs/msg/Imu".
template <class T>
std::string_view schema_name();
/// The ros2msg text with its dependencies (see above).
template <class T>
const std::string& schema_text();

}  // namespace twistmocap::bus::cdr
