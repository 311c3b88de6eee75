// Batch calibration from one or two static windows (paper eq. 4, DESIGN §5).
//
// With R_s = reference_orientation(pose, s), W = world_R_earth (common) and Ē_s the window's
// mean earth_R_sensor (already in the common earth frame), R_s = W · Ē_s · M_s gives the mount
//   M_s = sensor_R_segment = (W · Ē_s)⁻¹ · R_s                                    (eq. 4)
// Two poses A, B: Ē_s^B · (Ē_s^A)⁻¹ = W⁻¹ · D_s · W with D_s = R_s^B · (R_s^A)⁻¹, i.e. the
// world-frame abduction D_s seen from the earth frame; W⁻¹ = Rz(facing) turns D_s's rotation
// axis (anterior) into the observed one, so the facing is the 2-D angle between them.

#include <cmath>
#include <numbers>

#include "calibration_detail.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"

namespace twistmocap {

namespace {

using detail::fmt_deg;
using detail::sensor_label;

struct SensorWindow {
  bool present = false;  ///< the window had an entry for the sensor
  QuaternionMean mean;   ///< of earth_R_sensor, in the common earth frame
  WindowStats stats;
};

struct Prepared {
  std::array<std::optional<SensorId>, kSegmentCount> sensor{};
  std::array<std::array<SensorWindow, 2>, kSegmentCount> win{};
};

std::string window_name(const StaticWindow& w, std::size_t wi, std::size_t n_windows) {
  const char* pose = w.pose == CalibrationPose::NPose ? "N-pose" : "T-pose";
  if (n_windows == 1) return std::string(pose) + " window";
  return std::string(wi == 0 ? "first (" : "second (") + pose + ") window";
}

void prepare_window(const SensorMap& map, const StaticWindow& w, std::size_t wi, std::size_t n_windows,
                    const CalibratorParams& p, const EarthAlignment& align, Prepared& prep,
                    std::vector<std::string>& problems) {
  const std::string wname = window_name(w, wi, n_windows);
  for (const auto& [id, samples] : w.earth_R_sensor) {
    if (!map.segment_of(id))
      problems.push_back("sensor " + std::to_string(id) + " is not in the sensor map; its " +
                         std::to_string(samples.size()) + " samples in the " + wname + " were ignored");
  }
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    const auto id = prep.sensor[si];
    if (!id) continue;
    const auto seg = static_cast<SegmentId>(si);
    const std::string who = sensor_label(*id, seg);
    SensorWindow& sw = prep.win[si][wi];
    const auto it = w.earth_R_sensor.find(*id);
    if (it == w.earth_R_sensor.end() || it->second.empty()) {
      problems.push_back(who + ": missing in the " + wname);
      continue;
    }
    sw.present = true;
    sw.mean = average_quaternions(it->second, p.unit_norm_tolerance);
    // Left-multiplying every sample by a constant rotation left-multiplies their average.
    if (const auto a = align.find(*id); a != align.end()) sw.mean.mean = (a->second.normalized() * sw.mean.mean).normalized();
    sw.stats.used = sw.mean.used;
    sw.stats.rejected = sw.mean.rejected;
    sw.stats.spread_rad = sw.mean.spread_rad;
    if (sw.stats.rejected > 0)
      problems.push_back(who + ": " + std::to_string(sw.stats.rejected) + " of " +
                         std::to_string(it->second.size()) + " samples in the " + wname +
                         " rejected (NaN or not a unit quaternion)");
    if (sw.stats.used < p.min_samples) {
      problems.push_back(who + ": too few valid samples in the " + wname + " (" + std::to_string(sw.stats.used) +
                         " < " + std::to_string(p.min_samples) + ")");
      continue;
    }
    if (!(sw.stats.spread_rad <= p.max_spread_rad)) {
      problems.push_back(who + ": not still in the " + wname + " (spread " + fmt_deg(sw.stats.spread_rad) +
                         " > " + fmt_deg(p.max_spread_rad) + ")");
      continue;
    }
    sw.stats.usable = true;
  }
}

SegmentCalibrationStatus failure_status(const std::array<SensorWindow, 2>& win, std::size_t n_windows,
                                        const CalibratorParams& p) {
  bool any_present = false, any_enough = false;
  for (std::size_t wi = 0; wi < n_windows; ++wi) {
    any_present |= win[wi].present && win[wi].stats.used > 0;
    any_enough |= win[wi].stats.used >= p.min_samples;
  }
  if (!any_present) return SegmentCalibrationStatus::Missing;
  if (!any_enough) return SegmentCalibrationStatus::TooFewSamples;
  return SegmentCalibrationStatus::NotStill;
}

/// Turn of the subject about the vertical between the windows, from the torso (else pelvis)
/// sensor: the yaw part of Ē^B · (Ē^A)⁻¹. nullopt when neither is usable in both windows.
std::optional<double> trunk_turn(const Prepared& prep) {
  for (SegmentId s : {SegmentId::Torso, SegmentId::Pelvis}) {
    const auto& w = prep.win[index(s)];
    if (prep.sensor[index(s)] && w[0].stats.usable && w[1].stats.usable)
      return detail::twist_about_z(w[1].mean.mean * w[0].mean.mean.conjugate());
  }
  return std::nullopt;
}

CalibrationReport calibrate_impl(const SensorMap& map, const StaticWindow* const windows[2], std::size_t n_windows,
                                 std::optional<double> given_facing, const CalibratorParams& p,
                                 const EarthAlignment& align) {
  CalibrationReport rep;
  Prepared prep;
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    prep.sensor[si] = map.sensor_on(static_cast<SegmentId>(si));
    rep.segments[si].sensor = prep.sensor[si];
  }
  if (map.size() == 0) rep.problems.push_back("the sensor map is empty: nothing to calibrate");
  for (std::size_t wi = 0; wi < n_windows; ++wi)
    prepare_window(map, *windows[wi], wi, n_windows, p, align, prep, rep.problems);

  // Facing -----------------------------------------------------------------------------
  double gamma = 0.0;  // trunk turn between windows (second window's heading = facing + gamma)
  if (given_facing) {
    rep.facing_rad = std::remainder(*given_facing, 2.0 * std::numbers::pi);
    rep.facing_resolved = std::isfinite(rep.facing_rad);
    if (!rep.facing_resolved) rep.problems.push_back("the given facing is not a finite number");
  } else {
    if (p.compensate_trunk_turn) {
      if (const auto g = trunk_turn(prep)) gamma = *g;
    }
    rep.trunk_turn_rad = gamma;
    const Eigen::Quaterniond unturn = yaw_rotation(-gamma);
    double c = 0.0, s = 0.0, expected = 0.0;
    bool any_moving_segment = false;
    for (std::size_t si = 0; si < kSegmentCount; ++si) {
      const auto seg = static_cast<SegmentId>(si);
      Eigen::Quaterniond D = reference_orientation(windows[1]->pose, seg) *
                             reference_orientation(windows[0]->pose, seg).conjugate();
      if (D.vec().norm() < 1e-9) continue;  // this segment does not move between the poses
      any_moving_segment |= prep.sensor[si].has_value();
      const auto& w = prep.win[si];
      if (!prep.sensor[si] || !w[0].stats.usable || !w[1].stats.usable) continue;
      Eigen::Quaterniond m = unturn * w[1].mean.mean * w[0].mean.mean.conjugate();
      if (D.w() < 0) D.coeffs() = -D.coeffs();
      if (m.w() < 0) m.coeffs() = -m.coeffs();
      // vec(m) = Rz(facing) · vec(D): accumulate the 2-D Procrustes (Wahba) sums.
      const Eigen::Vector2d d2 = D.vec().head<2>(), m2 = m.vec().head<2>();
      c += d2.dot(m2);
      s += d2.x() * m2.y() - d2.y() * m2.x();
      expected += d2.squaredNorm();
      ++rep.facing_sensors;
    }
    if (expected == 0.0) {
      if (windows[0]->pose == windows[1]->pose)
        rep.problems.push_back("both windows are the same pose: the facing cannot be resolved (use an N-pose and a T-pose, or give the facing)");
      else if (!any_moving_segment)
        rep.problems.push_back("no sensor on an arm segment (upper arm, forearm, hand): the facing cannot be resolved from two poses; give the facing instead");
      else
        rep.problems.push_back("no arm sensor usable in both windows: the facing cannot be resolved");
    } else {
      rep.facing_signal = std::hypot(c, s) / expected;
      if (rep.facing_signal < p.min_facing_signal) {
        rep.problems.push_back("the two poses are too similar to resolve the facing (arm rotation " +
                               std::to_string(rep.facing_signal) + " of the expected, below " +
                               std::to_string(p.min_facing_signal) + ")");
      } else {
        rep.facing_rad = std::atan2(s, c);
        rep.facing_resolved = true;
      }
    }
  }

  // Mount rotations (eq. 4) -------------------------------------------------------------
  const double heading[2] = {rep.facing_rad, rep.facing_rad + gamma};
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    auto& sr = rep.segments[si];
    if (!prep.sensor[si]) continue;
    const auto seg = static_cast<SegmentId>(si);
    const auto& win = prep.win[si];
    sr.first = win[0].stats;
    sr.second = win[1].stats;
    std::vector<Eigen::Quaterniond> mounts;
    for (std::size_t wi = 0; wi < n_windows; ++wi) {
      if (!win[wi].stats.usable) continue;
      const Eigen::Quaterniond world_R_sensor = yaw_rotation(-heading[wi]) * win[wi].mean.mean;
      mounts.push_back(world_R_sensor.conjugate() * reference_orientation(windows[wi]->pose, seg));
    }
    if (mounts.empty()) {
      sr.status = failure_status(win, n_windows, p);
      continue;
    }
    if (!rep.facing_resolved) {
      sr.status = SegmentCalibrationStatus::NoHeading;
      continue;
    }
    if (mounts.size() == 2) sr.pose_mismatch_rad = detail::angle_between(mounts[0], mounts[1]);
    SensorCalibration cal;
    cal.sensor = *prep.sensor[si];
    cal.sensor_R_segment = mounts.size() == 1 ? mounts[0].normalized() : average_quaternions(mounts).mean;
    cal.world_R_earth = yaw_rotation(-rep.facing_rad);
    if (const auto a = align.find(cal.sensor); a != align.end())
      cal.world_R_earth = (cal.world_R_earth * a->second.normalized()).normalized();
    rep.calibration.segments[si] = cal;
    sr.status = SegmentCalibrationStatus::Calibrated;
    if (n_windows == 2 && mounts.size() == 1)
      rep.problems.push_back(sensor_label(cal.sensor, seg) + ": calibrated from one window only");
  }
  rep.ok = rep.problems.empty();
  return rep;
}

}  // namespace

CalibrationReport calibrate(const SensorMap& map, const StaticWindow& first, const StaticWindow& second,
                            const CalibratorParams& params, const EarthAlignment& common_R_earth) {
  const StaticWindow* const windows[2] = {&first, &second};
  return calibrate_impl(map, windows, 2, std::nullopt, params, common_R_earth);
}

CalibrationReport calibrate_with_facing(const SensorMap& map, const StaticWindow& window,
                                        double facing_in_earth_rad, const CalibratorParams& params,
                                        const EarthAlignment& common_R_earth) {
  const StaticWindow* const windows[2] = {&window, &window};
  return calibrate_impl(map, windows, 1, facing_in_earth_rad, params, common_R_earth);
}

std::optional<double> facing_from_sensor_axis(const Eigen::Quaterniond& earth_R_sensor,
                                              const Eigen::Vector3d& forward_in_sensor) {
  if (!earth_R_sensor.coeffs().allFinite() || earth_R_sensor.norm() == 0.0 || !forward_in_sensor.allFinite() ||
      forward_in_sensor.norm() == 0.0)
    return std::nullopt;
  const Eigen::Vector3d f = earth_R_sensor.normalized() * forward_in_sensor.normalized();
  if (std::hypot(f.x(), f.y()) < 0.1) return std::nullopt;
  return std::atan2(f.y(), f.x());
}

EarthAlignmentReport align_earth_frames(const std::map<SensorId, std::vector<Eigen::Quaterniond>>& held_together,
                                        SensorId reference, const CalibratorParams& p, double max_tilt_rad) {
  EarthAlignmentReport rep;
  std::map<SensorId, QuaternionMean> means;
  for (const auto& [id, samples] : held_together) {
    const QuaternionMean m = average_quaternions(samples, p.unit_norm_tolerance);
    const std::string who = "sensor " + std::to_string(id);
    if (m.rejected > 0)
      rep.problems.push_back(who + ": " + std::to_string(m.rejected) + " samples rejected (NaN or not a unit quaternion)");
    if (m.used < p.min_samples) {
      rep.problems.push_back(who + ": too few valid samples (" + std::to_string(m.used) + " < " +
                             std::to_string(p.min_samples) + ")");
      continue;
    }
    if (!(m.spread_rad <= p.max_spread_rad)) {
      rep.problems.push_back(who + ": not still (spread " + fmt_deg(m.spread_rad) + " > " + fmt_deg(p.max_spread_rad) + ")");
      continue;
    }
    means[id] = m;
  }
  const auto ref = means.find(reference);
  if (ref == means.end()) {
    rep.problems.push_back("the reference sensor " + std::to_string(reference) + " has no usable samples");
    return rep;
  }
  for (const auto& [id, m] : means) {
    // Physically the same orientation: common_R_earth_i · E_i = E_ref.
    const Eigen::Quaterniond R = ref->second.mean * m.mean.conjugate();
    const Eigen::Quaterniond yaw = yaw_rotation(detail::twist_about_z(R));
    const double tilt = detail::angle_between(yaw, R);
    rep.common_R_earth[id] = yaw;
    rep.tilt_residual_rad[id] = tilt;
    if (tilt > max_tilt_rad)
      rep.problems.push_back("sensor " + std::to_string(id) + ": tilt residual " + fmt_deg(tilt) + " > " +
                             fmt_deg(max_tilt_rad) + " (not held in the common orientation?)");
  }
  rep.ok = rep.problems.empty();
  return rep;
}

std::optional<Calibration> rezero_heading(const Calibration& calibration, SegmentId trunk,
                                          const Eigen::Quaterniond& earth_R_sensor_of_trunk) {
  const auto& c = calibration.segments[index(trunk)];
  if (!c || !earth_R_sensor_of_trunk.coeffs().allFinite() || earth_R_sensor_of_trunk.norm() < 0.5) return std::nullopt;
  const Eigen::Quaterniond world_R_trunk =
      Calibration::segment_orientation(*c, earth_R_sensor_of_trunk.normalized());
  const auto psi = heading_of(world_R_trunk);
  if (!psi) return std::nullopt;
  // new_world_R_world = Rz(−ψ): the trunk's current heading becomes +x.
  const Eigen::Quaterniond new_R_old = yaw_rotation(-*psi);
  Calibration out = calibration;
  for (auto& s : out.segments)
    if (s) s->world_R_earth = (new_R_old * s->world_R_earth).normalized();
  return out;
}

}  // namespace twistmocap
