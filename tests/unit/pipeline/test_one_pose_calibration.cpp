// One standing pose (OpenSense-style) against simulated ground truth: a walking subject with
// random mounts on pelvis, thighs and shanks (the Xsens DOT set), the first still second as the
// N-pose, the heading from the pelvis sensor's forward axis:
//  - the true forward axis: every hip and knee angle within 0.01° of the truth;
//  - an axis 10° off: the facing is off by exactly those 10° and the angles show it (the error
//    docs/calibration.md documents);
//  - a given facing angle instead: as exact as the true axis;
//  - no heading sensor: a report that says so, nothing calibrated.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"

namespace twistmocap {
namespace {

constexpr double kFacing = 0.6;        // subject's facing in the world [rad]
constexpr double kEarthHeading = 0.4;  // world_R_earth = Rz(0.4): the sensors' earth frame is turned
constexpr JointId kJoints[] = {JointId::LeftHip, JointId::LeftKnee, JointId::RightHip, JointId::RightKnee};

struct Walk {
  BodyModel model = make_body_model(1.75);
  std::unique_ptr<MotionSource> motion;
  std::vector<SensorMount> mounts;
  SensorMap map;
  std::vector<QuaternionStream> streams;
};

Walk make_walk(std::uint64_t seed) {
  Walk w;
  BuiltinMotionParams mp;
  mp.facing_rad = kFacing;
  mp.start_position_m = Eigen::Vector3d(0.0, 0.0, standing_root_height(w.model));
  mp.gait_cycles = 4;
  w.motion = make_builtin_motion("walking", mp);
  PlacementParams pp;
  pp.kind = Placement::Random;
  pp.seed = seed;
  pp.first_sensor_id = 1;
  pp.earth_heading_rad = kEarthHeading;
  pp.segments = {SegmentId::Pelvis, SegmentId::LeftThigh, SegmentId::LeftShank, SegmentId::RightThigh,
                 SegmentId::RightShank};
  w.mounts = make_placement(w.model, pp);
  w.map = sensor_map(w.mounts);
  ImuSimParams ip;
  ip.rate_hz = 60.0;
  const ImuRecording rec = simulate_imus(w.model, *w.motion, w.mounts, ip);
  for (const auto& r : rec.sensors) w.streams.push_back({r.mount.sensor, r.t_ns, r.earth_R_sensor});
  return w;
}

const SensorMount& mount_on(const Walk& w, SegmentId s) {
  for (const auto& m : w.mounts)
    if (m.segment == s) return m;
  throw std::logic_error("no mount");
}

struct AngleErrors {
  double max_abs_deg = 0.0;     ///< largest |estimate − truth| over the hip and knee ISB angles
  double knee_flexion_range_deg = 0.0;  ///< of the truth (the walk really bends the knees)
  std::size_t frames = 0;
};

AngleErrors compare(const Walk& w, const OfflineResult& r) {
  AngleErrors e;
  double lo = 1e9, hi = -1e9;
  for (const auto& f : r.frames) {
    if (f.stamp_ns <= r.calibration_end_ns) continue;
    const SkeletonFrame t = truth_frame(w.model, w.motion->state(static_cast<double>(f.stamp_ns) * 1e-9), f.stamp_ns);
    for (const JointId j : kJoints) {
      const auto a = isb_joint(t.isb, j);
      const auto b = isb_joint(f.isb, j);
      for (std::size_t c = 0; c < 3; ++c) {
        const double d = std::remainder(b.deg[c] - a.deg[c], 360.0);
        e.max_abs_deg = std::max(e.max_abs_deg, std::abs(d));
      }
      if (j == JointId::RightKnee) {
        lo = std::min(lo, a.deg[0]);
        hi = std::max(hi, a.deg[0]);
      }
    }
    ++e.frames;
  }
  e.knee_flexion_range_deg = hi - lo;
  return e;
}

OfflineResult run(const Walk& w, const CalibrationProcedure& procedure) {
  OfflinePipelineParams p;
  p.frame_rate_hz = 60.0;
  p.procedure = procedure;
  return run_offline_pipeline(w.model, w.map, w.streams, p);
}

TEST(OnePose, HeadingFromThePelvisSensorsTrueForwardAxisGivesEveryHipAndKneeAngle) {
  const Walk w = make_walk(3);
  const Eigen::Vector3d forward = mount_on(w, SegmentId::Pelvis).sensor_R_segment * Eigen::Vector3d::UnitX();
  const OfflineResult r = run(w, CalibrationProcedure::one_pose(CalibrationPose::NPose, FacingFromAxis{SegmentId::Pelvis, forward}));
  ASSERT_TRUE(r.calibrated);
  EXPECT_TRUE(r.calibration.ok) << (r.calibration.problems.empty() ? "" : r.calibration.problems[0]);
  EXPECT_TRUE(r.calibration.facing_resolved);
  // The facing in the sensors' earth frame: the world facing minus the earth frame's heading.
  EXPECT_NEAR(std::remainder(r.calibration.facing_rad - (kFacing - kEarthHeading), 2 * std::numbers::pi), 0.0, 1e-6);
  // One pose: calibrated within the still start (5 s), not after a T-pose.
  EXPECT_LT(static_cast<double>(r.calibration_end_ns) * 1e-9, kDefaultStillStartS);
  const AngleErrors e = compare(w, r);
  EXPECT_GT(e.frames, 500u);
  EXPECT_GT(e.knee_flexion_range_deg, 40.0);
  EXPECT_LT(e.max_abs_deg, 0.01);
}

TEST(OnePose, AnAxisTenDegreesOffLeavesTheFacingTenDegreesOffAndTheAnglesShowIt) {
  const Walk w = make_walk(8);
  const auto& m = mount_on(w, SegmentId::Pelvis);
  // The forward axis turned 10° about the pelvis' vertical (z in the N-pose), in sensor coordinates.
  const Eigen::Vector3d off =
      m.sensor_R_segment * (Eigen::AngleAxisd(10.0 * kRadPerDeg, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX());
  const OfflineResult r = run(w, CalibrationProcedure::one_pose(CalibrationPose::NPose, FacingFromAxis{SegmentId::Pelvis, off}));
  ASSERT_TRUE(r.calibrated);
  EXPECT_NEAR(std::remainder(r.calibration.facing_rad - (kFacing - kEarthHeading), 2 * std::numbers::pi) * kDegPerRad, 10.0,
              1e-4);
  const AngleErrors e = compare(w, r);
  // A heading error δ turns every joint axis about the vertical: flexion leaks into ab/adduction
  // (≈ sin δ · flexion); with knee flexion up to ~60° that is several degrees.
  EXPECT_GT(e.max_abs_deg, 3.0);
  EXPECT_LT(e.max_abs_deg, 20.0);
}

TEST(OnePose, AGivenFacingAngleIsAsExactAsTheTrueAxis) {
  const Walk w = make_walk(5);
  const OfflineResult r = run(w, CalibrationProcedure::one_pose(CalibrationPose::NPose, kFacing - kEarthHeading));
  ASSERT_TRUE(r.calibrated);
  EXPECT_TRUE(r.calibration.ok);
  EXPECT_LT(compare(w, r).max_abs_deg, 0.01);
}

TEST(OnePose, WithoutTheHeadingSensorNothingIsCalibratedAndTheReportSaysWhy) {
  const Walk w = make_walk(5);
  const OfflineResult r =
      run(w, CalibrationProcedure::one_pose(CalibrationPose::NPose, FacingFromAxis{SegmentId::Torso, Eigen::Vector3d::UnitX()}));
  ASSERT_TRUE(r.calibrated);  // the procedure completed …
  EXPECT_FALSE(r.calibration.ok);
  EXPECT_FALSE(r.calibration.facing_resolved);
  ASSERT_FALSE(r.calibration.problems.empty());
  EXPECT_NE(r.calibration.problems[0].find("heading sensor (torso): no sensor mapped"), std::string::npos)
      << r.calibration.problems[0];
  for (const auto& s : r.calibration.segments)
    EXPECT_TRUE(s.status == SegmentCalibrationStatus::NoSensor || s.status == SegmentCalibrationStatus::NoHeading);

  // A vertical heading axis (the pelvis' own up axis) cannot give a heading either.
  const Eigen::Vector3d up = mount_on(w, SegmentId::Pelvis).sensor_R_segment * Eigen::Vector3d::UnitZ();
  const OfflineResult v = run(w, CalibrationProcedure::one_pose(CalibrationPose::NPose, FacingFromAxis{SegmentId::Pelvis, up}));
  EXPECT_FALSE(v.calibration.facing_resolved);
  ASSERT_FALSE(v.calibration.problems.empty());
  EXPECT_NE(v.calibration.problems[0].find("vertical"), std::string::npos) << v.calibration.problems[0];
}

}  // namespace
}  // namespace twistmocap
