#pragma once
// Forward kinematics by the product of exponentials (paper eq. 5–11, as a product, DESIGN §5):
//   root_T_c = exp(θ_1 ξ̂_1) ⋯ exp(θ_j ξ̂_j) · g_c(0)
// along the chain root → c, where (θ_k, ω_k) is the log map of joint k's rotation and
// ξ_k = [−ω_k × r_k; ω_k] its twist at the reference joint centre r_k.

#include <array>

#include <Eigen/Geometry>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/lie/se3.hpp"

namespace twistmocap {

/// Per joint: parent_R_child, the child segment's rotation relative to its parent, in the
/// parent frame (identity in the reference pose): world_R_child = world_R_parent · parent_R_child.
using JointRotations = std::array<Eigen::Quaterniond, kJointCount>;

/// Per-frame result of forward kinematics (model/data split: the model stays const).
struct Kinematics {
  std::array<SE3, kSegmentCount> world_T_segment;        ///< origin at the proximal joint centre (pelvis: root)
  std::array<Eigen::Vector3d, kJointCount> joint_position;  ///< joint centres in the world frame [m]
  std::array<Eigen::Vector3d, kSegmentCount> segment_tip;   ///< distal ends in the world frame [m]
};

/// PoE forward kinematics. world_T_root places the root (pelvis) in the world.
/// Joint rotations need not be exactly unit (the rotation of q/|q| is used) but must be finite and
/// non-zero; that is not checked here (the per-frame API rejects such readings before).
Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child,
                              const SE3& world_T_root = SE3());

}  // namespace twistmocap
