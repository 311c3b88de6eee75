#include "backends/fastdds/convert_ros2.hpp"

#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"

// fastddsgen types expose each field as an accessor pair: out.f(value) / in.f().
#define TO(f) out.f(in.f)
#define FROM(f) out.f = in.f()
#define TO_NESTED(f) to_wire(in.f, out.f())
#define FROM_NESTED(f) from_wire(in.f(), out.f)

namespace twistmocap::backends::fastdds {

namespace {

namespace bi = builtin_interfaces::msg::dds_;
namespace gm = geometry_msgs::msg::dds_;
namespace sm = std_msgs::msg::dds_;

void to_wire(const bus::ros2::Time& in, bi::Time_& out) { TO(sec); TO(nanosec); }
void from_wire(const bi::Time_& in, bus::ros2::Time& out) { FROM(sec); FROM(nanosec); }
void to_wire(const bus::ros2::Header& in, sm::Header_& out) { TO_NESTED(stamp); TO(frame_id); }
void from_wire(const sm::Header_& in, bus::ros2::Header& out) { FROM_NESTED(stamp); FROM(frame_id); }
void to_wire(const bus::Vector3& in, gm::Vector3_& out) { TO(x); TO(y); TO(z); }
void from_wire(const gm::Vector3_& in, bus::Vector3& out) { FROM(x); FROM(y); FROM(z); }
// Named fields on both sides: the wire order (x, y, z, w) is the IDL's business.
void to_wire(const bus::Quaternion& in, gm::Quaternion_& out) { TO(x); TO(y); TO(z); TO(w); }
void from_wire(const gm::Quaternion_& in, bus::Quaternion& out) { FROM(x); FROM(y); FROM(z); FROM(w); }
void to_wire(const bus::ros2::Transform& in, gm::Transform_& out) { TO_NESTED(translation); TO_NESTED(rotation); }
void from_wire(const gm::Transform_& in, bus::ros2::Transform& out) {
  FROM_NESTED(translation); FROM_NESTED(rotation);
}
void to_wire(const bus::ros2::TransformStamped& in, gm::TransformStamped_& out) {
  TO_NESTED(header); TO(child_frame_id); TO_NESTED(transform);
}
void from_wire(const gm::TransformStamped_& in, bus::ros2::TransformStamped& out) {
  FROM_NESTED(header); FROM(child_frame_id); FROM_NESTED(transform);
}

}  // namespace

void to_wire(const bus::ros2::TFMessage& in, tf2_msgs::msg::dds_::TFMessage_& out) {
  out.transforms().resize(in.transforms.size());
  for (std::size_t i = 0; i < in.transforms.size(); ++i) to_wire(in.transforms[i], out.transforms()[i]);
}
void from_wire(const tf2_msgs::msg::dds_::TFMessage_& in, bus::ros2::TFMessage& out) {
  out.transforms.resize(in.transforms().size());
  for (std::size_t i = 0; i < in.transforms().size(); ++i) from_wire(in.transforms()[i], out.transforms[i]);
}

void to_wire(const bus::ros2::JointState& in, sensor_msgs::msg::dds_::JointState_& out) {
  TO_NESTED(header); TO(name); TO(position); TO(velocity); TO(effort);
}
void from_wire(const sensor_msgs::msg::dds_::JointState_& in, bus::ros2::JointState& out) {
  FROM_NESTED(header); FROM(name); FROM(position); FROM(velocity); FROM(effort);
}

void to_wire(const bus::ros2::String& in, std_msgs::msg::dds_::String_& out) { TO(data); }
void from_wire(const std_msgs::msg::dds_::String_& in, bus::ros2::String& out) { FROM(data); }

void to_wire(const bus::ros2::Imu& in, sensor_msgs::msg::dds_::Imu_& out) {
  TO_NESTED(header); TO_NESTED(orientation); TO(orientation_covariance);
  TO_NESTED(angular_velocity); TO(angular_velocity_covariance);
  TO_NESTED(linear_acceleration); TO(linear_acceleration_covariance);
}
void from_wire(const sensor_msgs::msg::dds_::Imu_& in, bus::ros2::Imu& out) {
  FROM_NESTED(header); FROM_NESTED(orientation); FROM(orientation_covariance);
  FROM_NESTED(angular_velocity); FROM(angular_velocity_covariance);
  FROM_NESTED(linear_acceleration); FROM(linear_acceleration_covariance);
}

}  // namespace twistmocap::backends::fastdds
