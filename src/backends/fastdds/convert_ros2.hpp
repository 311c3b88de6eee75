#pragma once
// Private to the Fast DDS backend: bus::ros2 values <-> the fastddsgen types of idl/ros2,
// field by field. Generated types are only forward-declared here; convert_ros2.cpp includes them.

#include "twistmocap/bus/ros2_messages.hpp"

namespace tf2_msgs::msg::dds_ { class TFMessage_; }
namespace sensor_msgs::msg::dds_ { class JointState_; class Imu_; }
namespace std_msgs::msg::dds_ { class String_; }

namespace twistmocap::backends::fastdds {

void to_wire(const bus::ros2::TFMessage& in, tf2_msgs::msg::dds_::TFMessage_& out);
void to_wire(const bus::ros2::JointState& in, sensor_msgs::msg::dds_::JointState_& out);
void to_wire(const bus::ros2::String& in, std_msgs::msg::dds_::String_& out);
void to_wire(const bus::ros2::Imu& in, sensor_msgs::msg::dds_::Imu_& out);

void from_wire(const tf2_msgs::msg::dds_::TFMessage_& in, bus::ros2::TFMessage& out);
void from_wire(const sensor_msgs::msg::dds_::JointState_& in, bus::ros2::JointState& out);
void from_wire(const std_msgs::msg::dds_::String_& in, bus::ros2::String& out);
void from_wire(const sensor_msgs::msg::dds_::Imu_& in, bus::ros2::Imu& out);

}  // namespace twistmocap::backends::fastdds
