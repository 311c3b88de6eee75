// Range of motion per ISB angle (core/metrics/range_of_motion.hpp) on frames with known angles:
// the calibration phase, invalid angles and gimbal-lock convention values are left out.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/metrics/range_of_motion.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"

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

// The frame-by-frame accumulator and the batch function are one definition: on a simulated
// walking trial (calibration poses, then walking), with invalid and gimbal-locked frames mixed in,
// they agree exactly, and the knee's range matches a direct min/max over the trial's frames.
TEST(RangeOfMotionAccumulator, EqualsBatchOnASimulatedTrial) {
  const BodyModel model = make_body_model(1.75);
  BuiltinMotionParams mp;
  mp.gait_cycles = 3;
  mp.start_position_m.z() = standing_root_height(model);
  const auto motion = make_builtin_motion("walking", mp);
  const auto cal_end_ns = static_cast<std::int64_t>(calibration_end_s(motion->phases()) * 1e9);
  ASSERT_GT(cal_end_ns, 0);
  std::vector<SkeletonFrame> frames;
  for (std::int64_t t = 0; t <= static_cast<std::int64_t>(motion->duration_s() * 1e9); t += 25'000'000) {
    frames.push_back(truth_frame(model, motion->state(static_cast<double>(t) * 1e-9), t));
    const std::size_t k = frames.size();
    if (k % 17 == 0) frames.back().angle_validity[index(JointId::LeftKnee)] = Validity::Invalid;
    if (k % 23 == 0) frames.back().isb.left_knee.flexion_deg = NAN;
    if (k % 29 == 0) frames.back().isb.right_hip = {80.0, 89.5, 5.0, true};
  }
  const RangeOfMotion batch = range_of_motion(frames, cal_end_ns);
  RangeOfMotionAccumulator acc;
  for (const auto& f : frames) acc.add(f, f.stamp_ns > cal_end_ns);
  const RangeOfMotion live = acc.result();
  EXPECT_EQ(live.frames, batch.frames);
  EXPECT_EQ(live.trial_frames, batch.trial_frames);
  for (std::size_t i = 0; i < live.angles.size(); ++i) {
    const auto& a = live.angles[i];
    const auto& b = batch.angles[i];
    SCOPED_TRACE(i);
    EXPECT_EQ(a.joint, b.joint);
    EXPECT_EQ(a.component, b.component);
    EXPECT_EQ(a.angle, b.angle);
    EXPECT_EQ(a.plane, b.plane);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(std::isnan(a.min_deg), std::isnan(b.min_deg));
    if (!std::isnan(a.min_deg)) {
      EXPECT_EQ(a.min_deg, b.min_deg);
      EXPECT_EQ(a.max_deg, b.max_deg);
      EXPECT_EQ(a.range_deg, b.range_deg);
    }
    EXPECT_EQ(std::isnan(a.asymmetry_pct), std::isnan(b.asymmetry_pct));
    if (!std::isnan(a.asymmetry_pct)) {
      EXPECT_EQ(a.asymmetry_pct, b.asymmetry_pct);
    }
  }
  // Independent: the left knee's flexion over the trial frames that are valid and finite.
  double lo = INFINITY, hi = -INFINITY;
  std::size_t n = 0, trial = 0;
  for (const auto& f : frames) {
    if (f.stamp_ns <= cal_end_ns) continue;
    ++trial;
    const double d = f.isb.left_knee.flexion_deg;
    if (f.angle_validity[index(JointId::LeftKnee)] != Validity::Measured || !std::isfinite(d)) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    ++n;
  }
  const auto& knee = entry(live, JointId::LeftKnee, 0);
  EXPECT_EQ(live.trial_frames, trial);
  EXPECT_EQ(knee.frames, n);
  EXPECT_DOUBLE_EQ(knee.min_deg, lo);
  EXPECT_DOUBLE_EQ(knee.max_deg, hi);
  EXPECT_GT(knee.range_deg, 50.0);  // the simulated gait's knee: ~5° to ~60°
  // The locked right-hip frames (flexion 80°) are left out of flexion, kept in adduction.
  EXPECT_LT(entry(live, JointId::RightHip, 0).max_deg, 40.0);
  EXPECT_DOUBLE_EQ(entry(live, JointId::RightHip, 1).max_deg, 89.5);
}

TEST(RangeOfMotionAccumulator, UncalibratedFramesAndReset) {
  RangeOfMotionAccumulator acc;
  acc.add(frame(1, 150.0, -90.0), false);  // not calibrated: counted as a frame only
  acc.add(frame(2, 10.0, 20.0), true);
  acc.add(frame(3, 40.0, 30.0), true);
  RangeOfMotion r = acc.result();
  EXPECT_EQ(r.frames, 3u);
  EXPECT_EQ(r.trial_frames, 2u);
  EXPECT_DOUBLE_EQ(entry(r, JointId::LeftKnee, 0).range_deg, 30.0);
  EXPECT_DOUBLE_EQ(entry(r, JointId::RightKnee, 0).range_deg, 10.0);
  EXPECT_NEAR(entry(r, JointId::LeftKnee, 0).asymmetry_pct, 100.0 * 20.0 / 30.0, 1e-12);
  // result() does not disturb the accumulation; reset() starts over with the labels kept.
  acc.add(frame(4, 70.0, 30.0), true);
  EXPECT_DOUBLE_EQ(entry(acc.result(), JointId::LeftKnee, 0).range_deg, 60.0);
  acc.reset();
  r = acc.result();
  EXPECT_EQ(r.frames, 0u);
  EXPECT_TRUE(std::isnan(entry(r, JointId::LeftKnee, 0).range_deg));
  EXPECT_EQ(entry(r, JointId::LeftKnee, 0).angle, "flexion");
  EXPECT_EQ(entry(r, JointId::LeftKnee, 0).plane, AnglePlane::Sagittal);
  acc.add(frame(5, 12.0, 12.0), true);
  EXPECT_DOUBLE_EQ(entry(acc.result(), JointId::LeftKnee, 0).min_deg, 12.0);
}

}  // namespace
}  // namespace twistmocap
