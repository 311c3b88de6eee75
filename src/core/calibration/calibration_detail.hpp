#pragma once
// Internal helpers shared by the calibration sources (not installed, not public).

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap::detail {

inline constexpr double kRadToDeg = 57.29577951308232;

/// Rotation angle between two unit quaternions, sign-invariant, accurate near 0 (atan2 form).
inline double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

/// Angle of the twist about z in the swing–twist split of q: 2·atan2(z, w), wrapped to (−π, π].
/// 0 when q has no z/w part (a half turn about a horizontal axis: no defined twist).
inline double twist_about_z(const Eigen::Quaterniond& q) {
  if (q.w() == 0.0 && q.z() == 0.0) return 0.0;
  return std::remainder(2.0 * std::atan2(q.z(), q.w()), 2.0 * std::numbers::pi);
}

inline std::string fmt_deg(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f°", rad * kRadToDeg);
  return buf;
}

inline std::string sensor_label(SensorId id, SegmentId s) {
  return "sensor " + std::to_string(id) + " (" + std::string(name(s)) + ")";
}

}  // namespace twistmocap::detail
