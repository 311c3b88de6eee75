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

/// prefix_s = world_T_root · exp(θ_1 ξ̂_1) ⋯ exp(θ_j ξ̂_j) over the joints on the chain root → s
/// (eq. 8, as a product), as its rotation and translation.
struct PoePrefix {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

/// One factor of the product (eq. 8) for joint j, which moves segment c, child of p:
///   prefix_c = prefix_p · exp(θ_j ξ̂_j),   world_T_c = prefix_c · g_c(0) = (R_c, prefix_p · r_j),
/// where exp(θ_j ξ̂_j) = exp_joint_twist(q_j, r_j) (eq. 3 in closed form, se3.hpp) and g_c(0) = (I, r_j):
/// the segment frame sits at its proximal joint centre, aligned with the root frame in the
/// reference pose, and exp(θ_j ξ̂_j) fixes r_j (it lies on the joint's axis). Writes prefix_c,
/// the origin of world_T_c (the joint centre in the world) and joint_R, the rotation of
/// exp(θ_j ξ̂_j) (parent_R_child as a matrix, for whoever needs it next: the joint angles).
/// The products are written out on scalars: Eigen's packet loads of a matrix stored a moment
/// ago as scalars stall store forwarding, which cost a third of the frame's FK time.
inline void poe_factor(const PoePrefix& parent, const Eigen::Quaterniond& parent_R_child, const Eigen::Vector3d& centre,
                       PoePrefix& child, Eigen::Vector3d& origin, Eigen::Matrix3d& joint_R) {
  const SE3 e = exp_joint_twist(parent_R_child, centre);
  const Eigen::Matrix3d& A = parent.R;
  const Eigen::Matrix3d& B = e.rotation();
  const Eigen::Vector3d& te = e.translation();
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) child.R(i, k) = A(i, 0) * B(0, k) + A(i, 1) * B(1, k) + A(i, 2) * B(2, k);
    child.t(i) = (A(i, 0) * te(0) + A(i, 1) * te(1) + A(i, 2) * te(2)) + parent.t(i);
    origin(i) = (A(i, 0) * centre(0) + A(i, 1) * centre(1) + A(i, 2) * centre(2)) + parent.t(i);
  }
  joint_R = B;
}

/// PoE forward kinematics. world_T_root places the root (pelvis) in the world.
/// Joint rotations need not be exactly unit (the rotation of q/|q| is used) but must be finite and
/// non-zero; that is not checked here (the per-frame API rejects such readings before).
Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child,
                              const SE3& world_T_root = SE3());

}  // namespace twistmocap
