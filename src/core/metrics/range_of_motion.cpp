// Range of motion per ISB angle and left/right asymmetry (range_of_motion.hpp).
#include "twistmocap/core/metrics/range_of_motion.hpp"

#include <algorithm>
#include <cmath>

#include "twistmocap/core/angles/joint_angles.hpp"

namespace twistmocap {

std::string_view to_string(AnglePlane p) {
  switch (p) {
    case AnglePlane::Sagittal: return "sagittal";
    case AnglePlane::Frontal: return "frontal";
    case AnglePlane::Transverse: return "transverse";
    case AnglePlane::None: break;
  }
  return "";
}

double asymmetry_pct(double range_left_deg, double range_right_deg) {
  if (std::isnan(range_left_deg) || std::isnan(range_right_deg)) return std::numeric_limits<double>::quiet_NaN();
  const double larger = std::max(range_left_deg, range_right_deg);
  if (larger <= 0.0) return 0.0;
  return 100.0 * std::abs(range_left_deg - range_right_deg) / larger;
}

JointId contralateral(JointId j) {
  using J = JointId;
  switch (j) {
    case J::LeftShoulder: return J::RightShoulder;
    case J::LeftElbow: return J::RightElbow;
    case J::LeftWrist: return J::RightWrist;
    case J::RightShoulder: return J::LeftShoulder;
    case J::RightElbow: return J::LeftElbow;
    case J::RightWrist: return J::LeftWrist;
    case J::LeftHip: return J::RightHip;
    case J::LeftKnee: return J::RightKnee;
    case J::LeftAnkle: return J::RightAnkle;
    case J::RightHip: return J::LeftHip;
    case J::RightKnee: return J::LeftKnee;
    case J::RightAnkle: return J::LeftAnkle;
    case J::Waist: case J::Neck: break;
  }
  return j;
}

RangeOfMotionAccumulator::RangeOfMotionAccumulator() { reset(); }

void RangeOfMotionAccumulator::reset() {
  rom_ = RangeOfMotion{};
  const IsbAngles zero{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const IsbJointView names = isb_joint(zero, jid);
    const bool shoulder = jid == JointId::LeftShoulder || jid == JointId::RightShoulder;
    for (int c = 0; c < 3; ++c) {
      AngleRangeOfMotion& a = rom_.angles[3 * j + static_cast<std::size_t>(c)];
      a.joint = jid;
      a.component = c;
      a.angle = names.names[static_cast<std::size_t>(c)];
      a.plane = shoulder ? AnglePlane::None : static_cast<AnglePlane>(c);
    }
  }
}

void RangeOfMotionAccumulator::add(const SkeletonFrame& f, bool calibrated) {
  JointAngleSamples joints;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const IsbJointView v = isb_joint(f.isb, static_cast<JointId>(j));
    joints[j] = {v.deg, v.gimbal_lock, f.angle_validity[j] == Validity::Measured};
  }
  add(joints, calibrated);
}

void RangeOfMotionAccumulator::add(const JointAngleSamples& joints, bool calibrated) {
  ++rom_.frames;
  if (!calibrated) return;
  ++rom_.trial_frames;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const JointAngleSample& v = joints[j];
    if (!v.measured) continue;
    for (std::size_t c = 0; c < 3; ++c) {
      if (v.gimbal_lock && c != 1) continue;  // a convention value, not a measurement
      const double d = v.deg[c];
      if (!std::isfinite(d)) continue;
      AngleRangeOfMotion& a = rom_.angles[3 * j + c];
      a.min_deg = a.frames == 0 ? d : std::min(a.min_deg, d);
      a.max_deg = a.frames == 0 ? d : std::max(a.max_deg, d);
      ++a.frames;
    }
  }
}

RangeOfMotion RangeOfMotionAccumulator::result() const {
  RangeOfMotion rom = rom_;
  for (auto& a : rom.angles)
    if (a.frames > 0) a.range_deg = a.max_deg - a.min_deg;
  for (auto& a : rom.angles) {
    const JointId other = contralateral(a.joint);
    if (other == a.joint) continue;
    const AngleRangeOfMotion& b = rom.angles[3 * index(other) + static_cast<std::size_t>(a.component)];
    const bool left = side(child(a.joint)) == Side::Left;
    a.asymmetry_pct = left ? asymmetry_pct(a.range_deg, b.range_deg) : asymmetry_pct(b.range_deg, a.range_deg);
  }
  return rom;
}

RangeOfMotion range_of_motion(std::span<const SkeletonFrame> frames, std::int64_t calibration_end_ns) {
  RangeOfMotionAccumulator acc;
  for (const SkeletonFrame& f : frames) acc.add(f, f.stamp_ns > calibration_end_ns);
  return acc.result();
}

}  // namespace twistmocap
