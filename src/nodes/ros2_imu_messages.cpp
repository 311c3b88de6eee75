#include "twistmocap/nodes/ros2_imu_messages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/nodes/imu_sources.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"

namespace twistmocap::nodes {

const char* to_string(Ros2ImuRejection r) {
  switch (r) {
    case Ros2ImuRejection::BadStamp: return "bad stamp";
    case Ros2ImuRejection::NonFinite: return "non-finite value";
    case Ros2ImuRejection::NonUnitOrientation: return "non-unit orientation";
    case Ros2ImuRejection::NoData: return "no orientation and no angular velocity/acceleration";
    case Ros2ImuRejection::OutOfOrder: return "stamp not after the previous one";
    case Ros2ImuRejection::FilterRejected: return "raw sample unusable by the filter";
    case Ros2ImuRejection::UnmappedFrameId: return "unmapped frame_id";
  }
  return "?";
}

Eigen::Quaterniond enu_R_ned() {
  const double s = std::sqrt(0.5);
  return {0.0, s, s, 0.0};
}

Eigen::Quaterniond to_enu(const Eigen::Quaterniond& earth_R_sensor, io::Ros2EarthFrame frame) {
  return frame == io::Ros2EarthFrame::Ned ? enu_R_ned() * earth_R_sensor : earth_R_sensor;
}

std::optional<std::int64_t> checked_stamp_ns(const bus::ros2::Time& t) {
  if (t.nanosec >= 1'000'000'000u || t.sec < 0) return std::nullopt;
  return stamp_ns(t);
}

namespace {
bool finite(const bus::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

FilterParams six_d(FilterParams f) {
  set_use_magnetometer(f, false);
  return f;
}
}  // namespace

Ros2ImuConverter::Ros2ImuConverter(std::uint32_t subject_id, SensorId sensor, io::Ros2EarthFrame earth_frame,
                                   FilterParams filter)
    : subject_id_(subject_id), sensor_(sensor), earth_frame_(earth_frame), filter_(six_d(filter)) {}

std::variant<bus::ImuSample, Ros2ImuRejection> Ros2ImuConverter::convert(const bus::ros2::Imu& m,
                                                                        std::int64_t receive_ns) {
  const std::optional<std::int64_t> stamp = checked_stamp_ns(m.header.stamp);
  if (!stamp) return Ros2ImuRejection::BadStamp;
  const bool orientation = has_orientation(m);
  const bool gyro = has_angular_velocity(m), acc = has_linear_acceleration(m);
  if (!orientation && !(gyro && acc)) return Ros2ImuRejection::NoData;
  const Eigen::Quaterniond q = bus::to_eigen(m.orientation);
  if ((orientation && !q.coeffs().allFinite()) || (gyro && !finite(m.angular_velocity)) ||
      (acc && !finite(m.linear_acceleration)))
    return Ros2ImuRejection::NonFinite;
  if (orientation && check_unit_quaternion(q, kRos2OrientationNormTolerance) != QuaternionCheck::Unit)
    return Ros2ImuRejection::NonUnitOrientation;
  if (last_stamp_ns_ && *stamp <= *last_stamp_ns_) return Ros2ImuRejection::OutOfOrder;

  bus::ImuSample s;
  s.subject_id = subject_id_;
  s.sensor_id = sensor_;
  s.sensor_stamp_ns = *stamp;
  s.publish_stamp_ns = receive_ns;
  s.has_gyro = gyro;
  s.has_acc = acc;
  if (gyro) s.gyro_rad_s = m.angular_velocity;
  if (acc) s.acc_m_s2 = m.linear_acceleration;
  if (orientation) {
    // ENU: the driver's value bit for bit; NED: one rotation into ENU.
    s.earth_R_sensor = earth_frame_ == io::Ros2EarthFrame::Enu ? m.orientation : bus::to_wire(to_enu(q, earth_frame_));
    s.filter_flags = 0;  // the driver's filter: its health is unknown to us
  } else {
    const double dt_s = last_filter_stamp_ns_
                            ? std::min(static_cast<double>(*stamp - *last_filter_stamp_ns_) * 1e-9, kRos2MaxFilterDtS)
                            : kRos2FirstSampleDtS;
    const FilterOutput r =
        filter_.update(MargSample{bus::to_eigen(m.angular_velocity), bus::to_eigen(m.linear_acceleration), {}}, dt_s);
    if (r.health.input_rejected || !r.health.initialized) return Ros2ImuRejection::FilterRejected;
    s.earth_R_sensor = bus::to_wire(r.earth_R_sensor);
    s.filter_flags = filter_flags(r.health);
    last_filter_stamp_ns_ = *stamp;
  }
  s.sequence_number = next_sequence_++;
  last_stamp_ns_ = *stamp;
  return s;
}

}  // namespace twistmocap::nodes
