// ISB clinical angles and the paper's inter-segment angles on canonical poses built directly
// from rotations in our axes (x forward, y left, z up), independent of the ISB code.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/isb.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"

using namespace twistmocap;

namespace {
constexpr double kTol = 1e-9;  // [deg]

Eigen::Quaterniond about(double deg, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()));
}
const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

/// Mirror image of a right-side rotation: the same anatomical motion on the left.
Eigen::Quaterniond mirrored(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(mirror_sagittal(q.toRotationMatrix()));
}
/// Our y axis points left: a right-hand rotation about x that moves a right limb's distal end
/// medially moves a left limb's laterally. `lateral_sign` = +1 right side, −1 left side.
double medial(Side s) { return s == Side::Right ? 1.0 : -1.0; }
}  // namespace

TEST(IsbAngles, NPoseIsZeroAndOnlyTheShoulderIsLocked) {
  JointRotations r;
  r.fill(Eigen::Quaterniond::Identity());
  const IsbAngles a = isb_angles(r);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const IsbJointView v = isb_joint(a, static_cast<JointId>(j));
    for (double d : v.deg) EXPECT_EQ(d, 0.0) << name(static_cast<JointId>(j));
    const bool shoulder = j == index(JointId::LeftShoulder) || j == index(JointId::RightShoulder);
    EXPECT_EQ(v.gimbal_lock, shoulder) << name(static_cast<JointId>(j));
  }
}

TEST(IsbAngles, KneeBent90IsPlus90FlexionBothSides) {
  // Shank's distal end (−z) swings backwards (−x): +90° about our y.
  const Eigen::Quaterniond q = about(90, Y);
  ASSERT_TRUE((q * -Z).isApprox(-X, 1e-12));
  for (Side s : {Side::Left, Side::Right}) {
    const KneeAngles k = knee_angles(q, s);
    EXPECT_NEAR(k.flexion_deg, 90.0, kTol);
    EXPECT_NEAR(k.varus_deg, 0.0, kTol);
    EXPECT_NEAR(k.internal_rotation_deg, 0.0, kTol);
    EXPECT_FALSE(k.gimbal_lock);
  }
}

TEST(IsbAngles, HipFlexed30IsPlus30) {
  const Eigen::Quaterniond q = about(-30, Y);  // thigh's distal end forwards
  ASSERT_GT((q * -Z).x(), 0.0);
  for (Side s : {Side::Left, Side::Right}) {
    const HipAngles h = hip_angles(q, s);
    EXPECT_NEAR(h.flexion_deg, 30.0, kTol);
    EXPECT_NEAR(h.adduction_deg, 0.0, kTol);
    EXPECT_NEAR(h.internal_rotation_deg, 0.0, kTol);
  }
}

TEST(IsbAngles, HipAdductionAndInternalRotationSigns) {
  for (Side s : {Side::Left, Side::Right}) {
    // Adduction: distal end towards the midline (right leg: +y).
    const Eigen::Quaterniond add = about(15 * medial(s), X);
    EXPECT_GT((add * -Z).y() * medial(s), 0.0);
    EXPECT_NEAR(hip_angles(add, s).adduction_deg, 15.0, kTol);
    EXPECT_NEAR(hip_angles(add, s).flexion_deg, 0.0, kTol);
    // Internal rotation: the anterior face turns medially (right leg: x towards +y).
    const Eigen::Quaterniond in = about(20 * medial(s), Z);
    EXPECT_GT((in * X).y() * medial(s), 0.0);
    EXPECT_NEAR(hip_angles(in, s).internal_rotation_deg, 20.0, kTol);
    EXPECT_NEAR(knee_angles(in, s).internal_rotation_deg, 20.0, kTol);
    EXPECT_NEAR(knee_angles(add, s).varus_deg, 15.0, kTol);
  }
}

TEST(IsbAngles, ArmAbducted90InTheFrontalPlane) {
  for (Side s : {Side::Left, Side::Right}) {
    const Eigen::Quaterniond q = about(-90 * medial(s), X);  // distal end laterally
    EXPECT_NEAR((q * -Z).y(), -medial(s), 1e-12);
    const ShoulderAngles a = shoulder_angles(q, s);
    EXPECT_NEAR(a.elevation_deg, 90.0, kTol);
    EXPECT_NEAR(a.plane_of_elevation_deg, 0.0, kTol);
    EXPECT_NEAR(a.internal_rotation_deg, 0.0, kTol);
    EXPECT_FALSE(a.gimbal_lock);
  }
}

TEST(IsbAngles, ArmForwardFlexion90) {
  const Eigen::Quaterniond q = about(-90, Y);  // distal end forwards
  ASSERT_TRUE((q * -Z).isApprox(X, 1e-12));
  for (Side s : {Side::Left, Side::Right}) {
    const ShoulderAngles a = shoulder_angles(q, s);
    EXPECT_NEAR(a.elevation_deg, 90.0, kTol);
    EXPECT_NEAR(a.plane_of_elevation_deg, 90.0, kTol);
    // A pure rotation about the lateral axis is, in Y-X-Y, Ry(90°) Rx(−90°) Ry(−90°): the
    // sequence reports 90° of external rotation for it (the known Y-X-Y/Codman effect).
    EXPECT_NEAR(a.internal_rotation_deg, -90.0, kTol);
  }
}

TEST(IsbAngles, ShoulderInternalRotationWhileAbducted) {
  for (Side s : {Side::Left, Side::Right}) {
    // Abduct 90°, then turn the humerus about its own long axis (z) so that its anterior face
    // moves medially (as it would in the N-pose: +z for the right arm).
    const Eigen::Quaterniond q = about(-90 * medial(s), X) * about(30 * medial(s), Z);
    const ShoulderAngles a = shoulder_angles(q, s);
    EXPECT_NEAR(a.elevation_deg, 90.0, kTol);
    EXPECT_NEAR(a.plane_of_elevation_deg, 0.0, kTol);
    EXPECT_NEAR(a.internal_rotation_deg, 30.0, kTol);
  }
}

TEST(IsbAngles, ShoulderGimbalLockAtZeroElevation) {
  // Pure humeral axial rotation with the arm at the side: the plane of elevation is undefined.
  const ShoulderAngles a = shoulder_angles(about(40, Z), Side::Right);
  EXPECT_TRUE(a.gimbal_lock);
  EXPECT_EQ(a.plane_of_elevation_deg, 0.0);
  EXPECT_NEAR(a.elevation_deg, 0.0, kTol);
  EXPECT_NEAR(a.internal_rotation_deg, 40.0, kTol);
  // Arm straight up (180° abduction) with 25° internal rotation: also singular; the
  // convention must still reproduce the rotation.
  const Eigen::Quaterniond up = about(-180, X) * about(25, Z);
  const ShoulderAngles b = shoulder_angles(up, Side::Right);
  EXPECT_TRUE(b.gimbal_lock);
  EXPECT_NEAR(b.elevation_deg, 180.0, 1e-7);
  EXPECT_EQ(b.plane_of_elevation_deg, 0.0);
  EXPECT_LT(isb_rotation(b, Side::Right).angularDistance(up), 1e-7);
  // Just outside the margin the decomposition is exact again.
  const Eigen::Quaterniond small = about(-2.0, X);
  const ShoulderAngles c = shoulder_angles(small, Side::Right);
  EXPECT_FALSE(c.gimbal_lock);
  EXPECT_NEAR(c.elevation_deg, 2.0, kTol);
  EXPECT_NEAR(c.plane_of_elevation_deg, 0.0, 1e-6);
}

TEST(IsbAngles, ElbowFlexionAndPronation) {
  const Eigen::Quaterniond flex = about(-90, Y);  // forearm's distal end forwards
  for (Side s : {Side::Left, Side::Right}) {
    const ElbowAngles e = elbow_angles(flex, s);
    EXPECT_NEAR(e.flexion_deg, 90.0, kTol);
    EXPECT_NEAR(e.varus_deg, 0.0, kTol);
    EXPECT_NEAR(e.pronation_deg, 0.0, kTol);
    // From palms forward, pronation turns the palm (anterior face) medially.
    EXPECT_NEAR(elbow_angles(about(70 * medial(s), Z), s).pronation_deg, 70.0, kTol);
    EXPECT_NEAR(elbow_angles(about(10 * medial(s), X), s).varus_deg, 10.0, kTol);
  }
}

TEST(IsbAngles, WristFlexionAndUlnarDeviation) {
  for (Side s : {Side::Left, Side::Right}) {
    // Palms forward: palmar flexion moves the fingers forwards; ulnar deviation medially.
    EXPECT_NEAR(wrist_angles(about(-40, Y), s).flexion_deg, 40.0, kTol);
    EXPECT_NEAR(wrist_angles(about(20 * medial(s), X), s).ulnar_deviation_deg, 20.0, kTol);
    EXPECT_NEAR(wrist_angles(about(20 * medial(s), X), s).flexion_deg, 0.0, kTol);
  }
}

TEST(IsbAngles, AnkleDorsiflexion10AndInversion) {
  const Eigen::Quaterniond dorsi = about(-10, Y);  // toes (x) up
  ASSERT_GT((dorsi * X).z(), 0.0);
  for (Side s : {Side::Left, Side::Right}) {
    const AnkleAngles a = ankle_angles(dorsi, s);
    EXPECT_NEAR(a.dorsiflexion_deg, 10.0, kTol);
    EXPECT_NEAR(a.inversion_deg, 0.0, kTol);
    EXPECT_NEAR(a.internal_rotation_deg, 0.0, kTol);
    // Inversion: the sole (−z) turns to face medially.
    const Eigen::Quaterniond inv = about(12 * medial(s), X);
    EXPECT_GT((inv * -Z).y() * medial(s), 0.0);
    EXPECT_NEAR(ankle_angles(inv, s).inversion_deg, 12.0, kTol);
  }
}

TEST(IsbAngles, TrunkFlexionLateralBendingAxialRotation) {
  EXPECT_NEAR(spine_angles(about(30, Y)).flexion_deg, 30.0, kTol);  // thorax's up axis tilts forwards
  ASSERT_GT((about(30, Y) * Z).x(), 0.0);
  EXPECT_NEAR(spine_angles(about(20, X)).lateral_bending_deg, 20.0, kTol);  // top towards the right (−y)
  ASSERT_LT((about(20, X) * Z).y(), 0.0);
  EXPECT_NEAR(spine_angles(about(25, Z)).axial_rotation_deg, 25.0, kTol);  // front turns to the left
  EXPECT_NEAR(spine_angles(about(25, Z)).flexion_deg, 0.0, kTol);
}

TEST(IsbAngles, MirroredPosesGiveIdenticalAngles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Eigen::Quaterniond m = mirrored(q);
    auto same = [](const IsbJointView& a, const IsbJointView& b) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.deg[k], b.deg[k], 1e-8);
      EXPECT_EQ(a.gimbal_lock, b.gimbal_lock);
    };
    JointRotations r;
    r.fill(Eigen::Quaterniond::Identity());
    for (auto [left, right] : {std::pair{JointId::LeftShoulder, JointId::RightShoulder},
                               std::pair{JointId::LeftElbow, JointId::RightElbow},
                               std::pair{JointId::LeftWrist, JointId::RightWrist},
                               std::pair{JointId::LeftHip, JointId::RightHip},
                               std::pair{JointId::LeftKnee, JointId::RightKnee},
                               std::pair{JointId::LeftAnkle, JointId::RightAnkle}}) {
      r[index(right)] = q;
      r[index(left)] = m;
    }
    const IsbAngles a = isb_angles(r);
    for (auto [left, right] : {std::pair{JointId::LeftShoulder, JointId::RightShoulder},
                               std::pair{JointId::LeftElbow, JointId::RightElbow},
                               std::pair{JointId::LeftWrist, JointId::RightWrist},
                               std::pair{JointId::LeftHip, JointId::RightHip},
                               std::pair{JointId::LeftKnee, JointId::RightKnee},
                               std::pair{JointId::LeftAnkle, JointId::RightAnkle}})
      same(isb_joint(a, left), isb_joint(a, right));
    const InterSegmentAngles s = inter_segment_angles(r);
    EXPECT_NEAR(s.left_knee_deg, s.right_knee_deg, 1e-9);
    EXPECT_NEAR(s.left_shoulder_deg, s.right_shoulder_deg, 1e-9);
  }
}

TEST(IsbAngles, RoundTripAnglesToRotationToAngles) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> any(-179.0, 179.0), mid(-85.0, 85.0), elev(3.0, 177.0);
  for (int i = 0; i < 500; ++i) {
    IsbAngles in;
    auto zxy = [&](auto& t) {
      auto& [first, second, third, lock] = t;  // the three angles in sequence order
      first = any(rng);
      second = mid(rng);
      third = any(rng);
      lock = false;
    };
    zxy(in.waist); zxy(in.neck);
    zxy(in.left_elbow); zxy(in.right_elbow); zxy(in.left_wrist); zxy(in.right_wrist);
    zxy(in.left_hip); zxy(in.right_hip); zxy(in.left_knee); zxy(in.right_knee);
    zxy(in.left_ankle); zxy(in.right_ankle);
    for (ShoulderAngles* s : {&in.left_shoulder, &in.right_shoulder}) {
      s->plane_of_elevation_deg = any(rng);
      s->elevation_deg = elev(rng);
      s->internal_rotation_deg = any(rng);
    }
    const IsbAngles out = isb_angles(isb_pose(in));
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const IsbJointView a = isb_joint(in, static_cast<JointId>(j)), b = isb_joint(out, static_cast<JointId>(j));
      EXPECT_FALSE(b.gimbal_lock);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.deg[k], b.deg[k], 1e-7) << name(static_cast<JointId>(j)) << k;
    }
  }
}

TEST(IsbAngles, RoundTripRotationToAnglesToRotation) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    for (Side s : {Side::Left, Side::Right}) {
      const ShoulderAngles sh = shoulder_angles(q, s);
      if (!sh.gimbal_lock) { EXPECT_LT(isb_rotation(sh, s).angularDistance(q), 1e-9); }
      const HipAngles h = hip_angles(q, s);
      if (!h.gimbal_lock) { EXPECT_LT(isb_rotation(h, s).angularDistance(q), 1e-9); }
      const KneeAngles k = knee_angles(q, s);
      if (!k.gimbal_lock) { EXPECT_LT(isb_rotation(k, s).angularDistance(q), 1e-9); }
      const AnkleAngles a = ankle_angles(q, s);
      if (!a.gimbal_lock) { EXPECT_LT(isb_rotation(a, s).angularDistance(q), 1e-9); }
      const ElbowAngles e = elbow_angles(q, s);
      if (!e.gimbal_lock) { EXPECT_LT(isb_rotation(e, s).angularDistance(q), 1e-9); }
      const WristAngles w = wrist_angles(q, s);
      if (!w.gimbal_lock) { EXPECT_LT(isb_rotation(w, s).angularDistance(q), 1e-9); }
      checked += !sh.gimbal_lock;
    }
    const SpineAngles sp = spine_angles(q);
    if (!sp.gimbal_lock) { EXPECT_LT(isb_rotation(sp).angularDistance(q), 1e-9); }
  }
  EXPECT_GT(checked, 1900);
}

TEST(IsbAngles, NonUnitInputIsNormalised) {
  const Eigen::Quaterniond q = about(37, Eigen::Vector3d(0.2, 1.0, -0.3));
  Eigen::Quaterniond q2 = q;
  q2.coeffs() *= 2.5;
  const HipAngles a = hip_angles(q, Side::Left), b = hip_angles(q2, Side::Left);
  EXPECT_NEAR(a.flexion_deg, b.flexion_deg, 1e-12);
  EXPECT_NEAR(a.adduction_deg, b.adduction_deg, 1e-12);
  EXPECT_NEAR(a.internal_rotation_deg, b.internal_rotation_deg, 1e-12);
}

TEST(InterSegmentAngles, PureHingeEqualsIsbFlexion) {
  for (double t = 0.0; t <= 150.0; t += 7.5) {
    for (Side s : {Side::Left, Side::Right}) {
      EXPECT_NEAR(long_axis_angle_deg(about(t, Y)), knee_angles(about(t, Y), s).flexion_deg, 1e-9);
      EXPECT_NEAR(long_axis_angle_deg(about(-t, Y)), elbow_angles(about(-t, Y), s).flexion_deg, 1e-9);
    }
  }
}

TEST(InterSegmentAngles, TrunkUpperArmAngleIsTheHumerothoracicElevation) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    JointRotations r;
    r.fill(Eigen::Quaterniond::Identity());
    r[index(JointId::LeftShoulder)] = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    r[index(JointId::RightShoulder)] = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const InterSegmentAngles s = inter_segment_angles(r);
    const IsbAngles a = isb_angles(r);
    EXPECT_NEAR(s.left_shoulder_deg, a.left_shoulder.elevation_deg, 1e-7);
    EXPECT_NEAR(s.right_shoulder_deg, a.right_shoulder.elevation_deg, 1e-7);
  }
}

TEST(InterSegmentAngles, NPoseZeroAndIndependentGeometry) {
  JointRotations r;
  r.fill(Eigen::Quaterniond::Identity());
  const InterSegmentAngles z = inter_segment_angles(r);
  EXPECT_EQ(z.left_elbow_deg, 0.0);
  EXPECT_EQ(z.right_knee_deg, 0.0);
  // Elbow flexed 60° about an oblique axis perpendicular to the long axis: still 60°.
  r[index(JointId::RightElbow)] = about(60, Eigen::Vector3d(1, 1, 0));
  r[index(JointId::LeftKnee)] = about(179.9, Y);
  const InterSegmentAngles s = inter_segment_angles(r);
  EXPECT_NEAR(s.right_elbow_deg, 60.0, 1e-9);
  EXPECT_NEAR(s.left_knee_deg, 179.9, 1e-9);
  EXPECT_NEAR(*inter_segment_angle(s, JointId::RightElbow), 60.0, 1e-9);
  EXPECT_EQ(inter_segment_angle(s, JointId::Neck), nullptr);
  // Rotation about the long axis alone changes nothing.
  r[index(JointId::RightElbow)] = about(80, Z);
  EXPECT_NEAR(inter_segment_angles(r).right_elbow_deg, 0.0, 1e-9);
}
