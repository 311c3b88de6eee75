// The paper's inter-segment angles (§IV): angle between adjacent segments' long axes.
#include "twistmocap/core/angles/inter_segment_angles.hpp"

#include "twistmocap/core/angles/fast_atan2.hpp"

#include <cmath>
#include <numbers>

namespace twistmocap {

double long_axis_angle_deg(const Eigen::Quaterniond& parent_R_child) {
  // The child's long axis in the parent frame is R(q)·z = [2(xz + wy), 2(yz − wx), w² − x² − y² + z²]/|q|²;
  // the angle from z is atan2(|z × Rz|, z · Rz), which the common factor 1/|q|² does not change.
  const double w = parent_R_child.w(), x = parent_R_child.x(), y = parent_R_child.y(), z = parent_R_child.z();
  const double cx = 2.0 * (x * z + w * y), cy = 2.0 * (y * z - w * x), cz = w * w - x * x - y * y + z * z;
  return fast_atan2(std::sqrt(cx * cx + cy * cy), cz) * (180.0 / std::numbers::pi);
}

InterSegmentAngles inter_segment_angles(const JointRotations& r) {
  InterSegmentAngles a;
  a.left_shoulder_deg = long_axis_angle_deg(r[index(JointId::LeftShoulder)]);
  a.right_shoulder_deg = long_axis_angle_deg(r[index(JointId::RightShoulder)]);
  a.left_elbow_deg = long_axis_angle_deg(r[index(JointId::LeftElbow)]);
  a.right_elbow_deg = long_axis_angle_deg(r[index(JointId::RightElbow)]);
  a.left_knee_deg = long_axis_angle_deg(r[index(JointId::LeftKnee)]);
  a.right_knee_deg = long_axis_angle_deg(r[index(JointId::RightKnee)]);
  return a;
}

const double* inter_segment_angle(const InterSegmentAngles& a, JointId j) {
  switch (j) {
    case JointId::LeftShoulder: return &a.left_shoulder_deg;
    case JointId::RightShoulder: return &a.right_shoulder_deg;
    case JointId::LeftElbow: return &a.left_elbow_deg;
    case JointId::RightElbow: return &a.right_elbow_deg;
    case JointId::LeftKnee: return &a.left_knee_deg;
    case JointId::RightKnee: return &a.right_knee_deg;
    default: return nullptr;
  }
}

}  // namespace twistmocap
