#pragma once
// The project's topics: name, message type and default QoS per message type.
// A test may override a topic name (unique per process) through the endpoint options.

#include <string_view>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/qos.hpp"
#include "twistmocap/bus/ros2_messages.hpp"

namespace twistmocap::bus {

/// Our topics, then the ROS 2 ones (ROS2-NOTES.md). A ROS topic's name is its default (root
/// namespace); the ROS nodes put the namespaced ones (joint_states, robot_description,
/// imu/data) under their namespace through the endpoint options.
enum class Topic : std::uint8_t {
  Imu, Skeleton, Calibration, Command, Status, ImuHub,
  Ros2Tf, Ros2TfStatic, Ros2JointStates, Ros2RobotDescription, Ros2Imu,
};

/// "twistmocap/imu", "twistmocap/skeleton", …, "twistmocap/imu_hub", "rt/tf", "rt/tf_static", "rt/joint_states",
/// "rt/robot_description", "rt/imu/data".
std::string_view topic_name(Topic topic);
/// The DDS type name both vendors use on the wire, e.g. "twistmocap::msg::ImuSample",
/// "tf2_msgs::msg::dds_::TFMessage_".
std::string_view type_name(Topic topic);
/// True for the ROS 2 topics: their endpoints carry the ROS type hash in USER_DATA and have
/// data sharing off (as rmw_fastrtps does).
bool is_ros2(Topic topic);
/// The Jazzy type hash ("RIHS01_<sha256 hex>", ../shared/ros2/type_hashes_jazzy.json) of a ROS
/// topic's type; empty for ours. Endpoints announce it as USER_DATA "typehash=<hash>;".
std::string_view ros2_type_hash(Topic topic);

/// Per message type: its topic and default writer / reader profiles.
template <class T>
struct TopicTraits;

template <>
struct TopicTraits<ImuSample> {
  static constexpr Topic topic = Topic::Imu;
  static constexpr QosProfile writer_qos = QosProfile::ImuStream;
  static constexpr QosProfile reader_qos = QosProfile::ImuStreamReader;
};
// A hub's samples are IMU samples: same stream QoS (a late one is worthless, deadline = 2
// periods per hub instance, liveliness), so the fusion notices a silent hub as it does a sensor.
template <>
struct TopicTraits<ImuHubSample> {
  static constexpr Topic topic = Topic::ImuHub;
  static constexpr QosProfile writer_qos = QosProfile::ImuStream;
  static constexpr QosProfile reader_qos = QosProfile::ImuStreamReader;
};
template <>
struct TopicTraits<Skeleton> {
  static constexpr Topic topic = Topic::Skeleton;
  static constexpr QosProfile writer_qos = QosProfile::SkeletonWriter;
  static constexpr QosProfile reader_qos = QosProfile::SkeletonReliable;
};
template <>
struct TopicTraits<Calibration> {
  static constexpr Topic topic = Topic::Calibration;
  static constexpr QosProfile writer_qos = QosProfile::CalibrationLatched;
  static constexpr QosProfile reader_qos = QosProfile::CalibrationLatched;
};
template <>
struct TopicTraits<Command> {
  static constexpr Topic topic = Topic::Command;
  static constexpr QosProfile writer_qos = QosProfile::CommandQueue;
  static constexpr QosProfile reader_qos = QosProfile::CommandQueue;
};
template <>
struct TopicTraits<Status> {
  static constexpr Topic topic = Topic::Status;
  static constexpr QosProfile writer_qos = QosProfile::StatusLatched;
  static constexpr QosProfile reader_qos = QosProfile::StatusLatched;
};

// ROS 2 types: one default topic each (tf_static and the namespaced topics pass their name
// and, for tf_static, the profile Ros2TfStatic).
template <>
struct TopicTraits<ros2::TFMessage> {
  static constexpr Topic topic = Topic::Ros2Tf;
  static constexpr QosProfile writer_qos = QosProfile::Ros2Tf;
  static constexpr QosProfile reader_qos = QosProfile::Ros2Tf;
};
template <>
struct TopicTraits<ros2::JointState> {
  static constexpr Topic topic = Topic::Ros2JointStates;
  static constexpr QosProfile writer_qos = QosProfile::Ros2Reliable;
  static constexpr QosProfile reader_qos = QosProfile::Ros2Reliable;
};
template <>
struct TopicTraits<ros2::String> {
  static constexpr Topic topic = Topic::Ros2RobotDescription;
  static constexpr QosProfile writer_qos = QosProfile::Ros2Latched;
  static constexpr QosProfile reader_qos = QosProfile::Ros2Latched;
};
template <>
struct TopicTraits<ros2::Imu> {
  static constexpr Topic topic = Topic::Ros2Imu;
  static constexpr QosProfile writer_qos = QosProfile::Ros2SensorData;
  static constexpr QosProfile reader_qos = QosProfile::Ros2SensorData;
};

}  // namespace twistmocap::bus
