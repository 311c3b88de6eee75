#include "twistmocap/core/kinematics/forward_kinematics.hpp"

namespace twistmocap {

Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child, const SE3& world_T_root) {
  Kinematics out;
  // prefix[s] = world_T_root · exp(θ_1 ξ̂_1) ⋯ exp(θ_j ξ̂_j) over the joints on the chain root → s (eq. 8,
  // as a product). Fixed-size arrays on the stack: no allocation per call.
  std::array<SE3, kSegmentCount> prefix;
  prefix[index(SegmentId::Pelvis)] = world_T_root;
  out.world_T_segment[index(SegmentId::Pelvis)] = world_T_root;

  for (const JointId j : model.order) {
    const JointModel& jm = model.joints[index(j)];
    const std::size_t c = index(child(j));
    // exp(θ_j ξ̂_j) with (θ_j, ω_j) the log map of the joint quaternion and ξ_j = [−ω_j × r_j; ω_j]:
    // eq. 3 evaluated from the quaternion's half-angle terms (se3.hpp), no trigonometry.
    const PoeFactor f = poe_factor(prefix[index(jm.parent)], parent_R_child[index(j)], jm.centre);
    prefix[c] = f.prefix;
    out.world_T_segment[c] = SE3(f.prefix.rotation(), f.origin);
    out.joint_position[index(j)] = f.origin;
  }
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    out.segment_tip[s] = out.world_T_segment[s] * model.segments[s].tip;
  return out;
}

}  // namespace twistmocap
