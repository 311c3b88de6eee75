#include "backends/cyclone/convert_ros2.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

namespace twistmocap::backends::cyclone {

namespace {

// dds_write only reads the sample: the const_casts never lead to a write.
char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string text(const char* s) { return s == nullptr ? std::string() : std::string(s); }

/// A C sequence viewing `data[0..n)`, not owned (_release false: Cyclone frees nothing).
template <class Seq, class Element>
Seq view(Element* data, std::size_t n) {
  Seq seq{};
  seq._maximum = seq._length = static_cast<std::uint32_t>(n);
  seq._buffer = n == 0 ? nullptr : data;
  seq._release = false;
  return seq;
}

dds_sequence_double view(const std::vector<double>& v) {
  return view<dds_sequence_double>(const_cast<double*>(v.data()), v.size());
}
std::vector<double> values(const dds_sequence_double& seq) {
  return seq._length == 0 ? std::vector<double>() : std::vector<double>(seq._buffer, seq._buffer + seq._length);
}

void to_wire(const bus::ros2::Time& in, builtin_interfaces_msg_dds__Time_& out) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}
void from_wire(const builtin_interfaces_msg_dds__Time_& in, bus::ros2::Time& out) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}
void to_wire(const bus::ros2::Header& in, std_msgs_msg_dds__Header_& out) {
  to_wire(in.stamp, out.stamp);
  out.frame_id = borrow(in.frame_id);
}
void from_wire(const std_msgs_msg_dds__Header_& in, bus::ros2::Header& out) {
  from_wire(in.stamp, out.stamp);
  out.frame_id = text(in.frame_id);
}
void to_wire(const bus::Vector3& in, geometry_msgs_msg_dds__Vector3_& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}
void from_wire(const geometry_msgs_msg_dds__Vector3_& in, bus::Vector3& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}
// Named fields on both sides: the wire order (x, y, z, w) is the IDL's business.
void to_wire(const bus::Quaternion& in, geometry_msgs_msg_dds__Quaternion_& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
  out.w = in.w;
}
void from_wire(const geometry_msgs_msg_dds__Quaternion_& in, bus::Quaternion& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
  out.w = in.w;
}
void to_wire(const bus::ros2::TransformStamped& in, geometry_msgs_msg_dds__TransformStamped_& out) {
  to_wire(in.header, out.header);
  out.child_frame_id = borrow(in.child_frame_id);
  to_wire(in.transform.translation, out.transform.translation);
  to_wire(in.transform.rotation, out.transform.rotation);
}
void from_wire(const geometry_msgs_msg_dds__TransformStamped_& in, bus::ros2::TransformStamped& out) {
  from_wire(in.header, out.header);
  out.child_frame_id = text(in.child_frame_id);
  from_wire(in.transform.translation, out.transform.translation);
  from_wire(in.transform.rotation, out.transform.rotation);
}

template <std::size_t N>
void copy(const double (&in)[N], std::array<double, N>& out) {
  std::copy(std::begin(in), std::end(in), out.begin());
}
template <std::size_t N>
void copy(const std::array<double, N>& in, double (&out)[N]) {
  std::copy(in.begin(), in.end(), std::begin(out));
}

}  // namespace

void to_wire(const bus::ros2::TFMessage& in, tf2_msgs_msg_dds__TFMessage_& out, WriteScratch& scratch) {
  scratch.transforms.assign(in.transforms.size(), geometry_msgs_msg_dds__TransformStamped_{});
  for (std::size_t i = 0; i < in.transforms.size(); ++i) to_wire(in.transforms[i], scratch.transforms[i]);
  out.transforms = view<dds_sequence_geometry_msgs_msg_dds__TransformStamped_>(scratch.transforms.data(),
                                                                              scratch.transforms.size());
}
void from_wire(const tf2_msgs_msg_dds__TFMessage_& in, bus::ros2::TFMessage& out) {
  out.transforms.resize(in.transforms._length);
  for (std::uint32_t i = 0; i < in.transforms._length; ++i) from_wire(in.transforms._buffer[i], out.transforms[i]);
}

void to_wire(const bus::ros2::JointState& in, sensor_msgs_msg_dds__JointState_& out, WriteScratch& scratch) {
  to_wire(in.header, out.header);
  scratch.strings.clear();
  for (const auto& n : in.name) scratch.strings.push_back(borrow(n));
  out.name = view<dds_sequence_string>(scratch.strings.data(), scratch.strings.size());
  out.position = view(in.position);
  out.velocity = view(in.velocity);
  out.effort = view(in.effort);
}
void from_wire(const sensor_msgs_msg_dds__JointState_& in, bus::ros2::JointState& out) {
  from_wire(in.header, out.header);
  out.name.clear();
  for (std::uint32_t i = 0; i < in.name._length; ++i) out.name.push_back(text(in.name._buffer[i]));
  out.position = values(in.position);
  out.velocity = values(in.velocity);
  out.effort = values(in.effort);
}

void to_wire(const bus::ros2::String& in, std_msgs_msg_dds__String_& out, WriteScratch&) {
  out.data = borrow(in.data);
}
void from_wire(const std_msgs_msg_dds__String_& in, bus::ros2::String& out) { out.data = text(in.data); }

void to_wire(const bus::ros2::Imu& in, sensor_msgs_msg_dds__Imu_& out, WriteScratch&) {
  to_wire(in.header, out.header);
  to_wire(in.orientation, out.orientation);
  copy(in.orientation_covariance, out.orientation_covariance);
  to_wire(in.angular_velocity, out.angular_velocity);
  copy(in.angular_velocity_covariance, out.angular_velocity_covariance);
  to_wire(in.linear_acceleration, out.linear_acceleration);
  copy(in.linear_acceleration_covariance, out.linear_acceleration_covariance);
}
void from_wire(const sensor_msgs_msg_dds__Imu_& in, bus::ros2::Imu& out) {
  from_wire(in.header, out.header);
  from_wire(in.orientation, out.orientation);
  copy(in.orientation_covariance, out.orientation_covariance);
  from_wire(in.angular_velocity, out.angular_velocity);
  copy(in.angular_velocity_covariance, out.angular_velocity_covariance);
  from_wire(in.linear_acceleration, out.linear_acceleration);
  copy(in.linear_acceleration_covariance, out.linear_acceleration_covariance);
}

}  // namespace twistmocap::backends::cyclone
