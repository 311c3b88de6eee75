#include "twistmocap/core/lie/se3.hpp"

#include <cmath>

namespace twistmocap {

Eigen::Matrix4d SE3::hat(const Twist& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = SO3::hat(xi.tail<3>());
  X.topRightCorner<3, 1>() = xi.head<3>();
  return X;
}

Twist SE3::vee(const Eigen::Matrix4d& X) {
  Twist xi;
  xi << X.topRightCorner<3, 1>(), SO3::vee(X.topLeftCorner<3, 3>());
  return xi;
}

SE3 SE3::exp(const Twist& xi) {
  const Eigen::Vector3d w = xi.tail<3>();
  return SE3(SO3::exp(w), SO3::left_jacobian(w) * xi.head<3>());
}

Twist SE3::log() const {
  const Eigen::Vector3d w = SO3(R_).log();
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  // V⁻¹ = I − ½[ω]× + d [ω]×², d = (1 − θ sinθ / (2(1−cosθ))) / θ²
  double d;
  if (theta < kSmallAngle) {
    d = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
  } else {
    d = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / theta2;
  }
  const Eigen::Matrix3d K = SO3::hat(w);
  const Eigen::Matrix3d V_inv = Eigen::Matrix3d::Identity() - 0.5 * K + d * (K * K);
  Twist xi;
  xi << V_inv * t_, w;
  return xi;
}

Matrix6d SE3::adjoint() const {
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = R_;
  A.topRightCorner<3, 3>() = SO3::hat(t_) * R_;
  A.bottomRightCorner<3, 3>() = R_;
  return A;
}

Eigen::Matrix4d SE3::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = R_;
  M.topRightCorner<3, 1>() = t_;
  return M;
}

SE3 exp_unit_twist(const Twist& xi, double theta) {
  const Eigen::Vector3d v = xi.head<3>();
  const Eigen::Vector3d w = xi.tail<3>();
  if (w.squaredNorm() == 0.0) return SE3(Eigen::Matrix3d::Identity(), v * theta);
  const SO3 R = SO3::exp(theta * w);
  const Eigen::Vector3d t = (Eigen::Matrix3d::Identity() - R.matrix()) * w.cross(v) + w * (w.dot(v) * theta);
  return SE3(R, t);
}

SE3 exp_joint_twist(const Twist& xi, double sin_theta, double cos_theta) {
  const Eigen::Vector3d v = xi.head<3>();
  const Eigen::Vector3d w = xi.tail<3>();
  const Eigen::Matrix3d K = SO3::hat(w);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() + sin_theta * K + (1.0 - cos_theta) * (K * K);
  return SE3(R, (Eigen::Matrix3d::Identity() - R) * w.cross(v));
}

}  // namespace twistmocap
