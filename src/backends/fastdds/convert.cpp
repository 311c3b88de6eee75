#include "backends/fastdds/convert.hpp"

#include <array>
#include <cstdint>

#include "Calibration.h"
#include "Command.h"
#include "Common.h"
#include "ImuHubSample.h"
#include "ImuSample.h"
#include "Skeleton.h"
#include "Status.h"

// fastddsgen types expose each field as an accessor pair: out.f(value) / in.f().
#define TO(f) out.f(in.f)
#define FROM(f) out.f = in.f()
#define TO_ENUM(f) out.f(static_cast<std::uint8_t>(in.f))
#define FROM_ENUM(f) out.f = static_cast<decltype(out.f)>(in.f())
#define TO_NESTED(f) to_wire(in.f, out.f())
#define FROM_NESTED(f) from_wire(in.f(), out.f)

namespace twistmocap::backends::fastdds {

namespace {

void to_wire(const bus::Quaternion& in, msg::Quaternion& out) { TO(w); TO(x); TO(y); TO(z); }
void from_wire(const msg::Quaternion& in, bus::Quaternion& out) { FROM(w); FROM(x); FROM(y); FROM(z); }
void to_wire(const bus::Vector3& in, msg::Vector3& out) { TO(x); TO(y); TO(z); }
void from_wire(const msg::Vector3& in, bus::Vector3& out) { FROM(x); FROM(y); FROM(z); }

void to_wire(const bus::SegmentPose& in, msg::SegmentPose& out) {
  TO_NESTED(world_p_segment); TO_NESTED(world_R_segment); TO(valid); TO(stale);
}
void from_wire(const msg::SegmentPose& in, bus::SegmentPose& out) {
  FROM_NESTED(world_p_segment); FROM_NESTED(world_R_segment); FROM(valid); FROM(stale);
}

void to_wire(const bus::JointState& in, msg::JointState& out) {
  TO_NESTED(world_p_joint); TO(position_valid);
  TO(isb_first_deg); TO(isb_second_deg); TO(isb_third_deg); TO(isb_gimbal_lock); TO(isb_valid);
  TO(inter_segment_deg); TO(inter_segment_valid);
  TO(twist_angle_deg); TO_NESTED(twist_axis); TO(twist_valid);
}
void from_wire(const msg::JointState& in, bus::JointState& out) {
  FROM_NESTED(world_p_joint); FROM(position_valid);
  FROM(isb_first_deg); FROM(isb_second_deg); FROM(isb_third_deg); FROM(isb_gimbal_lock); FROM(isb_valid);
  FROM(inter_segment_deg); FROM(inter_segment_valid);
  FROM(twist_angle_deg); FROM_NESTED(twist_axis); FROM(twist_valid);
}

void to_wire(const bus::SegmentCalibration& in, msg::SegmentCalibration& out) {
  TO(sensor_id); TO_ENUM(status); TO_NESTED(sensor_R_segment); TO_NESTED(world_R_earth);
}
void from_wire(const msg::SegmentCalibration& in, bus::SegmentCalibration& out) {
  FROM(sensor_id); FROM_ENUM(status); FROM_NESTED(sensor_R_segment); FROM_NESTED(world_R_earth);
}

void to_wire(const bus::SensorHealth& in, msg::SensorHealth& out) {
  TO(sensor_id); TO(present); TO(received); TO(accepted); TO(rejected_nan); TO(rejected_non_unit);
  TO(rejected_sequence); TO(rejected_future_stamp); TO(deadline_missed); TO(stale); TO(alive);
  TO(filter_flags); TO(last_sensor_stamp_ns);
}
void from_wire(const msg::SensorHealth& in, bus::SensorHealth& out) {
  FROM(sensor_id); FROM(present); FROM(received); FROM(accepted); FROM(rejected_nan);
  FROM(rejected_non_unit); FROM(rejected_sequence); FROM(rejected_future_stamp);
  FROM(deadline_missed); FROM(stale); FROM(alive); FROM(filter_flags); FROM(last_sensor_stamp_ns);
}

template <class In, class Out, std::size_t N>
void to_wire_array(const std::array<In, N>& in, std::array<Out, N>& out) {
  for (std::size_t i = 0; i < N; ++i) to_wire(in[i], out[i]);
}
template <class In, class Out, std::size_t N>
void from_wire_array(const std::array<In, N>& in, std::array<Out, N>& out) {
  for (std::size_t i = 0; i < N; ++i) from_wire(in[i], out[i]);
}

}  // namespace

void to_wire(const bus::ImuSample& in, msg::ImuSample& out) {
  TO(subject_id); TO(sensor_id); TO(sequence_number); TO(sensor_stamp_ns); TO(publish_stamp_ns);
  TO_NESTED(earth_R_sensor); TO(filter_flags); TO(has_gyro); TO(has_acc); TO(has_mag);
  TO_NESTED(gyro_rad_s); TO_NESTED(acc_m_s2); TO_NESTED(mag_uT);
}
void from_wire(const msg::ImuSample& in, bus::ImuSample& out) {
  FROM(subject_id); FROM(sensor_id); FROM(sequence_number); FROM(sensor_stamp_ns);
  FROM(publish_stamp_ns); FROM_NESTED(earth_R_sensor); FROM(filter_flags); FROM(has_gyro);
  FROM(has_acc); FROM(has_mag); FROM_NESTED(gyro_rad_s); FROM_NESTED(acc_m_s2); FROM_NESTED(mag_uT);
}

void to_wire(const bus::ImuHubSample& in, msg::ImuHubSample& out) {
  TO(subject_id); TO(hub_id); TO(sequence_number); TO(publish_stamp_ns);
  auto& samples = out.samples();
  samples.resize(in.samples.size());
  for (std::size_t i = 0; i < in.samples.size(); ++i) to_wire(in.samples[i], samples[i]);
}
void from_wire(const msg::ImuHubSample& in, bus::ImuHubSample& out) {
  FROM(subject_id); FROM(hub_id); FROM(sequence_number); FROM(publish_stamp_ns);
  const auto& samples = in.samples();
  out.samples.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) from_wire(samples[i], out.samples[i]);
}

void to_wire(const bus::Skeleton& in, msg::Skeleton& out) {
  TO(subject_id); TO(source_id); TO(frame_sequence); TO(frame_stamp_ns);
  TO(oldest_sensor_stamp_ns); TO(newest_sensor_stamp_ns); TO(first_sample_publish_stamp_ns);
  TO(completing_sample_publish_stamp_ns);
  TO(fusion_publish_stamp_ns); TO_ENUM(fusion_state); TO(calibrated);
  to_wire_array(in.segments, out.segments());
  to_wire_array(in.joints, out.joints());
}
void from_wire(const msg::Skeleton& in, bus::Skeleton& out) {
  FROM(subject_id); FROM(source_id); FROM(frame_sequence); FROM(frame_stamp_ns);
  FROM(oldest_sensor_stamp_ns); FROM(newest_sensor_stamp_ns); FROM(first_sample_publish_stamp_ns);
  FROM(completing_sample_publish_stamp_ns);
  FROM(fusion_publish_stamp_ns); FROM_ENUM(fusion_state); FROM(calibrated);
  from_wire_array(in.segments(), out.segments);
  from_wire_array(in.joints(), out.joints);
}

void to_wire(const bus::Calibration& in, msg::Calibration& out) {
  TO(subject_id); TO(source_id); TO(sequence_number); TO(stamp_ns); TO_ENUM(pose);
  to_wire_array(in.segments, out.segments());
}
void from_wire(const msg::Calibration& in, bus::Calibration& out) {
  FROM(subject_id); FROM(source_id); FROM(sequence_number); FROM(stamp_ns); FROM_ENUM(pose);
  from_wire_array(in.segments(), out.segments);
}

void to_wire(const bus::Command& in, msg::Command& out) {
  TO(subject_id); TO(source_id); TO(sequence_number); TO(stamp_ns); TO_ENUM(kind); TO(hold_s);
}
void from_wire(const msg::Command& in, bus::Command& out) {
  FROM(subject_id); FROM(source_id); FROM(sequence_number); FROM(stamp_ns); FROM_ENUM(kind);
  FROM(hold_s);
}

void to_wire(const bus::Status& in, msg::Status& out) {
  TO(subject_id); TO(source_id); TO(stamp_ns); TO_ENUM(fusion_state); TO(frames_published);
  TO(frames_incomplete); TO(rejected_unknown_sensor);
  to_wire_array(in.sensors, out.sensors());
}
void from_wire(const msg::Status& in, bus::Status& out) {
  FROM(subject_id); FROM(source_id); FROM(stamp_ns); FROM_ENUM(fusion_state);
  FROM(frames_published); FROM(frames_incomplete); FROM(rejected_unknown_sensor);
  from_wire_array(in.sensors(), out.sensors);
}

}  // namespace twistmocap::backends::fastdds
