// SubjectFusion::restore_calibration: a calibration computed by another fusion (hot standby,
// restart) gives the same solved frames as the one that computed it. Truth: an independent
// run that calibrated itself on the same readings; control: a fusion that restores nothing, or
// another subject's calibration, does not match.
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "support/posed_sensors.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"

namespace twistmocap {
namespace {

using test::SegmentOrientations;
constexpr std::int64_t kPeriod = 25'000'000;  // 40 Hz
constexpr double kFacing = 0.7;

SubjectFusionParams params(bool auto_calibrate) {
  SubjectFusionParams p;
  p.calibrator = test::quick_calibrator();
  p.auto_calibrate = auto_calibrate;
  return p;
}

struct Rig {
  BodyModel model = make_body_model(1.75);
  SensorMap map = default_sensor_map();
  std::vector<SensorMount> mounts;
  SubjectFusion fusion;
  std::int64_t t = 5'000'000'000;
  std::uint64_t seq = 0;
  std::vector<FusedFrame> frames;

  Rig(SubjectFusionParams p, unsigned mount_seed)
      : mounts(make_mounts(model, map, Placement::Random, mount_seed)), fusion(model, map, p) {}

  void tick(const SegmentOrientations& pose) {
    for (const auto& m : mounts) fusion.add({m.sensor, seq, t, t, test::earth_R_sensor(m, pose), 0x1}, t);
    ++seq;
    FusedFrame f;
    while (fusion.next_frame(t, f)) frames.push_back(f);
    t += kPeriod;
  }
  void hold(const SegmentOrientations& pose, double seconds) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 40)); ++k) tick(pose);
  }
  void calibrate_n_then_t() {
    hold(test::reference_pose(CalibrationPose::NPose, kFacing), 1.5);
    hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
    hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.5);
  }
  /// A movement after the calibration: the left elbow flexes while the subject turns.
  void move() {
    for (int k = 0; k < 40; ++k) tick(test::left_elbow_flexed(2.0 * k, kFacing + 0.01 * k));
  }
};

/// Largest difference over the last `n` frames of two runs: segment orientations [rad] and ISB
/// angles [deg]; +inf when a frame of either is not calibrated.
double largest_difference(const Rig& a, const Rig& b, std::size_t n) {
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const FusedFrame& fa = a.frames[a.frames.size() - 1 - k];
    const FusedFrame& fb = b.frames[b.frames.size() - 1 - k];
    if (!fa.calibrated || !fb.calibrated) return std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const Eigen::Quaterniond qa(fa.solved.segments[s].world_T_segment.rotation());
      const Eigen::Quaterniond qb(fb.solved.segments[s].world_T_segment.rotation());
      worst = std::max(worst, qa.angularDistance(qb));
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto va = isb_joint(fa.solved.isb, static_cast<JointId>(j));
      const auto vb = isb_joint(fb.solved.isb, static_cast<JointId>(j));
      for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(va.deg[i] - vb.deg[i]));
    }
  }
  return worst;
}

TEST(RestoreCalibration, AdoptedCalibrationSolvesTheSameFramesAsTheOriginal) {
  Rig primary(params(true), 11);
  primary.calibrate_n_then_t();
  ASSERT_TRUE(primary.fusion.calibration());

  // The standby sees the same sensors but only from now on: still in its automatic procedure.
  Rig standby(params(true), 11);
  standby.t = primary.t;
  standby.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  ASSERT_EQ(standby.fusion.calibrating(), CalibrationStart::Auto);
  ASSERT_TRUE(standby.fusion.restore_calibration(*primary.fusion.calibration(), CalibrationStart::Auto));
  EXPECT_FALSE(standby.fusion.calibrating());  // no pose needed any more
  EXPECT_EQ(standby.fusion.calibration_sequence(), 1u);
  EXPECT_EQ(standby.fusion.calibration_start(), CalibrationStart::Auto);
  EXPECT_FALSE(standby.fusion.calibration_report());

  // Control: a standby that adopts nothing stays uncalibrated on the same readings.
  Rig alone(params(true), 11);
  alone.t = primary.t;
  alone.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);

  primary.seq = standby.seq = alone.seq = 1000;
  primary.move();
  standby.move();
  alone.move();
  EXPECT_LT(largest_difference(primary, standby, 40), 1e-9);
  EXPECT_EQ(largest_difference(primary, alone, 40), std::numeric_limits<double>::infinity());
  EXPECT_EQ(standby.frames.back().state, FusionState::Tracking);
}

TEST(RestoreCalibration, AnotherSubjectsCalibrationDoesNotMatch) {
  // Control of the comparison: same map, other mounts → its calibration solves other frames.
  Rig primary(params(true), 11), other(params(true), 12), standby(params(false), 11);
  primary.calibrate_n_then_t();
  other.calibrate_n_then_t();
  ASSERT_TRUE(primary.fusion.calibration() && other.fusion.calibration());
  standby.t = primary.t;
  ASSERT_TRUE(standby.fusion.restore_calibration(*other.fusion.calibration(), std::nullopt));
  primary.seq = standby.seq = 1000;
  primary.move();
  standby.move();
  EXPECT_GT(largest_difference(primary, standby, 40), 1.0);
}

TEST(RestoreCalibration, RefusesCalibrationsThatDoNotFitAndChangesNothing) {
  Rig primary(params(true), 11);
  primary.calibrate_n_then_t();
  const Calibration good = *primary.fusion.calibration();
  Rig standby(params(true), 11);
  standby.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);

  EXPECT_FALSE(standby.fusion.restore_calibration(Calibration{}, CalibrationStart::Auto));  // nothing calibrated
  Calibration wrong_sensor = good;
  wrong_sensor.segments[0]->sensor += 100;
  EXPECT_FALSE(standby.fusion.restore_calibration(wrong_sensor, CalibrationStart::Auto));
  Calibration not_unit = good;
  not_unit.segments[3]->sensor_R_segment.coeffs() *= 1.5;
  EXPECT_FALSE(standby.fusion.restore_calibration(not_unit, CalibrationStart::Auto));
  Calibration nan = good;
  nan.segments[5]->world_R_earth.w() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(standby.fusion.restore_calibration(nan, CalibrationStart::Auto));

  EXPECT_FALSE(standby.fusion.calibration());
  EXPECT_EQ(standby.fusion.calibration_sequence(), 0u);
  EXPECT_EQ(standby.fusion.calibrating(), CalibrationStart::Auto);  // the procedure goes on
  EXPECT_TRUE(standby.fusion.restore_calibration(good, CalibrationStart::Auto));  // and the good one fits
}

}  // namespace
}  // namespace twistmocap
