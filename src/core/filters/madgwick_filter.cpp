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

Eigen::Quaterniond MadgwickCorrection::correct(const MadgwickParams& p, const Eigen::Quaterniond& q,
                                               const CorrectionInput& in) {
  const Eigen::Vector3d& w = in.gyr_rad_s;
  // q̇ = ½ q ⊗ (0, ω)  (report eq. 3)
  Eigen::Vector4d qdot = 0.5 * (q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z())).coeffs();  // x,y,z,w
  if (in.acc_ok) {
    // ∇f = Jᵀ f (eq. 34 for gravity, eq. 44 with the magnetic reference b of eq. 45–46).
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d a = in.acc_m_s2.normalized();
    Eigen::Vector4d grad = madgwick_jacobian(q, up).transpose() * (madgwick_rotate_to_sensor(q, up) - a);  // w,x,y,z
    if (in.mag_uT) {
      const Eigen::Vector3d m = in.mag_uT->normalized();
      const Eigen::Vector3d h = q * m;  // measured field in the earth frame
      const Eigen::Vector3d n = earth_north(p.earth_frame);
      const Eigen::Vector3d b = p.mag_reference_scale * (std::hypot(h.dot(n), h.dot(up.cross(n))) * n + h.z() * up);
      grad += madgwick_jacobian(q, b).transpose() * (madgwick_rotate_to_sensor(q, b) - m);
    }
    const double gn = grad.norm();
    if (gn > 1e-12) {
      grad *= p.beta / gn;
      qdot -= Eigen::Vector4d(grad[1], grad[2], grad[3], grad[0]);  // to Eigen's x,y,z,w storage
    }
  }
  Eigen::Quaterniond out = q;
  out.coeffs() += qdot * in.dt_s;
  return out.normalized();
}

template class FilterBase<MadgwickParams, MadgwickCorrection>;

}  // namespace twistmocap
