// Two fusion nodes on one fake bus (tests/support/fake_participant.hpp): the rule by which they
// share a subject's calibration (should_adopt: the newest origin wins) — a standby adopts the
// primary's and re-announces it with its origin unchanged, nobody re-adopts (no ping-pong), a
// newer calibration of either side wins on both, a reset is not adopted, and the state dir
// restores the calibration at construction. Manual clock, spin_once(); no DDS, no sleeps.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "support/fake_participant.hpp"
#include "support/posed_sensors.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/fusion_messages.hpp"
#include "twistmocap/nodes/fusion_node.hpp"

namespace twistmocap::nodes {
namespace {

constexpr std::int64_t kPeriod = 25'000'000;

FusionNodeParams params(std::uint32_t source, bool auto_calibrate, std::string state_dir = {}) {
  FusionNodeParams p;
  p.source_id = source;
  p.calibrator = test::quick_calibrator();
  p.auto_calibrate = auto_calibrate;
  p.state_dir = std::move(state_dir);
  return p;
}

/// A primary (source 1) and a standby (source 2) on one bus: every write reaches both readers.
struct Pair {
  test::FakeParticipant bus;
  BodyModel model = make_body_model(1.75);
  std::vector<SensorMount> mounts = make_mounts(model, default_sensor_map(), Placement::Random, 11);
  std::int64_t now = 10'000'000'000;
  std::uint64_t seq = 0, command_seq = 0;
  std::optional<FusionNode> primary, standby;

  Pair(FusionNodeParams p, FusionNodeParams s) {
    primary.emplace(bus, model, default_sensor_map(), std::move(p), [this] { return now; });
    standby.emplace(bus, model, default_sensor_map(), std::move(s), [this] { return now; });
  }
  void spin() {
    // Twice: what one writes in its spin is read by the other in the next.
    for (int k = 0; k < 2; ++k) {
      if (primary) primary->spin_once();
      if (standby) standby->spin_once();
    }
  }
  void tick(const test::SegmentOrientations& pose) {
    for (const auto& m : mounts) {
      bus::ImuSample s;
      s.subject_id = 1;
      s.sensor_id = m.sensor;
      s.sequence_number = seq;
      s.sensor_stamp_ns = s.publish_stamp_ns = now;
      s.earth_R_sensor = bus::to_wire(test::earth_R_sensor(m, pose));
      s.filter_flags = bus::filter_flag::initialized;
      bus.deliver(s);
    }
    ++seq;
    spin();
    now += kPeriod;
  }
  void hold(const test::SegmentOrientations& pose, double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 40 + 0.5); ++k) tick(pose);
  }
  void calibrate() {
    hold(test::reference_pose(CalibrationPose::NPose, 0.4), 1.5);
    hold(test::reference_pose(CalibrationPose::TPose, 0.4), 1.5);
    hold(test::reference_pose(CalibrationPose::NPose, 0.4), 0.25);
  }
  void command(bus::CommandKind kind) {
    bus::Command c;
    c.subject_id = 1;
    c.source_id = 5;
    c.sequence_number = ++command_seq;
    c.kind = kind;
    bus.deliver(c);
    spin();
  }
  const std::vector<bus::Calibration>& calibrations() { return bus.written<bus::Calibration>(); }
  std::vector<bus::Skeleton> skeletons(std::uint32_t source) {
    std::vector<bus::Skeleton> out;
    for (const auto& s : bus.written<bus::Skeleton>())
      if (s.source_id == source) out.push_back(s);
    return out;
  }
};

bus::Calibration calibrated_message(std::uint32_t source, std::int64_t stamp) {
  bus::Calibration c;
  c.subject_id = 1;
  c.source_id = source;
  c.stamp_ns = stamp;
  c.pose = bus::CalibrationPose::AutoStill;
  c.segments[0].status = bus::SegmentCalibrationStatus::Calibrated;
  c.segments[0].sensor_id = 1;
  return c;
}

TEST(ShouldAdopt, NewestOriginWinsAndNothingElse) {
  const auto peer = calibrated_message(2, 1000);
  EXPECT_TRUE(should_adopt(peer, std::nullopt));
  EXPECT_TRUE(should_adopt(peer, CalibrationOrigin{1, 999}));
  EXPECT_TRUE(should_adopt(peer, CalibrationOrigin{1, 1000}));   // same stamp: higher source wins
  EXPECT_FALSE(should_adopt(peer, CalibrationOrigin{3, 1000}));
  EXPECT_FALSE(should_adopt(peer, CalibrationOrigin{2, 1000}));  // itself: the echo, the re-announcement
  EXPECT_FALSE(should_adopt(peer, CalibrationOrigin{1, 1001}));
  auto reset = peer;
  reset.pose = bus::CalibrationPose::None;
  EXPECT_FALSE(should_adopt(reset, std::nullopt));  // a reset is nobody else's to adopt
  auto empty = peer;
  empty.segments[0].status = bus::SegmentCalibrationStatus::Failed;
  EXPECT_FALSE(should_adopt(empty, std::nullopt));
}

TEST(StateConversion, MessageToStateAndBackKeepsTheCalibration) {
  bus::Calibration c = calibrated_message(7, 123456789);
  c.sequence_number = 4;
  c.segments[0].sensor_R_segment = bus::to_wire(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())));
  const auto back = from_state(to_state(c), default_sensor_map());
  EXPECT_EQ(origin_of(back), origin_of(c));
  EXPECT_EQ(back.sequence_number, 4u);
  EXPECT_EQ(back.segments[0], c.segments[0]);
  EXPECT_EQ(back.segments[1].status, bus::SegmentCalibrationStatus::Pending);  // mapped, not calibrated
}

TEST(FailoverNodes, StandbyAdoptsThePrimarysCalibrationAndNobodyReAdopts) {
  Pair pair(params(1, true), params(2, false));  // the standby cannot calibrate itself
  pair.calibrate();
  ASSERT_EQ(pair.calibrations().size(), 2u);  // the primary's, then the standby's re-announcement
  const bus::Calibration& first = pair.calibrations()[0];
  const bus::Calibration& again = pair.calibrations()[1];
  EXPECT_EQ(first.source_id, 1u);
  EXPECT_EQ(again, first);  // verbatim: origin, sequence, segments
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.4), 1.0);
  EXPECT_EQ(pair.calibrations().size(), 2u);  // no ping-pong
  // Same calibration, same readings: the same skeletons, frame by frame.
  const auto p = pair.skeletons(1), s = pair.skeletons(2);
  ASSERT_FALSE(s.empty());
  ASSERT_TRUE(s.back().calibrated);
  const auto& ps = p[p.size() - 1];
  const auto& ss = s[s.size() - 1];
  ASSERT_EQ(ps.frame_stamp_ns, ss.frame_stamp_ns);
  for (std::size_t j = 0; j < ps.joints.size(); ++j) {
    EXPECT_NEAR(ps.joints[j].isb_first_deg, ss.joints[j].isb_first_deg, 1e-9);
    EXPECT_NEAR(ps.joints[j].isb_third_deg, ss.joints[j].isb_third_deg, 1e-9);
  }
  const auto c = pair.standby->counters().subjects.at(1);
  EXPECT_EQ(c.calibrations_adopted, 1u);
  EXPECT_EQ(c.calibration_source_id, 1u);
  EXPECT_EQ(c.calibration_stamp_ns, first.stamp_ns);
}

TEST(FailoverNodes, ControlWithoutFollowingTheStandbyStaysUncalibrated) {
  FusionNodeParams s = params(2, false);
  s.follow_peer_calibration = false;
  Pair pair(params(1, true), s);
  pair.calibrate();
  EXPECT_EQ(pair.calibrations().size(), 1u);
  EXPECT_FALSE(pair.skeletons(2).back().calibrated);
}

TEST(FailoverNodes, ANewerCalibrationOfEitherWinsOnBoth) {
  Pair pair(params(1, true), params(2, false));
  pair.calibrate();
  ASSERT_EQ(pair.calibrations().size(), 2u);
  // A commanded recalibration: both compute a new one in the same frame (same stamp on this
  // manual clock: the higher source id wins), and both end on the same, newer than the first.
  pair.command(bus::CommandKind::StartNPoseCalibration);
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.9), 1.5);
  pair.hold(test::reference_pose(CalibrationPose::TPose, 0.9), 1.5);
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.9), 0.5);
  const auto pc = pair.primary->counters().subjects.at(1), sc = pair.standby->counters().subjects.at(1);
  EXPECT_EQ(pc.calibration_stamp_ns, sc.calibration_stamp_ns);  // the same origin in force on both
  EXPECT_EQ(pc.calibration_source_id, sc.calibration_source_id);
  EXPECT_GT(pc.calibration_stamp_ns, pair.calibrations()[0].stamp_ns);
  const auto n = pair.calibrations().size();
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.9), 1.0);
  EXPECT_EQ(pair.calibrations().size(), n);  // settled
}

TEST(FailoverNodes, AResetIsNotUndoneByThePeersOlderCalibration) {
  Pair pair(params(1, false), params(2, false));
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.4), 0.25);
  pair.command(bus::CommandKind::StartNPoseCalibration);
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.4), 1.5);
  pair.hold(test::reference_pose(CalibrationPose::TPose, 0.4), 1.5);
  ASSERT_TRUE(pair.primary->counters().subjects.at(1).calibrated);
  pair.command(bus::CommandKind::ResetCalibration);
  pair.hold(test::reference_pose(CalibrationPose::NPose, 0.4), 0.5);
  EXPECT_FALSE(pair.primary->counters().subjects.at(1).calibrated);
  EXPECT_FALSE(pair.standby->counters().subjects.at(1).calibrated);
}

TEST(FailoverNodes, StateDirRestoresTheCalibrationAtConstructionAndIgnoresJunk) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("twistmocap_failover_node_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  bus::Skeleton calibrated_frame;
  {
    Pair pair(params(1, true, dir.string()), params(2, false));
    pair.calibrate();
    ASSERT_TRUE(fs::exists(dir / "subject_1.calibration"));
    calibrated_frame = pair.skeletons(1).back();
  }
  { std::ofstream(dir / "subject_2.calibration") << "garbage"; }
  std::vector<std::string> warnings;
  FusionNodeParams p = params(1, true, dir.string());
  p.on_warning = [&](const std::string& w) { warnings.push_back(w); };
  FusionNodeParams s = params(2, false);
  s.follow_peer_calibration = false;  // only the state file can calibrate the primary
  Pair restarted(std::move(p), std::move(s));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("subject_2.calibration"), std::string::npos) << warnings[0];
  restarted.tick(test::reference_pose(CalibrationPose::NPose, 0.4));
  restarted.tick(test::reference_pose(CalibrationPose::NPose, 0.4));
  const auto sk = restarted.skeletons(1);
  ASSERT_FALSE(sk.empty());
  EXPECT_TRUE(sk.front().calibrated);  // the first skeleton
  for (std::size_t j = 0; j < sk.front().joints.size(); ++j)
    EXPECT_NEAR(sk.front().joints[j].isb_first_deg, calibrated_frame.joints[j].isb_first_deg, 1e-6);
  EXPECT_FALSE(restarted.skeletons(2).back().calibrated);  // control: no state dir there
  // A reset removes the file: a later restart must not bring the old calibration back.
  restarted.command(bus::CommandKind::ResetCalibration);
  EXPECT_FALSE(fs::exists(dir / "subject_1.calibration"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace twistmocap::nodes
