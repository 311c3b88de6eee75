#pragma once
// Small quaternion helpers shared by the simulation sources (private to src/core/sim).

#include <cmath>

#include <Eigen/Geometry>

#include "twistmocap/core/lie/so3.hpp"

namespace twistmocap::sim_detail {

/// exp of a rotation vector as a unit quaternion (series below kSmallAngle).
inline Eigen::Quaterniond qexp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < kSmallAngle) {
    const Eigen::Quaterniond q(1.0 - theta * theta / 8.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  const Eigen::Vector3d v = std::sin(0.5 * theta) / theta * phi;
  return Eigen::Quaterniond(std::cos(0.5 * theta), v.x(), v.y(), v.z());
}

/// log of a unit quaternion as a rotation vector, |φ| ≤ π.
inline Eigen::Vector3d qlog(const Eigen::Quaterniond& q) { return rotation_vector(q); }

inline Eigen::Quaterniond rot_x(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX())); }
inline Eigen::Quaterniond rot_y(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY())); }
inline Eigen::Quaterniond rot_z(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace twistmocap::sim_detail
