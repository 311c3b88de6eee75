#pragma once
// Deterministic values of every bus type, each field set to a distinct non-default value
// (so a swapped or skipped field shows), for the CDR tests and the MCAP fixture writer.
// sample_values<T>() is {default value, value from seed 1, value from seed 2}.

#include <string>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/ros2_messages.hpp"

namespace twistmocap::bus::test {

/// A distinct double per (seed, slot): k + seed/8, sign alternating.
inline double value(int seed, int k) { return (k % 2 ? -1.0 : 1.0) * (k + 0.125 * seed + 0.001 * k * k); }

inline Quaternion quaternion(int seed, int k) { return {value(seed, k), value(seed, k + 1), value(seed, k + 2), value(seed, k + 3)}; }
inline Vector3 vector3(int seed, int k) { return {value(seed, k), value(seed, k + 1), value(seed, k + 2)}; }

inline ImuSample make_imu_sample(int seed, std::uint32_t sensor = 3, std::uint64_t sequence = 1234567890123ull) {
  ImuSample s;
  s.subject_id = 10u + static_cast<std::uint32_t>(seed);
  s.sensor_id = sensor;
  s.sequence_number = sequence;
  s.sensor_stamp_ns = -1'000'000'007ll * seed;
  s.publish_stamp_ns = 1'765'000'000'000'000'000ll + seed;
  s.earth_R_sensor = quaternion(seed, 1);
  s.filter_flags = 0x45u + static_cast<std::uint32_t>(seed);
  s.has_gyro = true;
  s.has_acc = seed % 2 == 1;
  s.has_mag = true;
  s.gyro_rad_s = vector3(seed, 10);
  s.acc_m_s2 = vector3(seed, 20);
  s.mag_uT = vector3(seed, 30);
  return s;
}

/// A hub of `sensors` elements (15: a full body), each a distinct make_imu_sample of the hub's
/// subject and publish stamp (as the bus requires), sensor ids 1, 2, …
inline ImuHubSample make_imu_hub_sample(int seed, std::size_t sensors = 15) {
  ImuHubSample h;
  h.subject_id = 60u + static_cast<std::uint32_t>(seed);
  h.hub_id = 0xA0u + static_cast<std::uint32_t>(seed);
  h.sequence_number = 9'876'543'210ull + static_cast<std::uint64_t>(seed);
  h.publish_stamp_ns = 1'765'000'000'123'456'789ll + seed;
  for (std::size_t i = 0; i < sensors; ++i) {
    ImuSample s = make_imu_sample(seed * 100 + static_cast<int>(i), static_cast<std::uint32_t>(i + 1), 1000 + i);
    s.subject_id = h.subject_id;
    s.publish_stamp_ns = h.publish_stamp_ns;
    h.samples.push_back(s);
  }
  return h;
}

inline Skeleton make_skeleton(int seed, std::uint64_t frame = 77) {
  Skeleton m;
  m.subject_id = 20u + static_cast<std::uint32_t>(seed);
  m.source_id = 5;
  m.frame_sequence = frame;
  m.frame_stamp_ns = 100 + seed;
  m.oldest_sensor_stamp_ns = -200;
  m.newest_sensor_stamp_ns = 300;
  m.first_sample_publish_stamp_ns = 400;
  m.completing_sample_publish_stamp_ns = 450 + seed;
  m.fusion_publish_stamp_ns = 500 + seed;
  m.fusion_state = FusionState::Degraded;
  m.calibrated = true;
  for (std::size_t i = 0; i < kSegments; ++i) {
    const int k = 100 + 10 * static_cast<int>(i);
    m.segments[i] = {vector3(seed, k), quaternion(seed, k + 3), i % 2 == 0, i % 3 == 0};
  }
  for (std::size_t i = 0; i < kJoints; ++i) {
    const int k = 400 + 20 * static_cast<int>(i);
    JointState& j = m.joints[i];
    j.world_p_joint = vector3(seed, k);
    j.position_valid = i % 2 == 1;
    j.isb_first_deg = value(seed, k + 3);
    j.isb_second_deg = value(seed, k + 4);
    j.isb_third_deg = value(seed, k + 5);
    j.isb_gimbal_lock = i == 3;
    j.isb_valid = true;
    j.inter_segment_deg = value(seed, k + 6);
    j.inter_segment_valid = i % 3 == 1;
    j.twist_angle_deg = value(seed, k + 7);
    j.twist_axis = vector3(seed, k + 8);
    j.twist_valid = i != 5;
  }
  return m;
}

inline Calibration make_calibration(int seed, std::uint64_t sequence = 4) {
  Calibration c;
  c.subject_id = 30u + static_cast<std::uint32_t>(seed);
  c.source_id = 6;
  c.sequence_number = sequence;
  c.stamp_ns = 123456789 + seed;
  c.pose = CalibrationPose::NPose;
  for (std::size_t i = 0; i < kSegments; ++i) {
    const int k = 700 + 10 * static_cast<int>(i);
    c.segments[i] = {static_cast<std::uint32_t>(i + 1), static_cast<SegmentCalibrationStatus>(i % 4),
                     quaternion(seed, k), quaternion(seed, k + 4)};
  }
  return c;
}

inline Command make_command(int seed, std::uint64_t sequence = 9) {
  Command c;
  c.subject_id = 40u + static_cast<std::uint32_t>(seed);
  c.source_id = 0xDEADBEEFu;
  c.sequence_number = sequence;
  c.stamp_ns = -42 - seed;
  c.kind = CommandKind::StartNPoseCalibration;
  c.hold_s = 1.5 + seed;
  return c;
}

inline Status make_status(int seed, std::int64_t stamp = 11) {
  Status s;
  s.subject_id = 50u + static_cast<std::uint32_t>(seed);
  s.source_id = 7;
  s.stamp_ns = stamp;
  s.fusion_state = FusionState::Tracking;
  s.frames_published = 1000 + static_cast<std::uint64_t>(seed);
  s.frames_incomplete = 3;
  s.rejected_unknown_sensor = 2;
  for (std::size_t i = 0; i < kSegments; ++i) {
    SensorHealth& h = s.sensors[i];
    const auto u = static_cast<std::uint64_t>(i + 1);
    h.sensor_id = static_cast<std::uint32_t>(i + 100);
    h.present = i % 2 == 0;
    h.received = 1000 * u + 1;
    h.accepted = 1000 * u;
    h.rejected_nan = u;
    h.rejected_non_unit = u + 1;
    h.rejected_sequence = u + 2;
    h.rejected_future_stamp = u + 3;
    h.deadline_missed = static_cast<std::uint32_t>(i + 4);
    h.stale = i % 3 == 0;
    h.alive = i % 3 != 2;
    h.filter_flags = static_cast<std::uint32_t>(i * 3);
    h.last_sensor_stamp_ns = -static_cast<std::int64_t>(i) * 1'000'000 - seed;
  }
  return s;
}

inline ros2::Header header(int seed, std::string frame) {
  return {{1'765'000'000 + seed, 999'999'999u - static_cast<std::uint32_t>(seed)}, std::move(frame)};
}

inline ros2::TFMessage make_tf(int seed) {
  ros2::TFMessage m;
  for (int i = 0; i < 3 + seed; ++i)
    m.transforms.push_back({header(seed, "twistmocap/subject1/world"), "segment_" + std::to_string(i) + "_é",
                            {vector3(seed, 40 * i), quaternion(seed, 40 * i + 3)}});
  return m;
}

inline ros2::JointState make_joint_state(int seed) {
  ros2::JointState m;
  m.header = header(seed, "");
  for (int i = 0; i < 5 + seed; ++i) {
    m.name.push_back("joint_" + std::string(static_cast<std::size_t>(i), 'x'));
    m.position.push_back(value(seed, i));
    m.velocity.push_back(value(seed, i + 50));
  }  // effort empty: allowed, and it tests an empty sequence after others
  return m;
}

inline ros2::String make_string(int seed) { return {"<robot name=\"r" + std::to_string(seed) + "\"/>\n"}; }

inline ros2::Imu make_imu(int seed) {
  ros2::Imu m;
  m.header = header(seed, "imu_3");
  m.orientation = quaternion(seed, 1);
  m.angular_velocity = vector3(seed, 5);
  m.linear_acceleration = vector3(seed, 8);
  for (std::size_t i = 0; i < 9; ++i) {
    m.orientation_covariance[i] = value(seed, 20 + static_cast<int>(i));
    m.angular_velocity_covariance[i] = value(seed, 30 + static_cast<int>(i));
    m.linear_acceleration_covariance[i] = value(seed, 40 + static_cast<int>(i));
  }
  return m;
}

template <class T>
T make(int seed);
template <> inline ImuSample make<ImuSample>(int seed) { return make_imu_sample(seed); }
template <> inline ImuHubSample make<ImuHubSample>(int seed) { return make_imu_hub_sample(seed); }
template <> inline Skeleton make<Skeleton>(int seed) { return make_skeleton(seed); }
template <> inline Calibration make<Calibration>(int seed) { return make_calibration(seed); }
template <> inline Command make<Command>(int seed) { return make_command(seed); }
template <> inline Status make<Status>(int seed) { return make_status(seed); }
template <> inline ros2::TFMessage make<ros2::TFMessage>(int seed) { return make_tf(seed); }
template <> inline ros2::JointState make<ros2::JointState>(int seed) { return make_joint_state(seed); }
template <> inline ros2::String make<ros2::String>(int seed) { return make_string(seed); }
template <> inline ros2::Imu make<ros2::Imu>(int seed) { return make_imu(seed); }

template <class T>
std::vector<T> sample_values() {
  return {T{}, make<T>(1), make<T>(2)};
}

}  // namespace twistmocap::bus::test
