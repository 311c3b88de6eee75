#include "twistmocap/nodes/fusion_messages.hpp"

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/lie/so3.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap::nodes {

bus::FusionState to_message(FusionState s) {
  switch (s) {
    case FusionState::WaitingForSensors: return bus::FusionState::WaitingForSensors;
    case FusionState::Calibrating: return bus::FusionState::Calibrating;
    case FusionState::Tracking: return bus::FusionState::Tracking;
    case FusionState::Degraded: return bus::FusionState::Degraded;
    case FusionState::Uncalibrated: return bus::FusionState::Uncalibrated;
  }
  return bus::FusionState::WaitingForSensors;
}

bus::CalibrationPose to_message(std::optional<CalibrationStart> s) {
  if (!s) return bus::CalibrationPose::None;
  switch (*s) {
    case CalibrationStart::Auto: return bus::CalibrationPose::AutoStill;
    case CalibrationStart::TPose: return bus::CalibrationPose::TPose;
    case CalibrationStart::NPose: return bus::CalibrationPose::NPose;
  }
  return bus::CalibrationPose::None;
}

bus::SegmentCalibrationStatus to_message(SegmentCalibrationStatus s) {
  switch (s) {
    case SegmentCalibrationStatus::NoSensor: return bus::SegmentCalibrationStatus::NoSensor;
    case SegmentCalibrationStatus::Calibrated: return bus::SegmentCalibrationStatus::Calibrated;
    default: return bus::SegmentCalibrationStatus::Failed;
  }
}

OrientationSample from_message(const bus::ImuSample& m) {
  OrientationSample r;
  r.sensor = m.sensor_id;
  r.sequence_number = m.sequence_number;
  r.sensor_stamp_ns = m.sensor_stamp_ns;
  r.publish_stamp_ns = m.publish_stamp_ns;
  r.earth_R_sensor = bus::to_eigen(m.earth_R_sensor);
  r.filter_flags = m.filter_flags;
  return r;
}

std::optional<FusionCommand> from_message(const bus::Command& c) {
  FusionCommand out;
  out.source_id = c.source_id;
  out.sequence_number = c.sequence_number;
  out.hold_s = c.hold_s;
  switch (c.kind) {
    case bus::CommandKind::StartTPoseCalibration: out.kind = FusionCommandKind::StartTPoseCalibration; break;
    case bus::CommandKind::StartNPoseCalibration: out.kind = FusionCommandKind::StartNPoseCalibration; break;
    case bus::CommandKind::ReZeroHeading: out.kind = FusionCommandKind::ReZeroHeading; break;
    case bus::CommandKind::ResetCalibration: out.kind = FusionCommandKind::ResetCalibration; break;
    case bus::CommandKind::RequestStatus: out.kind = FusionCommandKind::RequestStatus; break;
    case bus::CommandKind::None: return std::nullopt;
  }
  return out;
}

void to_message(const FusedFrame& f, const MessageOrigin& origin, bus::Skeleton& k) {
  k = bus::Skeleton{};
  k.subject_id = origin.subject_id;
  k.source_id = origin.source_id;
  k.frame_sequence = f.sequence;
  k.frame_stamp_ns = f.stamp_ns;
  k.oldest_sensor_stamp_ns = f.oldest_sensor_stamp_ns;
  k.newest_sensor_stamp_ns = f.newest_sensor_stamp_ns;
  k.first_sample_publish_stamp_ns = f.first_sample_publish_ns ? f.first_sample_publish_ns : f.completing_sample_publish_ns;
  k.completing_sample_publish_stamp_ns = f.completing_sample_publish_ns;
  k.fusion_state = to_message(f.state);
  k.calibrated = f.calibrated;
  for (std::size_t seg = 0; seg < kSegmentCount; ++seg) k.segments[seg].stale = f.segment_stale[seg];
  if (!f.calibrated) return;
  const SkeletonFrame& frame = f.solved;
  for (std::size_t seg = 0; seg < kSegmentCount; ++seg) {
    const SegmentState& st = frame.segments[seg];
    auto& out = k.segments[seg];
    out.world_p_segment = bus::to_wire(Eigen::Vector3d(st.world_T_segment.translation()));
    out.world_R_segment = bus::to_wire(Eigen::Quaterniond(st.world_T_segment.rotation()).normalized());
    out.valid = st.validity != Validity::Invalid && st.position_validity != Validity::Invalid;
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    auto& out = k.joints[j];
    out.world_p_joint = bus::to_wire(frame.joint_position[j]);
    out.position_valid = frame.joint_position_validity[j] != Validity::Invalid;
    const bool angles_ok = frame.angle_validity[j] != Validity::Invalid;
    const IsbJointView v = isb_joint(frame.isb, jid);
    out.isb_first_deg = v.deg[0];
    out.isb_second_deg = v.deg[1];
    out.isb_third_deg = v.deg[2];
    out.isb_gimbal_lock = v.gimbal_lock;
    out.isb_valid = angles_ok;
    if (const double* d = inter_segment_angle(frame.inter_segment, jid)) {
      out.inter_segment_deg = *d;
      out.inter_segment_valid = angles_ok;
    }
    // parent_R_child = exp(θ ω̂), θ ∈ [0, π] (paper §III); the axis is z by convention at θ = 0.
    const AxisAngle aa = axis_angle(frame.parent_R_child[j]);
    out.twist_angle_deg = aa.theta * kDegPerRad;
    out.twist_axis = aa.theta > 0.0 ? bus::to_wire(aa.axis) : bus::Vector3{0.0, 0.0, 1.0};
    out.twist_valid = angles_ok;
  }
}

bus::Calibration calibration_message(const SubjectFusion& fusion, const MessageOrigin& origin, std::int64_t stamp_ns) {
  bus::Calibration c;
  c.subject_id = origin.subject_id;
  c.source_id = origin.source_id;
  c.sequence_number = fusion.calibration_sequence();
  c.stamp_ns = stamp_ns;
  const auto& calibration = fusion.calibration();
  const auto& report = fusion.calibration_report();
  c.pose = calibration ? to_message(fusion.calibration_start()) : bus::CalibrationPose::None;
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    auto& out = c.segments[k];
    const auto sensor = fusion.map().sensor_on(static_cast<SegmentId>(k));
    out.sensor_id = sensor.value_or(0);
    out.status = sensor ? bus::SegmentCalibrationStatus::Pending : bus::SegmentCalibrationStatus::NoSensor;
    if (report) out.status = to_message(report->segments[k].status);
    if (calibration && calibration->segments[k]) {
      out.sensor_R_segment = bus::to_wire(calibration->segments[k]->sensor_R_segment);
      out.world_R_earth = bus::to_wire(calibration->segments[k]->world_R_earth);
      if (!report) out.status = bus::SegmentCalibrationStatus::Calibrated;
    }
  }
  return c;
}

bool should_adopt(const bus::Calibration& peer, std::optional<CalibrationOrigin> in_force) {
  if (peer.pose == bus::CalibrationPose::None) return false;
  if (!calibration_from_message(peer)) return false;
  return !in_force || origin_of(peer) > *in_force;
}

std::optional<Calibration> calibration_from_message(const bus::Calibration& c) {
  if (c.pose == bus::CalibrationPose::None) return std::nullopt;
  Calibration out;
  bool any = false;
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    const auto& seg = c.segments[k];
    if (seg.status != bus::SegmentCalibrationStatus::Calibrated) continue;
    out.segments[k] = SensorCalibration{seg.sensor_id, bus::to_eigen(seg.sensor_R_segment), bus::to_eigen(seg.world_R_earth)};
    any = true;
  }
  if (!any) return std::nullopt;
  return out;
}

std::optional<CalibrationStart> start_from_message(bus::CalibrationPose p) {
  switch (p) {
    case bus::CalibrationPose::AutoStill: return CalibrationStart::Auto;
    case bus::CalibrationPose::TPose: return CalibrationStart::TPose;
    case bus::CalibrationPose::NPose: return CalibrationStart::NPose;
    default: return std::nullopt;
  }
}

io::CalibrationState to_state(const bus::Calibration& c) {
  io::CalibrationState s;
  s.subject_id = c.subject_id;
  s.source_id = c.source_id;
  s.sequence_number = c.sequence_number;
  s.stamp_ns = c.stamp_ns;
  s.start = start_from_message(c.pose);
  if (auto cal = calibration_from_message(c)) s.calibration = *cal;
  return s;
}

bus::Calibration from_state(const io::CalibrationState& s, const SensorMap& map) {
  bus::Calibration c;
  c.subject_id = s.subject_id;
  c.source_id = s.source_id;
  c.sequence_number = s.sequence_number;
  c.stamp_ns = s.stamp_ns;
  c.pose = s.start ? to_message(s.start) : bus::CalibrationPose::AutoStill;  // a calibration, of unknown start
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    auto& out = c.segments[k];
    const auto sensor = map.sensor_on(static_cast<SegmentId>(k));
    out.sensor_id = sensor.value_or(0);
    out.status = sensor ? bus::SegmentCalibrationStatus::Pending : bus::SegmentCalibrationStatus::NoSensor;
    if (const auto& seg = s.calibration.segments[k]) {
      out.sensor_id = seg->sensor;
      out.sensor_R_segment = bus::to_wire(seg->sensor_R_segment);
      out.world_R_earth = bus::to_wire(seg->world_R_earth);
      out.status = bus::SegmentCalibrationStatus::Calibrated;
    }
  }
  return c;
}

bus::Status status_message(const SubjectFusion& fusion, const MessageOrigin& origin, std::int64_t stamp_ns,
                           std::uint64_t frames_published) {
  bus::Status st;
  st.subject_id = origin.subject_id;
  st.source_id = origin.source_id;
  st.stamp_ns = stamp_ns;
  st.fusion_state = to_message(fusion.state());
  st.frames_published = frames_published;
  st.frames_incomplete = fusion.frames_incomplete();
  st.rejected_unknown_sensor = fusion.rejected_unknown_sensor();
  for (const SensorHealth& s : fusion.sensors()) {
    bus::SensorHealth& h = st.sensors[index(s.segment)];
    h.sensor_id = s.sensor;
    h.present = true;
    h.received = s.samples.received();
    h.accepted = s.samples[SampleVerdict::Accepted];
    h.rejected_nan = s.samples[SampleVerdict::NonFinite];
    h.rejected_non_unit = s.samples[SampleVerdict::NonUnit];
    h.rejected_sequence = s.samples[SampleVerdict::Duplicate] + s.samples[SampleVerdict::OutOfOrder];
    h.rejected_future_stamp = s.samples[SampleVerdict::FutureStamp];
    h.deadline_missed = s.deadline_missed;
    h.stale = s.stale || !s.seen;
    h.alive = s.alive;
    h.filter_flags = s.filter_flags;
    h.last_sensor_stamp_ns = s.last_sensor_stamp_ns;
  }
  return st;
}

}  // namespace twistmocap::nodes
