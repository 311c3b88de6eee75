// Adaptive-gain complementary filter after Tian, Wei, Tan (TNSRE 2013): gyro prediction, Gauss–Newton
// acc/mag quaternion, fusion with a gain adapted to the dynamics. docs/filters.md has the details.
#include "twistmocap/core/filters/complementary_filter.hpp"

#include <algorithm>
#include <cmath>

#include "twistmocap/core/lie/so3.hpp"

namespace twistmocap {

double complementary_gain(const ComplementaryParams& p, double acc_norm, double gyr_norm, double dt) {
  const double k0 = 1.0 - std::exp(-p.gain_rate_per_s * dt);
  const double dev = std::abs(acc_norm / p.gravity_m_s2 - 1.0);
  double w_acc = 1.0;
  if (p.reject_acc && dev >= p.acc_rejection_threshold) {
    w_acc = 0.0;
  } else if (p.reject_acc && dev > p.acc_soft_threshold) {
    w_acc = (p.acc_rejection_threshold - dev) / (p.acc_rejection_threshold - p.acc_soft_threshold);
  }
  const double r = p.gyr_reference_rad_s > 0.0 ? gyr_norm / p.gyr_reference_rad_s : 0.0;
  const double w_gyr = 1.0 / (1.0 + r * r);
  return k0 * w_acc * w_gyr;
}

Eigen::Quaterniond gauss_newton_acc_mag(const Eigen::Quaterniond& q0, const Eigen::Vector3d& acc,
                                        const Eigen::Vector3d* mag, EarthFrame frame, double mag_weight,
                                        int iterations, double damping) {
  const Eigen::Vector3d a = acc.normalized();
  const Eigen::Vector3d m = mag ? mag->normalized() : Eigen::Vector3d::Zero();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d north = earth_north(frame);
  Eigen::Quaterniond q = q0.normalized();
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    // Residual e(δ) = d − R exp(δ) s ≈ (d − R s) + R [s]× δ for R·exp(δ) (perturbation in the sensor frame).
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Identity() * damping;
    Eigen::Vector3d Jte = Eigen::Vector3d::Zero();
    {
      const Eigen::Matrix3d J = R * SO3::hat(a);
      const Eigen::Vector3d e = up - R * a;
      JtJ += J.transpose() * J;
      Jte += J.transpose() * e;
    }
    if (mag) {
      // b(δ) = |h_horizontal| north + h_z up follows h = R exp(δ) m̂, so de/dδ = (I − B) R [m̂]× with
      // B = ∂b/∂h: the exact Jacobian only sees the tangential (heading) part of the residual, so the
      // magnetometer cannot tilt the estimate and Gauss–Newton converges quadratically.
      const Eigen::Vector3d h = R * m;
      const Eigen::Vector3d east = north.cross(up);
      const Eigen::Vector3d h_h = h.dot(north) * north + h.dot(east) * east;
      const double hn = h_h.norm();
      if (hn > 1e-9) {  // a vertical field carries no heading information
        const Eigen::Vector3d b = hn * north + h.z() * up;
        const Eigen::Matrix3d B = north * (h_h / hn).transpose() + up * up.transpose();
        const Eigen::Matrix3d J = mag_weight * (Eigen::Matrix3d::Identity() - B) * R * SO3::hat(m);
        const Eigen::Vector3d e = mag_weight * (b - h);
        JtJ += J.transpose() * J;
        Jte += J.transpose() * e;
      }
    }
    const Eigen::Vector3d delta = -JtJ.ldlt().solve(Jte);
    if (!delta.allFinite()) break;
    q = integrate_body_rate(q, delta, 1.0);
    if (delta.squaredNorm() < 1e-24) break;
  }
  return q;
}

Eigen::Quaterniond ComplementaryCorrection::correct(const ComplementaryParams& p, const Eigen::Quaterniond& q,
                                                    const CorrectionInput& in) {
  const Eigen::Quaterniond q_w = integrate_body_rate(q, in.gyr_rad_s, in.dt_s);  // 1. prediction
  const double k = in.acc_ok ? complementary_gain(p, in.acc_m_s2.norm(), in.gyr_rad_s.norm(), in.dt_s) : 0.0;
  if (!(k > 0.0)) return q_w;
  // 2. Gauss–Newton measurement quaternion, started at the prediction.
  Eigen::Quaterniond q_m = gauss_newton_acc_mag(q_w, in.acc_m_s2, in.mag_uT, p.earth_frame, p.mag_weight,
                                                p.gauss_newton_iterations, p.gauss_newton_damping);
  if (q_m.dot(q_w) < 0.0) q_m.coeffs() = -q_m.coeffs();
  // 3. Complementary fusion, linear in the quaternion components then normalised.
  Eigen::Quaterniond out;
  out.coeffs() = (1.0 - k) * q_w.coeffs() + k * q_m.coeffs();
  return out.normalized();
}

template class FilterBase<ComplementaryParams, ComplementaryCorrection>;

}  // namespace twistmocap
