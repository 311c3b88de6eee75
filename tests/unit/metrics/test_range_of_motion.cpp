// Range of motion per ISB angle (core/metrics/range_of_motion.hpp) on frames with known angles:
// the calibration phase, invalid angles and gimbal-lock convention values are left out.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/metrics/range_of_motion.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"

namespace twistmocap {
namespace {

const AngleRangeOfMotion& entry(const RangeOfMotion& rom, JointId j, int c) {
  return rom.angles[3 * index(j) + static_cast<std::size_t>(c)];
}

// The N-pose (all angles 0, measured; the shoulders at gimbal lock), then the knees set.
SkeletonFrame frame(std::int64_t t_ns, double left_knee, double right_knee) {
  SkeletonFrame f = truth_frame(make_body_model(1.75), BodyState::reference(), t_ns);
  f.isb.left_knee.flexion_deg = left_knee;
  f.isb.right_knee.flexion_deg = right_knee;
  return f;
}

TEST(RangeOfMotion, AsymmetryDefinition) {
  EXPECT_DOUBLE_EQ(asymmetry_pct(60.0, 45.0), 25.0);
  EXPECT_DOUBLE_EQ(asymmetry_pct(45.0, 60.0), 25.0);
  EXPECT_DOUBLE_EQ(asymmetry_pct(30.0, 30.0), 0.0);
  EXPECT_DOUBLE_EQ(asymmetry_pct(0.0, 20.0), 100.0);
  EXPECT_DOUBLE_EQ(asymmetry_pct(0.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(asymmetry_pct(NAN, 3.0)));
}

TEST(RangeOfMotion, MinMaxRangeOverTheTrialOnly) {
  std::vector<SkeletonFrame> frames;
  frames.push_back(frame(1, 150.0, -90.0));  // calibration phase (≤ 2): ignored
  frames.push_back(frame(2, 150.0, -90.0));
  frames.push_back(frame(3, 5.0, 2.0));
  frames.push_back(frame(4, 65.0, 47.0));
  frames.push_back(frame(5, 30.0, 10.0));
  SkeletonFrame bad = frame(6, 170.0, 170.0);
  bad.angle_validity[index(JointId::LeftKnee)] = Validity::Invalid;
  bad.angle_validity[index(JointId::RightKnee)] = Validity::InferredFromParent;
  frames.push_back(bad);
  const RangeOfMotion rom = range_of_motion(frames, 2);
  EXPECT_EQ(rom.frames, 6u);
  EXPECT_EQ(rom.trial_frames, 4u);
  const auto& l = entry(rom, JointId::LeftKnee, 0);
  const auto& r = entry(rom, JointId::RightKnee, 0);
  EXPECT_EQ(l.angle, "flexion");
  EXPECT_EQ(l.plane, AnglePlane::Sagittal);
  EXPECT_EQ(l.frames, 3u);
  EXPECT_DOUBLE_EQ(l.min_deg, 5.0);
  EXPECT_DOUBLE_EQ(l.max_deg, 65.0);
  EXPECT_DOUBLE_EQ(l.range_deg, 60.0);
  EXPECT_DOUBLE_EQ(r.range_deg, 45.0);
  EXPECT_DOUBLE_EQ(l.asymmetry_pct, 25.0);
  EXPECT_DOUBLE_EQ(r.asymmetry_pct, 25.0);
  // Midline joints have no asymmetry; their (zero) angles still have a range.
  EXPECT_TRUE(std::isnan(entry(rom, JointId::Waist, 0).asymmetry_pct));
  EXPECT_DOUBLE_EQ(entry(rom, JointId::Waist, 0).range_deg, 0.0);
  EXPECT_EQ(entry(rom, JointId::Waist, 1).plane, AnglePlane::Frontal);
  EXPECT_EQ(entry(rom, JointId::LeftHip, 2).plane, AnglePlane::Transverse);
  EXPECT_EQ(entry(rom, JointId::LeftShoulder, 1).plane, AnglePlane::None);
  EXPECT_EQ(entry(rom, JointId::LeftShoulder, 1).angle, "elevation");
}

TEST(RangeOfMotion, GimbalLockLeavesOutTheConventionAnglesOnly) {
  std::vector<SkeletonFrame> frames{frame(10, 0, 0), frame(20, 0, 0)};
  frames[0].isb.right_shoulder = {0.0, 0.5, 80.0, true};  // arm down: plane := 0, rotation takes the turn
  frames[1].isb.right_shoulder = {40.0, 30.0, 10.0, false};
  const RangeOfMotion rom = range_of_motion(frames, 0);
  EXPECT_EQ(entry(rom, JointId::RightShoulder, 0).frames, 1u);
  EXPECT_EQ(entry(rom, JointId::RightShoulder, 1).frames, 2u);
  EXPECT_DOUBLE_EQ(entry(rom, JointId::RightShoulder, 1).range_deg, 29.5);
  EXPECT_DOUBLE_EQ(entry(rom, JointId::RightShoulder, 2).range_deg, 0.0);
  // The left arm hangs still (elevation 0 in both frames): range 0 against 29.5, asymmetry 100 %.
  EXPECT_DOUBLE_EQ(entry(rom, JointId::LeftShoulder, 1).asymmetry_pct, 100.0);
}

TEST(RangeOfMotion, NoTrialFrameGivesNaN) {
  const std::vector<SkeletonFrame> frames{frame(1, 10, 10)};
  const RangeOfMotion rom = range_of_motion(frames, 1);
  EXPECT_EQ(rom.trial_frames, 0u);
  EXPECT_EQ(entry(rom, JointId::LeftKnee, 0).frames, 0u);
  EXPECT_TRUE(std::isnan(entry(rom, JointId::LeftKnee, 0).range_deg));
  EXPECT_TRUE(std::isnan(entry(rom, JointId::LeftKnee, 0).asymmetry_pct));
}

}  // namespace
}  // namespace twistmocap
