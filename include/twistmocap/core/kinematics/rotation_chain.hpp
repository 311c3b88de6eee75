#pragma once
// Two other ways to compose the body's chains, for tests and benchmarks only:
//  - rotation_chain: the classic per-DoF chain the paper compares against (§II, §III-B): for each
//    joint, translate to its centre and multiply one rotation matrix per DoF, R(α1) R(α2) R(α3).
//    It shares nothing with forward_kinematics but the model, so it is an independent check.
//  - exp_of_sum_chain: the paper's eq. 8–11, exp(Σ θ_i ξ̂_i) · g(0). It equals the product of
//    exponentials only when the twists commute (e.g. coaxial joints); do not use it for tracking.

#include <array>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"

namespace twistmocap {

/// Per joint, the angle of each DoF in the joint's DoF order (model.joints[j].dofs) [rad].
/// Entries past a joint's DoF count are ignored.
using DofAngles = std::array<std::array<double, kMaxJointDofs>, kJointCount>;

/// parent_R_child of every joint: R(α1) R(α2) ⋯ about the joint's DoF axes (intrinsic order).
JointRotations dof_angles_to_rotations(const BodyModel& model, const DofAngles& alpha);

/// Every segment pose, joint position and tip by the per-DoF homogeneous-transform chain.
Kinematics rotation_chain(const BodyModel& model, const DofAngles& alpha, const SE3& world_T_root = SE3());

/// The paper's exp-of-sum form (eq. 8–11): root_T_c = exp(Σ_{k ∈ root→c} θ_k ξ̂_k) · g_c(0), with
/// (θ_k, ω_k) the log map of joint k's rotation. Wrong whenever the chain's twists do not commute.
Kinematics exp_of_sum_chain(const BodyModel& model, const JointRotations& parent_R_child,
                            const SE3& world_T_root = SE3());

}  // namespace twistmocap
