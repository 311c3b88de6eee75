#include "twistmocap/core/lie/so3.hpp"

#include <cmath>

namespace twistmocap {

SO3 SO3::exp(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  double a;  // sinθ/θ
  double b;  // (1−cosθ)/θ²
  if (theta < kSmallAngle) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  const Eigen::Matrix3d K = hat(phi);
  return SO3(Eigen::Matrix3d::Identity() + a * K + b * (K * K));
}

Eigen::Matrix3d SO3::left_jacobian(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  double b;  // (1−cosθ)/θ²
  double c;  // (θ−sinθ)/θ³
  if (theta < kSmallAngle) {
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d K = hat(phi);
  return Eigen::Matrix3d::Identity() + b * K + c * (K * K);
}

Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // same rotation, θ ≤ π
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();  // sin(θ/2)
  if (s < kSmallAngle) {
    // θ = 2 atan2(s, w) ≈ 2 s / w (1 − s²/(3w²)); φ = θ v / s
    const double w = q.w();
    return (2.0 / w) * (1.0 - s * s / (3.0 * w * w)) * v;
  }
  const double theta = 2.0 * std::atan2(s, q.w());
  return (theta / s) * v;
}

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  double c;  // cos(θ/2)
  double s;  // sin(θ/2)/θ
  if (theta < kSmallAngle) {
    c = 1.0 - theta2 / 8.0 + theta2 * theta2 / 384.0;
    s = 0.5 - theta2 / 48.0 + theta2 * theta2 / 3840.0;
  } else {
    c = std::cos(0.5 * theta);
    s = std::sin(0.5 * theta) / theta;
  }
  return Eigen::Quaterniond(c, s * phi.x(), s * phi.y(), s * phi.z());
}

Eigen::Vector3d SO3::log() const { return rotation_vector(Eigen::Quaterniond(R_)); }

AxisAngle axis_angle(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().stableNorm();  // plain norm() underflows to 0 below |u| ~ 1e-154 and loses the axis
  AxisAngle aa;
  aa.theta = 2.0 * std::atan2(s, q.w());
  if (s > 0.0) aa.axis = q.vec() / s;
  return aa;
}

Eigen::Quaterniond quaternion(const AxisAngle& aa) {
  const double h = 0.5 * aa.theta;
  const Eigen::Vector3d v = std::sin(h) * aa.axis;
  return Eigen::Quaterniond(std::cos(h), v.x(), v.y(), v.z());
}

}  // namespace twistmocap
