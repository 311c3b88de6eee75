#pragma once
// ROS 2 messages as plain C++ values (no vendor type), for the ROS-facing topics (DESIGN §3,
// ../shared/ROS2-NOTES.md). Field by field the Humble/Jazzy `.msg` layouts; the backends
// convert to the IDL types in idl/ros2/ (`pkg::msg::dds_::Type_`, @final, no key, XCDR1).
// Quaternions reuse bus::Quaternion (named fields): the wire order x, y, z, w is the
// converters' business only. ROS types have no key: dispose / unregister do nothing useful.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "twistmocap/bus/messages.hpp"

namespace twistmocap::bus::ros2 {

/// builtin_interfaces/Time: seconds and nanoseconds since the epoch of the clock in use.
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;  ///< 0 .. 999 999 999
  friend bool operator==(const Time&, const Time&) = default;
};

/// std_msgs/Header (ROS 2: no seq).
struct Header {
  Time stamp;
  std::string frame_id;
  friend bool operator==(const Header&, const Header&) = default;
};

/// geometry_msgs/Transform.
struct Transform {
  Vector3 translation;
  Quaternion rotation;
  friend bool operator==(const Transform&, const Transform&) = default;
};

/// geometry_msgs/TransformStamped: header.frame_id is the parent, child_frame_id the child;
/// the transform maps child coordinates into the parent frame.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Transform transform;
  friend bool operator==(const TransformStamped&, const TransformStamped&) = default;
};

/// tf2_msgs/TFMessage (rt/tf, rt/tf_static).
struct TFMessage {
  std::vector<TransformStamped> transforms;
  friend bool operator==(const TFMessage&, const TFMessage&) = default;
};

/// sensor_msgs/JointState: arrays of equal length or empty; rad, rad/s, N·m.
struct JointState {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> effort;
  friend bool operator==(const JointState&, const JointState&) = default;
};

/// sensor_msgs/Imu. Covariances row-major 3×3; all zero = unknown; element 0 = −1 = the
/// quantity is not estimated (e.g. no orientation).
struct Imu {
  Header header;
  Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  Vector3 angular_velocity;  ///< rad/s
  std::array<double, 9> angular_velocity_covariance{};
  Vector3 linear_acceleration;  ///< m/s², specific force (gravity included)
  std::array<double, 9> linear_acceleration_covariance{};
  friend bool operator==(const Imu&, const Imu&) = default;
};

/// std_msgs/String (rt/<ns>/robot_description carries the URDF).
struct String {
  std::string data;
  friend bool operator==(const String&, const String&) = default;
};

}  // namespace twistmocap::bus::ros2
