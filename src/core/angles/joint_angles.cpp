// ISB joint angles (Wu et al. 2002, 2005; Grood & Suntay 1983). Sign table: docs/joint-angles.md.
#include "twistmocap/core/angles/joint_angles.hpp"

#include <cmath>
#include <numbers>

#include "twistmocap/core/angles/cardan.hpp"
#include "twistmocap/core/angles/fast_atan2.hpp"
#include "twistmocap/core/angles/isb.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {
namespace {

/// (−π, π] for a ∈ (−2π, 2π].
double wrap(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (a > std::numbers::pi) a -= kTwoPi;
  if (a <= -std::numbers::pi) a += kTwoPi;
  return a;
}

/// isb_relative_rotation() (isb.hpp) without the matrix products: conjugation by ours_R_isb
/// and the sagittal mirror only permute and negate entries: R_isb(i, j) = t_i t_j R(π_i, π_j),
/// π = (x, z, y); t = (1, 1, −1) without mirroring and (1, 1, 1) with it (the mirror's −y cancels
/// the ISB Z = −y). The round-trip tests check it against the definition (isb_rotation uses it).
Eigen::Matrix3d isb_matrix(const Eigen::Matrix3d& R, Side side) {
  const double t = side == Side::Left ? 1.0 : -1.0;
  Eigen::Matrix3d out;
  out << R(0, 0), R(0, 2), t * R(0, 1),  //
      R(2, 0), R(2, 2), t * R(2, 1),     //
      t * R(1, 0), t * R(1, 2), R(1, 1);
  return out;
}

/// The rotation matrix of q/|q|.
Eigen::Matrix3d unit_rotation_matrix(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(q.coeffs() * (1.0 / q.norm())).toRotationMatrix();
}

/// A Z-X-Y joint: clinical angle k = sign[k] · Cardan angle k (right-hand rule about the ISB
/// axes of the right side; sign −1 where ISB's positive direction is the opposite one).
struct ZxySigns {
  double first, second, third;
};
constexpr ZxySigns kSpine{-1.0, 1.0, 1.0};  // +Z tilts the thorax backwards: extension
constexpr ZxySigns kKnee{-1.0, 1.0, 1.0};   // +Z moves the shank forwards: extension
constexpr ZxySigns kDirect{1.0, 1.0, 1.0};  // hip, ankle, elbow, wrist

struct Triple {
  double a, b, c;  // clinical angles [deg], sequence order
  bool lock;
};

Triple zxy_triple(const CardanAngles& g, const ZxySigns& s) {
  return {s.first * g.first * kDegPerRad, s.second * g.second * kDegPerRad, s.third * g.third * kDegPerRad, g.gimbal_lock};
}

Triple zxy_angles(const Eigen::Quaterniond& q, Side side, const ZxySigns& s, const IsbParams& p) {
  const Eigen::Matrix3d R = isb_matrix(unit_rotation_matrix(q), side);
  return zxy_triple(
      decompose(CardanSequence::ZXY, R, p.gimbal_lock_margin_deg * kRadPerDeg, LockConvention::ThirdZero), s);
}

// Humerothoracic Y-X-Y (Wu 2005): R = Ry(plane) · Rx(−elevation) · Ry(axial). ISB's elevation
// is a negative rotation about X (right-hand rule, right side), so we take the b ≤ 0 branch of
// the Euler decomposition: (a, b, c) ≡ (a + π, −b, c + π).
ShoulderAngles shoulder_from_cardan(const CardanAngles& g) {
  ShoulderAngles out;
  out.elevation_deg = g.second * kDegPerRad;
  out.gimbal_lock = g.gimbal_lock;
  if (g.gimbal_lock) {
    // Plane of elevation undefined: 0 by convention; the whole turn about the long axis is
    // axial rotation. Both branches agree on it: R ≈ Ry(plane ± axial) Rx(0 | ∓180°).
    out.plane_of_elevation_deg = 0.0;
    out.internal_rotation_deg = g.third * kDegPerRad;
  } else {
    out.plane_of_elevation_deg = wrap(g.first + std::numbers::pi) * kDegPerRad;
    out.internal_rotation_deg = wrap(g.third + std::numbers::pi) * kDegPerRad;
  }
  return out;
}

Eigen::Quaterniond zxy_rotation(double a_deg, double b_deg, double c_deg, Side side, const ZxySigns& s) {
  const CardanAngles g{s.first * a_deg * kRadPerDeg, s.second * b_deg * kRadPerDeg, s.third * c_deg * kRadPerDeg, false};
  return Eigen::Quaterniond(ours_relative_rotation(compose(CardanSequence::ZXY, g), side)).normalized();
}

template <class T>
T to(const Triple& t);
template <>
SpineAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }
template <>
ElbowAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }
template <>
WristAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }
template <>
HipAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }
template <>
KneeAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }
template <>
AnkleAngles to(const Triple& t) { return {t.a, t.b, t.c, t.lock}; }

}  // namespace

SpineAngles spine_angles(const Eigen::Quaterniond& q, const IsbParams& p) {
  return to<SpineAngles>(zxy_angles(q, Side::None, kSpine, p));
}
ElbowAngles elbow_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  return to<ElbowAngles>(zxy_angles(q, side, kDirect, p));
}
WristAngles wrist_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  return to<WristAngles>(zxy_angles(q, side, kDirect, p));
}
HipAngles hip_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  return to<HipAngles>(zxy_angles(q, side, kDirect, p));
}
KneeAngles knee_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  return to<KneeAngles>(zxy_angles(q, side, kKnee, p));
}
AnkleAngles ankle_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  return to<AnkleAngles>(zxy_angles(q, side, kDirect, p));
}

ShoulderAngles shoulder_angles(const Eigen::Quaterniond& q, Side side, const IsbParams& p) {
  const Eigen::Matrix3d R = isb_matrix(unit_rotation_matrix(q), side);
  return shoulder_from_cardan(
      decompose(CardanSequence::YXY, R, p.gimbal_lock_margin_deg * kRadPerDeg, LockConvention::FirstZero));
}

Eigen::Quaterniond isb_rotation(const ShoulderAngles& a, Side side) {
  const CardanAngles g{a.plane_of_elevation_deg * kRadPerDeg, -a.elevation_deg * kRadPerDeg, a.internal_rotation_deg * kRadPerDeg,
                       false};
  const Eigen::Matrix3d R = compose(CardanSequence::YXY, g);
  return Eigen::Quaterniond(ours_relative_rotation(R, side)).normalized();
}
Eigen::Quaterniond isb_rotation(const SpineAngles& a) {
  return zxy_rotation(a.flexion_deg, a.lateral_bending_deg, a.axial_rotation_deg, Side::None, kSpine);
}
Eigen::Quaterniond isb_rotation(const ElbowAngles& a, Side side) {
  return zxy_rotation(a.flexion_deg, a.varus_deg, a.pronation_deg, side, kDirect);
}
Eigen::Quaterniond isb_rotation(const WristAngles& a, Side side) {
  return zxy_rotation(a.flexion_deg, a.ulnar_deviation_deg, a.pronation_deg, side, kDirect);
}
Eigen::Quaterniond isb_rotation(const HipAngles& a, Side side) {
  return zxy_rotation(a.flexion_deg, a.adduction_deg, a.internal_rotation_deg, side, kDirect);
}
Eigen::Quaterniond isb_rotation(const KneeAngles& a, Side side) {
  return zxy_rotation(a.flexion_deg, a.varus_deg, a.internal_rotation_deg, side, kKnee);
}
Eigen::Quaterniond isb_rotation(const AnkleAngles& a, Side side) {
  return zxy_rotation(a.dorsiflexion_deg, a.inversion_deg, a.internal_rotation_deg, side, kDirect);
}

namespace {

// One frame's angles with every atan2 in one fast_atan2_batch: joint j's b, a, c (cardan.hpp
// order) in slots 3j … 3j+2, then the elbows' and knees' long-axis angles. The shoulders'
// inter-segment angle is their ISB elevation: the same atan2 of the same numbers (|R z × z|, R z · z
// in ISB axes: the Y axis is our z), so it is not computed twice.
constexpr std::size_t kLongAxisSlot = 3 * kJointCount;
constexpr std::array<JointId, 4> kLongAxisJoints = {JointId::LeftElbow, JointId::RightElbow, JointId::LeftKnee,
                                                    JointId::RightKnee};
constexpr std::size_t kSlots = kLongAxisSlot + kLongAxisJoints.size();

CardanSequence sequence(JointId j) {
  return j == JointId::LeftShoulder || j == JointId::RightShoulder ? CardanSequence::YXY : CardanSequence::ZXY;
}

void isb_batch(const JointRotationMatrices& rot, const IsbParams& p, IsbAngles& a, InterSegmentAngles* inter) {
  std::array<Eigen::Matrix3d, kJointCount> R;
  std::array<double, kJointCount> numeric;
  std::array<double, kSlots> y, x, v;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    R[j] = isb_matrix(rot[j], side(child(jid)));
    numeric[j] = cardan_atan2_arguments(sequence(jid), R[j], std::span<double, 3>(&y[3 * j], 3),
                                        std::span<double, 3>(&x[3 * j], 3));
  }
  std::size_t n = 3 * kJointCount;
  if (inter) {
    // long_axis_angle_deg(): atan2(|z × R z|, z · R z), R z = the third column.
    for (const JointId j : kLongAxisJoints) {
      const Eigen::Matrix3d& m = rot[index(j)];
      y[n] = std::sqrt(m(0, 2) * m(0, 2) + m(1, 2) * m(1, 2));
      x[n] = m(2, 2);
      ++n;
    }
  }
  fast_atan2_batch(std::span(y.data(), n), std::span(x.data(), n), std::span(v.data(), n));

  const double margin = p.gimbal_lock_margin_deg * kRadPerDeg;
  auto cardan = [&](JointId j, LockConvention c) {
    const std::size_t i = index(j);
    return cardan_angles(sequence(j), R[i], numeric[i], std::span<const double, 3>(&v[3 * i], 3), margin, c);
  };
  auto zxy = [&](JointId j, const ZxySigns& s) { return zxy_triple(cardan(j, LockConvention::ThirdZero), s); };
  using J = JointId;
  a.waist = to<SpineAngles>(zxy(J::Waist, kSpine));
  a.neck = to<SpineAngles>(zxy(J::Neck, kSpine));
  a.left_shoulder = shoulder_from_cardan(cardan(J::LeftShoulder, LockConvention::FirstZero));
  a.right_shoulder = shoulder_from_cardan(cardan(J::RightShoulder, LockConvention::FirstZero));
  a.left_elbow = to<ElbowAngles>(zxy(J::LeftElbow, kDirect));
  a.right_elbow = to<ElbowAngles>(zxy(J::RightElbow, kDirect));
  a.left_wrist = to<WristAngles>(zxy(J::LeftWrist, kDirect));
  a.right_wrist = to<WristAngles>(zxy(J::RightWrist, kDirect));
  a.left_hip = to<HipAngles>(zxy(J::LeftHip, kDirect));
  a.right_hip = to<HipAngles>(zxy(J::RightHip, kDirect));
  a.left_knee = to<KneeAngles>(zxy(J::LeftKnee, kKnee));
  a.right_knee = to<KneeAngles>(zxy(J::RightKnee, kKnee));
  a.left_ankle = to<AnkleAngles>(zxy(J::LeftAnkle, kDirect));
  a.right_ankle = to<AnkleAngles>(zxy(J::RightAnkle, kDirect));
  if (inter) {
    inter->left_shoulder_deg = a.left_shoulder.elevation_deg;
    inter->right_shoulder_deg = a.right_shoulder.elevation_deg;
    inter->left_elbow_deg = v[kLongAxisSlot + 0] * kDegPerRad;
    inter->right_elbow_deg = v[kLongAxisSlot + 1] * kDegPerRad;
    inter->left_knee_deg = v[kLongAxisSlot + 2] * kDegPerRad;
    inter->right_knee_deg = v[kLongAxisSlot + 3] * kDegPerRad;
  }
}

}  // namespace

IsbAngles isb_angles(const JointRotations& r, const IsbParams& p) {
  JointRotationMatrices m;
  for (std::size_t j = 0; j < kJointCount; ++j) m[j] = unit_rotation_matrix(r[j]);
  IsbAngles a;
  isb_batch(m, p, a, nullptr);
  return a;
}

void frame_angles(const JointRotationMatrices& parent_R_child, const IsbParams& p, IsbAngles& isb,
                  InterSegmentAngles& inter_segment) {
  isb_batch(parent_R_child, p, isb, &inter_segment);
}

JointRotations isb_pose(const IsbAngles& a) {
  using J = JointId;
  constexpr Side L = Side::Left, R = Side::Right;
  JointRotations r;
  r[index(J::Waist)] = isb_rotation(a.waist);
  r[index(J::Neck)] = isb_rotation(a.neck);
  r[index(J::LeftShoulder)] = isb_rotation(a.left_shoulder, L);
  r[index(J::RightShoulder)] = isb_rotation(a.right_shoulder, R);
  r[index(J::LeftElbow)] = isb_rotation(a.left_elbow, L);
  r[index(J::RightElbow)] = isb_rotation(a.right_elbow, R);
  r[index(J::LeftWrist)] = isb_rotation(a.left_wrist, L);
  r[index(J::RightWrist)] = isb_rotation(a.right_wrist, R);
  r[index(J::LeftHip)] = isb_rotation(a.left_hip, L);
  r[index(J::RightHip)] = isb_rotation(a.right_hip, R);
  r[index(J::LeftKnee)] = isb_rotation(a.left_knee, L);
  r[index(J::RightKnee)] = isb_rotation(a.right_knee, R);
  r[index(J::LeftAnkle)] = isb_rotation(a.left_ankle, L);
  r[index(J::RightAnkle)] = isb_rotation(a.right_ankle, R);
  return r;
}

namespace {
template <class T>
IsbJointView view(const T& t, double T::*m0, double T::*m1, double T::*m2, std::string_view n0,
                  std::string_view n1, std::string_view n2) {
  return {{t.*m0, t.*m1, t.*m2}, {n0, n1, n2}, t.gimbal_lock};
}
IsbJointView view(const SpineAngles& t) {
  return view(t, &SpineAngles::flexion_deg, &SpineAngles::lateral_bending_deg, &SpineAngles::axial_rotation_deg,
              "flexion", "lateral_bending", "axial_rotation");
}
IsbJointView view(const ShoulderAngles& t) {
  return view(t, &ShoulderAngles::plane_of_elevation_deg, &ShoulderAngles::elevation_deg,
              &ShoulderAngles::internal_rotation_deg, "plane_of_elevation", "elevation", "internal_rotation");
}
IsbJointView view(const ElbowAngles& t) {
  return view(t, &ElbowAngles::flexion_deg, &ElbowAngles::varus_deg, &ElbowAngles::pronation_deg, "flexion",
              "varus", "pronation");
}
IsbJointView view(const WristAngles& t) {
  return view(t, &WristAngles::flexion_deg, &WristAngles::ulnar_deviation_deg, &WristAngles::pronation_deg,
              "flexion", "ulnar_deviation", "pronation");
}
IsbJointView view(const HipAngles& t) {
  return view(t, &HipAngles::flexion_deg, &HipAngles::adduction_deg, &HipAngles::internal_rotation_deg,
              "flexion", "adduction", "internal_rotation");
}
IsbJointView view(const KneeAngles& t) {
  return view(t, &KneeAngles::flexion_deg, &KneeAngles::varus_deg, &KneeAngles::internal_rotation_deg,
              "flexion", "varus", "internal_rotation");
}
IsbJointView view(const AnkleAngles& t) {
  return view(t, &AnkleAngles::dorsiflexion_deg, &AnkleAngles::inversion_deg, &AnkleAngles::internal_rotation_deg,
              "dorsiflexion", "inversion", "internal_rotation");
}
}  // namespace

IsbJointView isb_joint(const IsbAngles& a, JointId j) {
  switch (j) {
    case JointId::Waist: return view(a.waist);
    case JointId::Neck: return view(a.neck);
    case JointId::LeftShoulder: return view(a.left_shoulder);
    case JointId::RightShoulder: return view(a.right_shoulder);
    case JointId::LeftElbow: return view(a.left_elbow);
    case JointId::RightElbow: return view(a.right_elbow);
    case JointId::LeftWrist: return view(a.left_wrist);
    case JointId::RightWrist: return view(a.right_wrist);
    case JointId::LeftHip: return view(a.left_hip);
    case JointId::RightHip: return view(a.right_hip);
    case JointId::LeftKnee: return view(a.left_knee);
    case JointId::RightKnee: return view(a.right_knee);
    case JointId::LeftAnkle: return view(a.left_ankle);
    case JointId::RightAnkle: return view(a.right_ankle);
  }
  return {};
}

}  // namespace twistmocap
