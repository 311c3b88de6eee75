// Body model from height and measured lengths; validate() and compute_order().
// Ratios are written out here from Winter (2009) Fig. 4.1 and de Leva (1996) Table 1, not taken
// from the header's constants, so a wrong constant fails.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "twistmocap/core/kinematics/anthropometry.hpp"

using namespace twistmocap;
using S = SegmentId;
using J = JointId;

namespace {

const Eigen::Vector3d& centre(const BodyModel& m, J j) { return m.joint(j).centre; }
double len(const BodyModel& m, S s) { return m.segment(s).length_m; }
/// Height of the floor in the root frame: the toe tips stand on it.
double floor_z(const BodyModel& m) {
  return centre(m, J::LeftAnkle).z() + m.segment(S::LeftFoot).tip.z();
}
Eigen::Vector3d mirror_point(const Eigen::Vector3d& p) { return {p.x(), -p.y(), p.z()}; }
Eigen::Vector3d mirror_axis(const Eigen::Vector3d& a) { return {-a.x(), a.y(), -a.z()}; }

constexpr std::array<std::pair<J, J>, 6> kMirrorJoints = {{{J::LeftShoulder, J::RightShoulder},
                                                           {J::LeftElbow, J::RightElbow},
                                                           {J::LeftWrist, J::RightWrist},
                                                           {J::LeftHip, J::RightHip},
                                                           {J::LeftKnee, J::RightKnee},
                                                           {J::LeftAnkle, J::RightAnkle}}};

}  // namespace

TEST(Anthropometry, RatiosMatchWinterFig41) {
  for (const double H : {1.0, 1.62, 1.85}) {
    const BodyModel m = make_body_model(H);
    const double tol = 1e-12;
    for (S s : {S::LeftUpperArm, S::RightUpperArm}) EXPECT_NEAR(len(m, s), 0.186 * H, tol);
    for (S s : {S::LeftForearm, S::RightForearm}) EXPECT_NEAR(len(m, s), 0.146 * H, tol);
    for (S s : {S::LeftHand, S::RightHand}) EXPECT_NEAR(len(m, s), 0.108 * H, tol);
    for (S s : {S::LeftThigh, S::RightThigh}) EXPECT_NEAR(len(m, s), 0.245 * H, tol);
    for (S s : {S::LeftShank, S::RightShank}) EXPECT_NEAR(len(m, s), 0.246 * H, tol);
    EXPECT_NEAR((centre(m, J::LeftShoulder) - centre(m, J::RightShoulder)).norm(), 0.259 * H, tol);
    EXPECT_NEAR((centre(m, J::LeftHip) - centre(m, J::RightHip)).norm(), 0.191 * H, tol);
    // Landmark heights above the floor.
    const double f = floor_z(m);
    EXPECT_NEAR(centre(m, J::LeftAnkle).z() - f, 0.039 * H, tol);
    EXPECT_NEAR(centre(m, J::LeftKnee).z() - f, 0.285 * H, tol);  // Fig. 4.1: knee 0.285H
    EXPECT_NEAR(centre(m, J::LeftHip).z() - f, 0.530 * H, tol);
    EXPECT_NEAR(centre(m, J::LeftShoulder).z() - f, 0.818 * H, tol);
    EXPECT_NEAR(centre(m, J::LeftElbow).z() - f, (0.818 - 0.186) * H, tol);  // Fig. 4.1 prints 0.630H
    EXPECT_NEAR(centre(m, J::LeftWrist).z() - f, 0.485 * H, 1.5e-3 * H);    // Fig. 4.1: wrist 0.485H (rounded)
    const double vertex = centre(m, J::Neck).z() + m.segment(S::Head).tip.z();
    EXPECT_NEAR(vertex - f, 1.0 * H, tol);
    // Waist joint: de Leva 1996 lower trunk, 145.7 mm of 1741 mm stature.
    EXPECT_NEAR(centre(m, J::Waist).z(), 145.7 / 1741.0 * H, tol);
    // Foot: toe tip 3/4 of the 0.152H foot length ahead of the ankle, on the floor.
    EXPECT_NEAR(m.segment(S::LeftFoot).tip.x(), 0.75 * 0.152 * H, tol);
    EXPECT_NEAR(m.segment(S::LeftFoot).tip.y(), 0.0, tol);
    // Root at the midpoint of the hip joint centres.
    EXPECT_LT((centre(m, J::LeftHip) + centre(m, J::RightHip)).norm(), tol);
    EXPECT_EQ(m.height_m, H);
  }
}

TEST(Anthropometry, EverythingScalesWithHeight) {
  const BodyModel a = make_body_model(1.5), b = make_body_model(1.9);
  const double k = 1.9 / 1.5;
  for (std::size_t j = 0; j < kJointCount; ++j)
    EXPECT_LT((b.joints[j].centre - k * a.joints[j].centre).norm(), 1e-12) << kJointNames[j];
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    EXPECT_NEAR(b.segments[s].length_m, k * a.segments[s].length_m, 1e-12) << kSegmentNames[s];
    EXPECT_LT((b.segments[s].tip - k * a.segments[s].tip).norm(), 1e-12) << kSegmentNames[s];
  }
}

TEST(Anthropometry, MeasuredLengthsOverride) {
  SegmentLengths meas;
  meas.length_m[index(S::LeftThigh)] = 0.50;
  meas.length_m[index(S::RightForearm)] = 0.27;
  meas.length_m[index(S::Pelvis)] = 0.12;
  meas.length_m[index(S::LeftFoot)] = 0.15;
  meas.shoulder_width_m = 0.38;
  meas.hip_width_m = 0.18;
  const double H = 1.75;
  const BodyModel m = make_body_model(H, meas, "S01");
  const BodyModel ref = make_body_model(H);
  EXPECT_EQ(m.subject, "S01");
  EXPECT_DOUBLE_EQ(len(m, S::LeftThigh), 0.50);
  EXPECT_NEAR((centre(m, J::LeftKnee) - centre(m, J::LeftHip)).norm(), 0.50, 1e-12);
  EXPECT_NEAR(len(m, S::RightThigh), 0.245 * H, 1e-12);  // the other side keeps its scaled value
  EXPECT_NEAR((centre(m, J::RightWrist) - centre(m, J::RightElbow)).norm(), 0.27, 1e-12);
  EXPECT_NEAR(centre(m, J::Waist).z(), 0.12, 1e-12);
  EXPECT_NEAR(m.segment(S::LeftFoot).tip.norm(), 0.15, 1e-12);
  EXPECT_LT((m.segment(S::LeftFoot).tip.normalized() - ref.segment(S::LeftFoot).tip.normalized()).norm(), 1e-12);
  EXPECT_NEAR(centre(m, J::LeftShoulder).y() - centre(m, J::RightShoulder).y(), 0.38, 1e-12);
  EXPECT_NEAR(centre(m, J::LeftHip).y() - centre(m, J::RightHip).y(), 0.18, 1e-12);
  EXPECT_NEAR(len(m, S::Head), ref.segment(S::Head).length_m, 1e-12);
  // The chain below a measured segment moves with it.
  EXPECT_NEAR(centre(m, J::LeftAnkle).z(), -(0.50 + 0.246 * H), 1e-12);
  EXPECT_FALSE(validate(m).has_value());
}

TEST(Anthropometry, LeftRightMirrorSymmetry) {
  const BodyModel m = make_body_model(1.78);
  for (const auto& [l, r] : kMirrorJoints) {
    EXPECT_LT((centre(m, r) - mirror_point(centre(m, l))).norm(), 1e-15) << name(l);
    ASSERT_EQ(m.joint(l).dofs.size(), m.joint(r).dofs.size());
    for (std::size_t k = 0; k < m.joint(l).dofs.size(); ++k) {
      EXPECT_EQ(m.joint(l).dofs[k].name, m.joint(r).dofs[k].name);
      EXPECT_LT((m.joint(r).dofs[k].axis - mirror_axis(m.joint(l).dofs[k].axis)).norm(), 1e-15)
          << name(l) << " " << m.joint(l).dofs[k].name;
    }
    const S ls = child(l), rs = child(r);
    EXPECT_LT((m.segment(rs).tip - mirror_point(m.segment(ls).tip)).norm(), 1e-15);
  }
}

TEST(Anthropometry, DofOfPaperSectionII) {
  const BodyModel m = make_body_model(1.7);
  const std::array<std::size_t, kJointCount> expected = {3, 3, 3, 2, 2, 3, 2, 2, 3, 1, 1, 3, 1, 1};
  std::size_t total = 0;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(m.joints[j].dofs.size(), expected[j]) << kJointNames[j];
    total += m.joints[j].dofs.size();
    for (std::size_t a = 0; a < m.joints[j].dofs.size(); ++a) {
      EXPECT_NEAR(m.joints[j].dofs[a].axis.norm(), 1.0, 1e-15);
      for (std::size_t b = a + 1; b < m.joints[j].dofs.size(); ++b)
        EXPECT_NEAR(m.joints[j].dofs[a].axis.dot(m.joints[j].dofs[b].axis), 0.0, 1e-15);
    }
  }
  EXPECT_EQ(total, 30u);  // paper: 38 with the shoulders' 2×3 translations and neck, which we do not model as DoF
  EXPECT_EQ(m.joint(J::LeftKnee).dofs[0].name, "flexion");
  EXPECT_EQ(m.joint(J::LeftAnkle).dofs[0].name, "dorsiflexion");
  EXPECT_EQ(m.joint(J::LeftElbow).dofs[1].name, "pronation");
}

TEST(Anthropometry, StandardOrderIsJointOrder) {
  const BodyModel m = make_body_model(1.7);
  for (std::size_t k = 0; k < kJointCount; ++k) EXPECT_EQ(index(m.order[k]), k);
  for (std::size_t j = 0; j < kJointCount; ++j) EXPECT_EQ(m.joints[j].parent, kJointParent[j]);
}

TEST(Anthropometry, BadInputThrows) {
  EXPECT_THROW(make_body_model(0.0), std::invalid_argument);
  EXPECT_THROW(make_body_model(-1.7), std::invalid_argument);
  EXPECT_THROW(make_body_model(std::nan("")), std::invalid_argument);
  EXPECT_THROW(make_body_model(std::numeric_limits<double>::infinity()), std::invalid_argument);
  SegmentLengths bad;
  bad.length_m[index(S::LeftShank)] = -0.4;
  EXPECT_THROW(make_body_model(1.7, bad), std::invalid_argument);
  SegmentLengths nan_len;
  nan_len.length_m[index(S::Head)] = std::nan("");
  EXPECT_THROW(make_body_model(1.7, nan_len), std::invalid_argument);
  SegmentLengths zero_width;
  zero_width.hip_width_m = 0.0;
  EXPECT_THROW(make_body_model(1.7, zero_width), std::invalid_argument);
  try {
    make_body_model(1.7, bad);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("left_shank"), std::string::npos) << e.what();
  }
}

// ---- validate() catches each bad case -------------------------------------------------------

namespace {
void expect_invalid(const BodyModel& m, const std::string& needle) {
  const auto why = validate(m);
  ASSERT_TRUE(why.has_value()) << "expected a reason containing '" << needle << "'";
  EXPECT_NE(why->find(needle), std::string::npos) << *why;
}
}  // namespace

TEST(Validate, AcceptsScaledModels) {
  for (const double H : {0.5, 1.0, 1.7, 2.3}) EXPECT_FALSE(validate(make_body_model(H)).has_value());
}

TEST(Validate, NonFiniteNumbers) {
  const BodyModel ok = make_body_model(1.7);
  BodyModel m = ok;
  m.joints[index(J::LeftKnee)].centre.x() = std::nan("");
  expect_invalid(m, "left_knee");
  m = ok;
  m.segments[index(S::Head)].tip.z() = std::numeric_limits<double>::infinity();
  expect_invalid(m, "head");
  m = ok;
  m.joints[index(J::Neck)].dofs[1].axis.y() = std::nan("");
  expect_invalid(m, "not finite");
  m = ok;
  m.height_m = std::nan("");
  expect_invalid(m, "height");
  m = ok;
  m.height_m = 0.0;
  expect_invalid(m, "height");
}

TEST(Validate, NonPositiveOrInconsistentLength) {
  const BodyModel ok = make_body_model(1.7);
  BodyModel m = ok;
  m.segments[index(S::RightShank)].length_m = -0.4;
  expect_invalid(m, "right_shank");
  m = ok;
  m.segments[index(S::RightShank)].length_m = 0.0;
  m.segments[index(S::RightShank)].tip.setZero();
  expect_invalid(m, "> 0");
  m = ok;
  m.segments[index(S::LeftHand)].length_m += 0.01;  // tip says otherwise
  expect_invalid(m, "left_hand");
}

TEST(Validate, DofAxesAndCounts) {
  const BodyModel ok = make_body_model(1.7);
  BodyModel m = ok;
  m.joints[index(J::RightHip)].dofs[0].axis = Eigen::Vector3d(0, 1.1, 0);
  expect_invalid(m, "unit");
  m = ok;
  m.joints[index(J::RightHip)].dofs[0].axis = Eigen::Vector3d::Zero();
  expect_invalid(m, "unit");
  m = ok;
  m.joints[index(J::LeftElbow)].dofs.clear();
  expect_invalid(m, "left_elbow");
  m = ok;
  m.joints[index(J::Waist)].dofs.push_back({"extra", Eigen::Vector3d::UnitX()});
  expect_invalid(m, "waist");
}

TEST(Validate, TreeProblems) {
  const BodyModel ok = make_body_model(1.7);
  BodyModel m = ok;
  // Cycle: the left shoulder hangs from the left forearm, which hangs (via the elbow) from the
  // upper arm the shoulder moves.
  m.joints[index(J::LeftShoulder)].parent = S::LeftForearm;
  expect_invalid(m, "cycle");
  m = ok;
  m.joints[index(J::LeftElbow)].parent = S::LeftForearm;  // its own child
  expect_invalid(m, "own child");
  m = ok;
  m.joints[index(J::LeftElbow)].parent = static_cast<SegmentId>(42);
  expect_invalid(m, "unknown parent");
  m = ok;
  m.order[3] = m.order[2];  // duplicate, elbow missing
  expect_invalid(m, "twice");
  m = ok;
  std::swap(m.order[2], m.order[3]);  // elbow before the shoulder that moves its parent
  expect_invalid(m, "before");
  m = ok;
  m.order[0] = static_cast<JointId>(99);
  expect_invalid(m, "not a joint");
}

TEST(ComputeOrder, StandardTreeAndReparentedTree) {
  std::array<JointId, kJointCount> order{};
  ASSERT_FALSE(compute_order(kJointParent, order).has_value());
  for (std::size_t k = 0; k < kJointCount; ++k) EXPECT_EQ(index(order[k]), k);

  // A valid but unusual tree: the waist hangs from the right foot. Every joint must come after
  // the joint that moves its parent segment.
  auto parents = kJointParent;
  parents[index(J::Waist)] = S::RightFoot;
  ASSERT_FALSE(compute_order(parents, order).has_value());
  std::array<int, kJointCount> pos{};
  for (std::size_t k = 0; k < kJointCount; ++k) pos[index(order[k])] = static_cast<int>(k);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (auto p = proximal_joint(parents[j])) {
      EXPECT_LT(pos[index(*p)], pos[j]) << kJointNames[j];
    }
  EXPECT_LT(pos[index(J::RightAnkle)], pos[index(J::Waist)]);

  parents = kJointParent;
  parents[index(J::LeftHip)] = S::LeftFoot;  // hip → thigh → knee → shank → ankle → foot → hip
  const auto why = compute_order(parents, order);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("left_hip"), std::string::npos) << *why;
}
