#pragma once
// ROS 2 sensor_msgs/Imu → our ImuSample, one sensor at a time (issue 9, "In"). No bus endpoint,
// no clock, no thread: Ros2ImuInput (ros2_imu_input.hpp) feeds it and passes the receive time.
//
// - With an orientation: earth_R_sensor is the message's orientation (REP 145: the earth frame is
//   ENU, the sensor frame the driver's body frame — calibration measures each mount rotation, so
//   any body-frame convention is absorbed; the earth frame must have z up, so NED drivers'
//   orientations are turned into ENU: enu_R_sensor = enu_R_ned · ned_R_sensor).
// - orientation_covariance[0] = −1 (no orientation): our onboard filter (6D: sensor_msgs/Imu has
//   no magnetometer) runs on angular_velocity and linear_acceleration, dt from consecutive header
//   stamps of this sensor.
// - Bad messages are rejected with a reason and leave the state unchanged: they are never
//   forwarded (the fusion cannot tell a dropped one from a lost one, so the input counts them).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <variant>

#include <Eigen/Geometry>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/ros2_messages.hpp"
#include "twistmocap/core/filters/any_filter.hpp"
#include "twistmocap/core/lie/unit_quaternion.hpp"
#include "twistmocap/io/ros2_imu_map.hpp"

namespace twistmocap::nodes {

enum class Ros2ImuRejection : std::uint8_t {
  BadStamp,            ///< header.stamp.nanosec ≥ 10⁹ or sec < 0
  NonFinite,           ///< NaN/Inf in a field that is used
  NonUnitOrientation,  ///< |‖q‖ − 1| > kRos2OrientationNormTolerance (not renormalised)
  NoData,              ///< neither an orientation nor both angular velocity and acceleration
  OutOfOrder,          ///< stamp equal to or older than this sensor's last accepted one
  FilterRejected,      ///< raw sample the onboard filter cannot use (e.g. zero acceleration)
  UnmappedFrameId,     ///< shared topic: header.frame_id is no mapped sensor (counted per topic)
};
inline constexpr std::size_t kRos2ImuRejectionCount = 7;
const char* to_string(Ros2ImuRejection r);

/// Messages of one kind per rejection reason, indexed by Ros2ImuRejection.
using Ros2ImuRejectionCounts = std::array<std::uint64_t, kRos2ImuRejectionCount>;

/// The fusion's own limit (FrameAssembler, kUnitNormTolerance = 1e-2): what we pass, it accepts.
/// Drivers' float32 quaternions are unit to ~1e-7 and rounded printouts to ~1e-4; 1e-2 still
/// catches zero, uninitialised and garbage quaternions. Within it the value is passed as is
/// (the fusion normalises); beyond it the message is rejected, never renormalised.
inline constexpr double kRos2OrientationNormTolerance = kUnitNormTolerance;

/// The dt given to the onboard filter for a sensor's first raw message (there is no previous
/// stamp): the filter initialises its orientation from that sample's acceleration, dt only
/// advances its rest timer by one step [s].
inline constexpr double kRos2FirstSampleDtS = 0.01;

/// The longest dt the onboard filter integrates one gyro sample over [s]. A driver that paused
/// for seconds would otherwise turn the sensor by rate × pause: after a gap the tilt recovers
/// from the accelerometer, the heading change during the gap is lost (re-zero if it matters;
/// the fusion flags the sensor stale meanwhile). 0.2 s: twice the period of a 10 Hz driver.
inline constexpr double kRos2MaxFilterDtS = 0.2;

/// enu_R_ned: north → y, east → x, down → −z (a half turn about (1, 1, 0)/√2).
Eigen::Quaterniond enu_R_ned();

/// The orientation in our (ENU, z up) earth frame: as is for ENU, enu_R_ned · q for NED.
Eigen::Quaterniond to_enu(const Eigen::Quaterniond& earth_R_sensor, io::Ros2EarthFrame frame);

/// builtin_interfaces/Time as nanoseconds (sec·10⁹ + nanosec); nullopt when nanosec ≥ 10⁹ or sec < 0.
std::optional<std::int64_t> checked_stamp_ns(const bus::ros2::Time& t);

/// The message carries an orientation (orientation_covariance[0] ≠ −1).
inline bool has_orientation(const bus::ros2::Imu& m) { return m.orientation_covariance[0] != -1.0; }
inline bool has_angular_velocity(const bus::ros2::Imu& m) { return m.angular_velocity_covariance[0] != -1.0; }
inline bool has_linear_acceleration(const bus::ros2::Imu& m) { return m.linear_acceleration_covariance[0] != -1.0; }

/// One sensor fed by ROS 2 messages: its stamps, sequence numbers and onboard filter.
class Ros2ImuConverter {
 public:
  /// `filter` is made 6D (no magnetometer in sensor_msgs/Imu).
  Ros2ImuConverter(std::uint32_t subject_id, SensorId sensor, io::Ros2EarthFrame earth_frame, FilterParams filter);

  /// The sample to forward (publish_stamp_ns = receive_ns), or why the message is rejected
  /// (then nothing changes: the next message is checked against the last accepted one).
  std::variant<bus::ImuSample, Ros2ImuRejection> convert(const bus::ros2::Imu& message, std::int64_t receive_ns);

  SensorId sensor() const { return sensor_; }

 private:
  std::uint32_t subject_id_;
  SensorId sensor_;
  io::Ros2EarthFrame earth_frame_;
  AnyFilter filter_;
  std::uint64_t next_sequence_ = 0;
  std::optional<std::int64_t> last_stamp_ns_;         ///< last accepted message
  std::optional<std::int64_t> last_filter_stamp_ns_;  ///< last message the filter integrated
};

}  // namespace twistmocap::nodes
