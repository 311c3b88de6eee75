#include "twistmocap/core/kinematics/rotation_chain.hpp"

#include <Eigen/Geometry>

namespace twistmocap {

namespace {

/// Origin of each segment frame in the reference pose: its proximal joint centre (pelvis: root).
Eigen::Vector3d reference_origin(const BodyModel& model, SegmentId s) {
  const auto j = proximal_joint(s);
  return j ? model.joint(*j).centre : Eigen::Vector3d::Zero();
}

void fill_points(const BodyModel& model, Kinematics& k) {
  for (std::size_t j = 0; j < kJointCount; ++j)
    k.joint_position[j] = k.world_T_segment[index(child(static_cast<JointId>(j)))].translation();
  for (std::size_t s = 0; s < kSegmentCount; ++s) k.segment_tip[s] = k.world_T_segment[s] * model.segments[s].tip;
}

}  // namespace

JointRotations dof_angles_to_rotations(const BodyModel& model, const DofAngles& alpha) {
  JointRotations q;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
    const auto& dofs = model.joints[j].dofs;
    for (std::size_t k = 0; k < dofs.size() && k < kMaxJointDofs; ++k)
      r = r * Eigen::Quaterniond(Eigen::AngleAxisd(alpha[j][k], dofs[k].axis));
    q[j] = r;
  }
  return q;
}

Kinematics rotation_chain(const BodyModel& model, const DofAngles& alpha, const SE3& world_T_root) {
  // Classic homogeneous transforms (3×4 affine products): world_T_child = world_T_parent ·
  // Trans(r_j − o_parent) · Rot(a_1, α_1) · Rot(a_2, α_2) ⋯, one rotation matrix per DoF.
  std::array<Eigen::Isometry3d, kSegmentCount> T;
  T[index(SegmentId::Pelvis)].linear() = world_T_root.rotation();
  T[index(SegmentId::Pelvis)].translation() = world_T_root.translation();
  T[index(SegmentId::Pelvis)].makeAffine();
  for (const JointId j : model.order) {
    const JointModel& jm = model.joint(j);
    Eigen::Isometry3d t = T[index(jm.parent)];
    t.translate(jm.centre - reference_origin(model, jm.parent));
    for (std::size_t k = 0; k < jm.dofs.size() && k < kMaxJointDofs; ++k)
      t.rotate(Eigen::AngleAxisd(alpha[index(j)][k], jm.dofs[k].axis).toRotationMatrix());
    T[index(child(j))] = t;
  }
  Kinematics out;
  for (std::size_t s = 0; s < kSegmentCount; ++s) out.world_T_segment[s] = SE3(T[s].linear(), T[s].translation());
  fill_points(model, out);
  return out;
}

Kinematics exp_of_sum_chain(const BodyModel& model, const JointRotations& parent_R_child, const SE3& world_T_root) {
  std::array<Twist, kSegmentCount> sum;  // Σ θ_k ξ_k along root → segment
  sum[index(SegmentId::Pelvis)].setZero();
  Kinematics out;
  out.world_T_segment[index(SegmentId::Pelvis)] = world_T_root;
  for (const JointId j : model.order) {
    const JointModel& jm = model.joint(j);
    const AxisAngle aa = axis_angle(parent_R_child[index(j)]);
    const std::size_t c = index(child(j));
    sum[c] = sum[index(jm.parent)] + aa.theta * joint_twist(aa.axis, jm.centre);
    const SE3 root_T_c = SE3::exp(sum[c]) * SE3(Eigen::Matrix3d::Identity(), jm.centre);
    out.world_T_segment[c] = world_T_root * root_T_c;
  }
  fill_points(model, out);
  return out;
}

}  // namespace twistmocap
