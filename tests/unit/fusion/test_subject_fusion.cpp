// SubjectFusion without any bus: exact sensor readings of held poses (posed_sensors.hpp), exact
// times, every command and health path. Truth: the held pose's segment orientations and angles.
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "support/posed_sensors.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {
namespace {

using test::SegmentOrientations;
constexpr std::int64_t kPeriod = 25'000'000;  // 40 Hz
constexpr double kFacing = 0.7;               // the subject faces 0.7 rad from earth x

SubjectFusionParams fast_params(bool auto_calibrate) {
  SubjectFusionParams p;
  p.calibrator = test::quick_calibrator();
  p.auto_calibrate = auto_calibrate;
  return p;
}

/// One subject with randomly strapped sensors, fed one 40 Hz tick at a time.
struct Rig {
  BodyModel model = make_body_model(1.75);
  SensorMap map = default_sensor_map();
  std::vector<SensorMount> mounts = make_mounts(model, map, Placement::Random, 11);
  SubjectFusion fusion;
  std::int64_t t = 5'000'000'000;  // sensor clock of the next tick
  std::uint64_t seq = 0;
  std::vector<FusedFrame> frames;   // every frame released so far

  explicit Rig(SubjectFusionParams p) : fusion(model, map, p) {}

  /// Every sensor but `silent` reports `pose` at t (now = t), then the due frames are taken.
  void tick(const SegmentOrientations& pose, std::optional<SensorId> silent = std::nullopt) {
    for (const auto& m : mounts) {
      if (silent && m.sensor == *silent) continue;
      OrientationSample s{m.sensor, seq, t, t, test::earth_R_sensor(m, pose), 0x1};
      EXPECT_EQ(fusion.add(s, t), SampleVerdict::Accepted);
    }
    ++seq;
    take_frames(t);
    t += kPeriod;
  }
  void hold(const SegmentOrientations& pose, double seconds, std::optional<SensorId> silent = std::nullopt) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 40)); ++k) tick(pose, silent);
  }
  void take_frames(std::int64_t now) {
    FusedFrame f;
    while (fusion.next_frame(now, f)) frames.push_back(f);
  }
  /// N-pose then T-pose, 1.5 s each, then the N-pose again: the automatic procedure.
  void calibrate_n_then_t() {
    hold(test::reference_pose(CalibrationPose::NPose, kFacing), 1.5);
    hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
    hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.5);
  }
  const FusedFrame& last() const { return frames.back(); }
};

/// Orientation of a solved segment against the pose it should show (world x = facing).
double error_rad(const FusedFrame& f, SegmentId s, const SegmentOrientations& truth_in_world) {
  const Eigen::Quaterniond solved(f.solved.segment(s).world_T_segment.rotation());
  return solved.angularDistance(truth_in_world[index(s)]);
}

TEST(SubjectFusion, CalibratesAutomaticallyFromStillPosesThenTracksAnyFacing) {
  Rig rig(fast_params(true));
  EXPECT_EQ(rig.fusion.calibrating(), CalibrationStart::Auto);
  rig.calibrate_n_then_t();
  ASSERT_TRUE(rig.fusion.calibration());
  EXPECT_EQ(rig.fusion.calibration_start(), CalibrationStart::Auto);
  EXPECT_EQ(rig.fusion.calibration_sequence(), 1u);
  ASSERT_TRUE(rig.fusion.calibration_report());
  EXPECT_TRUE(rig.fusion.calibration_report()->ok);
  EXPECT_FALSE(rig.fusion.calibrating());

  rig.hold(test::left_elbow_flexed(60.0, kFacing), 0.5);
  const FusedFrame& f = rig.last();
  EXPECT_TRUE(f.calibrated);
  EXPECT_EQ(f.state, FusionState::Tracking);
  EXPECT_EQ(rig.fusion.state(), FusionState::Tracking);
  // Calibrated world: x = the subject's facing, so the held pose shows without the turn.
  const SegmentOrientations truth = test::left_elbow_flexed(60.0, 0.0);
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    EXPECT_LT(error_rad(f, static_cast<SegmentId>(s), truth), 1e-7) << name(static_cast<SegmentId>(s));
  EXPECT_NEAR(f.solved.isb.left_elbow.flexion_deg, 60.0, 1e-5);
  EXPECT_NEAR(f.solved.isb.right_elbow.flexion_deg, 0.0, 1e-5);
  EXPECT_NEAR(f.solved.isb.left_knee.flexion_deg, 0.0, 1e-5);
}

TEST(SubjectFusion, FramesComeOnePerPeriodWithTheirStampsAndStates) {
  Rig rig(fast_params(true));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  ASSERT_EQ(rig.frames.size(), 10u);  // each tick completes its frame at once
  for (std::size_t k = 0; k < rig.frames.size(); ++k) {
    const FusedFrame& f = rig.frames[k];
    EXPECT_EQ(f.sequence, k);
    EXPECT_EQ(f.stamp_ns, 5'000'000'000 + static_cast<std::int64_t>(k) * kPeriod);
    EXPECT_EQ(f.oldest_sensor_stamp_ns, f.stamp_ns);
    EXPECT_EQ(f.newest_sensor_stamp_ns, f.stamp_ns);
    EXPECT_EQ(f.first_sample_publish_ns, f.stamp_ns);
    EXPECT_EQ(f.state, FusionState::Calibrating);
    EXPECT_FALSE(f.calibrated);
  }
  EXPECT_EQ(rig.fusion.frames(), 10u);
  EXPECT_EQ(rig.fusion.samples(), 150u);
}

TEST(SubjectFusion, WaitsForEverySensorBeforeCalibrating) {
  Rig rig(fast_params(false));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25, SensorId{9});
  EXPECT_EQ(rig.fusion.state(), FusionState::WaitingForSensors);
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  EXPECT_EQ(rig.fusion.state(), FusionState::Uncalibrated);
  EXPECT_FALSE(rig.last().calibrated);
}

TEST(SubjectFusion, CalibrationByCommandTPoseFirstAndRepeatsIgnored) {
  Rig rig(fast_params(false));
  rig.hold(test::reference_pose(CalibrationPose::TPose, kFacing), 0.5);
  EXPECT_FALSE(rig.fusion.calibrating());
  EXPECT_EQ(rig.fusion.state(), FusionState::Uncalibrated);

  FusionCommand c{FusionCommandKind::StartTPoseCalibration, 7, 3, 0.0};
  EXPECT_TRUE(rig.fusion.command(c));
  EXPECT_EQ(rig.fusion.calibrating(), CalibrationStart::TPose);
  EXPECT_FALSE(rig.fusion.command(c));  // same sequence from the same source: a repeat
  c.sequence_number = 2;
  EXPECT_FALSE(rig.fusion.command(c));  // older
  rig.hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
  EXPECT_EQ(rig.fusion.state(), FusionState::Calibrating);
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 1.5);
  ASSERT_TRUE(rig.fusion.calibration());
  EXPECT_EQ(rig.fusion.calibration_start(), CalibrationStart::TPose);
  EXPECT_EQ(rig.fusion.calibration_sequence(), 1u);
  const SegmentOrientations n = test::reference_pose(CalibrationPose::NPose, 0.0);
  for (std::size_t s = 0; s < kSegmentCount; ++s) EXPECT_LT(error_rad(rig.last(), static_cast<SegmentId>(s), n), 1e-7);
}

TEST(SubjectFusion, HoldTimeOfTheCommandSetsTheStillWindow) {
  Rig rig(fast_params(false));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::StartNPoseCalibration, 1, 1, 2.0}));
  // 1.5 s in a pose is enough for the 0.5 s window of the params, not for a 2 s hold.
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 3.0);
  rig.hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
  EXPECT_FALSE(rig.fusion.calibration());
  rig.hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
  EXPECT_TRUE(rig.fusion.calibration());
  EXPECT_EQ(rig.fusion.calibration_start(), CalibrationStart::NPose);
}

// Found by fuzz_sample (docs/fuzzing.md): hold_s comes off the wire; +inf or 1e135 s was
// converted to int64 ns (undefined behaviour; UBSan: "outside the range of representable
// values"). A hold that is no duration — NaN, ±inf, beyond an hour — now gets the default (the
// params' 0.5 s window, enough for the 1.5 s held here). Control: 3601 s fits in int64, so the
// old code took it as the window and never calibrated.
TEST(SubjectFusion, HoldTimeThatIsNoDurationGetsTheDefault) {
  for (const double hold_s : {std::numeric_limits<double>::infinity(), 1.61917e+135, 3601.0,
                              std::numeric_limits<double>::quiet_NaN(), -1.0}) {
    Rig rig(fast_params(false));
    rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
    ASSERT_TRUE(rig.fusion.command({FusionCommandKind::StartNPoseCalibration, 1, 1, hold_s}));
    rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 1.5);
    rig.hold(test::reference_pose(CalibrationPose::TPose, kFacing), 1.5);
    EXPECT_TRUE(rig.fusion.calibration()) << "hold_s " << hold_s;
  }
}

TEST(SubjectFusion, ReZeroHeadingMakesTheCurrentFacingWorldX) {
  Rig rig(fast_params(true));
  rig.calibrate_n_then_t();
  ASSERT_TRUE(rig.fusion.calibration());
  const double turn = 1.2;  // the subject turns in place
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing + turn), 0.25);
  const Eigen::Quaterniond turned(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond pelvis(rig.last().solved.segment(SegmentId::Pelvis).world_T_segment.rotation());
  EXPECT_LT(pelvis.angularDistance(turned), 1e-7);

  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::ReZeroHeading, 1, 1, 0.0}));
  EXPECT_EQ(rig.fusion.calibration_sequence(), 2u);
  EXPECT_EQ(rig.fusion.calibration_start(), CalibrationStart::Auto);  // kept
  EXPECT_FALSE(rig.fusion.calibration_report());  // no procedure behind this one
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing + turn), 0.25);
  const SegmentOrientations n = test::reference_pose(CalibrationPose::NPose, 0.0);
  for (std::size_t s = 0; s < kSegmentCount; ++s) EXPECT_LT(error_rad(rig.last(), static_cast<SegmentId>(s), n), 1e-7);
}

TEST(SubjectFusion, ReZeroWithoutCalibrationChangesNothing) {
  Rig rig(fast_params(false));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  EXPECT_TRUE(rig.fusion.command({FusionCommandKind::ReZeroHeading, 1, 1, 0.0}));
  EXPECT_EQ(rig.fusion.calibration_sequence(), 0u);
  EXPECT_FALSE(rig.fusion.calibration());
}

TEST(SubjectFusion, ResetForgetsTheCalibrationAndAutoModeStartsOver) {
  Rig rig(fast_params(true));
  rig.calibrate_n_then_t();
  ASSERT_TRUE(rig.fusion.calibration());
  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::ResetCalibration, 1, 1, 0.0}));
  EXPECT_FALSE(rig.fusion.calibration());
  EXPECT_FALSE(rig.fusion.calibration_start());
  EXPECT_FALSE(rig.fusion.calibration_report());
  EXPECT_EQ(rig.fusion.calibration_sequence(), 2u);
  EXPECT_EQ(rig.fusion.calibrating(), CalibrationStart::Auto);
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  EXPECT_FALSE(rig.last().calibrated);
  EXPECT_EQ(rig.last().state, FusionState::Calibrating);
  // … and calibrates again from the next N → T.
  rig.calibrate_n_then_t();
  EXPECT_TRUE(rig.fusion.calibration());
  EXPECT_EQ(rig.fusion.calibration_sequence(), 3u);
}

TEST(SubjectFusion, ResetWithoutAutoCalibrationLeavesItUncalibrated) {
  Rig rig(fast_params(false));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::StartNPoseCalibration, 1, 1, 0.0}));
  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::ResetCalibration, 1, 2, 0.0}));
  EXPECT_FALSE(rig.fusion.calibrating());
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.25);
  EXPECT_EQ(rig.fusion.state(), FusionState::Uncalibrated);
}

TEST(SubjectFusion, StoppedSensorIsStaleWhileFramesKeepTheirRate) {
  Rig rig(fast_params(true));
  rig.calibrate_n_then_t();
  const SensorId stopped = *rig.map.sensor_on(SegmentId::LeftForearm);
  const std::size_t before = rig.frames.size();
  const std::int64_t last_sample = rig.t - kPeriod;
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.5, stopped);
  // The frames still come once per period: each released by the bounded wait, never skipped.
  for (std::size_t k = before; k < rig.frames.size(); ++k) EXPECT_EQ(rig.frames[k].sequence, rig.frames[k - 1].sequence + 1);
  EXPECT_GE(rig.frames.size() - before, 18u);
  // Stale once its newest sample is older than stale_after (50 ms) at frame time.
  const SensorHealth* h = nullptr;
  for (const auto& s : rig.fusion.sensors())
    if (s.sensor == stopped) h = &s;
  ASSERT_NE(h, nullptr);
  EXPECT_TRUE(h->stale);
  EXPECT_EQ(h->last_sensor_stamp_ns, last_sample);
  for (std::size_t k = before; k < rig.frames.size(); ++k) {
    const FusedFrame& f = rig.frames[k];
    const bool should = f.stamp_ns - last_sample > rig.fusion.params().assembler.stale_after_ns;
    EXPECT_EQ(f.segment_stale[index(SegmentId::LeftForearm)], should) << k;
    EXPECT_EQ(f.state, should ? FusionState::Degraded : FusionState::Tracking) << k;
    EXPECT_FALSE(f.segment_stale[index(SegmentId::RightForearm)]);
  }
  // The stale segment follows its parent; the others stay exact.
  const SegmentOrientations n = test::reference_pose(CalibrationPose::NPose, 0.0);
  EXPECT_EQ(rig.last().solved.segment(SegmentId::LeftForearm).validity, Validity::InferredFromParent);
  EXPECT_LT(error_rad(rig.last(), SegmentId::RightForearm, n), 1e-7);
  // Back: fresh again with its next sample.
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.1);
  EXPECT_FALSE(rig.last().segment_stale[index(SegmentId::LeftForearm)]);
  EXPECT_EQ(rig.fusion.state(), FusionState::Tracking);
}

TEST(SubjectFusion, MissedDeadlinesAreCountedFromArrivalsOnePerSilentPeriod) {
  Rig rig(fast_params(true));
  const auto pose = test::reference_pose(CalibrationPose::NPose, kFacing);
  rig.hold(pose, 0.5);  // 40 Hz: every gap 25 ms, inside the 50 ms deadline
  for (const auto& s : rig.fusion.sensors()) EXPECT_EQ(s.deadline_missed, 0u) << s.sensor;
  const SensorId stopped = *rig.map.sensor_on(SegmentId::RightThigh);
  const std::int64_t last_arrival = rig.t - kPeriod;
  rig.hold(pose, 0.5, stopped);  // 20 ticks silent: ends at now = last_arrival + 500 ms
  const std::int64_t now = rig.t - kPeriod;
  const auto expected = static_cast<std::uint32_t>((now - last_arrival) / 50'000'000);  // DDS: one per period
  for (const auto& s : rig.fusion.sensors()) EXPECT_EQ(s.deadline_missed, s.sensor == stopped ? expected : 0u) << s.sensor;
  EXPECT_EQ(expected, 10u);
  // Back: counting restarts from its new arrival; no miss while it keeps the rate.
  rig.hold(pose, 0.5);
  for (const auto& s : rig.fusion.sensors()) EXPECT_EQ(s.deadline_missed, s.sensor == stopped ? expected : 0u) << s.sensor;
  // A sensor reported lost (no live writer) misses no deadline, as a not-alive DDS instance.
  rig.fusion.sensor_lost(stopped);
  rig.hold(pose, 0.5, stopped);
  for (const auto& s : rig.fusion.sensors()) {
    if (s.sensor == stopped) {
      EXPECT_EQ(s.deadline_missed, expected);
    }
  }
  // Off: none counted.
  SubjectFusionParams off = fast_params(true);
  off.deadline_ns.reset();
  Rig quiet(off);
  quiet.hold(pose, 0.2);
  quiet.hold(pose, 0.5, stopped);
  for (const auto& s : quiet.fusion.sensors()) EXPECT_EQ(s.deadline_missed, 0u);
}

TEST(SubjectFusion, TransportEventsAreCountedPerSensor) {
  Rig rig(fast_params(true));
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.1);
  rig.fusion.deadline_missed(3);
  rig.fusion.deadline_missed(3);
  rig.fusion.sensor_lost(4);
  rig.fusion.deadline_missed(99);  // not ours: ignored
  for (const auto& s : rig.fusion.sensors()) {
    EXPECT_EQ(s.deadline_missed, s.sensor == 3 ? 2u : 0u);
    EXPECT_EQ(s.alive, s.sensor != 4);
    EXPECT_TRUE(s.seen);
    EXPECT_EQ(s.filter_flags, 0x1u);
  }
  rig.hold(test::reference_pose(CalibrationPose::NPose, kFacing), 0.1);
  for (const auto& s : rig.fusion.sensors()) EXPECT_TRUE(s.alive);  // a sample proves a live sender
}

TEST(SubjectFusion, BadSamplesAreCountedOnceAndNeverFused) {
  Rig rig(fast_params(true));
  rig.calibrate_n_then_t();
  const SensorMount& m = rig.mounts[index(SegmentId::RightShank)];
  const auto pose = test::reference_pose(CalibrationPose::NPose, kFacing);
  const std::int64_t t = rig.t;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto good = test::earth_R_sensor(m, pose);
  const auto wild = test::earth_R_sensor(m, test::reference_pose(CalibrationPose::TPose, 2.0));
  auto sample = [&](std::uint64_t seq, std::int64_t stamp, Eigen::Quaterniond q, SensorId id = 0) {
    return OrientationSample{id ? id : m.sensor, seq, stamp, stamp, q, 0};
  };
  EXPECT_EQ(rig.fusion.add(sample(10'000, t, Eigen::Quaterniond(nan, 0, 0, 0)), t), SampleVerdict::NonFinite);
  EXPECT_EQ(rig.fusion.add(sample(10'001, t, Eigen::Quaterniond(wild.coeffs() * 1.5)), t), SampleVerdict::NonUnit);
  EXPECT_EQ(rig.fusion.add(sample(rig.seq - 1, t, wild), t), SampleVerdict::Duplicate);
  EXPECT_EQ(rig.fusion.add(sample(rig.seq - 2, t, wild), t), SampleVerdict::OutOfOrder);
  EXPECT_EQ(rig.fusion.add(sample(10'002, t + 10'000'000'000, wild), t), SampleVerdict::FutureStamp);
  EXPECT_EQ(rig.fusion.add(sample(1, t, good, SensorId{77}), t), SampleVerdict::UnknownSensor);
  // Within the tolerance: accepted (and normalised).
  EXPECT_EQ(rig.fusion.add(sample(rig.seq, t, Eigen::Quaterniond(good.coeffs() * (1.0 + 5e-3))), t),
            SampleVerdict::Accepted);
  const std::uint64_t rejected_before = rig.fusion.rejected();
  ++rig.seq;
  // The rest of this tick and the next ones: the frames show the true pose exactly.
  for (const auto& other : rig.mounts)
    if (other.sensor != m.sensor)
      rig.fusion.add({other.sensor, rig.seq - 1, t, t, test::earth_R_sensor(other, pose), 0}, t);
  rig.take_frames(t);
  rig.t += kPeriod;
  rig.hold(pose, 0.25);
  EXPECT_EQ(rig.fusion.rejected(), rejected_before);
  const SegmentOrientations n = test::reference_pose(CalibrationPose::NPose, 0.0);
  EXPECT_LT(error_rad(rig.last(), SegmentId::RightShank, n), 1e-7);
  EXPECT_NEAR(rig.last().solved.isb.right_knee.flexion_deg, 0.0, 1e-5);

  const SensorHealth& h = rig.fusion.sensors()[index(SegmentId::RightShank)];
  EXPECT_EQ(h.sensor, m.sensor);
  EXPECT_EQ(h.samples[SampleVerdict::NonFinite], 1u);
  EXPECT_EQ(h.samples[SampleVerdict::NonUnit], 1u);
  EXPECT_EQ(h.samples[SampleVerdict::Duplicate], 1u);
  EXPECT_EQ(h.samples[SampleVerdict::OutOfOrder], 1u);
  EXPECT_EQ(h.samples[SampleVerdict::FutureStamp], 1u);
  EXPECT_EQ(h.samples.rejected(), 5u);
  EXPECT_EQ(h.samples.received(), rig.seq + 5);
  EXPECT_EQ(rig.fusion.rejected_unknown_sensor(), 1u);
  EXPECT_EQ(rig.fusion.rejected(), 6u);
}

TEST(SubjectFusion, StatusIsDueByPeriodOnChangeAndOnRequest) {
  SubjectFusionParams p = fast_params(false);
  p.status_period_ns = 500'000'000;
  p.status_min_gap_ns = 100'000'000;
  Rig rig(p);
  const std::int64_t t0 = rig.t;
  EXPECT_TRUE(rig.fusion.status_due(t0));  // never reported
  rig.fusion.status_reported(t0);
  EXPECT_FALSE(rig.fusion.status_due(t0 + 50'000'000));
  rig.tick(test::reference_pose(CalibrationPose::NPose, kFacing));  // first samples: a change
  EXPECT_FALSE(rig.fusion.status_due(t0 + 99'000'000));             // … but at most every 100 ms
  EXPECT_TRUE(rig.fusion.status_due(t0 + 100'000'000));
  rig.fusion.status_reported(t0 + 100'000'000);
  EXPECT_FALSE(rig.fusion.status_due(t0 + 599'000'000));
  EXPECT_TRUE(rig.fusion.status_due(t0 + 600'000'000));  // the period
  EXPECT_EQ(rig.fusion.next_deadline(t0 + 100'000'000), t0 + 600'000'000);
  ASSERT_TRUE(rig.fusion.command({FusionCommandKind::RequestStatus, 1, 1, 0.0}));
  EXPECT_TRUE(rig.fusion.status_due(t0 + 100'000'001));  // at once
}

TEST(SubjectFusion, NextDeadlineIsTheBoundedWaitOfTheFrameInProgress) {
  Rig rig(fast_params(false));
  rig.tick(test::reference_pose(CalibrationPose::NPose, kFacing));
  const std::int64_t frame = rig.t;  // the next frame's time
  rig.fusion.status_reported(frame);
  // Due by its bounded wait unless its samples come first (the next Status is 500 ms away).
  EXPECT_EQ(rig.fusion.next_deadline(frame), frame + rig.fusion.params().assembler.max_wait_ns);
  // Released by that wait (incomplete), the next frame's wait is the next deadline.
  const std::int64_t later = frame + rig.fusion.params().assembler.max_wait_ns;
  const std::size_t before = rig.frames.size();
  rig.take_frames(later);
  EXPECT_EQ(rig.frames.size(), before + 1);
  EXPECT_EQ(rig.fusion.frames_incomplete(), 1u);
  EXPECT_EQ(rig.fusion.next_deadline(later), frame + kPeriod + rig.fusion.params().assembler.max_wait_ns);
}

TEST(SubjectFusion, RejectsBadConstruction) {
  const BodyModel model = make_body_model(1.75);
  EXPECT_THROW(SubjectFusion(model, SensorMap{}), std::invalid_argument);
  SubjectFusionParams p;
  p.assembler.frame_rate_hz = 0.0;
  EXPECT_THROW(SubjectFusion(model, default_sensor_map(), p), std::invalid_argument);
}

}  // namespace
}  // namespace twistmocap
