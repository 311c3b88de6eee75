#include "twistmocap/core/kinematics/anthropometry.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace twistmocap {

namespace {

using S = SegmentId;
using J = JointId;

constexpr double kAxisTolerance = 1e-6;    // |‖axis‖ − 1| allowed (config files carry ~7 digits)
constexpr double kLengthTolerance = 1e-6;  // |‖tip‖ − length| allowed [m]

/// Toe tip relative to the ankle in units of H: forward 0.75 foot lengths, down to the floor.
Eigen::Vector3d foot_tip_ratio() {
  return {kAnkleToToeFraction * winter2009::kFootLength, 0.0, -winter2009::kAnkleHeight};
}

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

std::array<double, kSegmentCount> default_length_ratios() {
  using namespace winter2009;
  std::array<double, kSegmentCount> r{};
  r[index(S::Pelvis)] = deleva1996::kLowerTrunk;
  // Neck joint at shoulder height on the midline: waist → neck is what is left of hip → shoulder.
  r[index(S::Torso)] = kShoulderHeight - kHipHeight - deleva1996::kLowerTrunk;
  r[index(S::Head)] = 1.0 - kShoulderHeight;  // neck (shoulder level) → vertex
  for (S s : {S::LeftUpperArm, S::RightUpperArm}) r[index(s)] = kUpperArm;
  for (S s : {S::LeftForearm, S::RightForearm}) r[index(s)] = kForearm;
  for (S s : {S::LeftHand, S::RightHand}) r[index(s)] = kHand;
  for (S s : {S::LeftThigh, S::RightThigh}) r[index(s)] = kThigh;
  for (S s : {S::LeftShank, S::RightShank}) r[index(s)] = kShank;
  for (S s : {S::LeftFoot, S::RightFoot}) r[index(s)] = foot_tip_ratio().norm();
  return r;
}

std::vector<Dof> default_dofs(JointId j) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  // Right side: ISB right-hand rule about ISB X (anterior = our x), Y (up = our z), Z (right = our −y).
  // Left side: mirror in the sagittal plane; a rotation axis (pseudovector) a maps to (−a_x, a_y, −a_z).
  // Flexion and knee/ankle axes lie along y and are the same on both sides.
  const bool left = side(child(j)) == Side::Left;
  const double m = left ? -1.0 : 1.0;
  switch (j) {
    case J::Waist:
    case J::Neck:
      return {{"flexion", y}, {"lateral_bending_right", x}, {"axial_rotation_left", z}};
    case J::LeftShoulder:
    case J::RightShoulder:
    case J::LeftHip:
    case J::RightHip:
      // Paper §II order: flexion–extension, internal–external, abduction–adduction.
      return {{"flexion", -y}, {"internal_rotation", m * z}, {"adduction", m * x}};
    case J::LeftElbow:
    case J::RightElbow:
      return {{"flexion", -y}, {"pronation", m * z}};
    case J::LeftWrist:
    case J::RightWrist:
      return {{"flexion", -y}, {"ulnar_deviation", m * x}};
    case J::LeftKnee:
    case J::RightKnee:
      return {{"flexion", y}};  // the shank swings backwards
    case J::LeftAnkle:
    case J::RightAnkle:
      return {{"dorsiflexion", -y}};  // toes up
  }
  return {};
}

BodyModel make_body_model(double height_m, const SegmentLengths& measured, std::string subject) {
  if (!std::isfinite(height_m) || height_m <= 0.0)
    throw std::invalid_argument("body height must be finite and > 0 m (got " + num(height_m) + ")");
  const auto ratios = default_length_ratios();
  std::array<double, kSegmentCount> L{};
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& m = measured.length_m[s];
    if (m && (!std::isfinite(*m) || *m <= 0.0))
      throw std::invalid_argument("measured length of segment '" + std::string(kSegmentNames[s]) +
                                  "' must be finite and > 0 m (got " + num(*m) + ")");
    L[s] = m ? *m : ratios[s] * height_m;
  }
  auto width = [&](const std::optional<double>& m, double ratio, const char* what) {
    if (m && (!std::isfinite(*m) || *m <= 0.0))
      throw std::invalid_argument(std::string("measured ") + what + " must be finite and > 0 m (got " + num(*m) + ")");
    return m ? *m : ratio * height_m;
  };
  const double shoulder_w = width(measured.shoulder_width_m, winter2009::kShoulderWidth, "shoulder width");
  const double hip_w = width(measured.hip_width_m, winter2009::kHipWidth, "hip width");

  BodyModel b;
  b.subject = std::move(subject);
  b.height_m = height_m;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), left = Eigen::Vector3d::UnitY();
  auto len = [&](S s) { return L[index(s)]; };

  // Segment tips relative to their proximal joint (pelvis: the root). Distal joints below are
  // the proximal joint plus the segment's tip, so centres and tips agree by construction.
  auto& seg = b.segments;
  seg[index(S::Pelvis)].tip = len(S::Pelvis) * up;
  seg[index(S::Torso)].tip = len(S::Torso) * up;
  seg[index(S::Head)].tip = len(S::Head) * up;
  for (S s : {S::LeftUpperArm, S::LeftForearm, S::LeftHand, S::RightUpperArm, S::RightForearm, S::RightHand,
              S::LeftThigh, S::LeftShank, S::RightThigh, S::RightShank})
    seg[index(s)].tip = -len(s) * up;
  for (S s : {S::LeftFoot, S::RightFoot}) seg[index(s)].tip = len(s) * foot_tip_ratio().normalized();
  for (std::size_t s = 0; s < kSegmentCount; ++s) seg[s].length_m = L[s];

  auto& jt = b.joints;
  auto centre = [&](J j) -> Eigen::Vector3d& { return jt[index(j)].centre; };
  auto tip = [&](S s) { return seg[index(s)].tip; };
  centre(J::Waist) = tip(S::Pelvis);
  centre(J::Neck) = centre(J::Waist) + tip(S::Torso);
  centre(J::LeftShoulder) = centre(J::Neck) + 0.5 * shoulder_w * left;
  centre(J::RightShoulder) = centre(J::Neck) - 0.5 * shoulder_w * left;
  centre(J::LeftElbow) = centre(J::LeftShoulder) + tip(S::LeftUpperArm);
  centre(J::RightElbow) = centre(J::RightShoulder) + tip(S::RightUpperArm);
  centre(J::LeftWrist) = centre(J::LeftElbow) + tip(S::LeftForearm);
  centre(J::RightWrist) = centre(J::RightElbow) + tip(S::RightForearm);
  centre(J::LeftHip) = 0.5 * hip_w * left;
  centre(J::RightHip) = -0.5 * hip_w * left;
  centre(J::LeftKnee) = centre(J::LeftHip) + tip(S::LeftThigh);
  centre(J::RightKnee) = centre(J::RightHip) + tip(S::RightThigh);
  centre(J::LeftAnkle) = centre(J::LeftKnee) + tip(S::LeftShank);
  centre(J::RightAnkle) = centre(J::RightKnee) + tip(S::RightShank);

  std::array<SegmentId, kJointCount> parents{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    jt[j].parent = kJointParent[j];
    jt[j].dofs = default_dofs(static_cast<JointId>(j));
    parents[j] = kJointParent[j];
  }
  if (auto why = compute_order(parents, b.order)) throw std::logic_error("standard tree: " + *why);
  if (auto why = validate(b)) throw std::logic_error("make_body_model built an invalid model: " + *why);
  return b;
}

std::optional<std::string> compute_order(const std::array<SegmentId, kJointCount>& parents,
                                         std::array<JointId, kJointCount>& order) {
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto p = static_cast<std::size_t>(parents[j]);
    if (p >= kSegmentCount)
      return "joint '" + std::string(kJointNames[j]) + "' has an unknown parent segment (index " + num(double(p)) + ")";
    if (p == j + 1)
      return "joint '" + std::string(kJointNames[j]) + "' has its own child segment '" +
             std::string(kSegmentNames[p]) + "' as parent";
  }
  // Kahn's algorithm; segments are placed once the joint that moves them is ordered.
  std::array<bool, kSegmentCount> placed{};
  placed[index(SegmentId::Pelvis)] = true;
  std::array<bool, kJointCount> done{};
  for (std::size_t k = 0; k < kJointCount; ++k) {
    std::size_t next = kJointCount;
    for (std::size_t j = 0; j < kJointCount && next == kJointCount; ++j)
      if (!done[j] && placed[index(parents[j])]) next = j;
    if (next == kJointCount) {
      std::string stuck;
      for (std::size_t j = 0; j < kJointCount; ++j)
        if (!done[j]) stuck += (stuck.empty() ? "" : ", ") + std::string(kJointNames[j]);
      return "joint tree is not rooted at the pelvis (cycle among: " + stuck + ")";
    }
    done[next] = true;
    placed[next + 1] = true;
    order[k] = static_cast<JointId>(next);
  }
  return std::nullopt;
}

std::optional<std::string> validate(const BodyModel& m) {
  if (!std::isfinite(m.height_m) || m.height_m <= 0.0) return "height_m must be finite and > 0 (got " + num(m.height_m) + ")";
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& seg = m.segments[s];
    const std::string who = "segment '" + std::string(kSegmentNames[s]) + "'";
    if (!std::isfinite(seg.length_m) || seg.length_m <= 0.0)
      return who + ": length_m must be finite and > 0 (got " + num(seg.length_m) + ")";
    if (!finite(seg.tip)) return who + ": tip is not finite";
    if (std::abs(seg.tip.norm() - seg.length_m) > kLengthTolerance)
      return who + ": |tip| = " + num(seg.tip.norm()) + " m differs from length_m = " + num(seg.length_m) + " m";
  }
  std::array<SegmentId, kJointCount> parents{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto& jm = m.joints[j];
    const std::string who = "joint '" + std::string(kJointNames[j]) + "'";
    if (!finite(jm.centre)) return who + ": centre is not finite";
    if (jm.dofs.empty() || jm.dofs.size() > kMaxJointDofs)
      return who + ": needs 1 to " + num(double(kMaxJointDofs)) + " DoF (got " + num(double(jm.dofs.size())) + ")";
    for (const auto& d : jm.dofs) {
      if (!finite(d.axis)) return who + ": axis of DoF '" + d.name + "' is not finite";
      if (std::abs(d.axis.norm() - 1.0) > kAxisTolerance)
        return who + ": axis of DoF '" + d.name + "' is not a unit vector (norm " + num(d.axis.norm()) + ")";
    }
    parents[j] = jm.parent;
  }
  std::array<JointId, kJointCount> scratch{};
  if (auto why = compute_order(parents, scratch)) return why;

  std::array<int, kJointCount> position{};
  position.fill(-1);
  for (std::size_t k = 0; k < kJointCount; ++k) {
    const auto j = static_cast<std::size_t>(m.order[k]);
    if (j >= kJointCount) return "order[" + num(double(k)) + "] is not a joint";
    if (position[j] >= 0) return "order lists joint '" + std::string(kJointNames[j]) + "' twice";
    position[j] = static_cast<int>(k);
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto p = proximal_joint(parents[j]);
    if (p && position[index(*p)] > position[j])
      return "order lists joint '" + std::string(kJointNames[j]) + "' before '" + std::string(name(*p)) +
             "', which moves its parent segment";
  }
  return std::nullopt;
}

}  // namespace twistmocap
