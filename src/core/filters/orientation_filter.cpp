// Shared pieces of the orientation filters: frames, initial orientation, rest/bias, magnetic reference.
#include "twistmocap/core/filters/orientation_filter.hpp"

#include <algorithm>
#include <cmath>

namespace twistmocap {

namespace {
// First-order low-pass coefficient for time constant tau (tau ≤ 0 → follow the input).
double lowpass_alpha(double dt_s, double tau_s) { return tau_s > 0.0 ? 1.0 - std::exp(-dt_s / tau_s) : 1.0; }
}  // namespace

Eigen::Vector3d earth_north(EarthFrame frame) {
  return frame == EarthFrame::Enu ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
}

bool update_rest_bias(const RestBiasParams& p, RestBiasState& s, const Eigen::Vector3d& gyr,
                      const Eigen::Vector3d& acc, double dt) {
  if (!s.lp_initialized) {
    s.gyr_lp = gyr;
    s.acc_lp = acc;
    s.lp_initialized = true;
  } else {
    const double a = lowpass_alpha(dt, p.lowpass_tau_s);
    s.gyr_lp += a * (gyr - s.gyr_lp);
    s.acc_lp += a * (acc - s.acc_lp);
  }
  // The low-passed rate includes the bias, so the threshold must exceed any bias we expect to learn.
  const bool quiet = s.gyr_lp.norm() < p.gyr_threshold_rad_s && (acc - s.acc_lp).norm() < p.acc_threshold_m_s2;
  s.rest_time_s = quiet ? s.rest_time_s + dt : 0.0;
  const bool still = s.rest_time_s >= p.min_rest_time_s;
  // Samples far from the low-pass (a motion starting, before the lagging low-pass notices) are kept
  // out of the bias; single noisy samples only skip themselves and do not end the rest.
  const bool calm_sample = (gyr - s.gyr_lp).norm() < p.gyr_threshold_rad_s;
  if (still && calm_sample && p.enabled) {
    s.bias_rad_s += lowpass_alpha(dt, p.bias_tau_s) * (gyr - s.bias_rad_s);
    const double n = s.bias_rad_s.norm();
    if (n > p.max_bias_rad_s) s.bias_rad_s *= p.max_bias_rad_s / n;
    s.total_still_s += dt;
  }
  return still;
}

double dip_angle(const Eigen::Vector3d& mag, const Eigen::Vector3d& up_sensor) {
  const double c = std::clamp(-mag.normalized().dot(up_sensor.normalized()), -1.0, 1.0);
  return std::asin(c);
}

bool accept_mag(const MagRejectionParams& p, MagRejectionState& s, const Eigen::Vector3d& mag,
                const Eigen::Vector3d& up_sensor, double dt) {
  const double norm = mag.norm();
  const double dip = dip_angle(mag, up_sensor);
  if (!s.learned) {
    s.norm_sum += norm;
    s.dip_sum_rad += dip;
    s.learn_count += 1;
    s.learn_time_s += dt;
    if (s.learn_time_s >= p.learn_time_s) {
      s.ref_norm = s.norm_sum / s.learn_count;
      s.ref_dip_rad = s.dip_sum_rad / s.learn_count;
      s.learned = true;
      s.rejected_time_s = 0.0;
    }
    return true;
  }
  if (!p.enabled) return true;
  const bool ok = std::abs(norm / s.ref_norm - 1.0) <= p.norm_tolerance &&
                  std::abs(dip - s.ref_dip_rad) <= p.dip_tolerance_rad;
  if (ok) {
    s.rejected_time_s = 0.0;
    return true;
  }
  s.rejected_time_s += dt;
  if (s.rejected_time_s > p.max_rejection_time_s) {
    // The field has changed for good (another room): start learning the new reference.
    s = MagRejectionState{};
  }
  return false;
}

Eigen::Quaterniond orientation_from_acc(const Eigen::Vector3d& acc) {
  const Eigen::Vector3d up = acc.normalized();
  // Earth x: the sensor's x axis projected on the horizontal plane (y if x is nearly vertical).
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - up.x() * up;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - up.y() * up;
  x.normalize();
  Eigen::Matrix3d sensor_R_earth;
  sensor_R_earth.col(0) = x;
  sensor_R_earth.col(1) = up.cross(x);
  sensor_R_earth.col(2) = up;
  return Eigen::Quaterniond(sensor_R_earth.transpose()).normalized();
}

Eigen::Quaterniond orientation_from_acc_mag(const Eigen::Vector3d& acc, const Eigen::Vector3d& mag,
                                            EarthFrame frame) {
  const Eigen::Vector3d up = acc.normalized();
  const Eigen::Vector3d east = mag.cross(up).normalized();  // north × up = east; the dip part drops out
  const Eigen::Vector3d north = up.cross(east);
  Eigen::Matrix3d sensor_R_earth;  // columns: earth axes in sensor coordinates
  if (frame == EarthFrame::Enu) {
    sensor_R_earth << east, north, up;
  } else {
    sensor_R_earth << north, -east, up;
  }
  return Eigen::Quaterniond(sensor_R_earth.transpose()).normalized();
}

Eigen::Quaterniond integrate_body_rate(const Eigen::Quaterniond& q, const Eigen::Vector3d& w, double dt) {
  const Eigen::Vector3d phi = w * dt;
  const double theta = phi.norm();
  Eigen::Quaterniond dq;
  if (theta < 1e-8) {
    // Series: cos(θ/2) ≈ 1, sin(θ/2)/θ ≈ ½ (error O(θ²) < 1e-16).
    dq = Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
  } else {
    const Eigen::Vector3d v = std::sin(0.5 * theta) / theta * phi;
    dq = Eigen::Quaterniond(std::cos(0.5 * theta), v.x(), v.y(), v.z());
  }
  return (q * dq).normalized();
}

bool usable_sample(const MargSample& sample, double dt) {
  const bool mag_finite = !sample.mag_uT || sample.mag_uT->allFinite();
  return std::isfinite(dt) && dt > 0.0 && sample.gyr_rad_s.allFinite() && sample.acc_m_s2.allFinite() &&
         mag_finite && sample.acc_m_s2.norm() >= 1e-9;
}

Eigen::Quaterniond initial_orientation(const MargSample& sample, bool use_mag, EarthFrame frame) {
  return use_mag ? orientation_from_acc_mag(sample.acc_m_s2, *sample.mag_uT, frame) : orientation_from_acc(sample.acc_m_s2);
}

}  // namespace twistmocap
