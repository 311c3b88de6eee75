#include "twistmocap/core/kinematics/forward_kinematics.hpp"

namespace twistmocap {

Kinematics forward_kinematics(const BodyModel& model, const JointRotations& parent_R_child, const SE3& world_T_root) {
  Kinematics out;
  // Fixed-size arrays on the stack: no allocation per call.
  std::array<PoePrefix, kSegmentCount> prefix;
  std::array<Eigen::Vector3d, kSegmentCount> origin;
  // exp(θ_j ξ̂_j) with (θ_j, ω_j) the log map of the joint quaternion and ξ_j = [−ω_j × r_j; ω_j]:
  // eq. 3 evaluated from the quaternion's half-angle terms (se3.hpp), no trigonometry. All of
  // them first (they are independent), then the products along the tree (poe_factor).
  std::array<Eigen::Matrix3d, kJointCount> joint_R;
  std::array<Eigen::Vector3d, kJointCount> joint_t;
  for (std::size_t j = 0; j < kJointCount; ++j)
    exp_joint_twist(parent_R_child[j], model.joints[j].centre, joint_R[j], joint_t[j]);
  constexpr std::size_t kRoot = index(SegmentId::Pelvis);
  prefix[kRoot] = {world_T_root.rotation(), world_T_root.translation()};
  origin[kRoot] = world_T_root.translation();
  for (const JointId j : model.order) {
    const JointModel& jm = model.joints[index(j)];
    const std::size_t c = index(child(j));
    poe_factor(prefix[index(jm.parent)], joint_R[index(j)], joint_t[index(j)], jm.centre, prefix[c], origin[c]);
    out.joint_position[index(j)] = origin[c];
  }
  // The segment frames once the loop's stores have settled (see poe_factor).
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    out.world_T_segment[s] = SE3(prefix[s].R, origin[s]);
    out.segment_tip[s] = prefix[s].R * model.segments[s].tip + origin[s];
  }
  return out;
}

}  // namespace twistmocap
