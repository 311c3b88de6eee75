// Madgwick's gradient-descent filter (report 2010, eqs. 25–34 and 42–46 for the magnetic reference).
#include "twistmocap/core/filters/madgwick_filter.hpp"

#include <cmath>

namespace twistmocap {

Eigen::Vector3d madgwick_rotate_to_sensor(const Eigen::Quaterniond& q, const Eigen::Vector3d& d) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return {2.0 * d.x() * (0.5 - y * y - z * z) + 2.0 * d.y() * (w * z + x * y) + 2.0 * d.z() * (x * z - w * y),
          2.0 * d.x() * (x * y - w * z) + 2.0 * d.y() * (0.5 - x * x - z * z) + 2.0 * d.z() * (w * x + y * z),
          2.0 * d.x() * (w * y + x * z) + 2.0 * d.y() * (y * z - w * x) + 2.0 * d.z() * (0.5 - x * x - y * y)};
}

Eigen::Matrix<double, 3, 4> madgwick_jacobian(const Eigen::Quaterniond& q, const Eigen::Vector3d& d) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double dx = d.x(), dy = d.y(), dz = d.z();
  Eigen::Matrix<double, 3, 4> J;  // columns: ∂/∂w, ∂/∂x, ∂/∂y, ∂/∂z
  J << 2 * (dy * z - dz * y), 2 * (dy * y + dz * z), 2 * (-2 * dx * y + dy * x - dz * w), 2 * (-2 * dx * z + dy * w + dz * x),
      2 * (dz * x - dx * z), 2 * (dx * y - 2 * dy * x + dz * w), 2 * (dx * x + dz * z), 2 * (-dx * w - 2 * dy * z + dz * y),
      2 * (dx * y - dy * x), 2 * (dx * z - dy * w - 2 * dz * x), 2 * (dx * w + dy * z - 2 * dz * y), 2 * (dx * x + dy * y);
  return J;
}

MadgwickFilter::MadgwickFilter(const MadgwickParams& params) : params_(params) {}

MadgwickOutput MadgwickFilter::update(const MargSample& sample, double dt) {
  MadgwickOutput out;
  if (!usable_sample(sample, dt)) {
    out.earth_R_sensor = state_.earth_R_sensor;
    out.gyr_bias_rad_s = state_.rest.bias_rad_s;
    out.health.initialized = state_.initialized;
    out.health.input_rejected = true;
    return out;
  }
  const Eigen::Vector3d& acc = sample.acc_m_s2;
  const bool have_mag = params_.use_magnetometer && sample.mag_uT && sample.mag_uT->norm() > 1e-12;

  const bool still = update_rest_bias(params_.rest, state_.rest, sample.gyr_rad_s, acc, dt);
  Eigen::Quaterniond q = state_.earth_R_sensor;
  if (!state_.initialized) {
    if (params_.init_from_first_sample) {
      q = initial_orientation(sample, have_mag, params_.earth_frame);
    }
    state_.initialized = true;
  } else {
    const Eigen::Vector3d w = sample.gyr_rad_s - state_.rest.bias_rad_s;
    // q̇ = ½ q ⊗ (0, ω)  (report eq. 3)
    Eigen::Vector4d qdot = 0.5 * (q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z())).coeffs();  // x,y,z,w
    const double acc_dev = std::abs(acc.norm() / params_.gravity_m_s2 - 1.0);
    const bool acc_ok = !params_.reject_acc || acc_dev <= params_.acc_rejection_threshold;
    bool mag_ok = false;
    if (have_mag) {
      mag_ok = accept_mag(params_.mag, state_.mag, *sample.mag_uT, dip_reference_up(state_.mag, acc, q), dt);
      out.health.mag_rejected = !mag_ok;
    }
    out.health.acc_rejected = !acc_ok;
    if (acc_ok) {
      // ∇f = Jᵀ f (eq. 34 for gravity, eq. 44 with the magnetic reference b of eq. 45–46).
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d a = acc.normalized();
      Eigen::Vector4d grad = madgwick_jacobian(q, up).transpose() * (madgwick_rotate_to_sensor(q, up) - a);  // w,x,y,z
      if (mag_ok) {
        const Eigen::Vector3d m = sample.mag_uT->normalized();
        const Eigen::Vector3d h = q * m;  // measured field in the earth frame
        const Eigen::Vector3d n = earth_north(params_.earth_frame);
        const Eigen::Vector3d b = params_.mag_reference_scale * (std::hypot(h.dot(n), h.dot(up.cross(n))) * n + h.z() * up);
        grad += madgwick_jacobian(q, b).transpose() * (madgwick_rotate_to_sensor(q, b) - m);
        out.health.mag_used = true;
      }
      const double gn = grad.norm();
      if (gn > 1e-12) {
        grad *= params_.beta / gn;
        qdot -= Eigen::Vector4d(grad[1], grad[2], grad[3], grad[0]);  // to Eigen's x,y,z,w storage
      }
    }
    q.coeffs() += qdot * dt;
    q.normalize();
  }
  state_.earth_R_sensor = q;
  out.earth_R_sensor = q;
  out.gyr_bias_rad_s = state_.rest.bias_rad_s;
  out.health.initialized = true;
  out.health.still = still;
  out.health.bias_converged = state_.rest.total_still_s >= params_.rest.converged_rest_time_s;
  return out;
}

}  // namespace twistmocap
