// Reference orientations of the calibration poses and small heading helpers.

#include <cmath>
#include <numbers>

#include "twistmocap/core/calibration/calibrator.hpp"

namespace twistmocap {

namespace {
bool is_arm(SegmentId s) {
  switch (s) {
    case SegmentId::LeftUpperArm: case SegmentId::LeftForearm: case SegmentId::LeftHand:
    case SegmentId::RightUpperArm: case SegmentId::RightForearm: case SegmentId::RightHand:
      return true;
    default:
      return false;
  }
}
}  // namespace

Eigen::Quaterniond reference_orientation(CalibrationPose pose, SegmentId s) {
  if (pose == CalibrationPose::NPose || !is_arm(s)) return Eigen::Quaterniond::Identity();
  // T-pose: abduction about the anterior axis x; +90° takes the left arm from −z (down) to +y
  // (left), −90° the right arm to −y.
  const double angle = side(s) == Side::Left ? std::numbers::pi / 2 : -std::numbers::pi / 2;
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
}

Eigen::Quaterniond yaw_rotation(double angle_rad) {
  return Eigen::Quaterniond(std::cos(angle_rad / 2), 0.0, 0.0, std::sin(angle_rad / 2));
}

std::optional<double> heading_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q.normalized() * Eigen::Vector3d::UnitX();
  if (std::hypot(x.x(), x.y()) < 0.1) return std::nullopt;
  return std::atan2(x.y(), x.x());
}

}  // namespace twistmocap
