// Forward kinematics by the product of exponentials against independent computations: the
// per-DoF rotation chain, a literal eq. 3 product, poses worked out by hand, and the paper's
// exp-of-sum form (equal only for commuting twists).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/kinematics/rotation_chain.hpp"

using namespace twistmocap;
using S = SegmentId;
using J = JointId;

namespace {

const double kPi = std::acos(-1.0);
const double kDeg = kPi / 180.0;

JointRotations identity_rotations() {
  JointRotations q;
  q.fill(Eigen::Quaterniond::Identity());
  return q;
}

DofAngles zero_angles() {
  DofAngles a{};
  for (auto& j : a) j.fill(0.0);
  return a;
}

DofAngles random_angles(std::mt19937& rng, double limit) {
  std::uniform_real_distribution<double> u(-limit, limit);
  DofAngles a{};
  for (auto& j : a)
    for (auto& x : j) x = u(rng);
  return a;
}

SE3 random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  return SE3(q.toRotationMatrix(), Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

/// Index of the DoF with this name in the model's joint.
std::size_t dof(const BodyModel& m, J j, const std::string& n) {
  const auto& d = m.joint(j).dofs;
  for (std::size_t k = 0; k < d.size(); ++k)
    if (d[k].name == n) return k;
  ADD_FAILURE() << "no DoF " << n << " in " << name(j);
  return 0;
}

double max_position_error(const Kinematics& a, const Kinematics& b) {
  double e = 0.0;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    e = std::max(e, (a.world_T_segment[s].translation() - b.world_T_segment[s].translation()).norm());
    e = std::max(e, (a.segment_tip[s] - b.segment_tip[s]).norm());
  }
  for (std::size_t j = 0; j < kJointCount; ++j) e = std::max(e, (a.joint_position[j] - b.joint_position[j]).norm());
  return e;
}

double max_rotation_error(const Kinematics& a, const Kinematics& b) {
  double e = 0.0;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    e = std::max(e, (a.world_T_segment[s].rotation() - b.world_T_segment[s].rotation()).norm());
  return e;
}

}  // namespace

TEST(ForwardKinematics, ReferencePoseGivesModelCentres) {
  const BodyModel m = make_body_model(1.76);
  const Kinematics k = forward_kinematics(m, identity_rotations());
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_LT((k.joint_position[j] - m.joints[j].centre).norm(), 1e-15) << kJointNames[j];
    const std::size_t c = index(child(static_cast<JointId>(j)));
    EXPECT_LT((k.world_T_segment[c].rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    EXPECT_LT((k.segment_tip[c] - (m.joints[j].centre + m.segments[c].tip)).norm(), 1e-15);
  }
  EXPECT_LT(k.segment_tip[0].z() - m.joint(J::Waist).centre.z(), 1e-15);
  // With the root placed in the world, everything moves rigidly with it.
  std::mt19937 rng(1);
  const SE3 world_T_root = random_pose(rng);
  const Kinematics w = forward_kinematics(m, identity_rotations(), world_T_root);
  for (std::size_t j = 0; j < kJointCount; ++j)
    EXPECT_LT((w.joint_position[j] - world_T_root * m.joints[j].centre).norm(), 1e-14);
}

TEST(ForwardKinematics, ProductOfExponentialsEqualsPerDofChainOnRandomPoses) {
  std::mt19937 rng(2);
  SegmentLengths meas;
  meas.length_m[index(S::LeftUpperArm)] = 0.31;
  meas.hip_width_m = 0.2;
  const std::array<BodyModel, 2> models = {make_body_model(1.74), make_body_model(1.60, meas)};
  int poses = 0;
  for (const BodyModel& m : models) {
    for (int i = 0; i < 300; ++i, ++poses) {
      const DofAngles alpha = random_angles(rng, kPi / 2);
      const SE3 world_T_root = (i % 2) ? random_pose(rng) : SE3();
      const Kinematics poe = forward_kinematics(m, dof_angles_to_rotations(m, alpha), world_T_root);
      const Kinematics chain = rotation_chain(m, alpha, world_T_root);
      ASSERT_LT(max_position_error(poe, chain), 1e-9) << "pose " << i;
      ASSERT_LT(max_rotation_error(poe, chain), 1e-9) << "pose " << i;
    }
  }
  EXPECT_EQ(poses, 600);
}

TEST(ForwardKinematics, EqualsLiteralProductOfEq3Exponentials) {
  // The implementation evaluates eq. 3 without trigonometry; here the textbook way:
  // (θ, ω) = log map, ξ = [−ω × r; ω], exp_unit_twist(ξ, θ), products along each chain.
  std::mt19937 rng(3);
  const BodyModel m = make_body_model(1.8);
  for (int i = 0; i < 100; ++i) {
    const JointRotations q = dof_angles_to_rotations(m, random_angles(rng, 2.5));
    const Kinematics k = forward_kinematics(m, q);
    std::array<SE3, kSegmentCount> prefix;
    for (const JointId j : m.order) {
      const AxisAngle aa = axis_angle(q[index(j)]);
      const Twist xi = joint_twist(aa.axis, m.joint(j).centre);
      prefix[index(child(j))] = prefix[index(m.joint(j).parent)] * exp_unit_twist(xi, aa.theta);
      const SE3 g = prefix[index(child(j))] * SE3(Eigen::Matrix3d::Identity(), m.joint(j).centre);
      EXPECT_LT((g.matrix() - k.world_T_segment[index(child(j))].matrix()).norm(), 1e-12);
    }
  }
}

TEST(ForwardKinematics, AcceptsQuaternionSignAndScale) {
  const BodyModel m = make_body_model(1.7);
  std::mt19937 rng(4);
  const JointRotations q = dof_angles_to_rotations(m, random_angles(rng, 1.5));
  JointRotations q2 = q;
  for (std::size_t j = 0; j < kJointCount; ++j) q2[j].coeffs() *= (j % 2 ? -1.0 : 1.0) * (1.0 + 1e-3 * j);
  EXPECT_LT(max_position_error(forward_kinematics(m, q), forward_kinematics(m, q2)), 1e-14);
}

TEST(ForwardKinematics, KneeBent90ByHand) {
  // H = 1.80: hip centre y = 0.191·1.8/2 = 0.1719, knee 0.245·1.8 = 0.441 below it, shank
  // 0.246·1.8 = 0.4428. Knee flexion 90° swings the shank straight back: ankle 0.4428 m behind
  // the knee at knee height. The foot turns with it: its toe vector (0.75·0.152·1.8, 0, −0.039·1.8)
  // = (0.2052, 0, −0.0702) becomes (−0.0702, 0, −0.2052).
  const BodyModel m = make_body_model(1.80);
  DofAngles a = zero_angles();
  a[index(J::LeftKnee)][dof(m, J::LeftKnee, "flexion")] = 90 * kDeg;
  const Kinematics k = forward_kinematics(m, dof_angles_to_rotations(m, a));
  const Eigen::Vector3d knee(0.0, 0.1719, -0.441), ankle(-0.4428, 0.1719, -0.441);
  EXPECT_LT((k.joint_position[index(J::LeftKnee)] - knee).norm(), 1e-12);
  EXPECT_LT((k.joint_position[index(J::LeftAnkle)] - ankle).norm(), 1e-12);
  EXPECT_LT((k.segment_tip[index(S::LeftFoot)] - (ankle + Eigen::Vector3d(-0.0702, 0, -0.2052))).norm(), 1e-12);
  // The right leg did not move.
  EXPECT_LT((k.joint_position[index(J::RightAnkle)] - m.joint(J::RightAnkle).centre).norm(), 1e-15);
}

TEST(ForwardKinematics, ArmPoseByHand) {
  // Right shoulder flexed 90° (arm straight forward) then elbow flexed 90° (forearm straight up).
  // H = 1.0: shoulder (0, −0.1295, z_s), upper arm 0.186, forearm 0.146, hand 0.108.
  const BodyModel m = make_body_model(1.0);
  DofAngles a = zero_angles();
  a[index(J::RightShoulder)][dof(m, J::RightShoulder, "flexion")] = 90 * kDeg;
  a[index(J::RightElbow)][dof(m, J::RightElbow, "flexion")] = 90 * kDeg;
  const Kinematics k = forward_kinematics(m, dof_angles_to_rotations(m, a));
  const Eigen::Vector3d s = m.joint(J::RightShoulder).centre;
  EXPECT_NEAR(s.y(), -0.1295, 1e-15);
  const Eigen::Vector3d elbow = s + Eigen::Vector3d(0.186, 0, 0);
  const Eigen::Vector3d wrist = elbow + Eigen::Vector3d(0, 0, 0.146);
  EXPECT_LT((k.joint_position[index(J::RightElbow)] - elbow).norm(), 1e-12);
  EXPECT_LT((k.joint_position[index(J::RightWrist)] - wrist).norm(), 1e-12);
  EXPECT_LT((k.segment_tip[index(S::RightHand)] - (wrist + Eigen::Vector3d(0, 0, 0.108))).norm(), 1e-12);
}

TEST(ForwardKinematics, DofSignsFollowTheirNames) {
  // A positive angle of each DoF moves the distal point the way its anatomical name says.
  const BodyModel m = make_body_model(1.75);
  const double a = 30 * kDeg;
  struct Case {
    J joint;
    const char* dof;
    std::function<Eigen::Vector3d(const Kinematics&)> point;
    Eigen::Vector3d direction;  // expected sign of the displacement
  };
  auto tip = [](S s) { return [s](const Kinematics& k) { return k.segment_tip[index(s)]; }; };
  auto joint = [](J j) { return [j](const Kinematics& k) { return k.joint_position[index(j)]; }; };
  auto axis_x = [](S s) {  // where the segment's forward (palm-normal for the hand) axis points
    return [s](const Kinematics& k) { return Eigen::Vector3d(k.world_T_segment[index(s)].rotation().col(0)); };
  };
  const Eigen::Vector3d fwd = Eigen::Vector3d::UnitX(), lft = Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitZ();
  const std::vector<Case> cases = {
      {J::Waist, "flexion", joint(J::Neck), fwd},
      {J::Waist, "lateral_bending_right", joint(J::Neck), -lft},
      {J::Waist, "axial_rotation_left", joint(J::LeftShoulder), -fwd},
      {J::Neck, "flexion", tip(S::Head), fwd},
      {J::LeftShoulder, "flexion", joint(J::LeftElbow), fwd},
      {J::RightShoulder, "flexion", joint(J::RightElbow), fwd},
      {J::LeftShoulder, "adduction", joint(J::LeftElbow), -lft},  // medial
      {J::RightShoulder, "adduction", joint(J::RightElbow), lft},
      {J::LeftShoulder, "internal_rotation", axis_x(S::LeftUpperArm), -lft},
      {J::RightShoulder, "internal_rotation", axis_x(S::RightUpperArm), lft},
      {J::LeftElbow, "flexion", joint(J::LeftWrist), fwd},
      {J::RightElbow, "pronation", axis_x(S::RightHand), lft},  // palm turns medially
      {J::LeftElbow, "pronation", axis_x(S::LeftHand), -lft},
      {J::LeftWrist, "flexion", tip(S::LeftHand), fwd},
      {J::LeftWrist, "ulnar_deviation", tip(S::LeftHand), -lft},
      {J::RightWrist, "ulnar_deviation", tip(S::RightHand), lft},
      {J::LeftHip, "flexion", joint(J::LeftKnee), fwd},
      {J::RightHip, "adduction", joint(J::RightKnee), lft},
      {J::LeftHip, "internal_rotation", tip(S::LeftFoot), -lft},  // toes turn in
      {J::RightHip, "internal_rotation", tip(S::RightFoot), lft},
      {J::LeftKnee, "flexion", joint(J::LeftAnkle), -fwd},
      {J::RightKnee, "flexion", joint(J::RightAnkle), -fwd},
      {J::LeftAnkle, "dorsiflexion", tip(S::LeftFoot), up},
      {J::RightAnkle, "dorsiflexion", tip(S::RightFoot), up},
  };
  const Kinematics ref = forward_kinematics(m, identity_rotations());
  for (const auto& c : cases) {
    DofAngles al = zero_angles();
    al[index(c.joint)][dof(m, c.joint, c.dof)] = a;
    const Kinematics k = forward_kinematics(m, dof_angles_to_rotations(m, al));
    const Eigen::Vector3d d = c.point(k) - c.point(ref);
    EXPECT_GT(d.normalized().dot(c.direction), 0.25) << name(c.joint) << " " << c.dof << " moved " << d.transpose();
  }
}

TEST(ForwardKinematics, LeftRightMirrorSymmetry) {
  // The same angles on both sides give mirror-image poses (y → −y).
  const BodyModel m = make_body_model(1.7);
  std::mt19937 rng(5);
  const std::array<std::pair<J, J>, 6> pairs = {{{J::LeftShoulder, J::RightShoulder}, {J::LeftElbow, J::RightElbow},
                                                 {J::LeftWrist, J::RightWrist}, {J::LeftHip, J::RightHip},
                                                 {J::LeftKnee, J::RightKnee}, {J::LeftAnkle, J::RightAnkle}}};
  for (int i = 0; i < 50; ++i) {
    DofAngles a = random_angles(rng, kPi / 2);
    a[index(J::Waist)].fill(0.0);  // midline joints would break the symmetry
    a[index(J::Neck)].fill(0.0);
    for (const auto& [l, r] : pairs) a[index(r)] = a[index(l)];
    const Kinematics k = forward_kinematics(m, dof_angles_to_rotations(m, a));
    for (const auto& [l, r] : pairs) {
      const Eigen::Vector3d pl = k.segment_tip[index(child(l))], pr = k.segment_tip[index(child(r))];
      EXPECT_LT((pr - Eigen::Vector3d(pl.x(), -pl.y(), pl.z())).norm(), 1e-12) << name(l);
    }
  }
}

// ---- the paper's exp-of-sum (eq. 8–11) --------------------------------------------------------

TEST(ExpOfSum, EqualsProductForCoaxialTwists) {
  // In the N-pose the elbow lies straight below the shoulder, so shoulder internal rotation and
  // elbow pronation turn about the same vertical line: identical twists, which commute.
  const BodyModel m = make_body_model(1.7);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 50; ++i) {
    DofAngles a = zero_angles();
    a[index(J::LeftShoulder)][dof(m, J::LeftShoulder, "internal_rotation")] = u(rng);
    a[index(J::LeftElbow)][dof(m, J::LeftElbow, "pronation")] = u(rng);
    a[index(J::RightShoulder)][dof(m, J::RightShoulder, "internal_rotation")] = u(rng);
    a[index(J::RightElbow)][dof(m, J::RightElbow, "pronation")] = u(rng);
    const JointRotations q = dof_angles_to_rotations(m, a);
    const Kinematics poe = forward_kinematics(m, q), sum = exp_of_sum_chain(m, q);
    EXPECT_LT(max_position_error(poe, sum), 1e-12);
    EXPECT_LT(max_rotation_error(poe, sum), 1e-12);
  }
}

TEST(ExpOfSum, DiffersForParallelAxesThroughDifferentPoints) {
  // Hip and knee flexion axes are parallel but 0.245H apart: these twists do not commute.
  const BodyModel m = make_body_model(1.7);
  DofAngles a = zero_angles();
  a[index(J::LeftHip)][dof(m, J::LeftHip, "flexion")] = 60 * kDeg;
  a[index(J::LeftKnee)][dof(m, J::LeftKnee, "flexion")] = 90 * kDeg;
  const JointRotations q = dof_angles_to_rotations(m, a);
  const Kinematics poe = forward_kinematics(m, q), sum = exp_of_sum_chain(m, q);
  const Kinematics chain = rotation_chain(m, a);
  EXPECT_LT(max_position_error(poe, chain), 1e-12);  // the product is right
  const double err = (poe.joint_position[index(J::LeftAnkle)] - sum.joint_position[index(J::LeftAnkle)]).norm();
  EXPECT_GT(err, 0.05) << "ankle error of exp-of-sum " << err;
  // Orientations agree here (rotations about one direction commute); positions do not.
  EXPECT_LT(max_rotation_error(poe, sum), 1e-12);
}

TEST(ExpOfSum, DiffersByALotForAGenericArmPose) {
  const BodyModel m = make_body_model(1.7);
  DofAngles a = zero_angles();
  a[index(J::Waist)] = {10 * kDeg, 5 * kDeg, 20 * kDeg};
  a[index(J::RightShoulder)] = {70 * kDeg, 20 * kDeg, -40 * kDeg};
  a[index(J::RightElbow)] = {80 * kDeg, 30 * kDeg, 0.0};
  a[index(J::RightWrist)] = {20 * kDeg, 10 * kDeg, 0.0};
  const JointRotations q = dof_angles_to_rotations(m, a);
  const Kinematics poe = forward_kinematics(m, q), sum = exp_of_sum_chain(m, q);
  EXPECT_LT(max_position_error(poe, rotation_chain(m, a)), 1e-12);
  const std::size_t hand = index(S::RightHand);
  const double pos_err = (poe.segment_tip[hand] - sum.segment_tip[hand]).norm();
  const Eigen::AngleAxisd rot_err(poe.world_T_segment[hand].rotation().transpose() * sum.world_T_segment[hand].rotation());
  EXPECT_GT(pos_err, 0.01) << pos_err;
  EXPECT_GT(rot_err.angle(), 1 * kDeg) << rot_err.angle() / kDeg;
  RecordProperty("hand_tip_error_m", std::to_string(pos_err));
  RecordProperty("hand_rotation_error_deg", std::to_string(rot_err.angle() / kDeg));
}

TEST(DofAngles, RotationsComposeInDofOrder) {
  const BodyModel m = make_body_model(1.7);
  std::mt19937 rng(7);
  const DofAngles a = random_angles(rng, 2.0);
  const JointRotations q = dof_angles_to_rotations(m, a);
  const auto& d = m.joint(J::LeftShoulder).dofs;
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(a[2][0], d[0].axis).toRotationMatrix() *
                                   Eigen::AngleAxisd(a[2][1], d[1].axis).toRotationMatrix() *
                                   Eigen::AngleAxisd(a[2][2], d[2].axis).toRotationMatrix();
  EXPECT_LT((q[index(J::LeftShoulder)].toRotationMatrix() - expected).norm(), 1e-14);
  // A 1-DoF joint ignores the unused entries.
  const Eigen::Matrix3d knee = Eigen::AngleAxisd(a[9][0], m.joint(J::LeftKnee).dofs[0].axis).toRotationMatrix();
  EXPECT_LT((q[index(J::LeftKnee)].toRotationMatrix() - knee).norm(), 1e-14);
}
