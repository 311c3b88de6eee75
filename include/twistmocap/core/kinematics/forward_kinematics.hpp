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

/// One factor of the product (eq. 8) for joint j, which moves segment c, child of p:
///   prefix_c = prefix_p · exp(θ_j ξ̂_j),   world_T_c = prefix_c · g_c(0) = (R_c, prefix_p · r_j),
/// where exp(θ_j ξ̂_j) = exp_joint_twist(q_j, r_j) (eq. 3 in closed form, se3.hpp) and g_c(0) = (I, r_j):
/// the segment frame sits at its proximal joint centre, aligned with the root frame in the
/// reference pose, and exp(θ_j ξ̂_j) fixes r_j (it lies on the joint's axis).
struct PoeFactor {
  SE3 joint_exp;  ///< exp(θ_j ξ̂_j); its rotation is parent_R_child as a matrix
  SE3 prefix;     ///< prefix_c
  Eigen::Vector3d origin;  ///< translation of world_T_c: the joint centre in the world
};
inline PoeFactor poe_factor(const SE3& parent_prefix, const Eigen::Quaterniond& parent_R_child,
                            const Eigen::Vector3d& centre) {
  PoeFactor f{exp_joint_twist(parent_R_child, centre), SE3(), parent_prefix * centre};
  f.prefix = parent_prefix * f.joint_exp;
  return f;
}

/// PoE forward kinematics. world_T_root places the root (pelvis) in the world.
/// Joint rotations need not be exactly unit (the rotation of q/|q| is used) but must be finite and
/// non-zero; that is not checked here (the per-frame API rejects such readings before).
Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child,
                              const SE3& world_T_root = SE3());

}  // namespace twistmocap
