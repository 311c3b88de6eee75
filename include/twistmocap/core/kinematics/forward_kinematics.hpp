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
/// where (joint_R, joint_t) = exp(θ_j ξ̂_j) = exp_joint_twist(q_j, r_j) (eq. 3 in closed form, se3.hpp) and
/// g_c(0) = (I, r_j): the segment frame sits at its proximal joint centre, aligned with the root
/// frame in the reference pose, and exp(θ_j ξ̂_j) fixes r_j (it lies on the joint's axis).
/// Writes prefix_c and the origin of world_T_c (the joint centre in the world).
///
/// The exponentials do not depend on each other: callers build all of them first and then walk
/// the tree, so that only these products lie on the chain root → c, and not the exponentials'
/// divisions. Written out on scalars read into locals: Eigen's packet loads of values stored
/// a moment ago as scalars stall store forwarding, and parent and child are entries of one
/// array, so the parent would be reloaded after every store to the child.
inline void poe_factor(const PoePrefix& parent, const Eigen::Matrix3d& joint_R, const Eigen::Vector3d& joint_t,
                       const Eigen::Vector3d& centre, PoePrefix& child, Eigen::Vector3d& origin) {
  double a[3][3], tp[3], b[3][3], te[3], r[3];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) a[i][k] = parent.R(i, k), b[i][k] = joint_R(i, k);
    tp[i] = parent.t(i), te[i] = joint_t(i), r[i] = centre(i);
  }
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) child.R(i, k) = a[i][0] * b[0][k] + a[i][1] * b[1][k] + a[i][2] * b[2][k];
    child.t(i) = (a[i][0] * te[0] + a[i][1] * te[1] + a[i][2] * te[2]) + tp[i];
    origin(i) = (a[i][0] * r[0] + a[i][1] * r[1] + a[i][2] * r[2]) + tp[i];
  }
}

/// PoE forward kinematics. world_T_root places the root (pelvis) in the world.
/// Joint rotations need not be exactly unit (the rotation of q/|q| is used) but must be finite and
/// non-zero; that is not checked here (the per-frame API rejects such readings before).
Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child,
                              const SE3& world_T_root = SE3());

}  // namespace twistmocap
