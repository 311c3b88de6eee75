// Live calibration: find the still window(s) in a stream of samples, then calibrate.

#include <limits>
#include <string>
#include <utility>

#include "calibration_detail.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"

namespace twistmocap {

CalibrationReport calibrate_with_facing_axis(const SensorMap& map, const StaticWindow& window,
                                             const FacingFromAxis& axis, const CalibratorParams& params,
                                             const EarthAlignment& common_R_earth) {
  std::string why;
  std::optional<double> facing;
  const std::string label = "heading sensor (" + std::string(name(axis.segment)) + ")";
  if (const auto id = map.sensor_on(axis.segment); !id) {
    why = label + ": no sensor mapped to the segment";
  } else if (const auto f = window.earth_R_sensor.find(*id); f == window.earth_R_sensor.end()) {
    why = label + ": sensor " + std::to_string(*id) + " has no samples in the window";
  } else {
    const QuaternionMean m = average_quaternions(f->second, params.unit_norm_tolerance);
    Eigen::Quaterniond common_R_sensor = m.mean;
    if (const auto a = common_R_earth.find(*id); a != common_R_earth.end())
      common_R_sensor = a->second.normalized() * common_R_sensor;
    if (m.used > 0) facing = facing_from_sensor_axis(common_R_sensor, axis.axis_in_sensor);
    if (!facing)
      why = label + ": " + (m.used == 0 ? "no valid sample in the window"
                                        : "the heading axis is within ~6 deg of vertical (or zero)");
  }
  if (facing) return calibrate_with_facing(map, window, *facing, params, common_R_earth);
  CalibrationReport rep =
      calibrate_with_facing(map, window, std::numeric_limits<double>::quiet_NaN(), params, common_R_earth);
  // calibrate_with_facing says "the given facing is not a finite number": say why instead.
  for (auto& p : rep.problems)
    if (p.find("given facing") != std::string::npos) p = why;
  rep.ok = false;
  return rep;
}

Calibrator::Calibrator(SensorMap map, CalibrationProcedure procedure, CalibratorParams params)
    : map_(std::move(map)), procedure_(std::move(procedure)), params_(params) {}

void Calibrator::add(SensorId sensor, std::int64_t t_ns, const Eigen::Quaterniond& earth_R_sensor) {
  if (state_.phase == CalibratorState::Phase::Done) return;
  if (!map_.segment_of(sensor)) {
    ++state_.unmapped_samples;
    return;
  }
  auto& buf = state_.recent[sensor];
  if (!buf.empty() && t_ns <= buf.back().t_ns) {
    ++state_.out_of_order_samples;
    return;
  }
  // Invalid samples are kept: calibrate() counts and reports them.
  buf.push_back({t_ns, earth_R_sensor});
  while (!buf.empty() && buf.front().t_ns < t_ns - params_.still_duration_ns) buf.pop_front();
  if (!state_.first_t_ns) {
    state_.first_t_ns = t_ns;
    state_.next_check_ns = t_ns;
  }
  if (t_ns < state_.next_check_ns) return;
  state_.next_check_ns = t_ns + params_.check_interval_ns;
  if (t_ns - *state_.first_t_ns < params_.still_duration_ns) return;  // not yet observed a full window

  const bool first_phase = state_.phase == CalibratorState::Phase::WaitingFirst;
  const CalibrationPose pose = first_phase ? procedure_.first : *procedure_.second;
  auto w = still_window(t_ns, pose);
  if (!w || (!first_phase && !differs_from_first(*w))) {
    // The pose ended before settle_ns passed. If it was held since observation began (samples
    // started mid-hold: a late-joining sensor stream), no motion into the pose was seen, so
    // settling is moot: its last still window is the pose. Missing it would let the next pose
    // pass for this one — for N then T, a calibration facing backwards.
    const bool held_from_start = first_phase && state_.still_since_ns && state_.held_since_start;
    std::optional<StaticWindow> last = std::move(state_.last_still);
    state_.still_since_ns.reset();
    state_.last_still.reset();
    state_.held_since_start = false;
    if (!held_from_start || !last) return;
    w = std::move(last);
  } else {
    if (!state_.still_since_ns) {
      state_.still_since_ns = t_ns;
      state_.held_since_start = first_phase && t_ns - *state_.first_t_ns < params_.still_duration_ns + params_.check_interval_ns;
    }
    if (t_ns - *state_.still_since_ns < params_.settle_ns) {
      if (state_.held_since_start) state_.last_still = std::move(w);
      return;
    }
  }
  state_.still_since_ns.reset();
  state_.last_still.reset();
  state_.held_since_start = false;

  if (!first_phase) {
    state_.result = calibrate(map_, *state_.first_window, *w, params_, procedure_.common_R_earth);
    state_.phase = CalibratorState::Phase::Done;
    return;
  }
  if (!procedure_.second) {
    state_.result = procedure_.facing_from_axis
                        ? calibrate_with_facing_axis(map_, *w, *procedure_.facing_from_axis, params_,
                                                     procedure_.common_R_earth)
                        : calibrate_with_facing(map_, *w, procedure_.facing_in_earth_rad, params_,
                                                procedure_.common_R_earth);
    state_.phase = CalibratorState::Phase::Done;
    return;
  }
  bool any_moving = false;
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    const auto seg = static_cast<SegmentId>(si);
    const double change = detail::angle_between(reference_orientation(procedure_.first, seg),
                                                reference_orientation(*procedure_.second, seg));
    any_moving |= change > 1e-9 && map_.sensor_on(seg).has_value();
  }
  if (!any_moving) {
    // No mapped sensor can show the pose change: waiting would never end. Report now.
    StaticWindow second = *w;
    second.pose = *procedure_.second;
    state_.result = calibrate(map_, *w, second, params_, procedure_.common_R_earth);
    state_.phase = CalibratorState::Phase::Done;
    return;
  }
  state_.first_window = std::move(w);
  state_.phase = CalibratorState::Phase::WaitingSecond;
}

std::optional<StaticWindow> Calibrator::still_window(std::int64_t t_ns, CalibrationPose pose) const {
  StaticWindow w;
  w.pose = pose;
  bool any_full = false;
  for (const auto& [id, buf] : state_.recent) {
    std::vector<Eigen::Quaterniond> samples;
    for (const auto& s : buf)
      if (s.t_ns >= t_ns - params_.still_duration_ns && s.t_ns <= t_ns) samples.push_back(s.q);
    if (samples.empty()) continue;  // silent sensor: calibrate() reports it missing
    const QuaternionMean m = average_quaternions(samples, params_.unit_norm_tolerance);
    if (m.used >= 2 && !(m.spread_rad <= params_.max_spread_rad)) return std::nullopt;  // someone moves
    any_full |= m.used >= params_.min_samples;
    w.earth_R_sensor.emplace(id, std::move(samples));
  }
  if (!any_full) return std::nullopt;
  return w;
}

bool Calibrator::differs_from_first(const StaticWindow& w) const {
  const StaticWindow& first = *state_.first_window;
  for (const auto& [id, samples] : w.earth_R_sensor) {
    const auto seg = map_.segment_of(id);
    const auto f = first.earth_R_sensor.find(id);
    if (!seg || f == first.earth_R_sensor.end()) continue;
    if (detail::angle_between(reference_orientation(first.pose, *seg), reference_orientation(w.pose, *seg)) < 1e-9)
      continue;  // this segment is not expected to move
    const QuaternionMean a = average_quaternions(f->second, params_.unit_norm_tolerance);
    const QuaternionMean b = average_quaternions(samples, params_.unit_norm_tolerance);
    if (a.used == 0 || b.used == 0) continue;
    if (detail::angle_between(a.mean, b.mean) >= params_.min_pose_change_rad) return true;
  }
  return false;
}

}  // namespace twistmocap
