#include "twistmocap/core/fusion/subject_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twistmocap/core/kinematics/anthropometry.hpp"

namespace twistmocap {

namespace {

std::vector<SensorId> mapped_sensors(const SensorMap& map) {
  std::vector<SensorId> out;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (auto id = map.sensor_on(static_cast<SegmentId>(s))) out.push_back(*id);
  return out;
}

// Runs in the member initialisers, before the frame assembler divides by the frame rate.
const SensorMap& checked(const BodyModel& model, const SensorMap& map, const SubjectFusionParams& p) {
  if (auto why = validate(model)) throw std::invalid_argument("subject fusion: body model: " + *why);
  if (map.size() == 0) throw std::invalid_argument("subject fusion: the sensor map is empty");
  if (!(p.assembler.frame_rate_hz > 0.0)) throw std::invalid_argument("subject fusion: frame rate must be > 0 Hz");
  if (p.status_period_ns <= 0) throw std::invalid_argument("subject fusion: status period must be > 0");
  if (p.deadline_ns && *p.deadline_ns <= 0) throw std::invalid_argument("subject fusion: deadline must be > 0");
  return map;
}

}  // namespace

SubjectFusion::SubjectFusion(const BodyModel& model, const SensorMap& map, SubjectFusionParams params)
    : model_(model),
      map_(checked(model, map, params)),
      params_(params),
      assembler_(mapped_sensors(map), params.assembler) {
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (auto id = map.sensor_on(static_cast<SegmentId>(s))) {
      SensorHealth h;
      h.sensor = *id;
      h.segment = static_cast<SegmentId>(s);
      health_.push_back(h);
    }
  readings_.reserve(health_.size());
  deadline_due_ns_.assign(health_.size(), 0);
  if (map.sensor_on(SegmentId::Torso)) trunk_ = SegmentId::Torso;
  else if (map.sensor_on(SegmentId::Pelvis)) trunk_ = SegmentId::Pelvis;
  if (params_.auto_calibrate) begin_calibration(CalibrationStart::Auto, 0.0);
}

std::optional<std::size_t> SubjectFusion::slot(SensorId s) const {
  for (std::size_t i = 0; i < health_.size(); ++i)
    if (health_[i].sensor == s) return i;
  return std::nullopt;
}

SampleVerdict SubjectFusion::add(const OrientationSample& r, std::int64_t now_ns) {
  ++samples_;
  const SampleVerdict v = assembler_.add(r.sensor, r.sequence_number, r.sensor_stamp_ns, r.publish_stamp_ns,
                                         r.earth_R_sensor, now_ns);
  const auto i = slot(r.sensor);
  (i ? health_[*i].samples : unknown_sensor_samples_).count(v);
  if (v != SampleVerdict::Accepted) {
    ++rejected_;
    status_dirty_ = true;
    return v;
  }
  SensorHealth& h = health_[*i];
  if (params_.deadline_ns) {
    count_missed_deadlines(*i, now_ns);  // the gap this sample ends
    deadline_due_ns_[*i] = now_ns + *params_.deadline_ns;
  }
  if (!h.alive || !h.seen) status_dirty_ = true;
  h.filter_flags = r.filter_flags;
  h.last_sensor_stamp_ns = r.sensor_stamp_ns;
  h.alive = h.seen = true;
  // The calibrator takes every accepted sample at its own stamp, not the released frames: a
  // sample that arrives after its frame went out (an IMU host stalled, then caught up in a
  // burst) still counts for the still window — a subject holding the pose is calibrated.
  // On the frames' clock: a sender whose clock offset is being corrected is mapped as in assembly.
  if (calibrator_) {
    const std::int64_t stamp = r.sensor_stamp_ns + assembler_.sensor_clock(r.sensor)->correction_ns;
    calibrator_->add(r.sensor, stamp, r.earth_R_sensor);
    if (calibrator_->result()) finish_calibration();
  }
  return v;
}

void SubjectFusion::deadline_missed(SensorId sensor) {
  if (auto i = slot(sensor)) {
    ++health_[*i].deadline_missed;
    status_dirty_ = true;
  }
}

void SubjectFusion::count_missed_deadlines(std::size_t i, std::int64_t now_ns) {
  std::int64_t& due = deadline_due_ns_[i];
  if (!params_.deadline_ns || due == 0 || now_ns < due) return;
  const std::int64_t period = *params_.deadline_ns;
  const std::int64_t missed = 1 + (now_ns - due) / period;  // one per period of silence
  health_[i].deadline_missed += static_cast<std::uint32_t>(missed);
  due += missed * period;
  status_dirty_ = true;
}

void SubjectFusion::count_missed_deadlines(std::int64_t now_ns) {
  if (!params_.deadline_ns) return;
  for (std::size_t i = 0; i < health_.size(); ++i) count_missed_deadlines(i, now_ns);
}

void SubjectFusion::sensor_lost(SensorId sensor) {
  if (auto i = slot(sensor)) {
    deadline_due_ns_[*i] = 0;  // no live sender: no deadline (as DDS: not for a not-alive instance)
    health_[*i].alive = false;
    status_dirty_ = true;
  }
}

void SubjectFusion::begin_calibration(CalibrationStart start, double hold_s) {
  CalibrationProcedure proc;
  proc.first = start == CalibrationStart::TPose ? CalibrationPose::TPose : CalibrationPose::NPose;
  proc.second = start == CalibrationStart::TPose ? CalibrationPose::NPose : CalibrationPose::TPose;
  CalibratorParams cp = params_.calibrator;
  // hold_s comes off the wire: NaN, ±inf or an absurd hold (beyond an hour; 1e10 s would not
  // even fit in int64 ns) is a corrupt command and gets the default, like 0.
  constexpr double kMaxHold_s = 3600.0;
  if (hold_s > 0.0 && hold_s <= kMaxHold_s) cp.still_duration_ns = static_cast<std::int64_t>(hold_s * 1e9);
  calibrator_.emplace(map_, proc, cp);
  calibrating_ = start;
  status_dirty_ = true;
}

void SubjectFusion::set_calibration(Calibration c, std::optional<CalibrationStart> start,
                                    std::optional<CalibrationReport> report) {
  calibration_ = std::move(c);
  calibration_start_ = start;
  report_ = std::move(report);
  solver_.emplace(model_, map_, *calibration_, params_.solver);
  // A re-zero (no report) turns every sensor's world_R_earth alike: the relative offsets stay.
  if (params_.heading_constraint && (report_ || !heading_)) {
    heading_.emplace(model_, *params_.heading_constraint);
    last_solved_ns_.reset();
  }
  ++calibration_sequence_;
  status_dirty_ = true;
}

void SubjectFusion::finish_calibration() {
  CalibrationReport report = *calibrator_->result();
  const CalibrationStart start = *calibrating_;
  calibrator_.reset();
  calibrating_.reset();
  const bool any = std::any_of(report.calibration.segments.begin(), report.calibration.segments.end(),
                               [](const auto& c) { return c.has_value(); });
  if (report.facing_resolved && any) {
    Calibration c = report.calibration;
    set_calibration(std::move(c), start, std::move(report));
  } else if (params_.auto_calibrate || start == CalibrationStart::Auto) {
    begin_calibration(start, 0.0);  // try again with the next still poses
  }
}

bool SubjectFusion::restore_calibration(const Calibration& c, std::optional<CalibrationStart> start) {
  // The wire rounds nothing (doubles), so a peer's unit quaternions stay unit to ~1e-15.
  constexpr double kUnitTolerance = 1e-6;
  auto unit = [](const Eigen::Quaterniond& q) {
    return std::isfinite(q.coeffs().sum()) && std::abs(q.norm() - 1.0) <= kUnitTolerance;
  };
  bool any = false;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& seg = c.segments[s];
    if (!seg) continue;
    if (map_.sensor_on(static_cast<SegmentId>(s)) != seg->sensor || !unit(seg->sensor_R_segment) || !unit(seg->world_R_earth))
      return false;
    any = true;
  }
  if (!any) return false;
  calibrator_.reset();
  calibrating_.reset();
  set_calibration(c, start, std::nullopt);
  return true;
}

void SubjectFusion::reset_calibration() {
  calibration_.reset();
  calibration_start_.reset();
  report_.reset();
  solver_.reset();
  heading_.reset();
  calibrator_.reset();
  calibrating_.reset();
  ++calibration_sequence_;
  status_dirty_ = true;
  if (params_.auto_calibrate) begin_calibration(CalibrationStart::Auto, 0.0);
}

bool SubjectFusion::command(const FusionCommand& cmd) {
  auto [it, fresh] = last_command_sequence_.try_emplace(cmd.source_id, cmd.sequence_number);
  if (!fresh) {
    if (cmd.sequence_number <= it->second) return false;
    it->second = cmd.sequence_number;
  }
  switch (cmd.kind) {
    case FusionCommandKind::StartTPoseCalibration:
      begin_calibration(CalibrationStart::TPose, cmd.hold_s);
      break;
    case FusionCommandKind::StartNPoseCalibration:
      begin_calibration(CalibrationStart::NPose, cmd.hold_s);
      break;
    case FusionCommandKind::ReZeroHeading:
      if (calibration_ && trunk_ && trunk_earth_R_sensor_)
        if (auto c = rezero_heading(*calibration_, *trunk_, *trunk_earth_R_sensor_))
          set_calibration(std::move(*c), calibration_start_, std::nullopt);
      break;
    case FusionCommandKind::ResetCalibration:
      reset_calibration();
      break;
    case FusionCommandKind::RequestStatus:
      status_dirty_ = true;
      last_status_ns_.reset();
      break;
  }
  return true;
}

bool SubjectFusion::next_frame(std::int64_t now_ns, FusedFrame& out) {
  count_missed_deadlines(now_ns);
  std::optional<AssembledFrame> f = assembler_.poll(now_ns);
  if (!f) return false;
  readings_.clear();
  bool any_stale = false, have_stamp = false;
  out.segment_stale.fill(false);
  out.oldest_sensor_stamp_ns = out.newest_sensor_stamp_ns = out.first_sample_publish_ns = 0;
  for (std::size_t i = 0; i < f->readings.size(); ++i) {
    const AssembledReading& r = f->readings[i];
    SensorHealth& h = health_[i];
    const bool usable = r.quality == ReadingQuality::Interpolated || r.quality == ReadingQuality::Held;
    if (h.stale != !usable) status_dirty_ = true;
    h.stale = !usable;
    out.segment_stale[index(h.segment)] = !usable;
    any_stale |= !usable;
    if (!usable) continue;
    readings_.push_back({r.sensor, r.earth_R_sensor});
    if (trunk_ && h.segment == *trunk_) trunk_earth_R_sensor_ = r.earth_R_sensor;
    if (!have_stamp) {
      out.oldest_sensor_stamp_ns = out.newest_sensor_stamp_ns = r.sample_stamp_ns;
      out.first_sample_publish_ns = r.sample_publish_ns;
      have_stamp = true;
    }
    out.oldest_sensor_stamp_ns = std::min(out.oldest_sensor_stamp_ns, r.sample_stamp_ns);
    out.newest_sensor_stamp_ns = std::max(out.newest_sensor_stamp_ns, r.sample_stamp_ns);
    out.first_sample_publish_ns = std::min(out.first_sample_publish_ns, r.sample_publish_ns);
  }

  FusionState state = FusionState::Tracking;
  if (std::any_of(health_.begin(), health_.end(), [](const SensorHealth& h) { return !h.seen; }))
    state = FusionState::WaitingForSensors;
  else if (calibrator_) state = FusionState::Calibrating;
  else if (!solver_) state = FusionState::Uncalibrated;
  else if (any_stale) state = FusionState::Degraded;
  if (state != state_) status_dirty_ = true;
  state_ = state;

  out.sequence = f->sequence;
  out.stamp_ns = f->stamp_ns;
  out.completing_sample_publish_ns = f->newest_sample_publish_ns;
  out.state = state;
  out.calibrated = solver_.has_value();
  if (solver_ && heading_) {
    const double dt = last_solved_ns_ ? static_cast<double>(f->stamp_ns - *last_solved_ns_) * 1e-9 : 0.0;
    correct_readings(*heading_, map_, *calibration_, readings_, dt);
    last_solved_ns_ = f->stamp_ns;
  }
  if (solver_) solver_->solve(f->stamp_ns, readings_, out.solved);
  ++frames_;
  return true;
}

bool SubjectFusion::status_due(std::int64_t now_ns) const {
  if (!last_status_ns_) return true;
  const std::int64_t since = now_ns - *last_status_ns_;
  return since >= params_.status_period_ns || (status_dirty_ && since >= params_.status_min_gap_ns);
}

void SubjectFusion::status_reported(std::int64_t now_ns) {
  last_status_ns_ = now_ns;
  status_dirty_ = false;
}

std::optional<std::int64_t> SubjectFusion::next_deadline(std::int64_t now_ns) const {
  std::optional<std::int64_t> t;
  // A frame whose wait ran out already but was not released has no data to be made from: a
  // new sample wakes the caller then, so that time is no deadline (no spinning).
  if (auto frame = assembler_.next_frame_time(); frame && *frame + params_.assembler.max_wait_ns > now_ns)
    t = *frame + params_.assembler.max_wait_ns;
  const std::int64_t status = last_status_ns_
                                  ? *last_status_ns_ + (status_dirty_ ? params_.status_min_gap_ns : params_.status_period_ns)
                                  : now_ns;
  return t ? std::min(*t, status) : status;
}

}  // namespace twistmocap
