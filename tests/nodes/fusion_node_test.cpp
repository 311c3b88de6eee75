// The fusion node on a fake bus (tests/support/fake_participant.hpp): what it writes for what it
// is given — Skeleton, Calibration and Status messages with exact values, two subjects,
// commands, transport events — on a manual clock, driven by spin_once(). No DDS, no sleeps.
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

FusionNodeParams fast_params(bool auto_calibrate) {
  FusionNodeParams p;
  p.source_id = 42;
  p.calibrator = test::quick_calibrator();
  p.auto_calibrate = auto_calibrate;
  return p;
}

struct Wearer {
  std::uint32_t subject = 1;
  double facing_rad = 0.0;
  std::vector<SensorMount> mounts;
  std::uint64_t seq = 0;
};

struct Rig {
  test::FakeParticipant bus;
  BodyModel model = make_body_model(1.75);
  std::int64_t now = 10'000'000'000;
  FusionNode node;
  std::uint64_t command_seq = 0;

  explicit Rig(FusionNodeParams p)
      : node(bus, model, default_sensor_map(), std::move(p), [this] { return now; }) {}

  Wearer wearer(std::uint32_t subject, double facing, std::uint64_t seed) {
    return {subject, facing, make_mounts(model, default_sensor_map(), Placement::Random, seed), 0};
  }
  /// One tick of every wearer's sensors (except `silent`) in their poses, then spin.
  void tick(std::vector<std::pair<Wearer*, test::SegmentOrientations>> poses, std::optional<SensorId> silent = {}) {
    for (auto& [w, pose] : poses) {
      for (const auto& m : w->mounts) {
        if (silent && m.sensor == *silent) continue;
        bus::ImuSample s;
        s.subject_id = w->subject;
        s.sensor_id = m.sensor;
        s.sequence_number = w->seq;
        s.sensor_stamp_ns = s.publish_stamp_ns = now;
        s.earth_R_sensor = bus::to_wire(test::earth_R_sensor(m, pose));
        s.filter_flags = bus::filter_flag::initialized;
        bus.deliver(s);
      }
      ++w->seq;
    }
    node.spin_once();
    now += kPeriod;
  }
  void hold(Wearer& w, const test::SegmentOrientations& pose, double seconds, std::optional<SensorId> silent = {}) {
    for (int k = 0; k < static_cast<int>(seconds * 40 + 0.5); ++k) tick({{&w, pose}}, silent);
  }
  void calibrate(Wearer& w) {
    hold(w, test::reference_pose(CalibrationPose::NPose, w.facing_rad), 1.5);
    hold(w, test::reference_pose(CalibrationPose::TPose, w.facing_rad), 1.5);
    hold(w, test::reference_pose(CalibrationPose::NPose, w.facing_rad), 0.25);
  }
  void command(std::uint32_t subject, bus::CommandKind kind) {
    bus::Command c;
    c.subject_id = subject;
    c.source_id = 5;
    c.sequence_number = ++command_seq;
    c.kind = kind;
    bus.deliver(c);
    node.spin_once();
  }
  std::vector<bus::Skeleton> skeletons(std::uint32_t subject) {
    std::vector<bus::Skeleton> out;
    for (const auto& s : bus.written<bus::Skeleton>())
      if (s.subject_id == subject) out.push_back(s);
    return out;
  }
  const bus::Status& last_status() { return bus.written<bus::Status>().back(); }
};

double angle_to_identity(const bus::Quaternion& q) {
  return bus::to_eigen(q).angularDistance(Eigen::Quaterniond::Identity());
}

TEST(FusionNodeOnFakeBus, TwoSubjectsAreCalibratedAndPublishedSeparately) {
  Rig rig(fast_params(true));
  Wearer a = rig.wearer(1, 0.3, 1), b = rig.wearer(2, -2.0, 2);
  for (int k = 0; k < 60; ++k)
    rig.tick({{&a, test::reference_pose(CalibrationPose::NPose, 0.3)}, {&b, test::reference_pose(CalibrationPose::NPose, -2.0)}});
  for (int k = 0; k < 60; ++k)
    rig.tick({{&a, test::reference_pose(CalibrationPose::TPose, 0.3)}, {&b, test::reference_pose(CalibrationPose::TPose, -2.0)}});
  for (int k = 0; k < 20; ++k)
    rig.tick({{&a, test::left_elbow_flexed(45.0, 0.3)}, {&b, test::reference_pose(CalibrationPose::NPose, -2.0)}});

  const auto& cals = rig.bus.written<bus::Calibration>();
  ASSERT_EQ(cals.size(), 2u);
  for (const auto& c : cals) {
    EXPECT_EQ(c.source_id, 42u);
    EXPECT_EQ(c.sequence_number, 1u);
    EXPECT_EQ(c.pose, bus::CalibrationPose::AutoStill);
    for (const auto& s : c.segments) EXPECT_EQ(s.status, bus::SegmentCalibrationStatus::Calibrated);
  }
  const auto sa = rig.skeletons(1), sb = rig.skeletons(2);
  ASSERT_EQ(sa.size(), 140u);  // one per tick each, none lost
  ASSERT_EQ(sb.size(), 140u);
  for (std::size_t k = 1; k < sa.size(); ++k) EXPECT_EQ(sa[k].frame_sequence, sa[k - 1].frame_sequence + 1);
  const bus::Skeleton& ka = sa.back();
  const bus::Skeleton& kb = sb.back();
  EXPECT_EQ(ka.fusion_state, bus::FusionState::Tracking);
  EXPECT_TRUE(ka.calibrated);
  EXPECT_EQ(ka.source_id, 42u);
  EXPECT_EQ(ka.fusion_publish_stamp_ns, rig.now - kPeriod);
  EXPECT_EQ(ka.frame_stamp_ns, rig.now - kPeriod);
  const auto& elbow = ka.joints[index(JointId::LeftElbow)];
  EXPECT_NEAR(elbow.isb_first_deg, 45.0, 1e-5);
  EXPECT_TRUE(elbow.isb_valid);
  EXPECT_NEAR(elbow.twist_angle_deg, 45.0, 1e-5);
  EXPECT_NEAR(kb.joints[index(JointId::LeftElbow)].isb_first_deg, 0.0, 1e-5);
  EXPECT_LT(angle_to_identity(kb.segments[index(SegmentId::Pelvis)].world_R_segment), 1e-7);
  for (const auto& s : kb.segments) EXPECT_TRUE(s.valid);

  const FusionCounters c = rig.node.counters();
  ASSERT_EQ(c.subjects.size(), 2u);
  EXPECT_EQ(c.subjects.at(1).frames, 140u);
  EXPECT_EQ(c.subjects.at(2).samples, 140u * 15);
  EXPECT_EQ(c.subjects.at(2).calibrations, 1u);
  EXPECT_EQ(c.samples_received, 2u * 140 * 15);
}

TEST(FusionNodeOnFakeBus, CommandsCalibrateReZeroAndResetWithTheirCalibrationMessages) {
  Rig rig(fast_params(false));
  // A command before any sample creates the subject.
  rig.command(3, bus::CommandKind::StartNPoseCalibration);
  EXPECT_TRUE(rig.bus.written<bus::Calibration>().empty());
  Wearer w = rig.wearer(3, 1.0, 3);
  rig.calibrate(w);
  {
    const auto& cals = rig.bus.written<bus::Calibration>();
    ASSERT_EQ(cals.size(), 1u);
    EXPECT_EQ(cals[0].pose, bus::CalibrationPose::NPose);
    EXPECT_EQ(cals[0].subject_id, 3u);
    // The mount rotations on the wire are the true ones.
    for (const auto& m : w.mounts)
      EXPECT_LT(bus::to_eigen(cals[0].segments[index(m.segment)].sensor_R_segment).angularDistance(m.sensor_R_segment), 1e-7);
  }
  // The subject turns; re-zero makes the new facing world x.
  rig.hold(w, test::reference_pose(CalibrationPose::NPose, 2.5), 0.25);
  EXPECT_GT(angle_to_identity(rig.skeletons(3).back().segments[0].world_R_segment), 1.4);
  rig.command(3, bus::CommandKind::ReZeroHeading);
  {
    const auto& cals = rig.bus.written<bus::Calibration>();
    ASSERT_EQ(cals.size(), 2u);
    EXPECT_EQ(cals[1].sequence_number, 2u);
    EXPECT_EQ(cals[1].pose, bus::CalibrationPose::NPose);
    for (const auto& s : cals[1].segments) EXPECT_EQ(s.status, bus::SegmentCalibrationStatus::Calibrated);
  }
  rig.hold(w, test::reference_pose(CalibrationPose::NPose, 2.5), 0.25);
  EXPECT_LT(angle_to_identity(rig.skeletons(3).back().segments[0].world_R_segment), 1e-7);
  // Reset: a Calibration without calibration, the skeleton uncalibrated.
  rig.command(3, bus::CommandKind::ResetCalibration);
  {
    const auto& cals = rig.bus.written<bus::Calibration>();
    ASSERT_EQ(cals.size(), 3u);
    EXPECT_EQ(cals[2].sequence_number, 3u);
    EXPECT_EQ(cals[2].pose, bus::CalibrationPose::None);
    for (const auto& s : cals[2].segments) EXPECT_EQ(s.status, bus::SegmentCalibrationStatus::Pending);
  }
  rig.hold(w, test::reference_pose(CalibrationPose::NPose, 2.5), 0.1);
  EXPECT_FALSE(rig.skeletons(3).back().calibrated);
  EXPECT_EQ(rig.skeletons(3).back().fusion_state, bus::FusionState::Uncalibrated);
  // A repeated command (same source and sequence) is ignored.
  bus::Command again;
  again.subject_id = 3;
  again.source_id = 5;
  again.sequence_number = rig.command_seq;
  again.kind = bus::CommandKind::ResetCalibration;
  rig.bus.deliver(again);
  rig.node.spin_once();
  EXPECT_EQ(rig.bus.written<bus::Calibration>().size(), 3u);
}

TEST(FusionNodeOnFakeBus, StatusReportsBadSamplesStaleSensorsAndTransportEvents) {
  Rig rig(fast_params(true));
  Wearer w = rig.wearer(1, 0.0, 4);
  rig.calibrate(w);
  const SensorId stopped = 5;  // left forearm
  const auto pose = test::reference_pose(CalibrationPose::NPose, 0.0);
  // Bad samples of sensor 9: NaN and non-unit; one of a sensor not in the map.
  bus::ImuSample bad;
  bad.subject_id = 1;
  bad.sensor_id = 9;
  bad.sequence_number = 100'000;
  bad.sensor_stamp_ns = rig.now;
  bad.earth_R_sensor = {std::numeric_limits<double>::quiet_NaN(), 0, 0, 0};
  rig.bus.deliver(bad);
  bad.sequence_number++;
  bad.earth_R_sensor = {2.0, 0, 0, 0};
  rig.bus.deliver(bad);
  bad.sensor_id = 99;
  bad.earth_R_sensor = {1.0, 0, 0, 0};
  rig.bus.deliver(bad);
  bus::ReaderEvent e;
  e.kind = bus::ReaderEventKind::DeadlineMissed;
  e.key = {1, stopped};
  rig.bus.deliver_event<bus::ImuSample>(e);
  rig.hold(w, pose, 0.5, stopped);
  e.kind = bus::ReaderEventKind::InstanceNoWriters;
  rig.bus.deliver_event<bus::ImuSample>(e);
  rig.command(1, bus::CommandKind::RequestStatus);  // written at once, whatever the last one was

  const bus::Status& st = rig.last_status();
  EXPECT_EQ(st.subject_id, 1u);
  EXPECT_EQ(st.source_id, 42u);
  EXPECT_EQ(st.fusion_state, bus::FusionState::Degraded);
  EXPECT_EQ(st.rejected_unknown_sensor, 1u);
  const bus::SensorHealth& h9 = st.sensors[index(*default_sensor_map().segment_of(9))];
  EXPECT_EQ(h9.sensor_id, 9u);
  EXPECT_EQ(h9.rejected_nan, 1u);
  EXPECT_EQ(h9.rejected_non_unit, 1u);
  EXPECT_EQ(h9.received, h9.accepted + 2);
  const bus::SensorHealth& h5 = st.sensors[index(SegmentId::LeftForearm)];
  EXPECT_TRUE(h5.stale);
  EXPECT_FALSE(h5.alive);
  // The transport's report, plus the fusion's own count: 0.5 s of silence = 10 periods of 50 ms.
  EXPECT_EQ(h5.deadline_missed, 1u + 10u);
  EXPECT_FALSE(st.sensors[index(SegmentId::RightForearm)].stale);
  EXPECT_TRUE(st.sensors[index(SegmentId::RightForearm)].alive);
  EXPECT_EQ(st.frames_published, rig.skeletons(1).size());
  // The skeleton flags the stale segment, and the bad samples changed no pose.
  const std::vector<bus::Skeleton> all = rig.skeletons(1);
  const bus::Skeleton& k = all.back();
  EXPECT_TRUE(k.segments[index(SegmentId::LeftForearm)].stale);
  EXPECT_FALSE(k.segments[index(SegmentId::RightThigh)].stale);
  EXPECT_LT(angle_to_identity(k.segments[index(SegmentId::RightThigh)].world_R_segment), 1e-7);
}

TEST(FusionNodeOnFakeBus, ServesOnlyItsSubjects) {
  FusionNodeParams p = fast_params(true);
  p.subjects = {2};
  Rig rig(p);
  Wearer one = rig.wearer(1, 0.0, 1), two = rig.wearer(2, 0.0, 2);
  for (int k = 0; k < 10; ++k)
    rig.tick({{&one, test::reference_pose(CalibrationPose::NPose)}, {&two, test::reference_pose(CalibrationPose::NPose)}});
  rig.command(1, bus::CommandKind::StartTPoseCalibration);
  EXPECT_TRUE(rig.skeletons(1).empty());
  EXPECT_EQ(rig.skeletons(2).size(), 10u);
  const FusionCounters c = rig.node.counters();
  EXPECT_EQ(c.samples_ignored, 150u);
  EXPECT_EQ(c.subjects.count(1), 0u);
}

TEST(FusionMessages, EnumMappingsAreOneToOne) {
  EXPECT_EQ(to_message(std::optional<CalibrationStart>{}), bus::CalibrationPose::None);
  EXPECT_EQ(to_message(CalibrationStart::Auto), bus::CalibrationPose::AutoStill);
  EXPECT_EQ(to_message(CalibrationStart::TPose), bus::CalibrationPose::TPose);
  EXPECT_EQ(to_message(CalibrationStart::NPose), bus::CalibrationPose::NPose);
  EXPECT_EQ(to_message(FusionState::Degraded), bus::FusionState::Degraded);
  EXPECT_EQ(to_message(FusionState::Uncalibrated), bus::FusionState::Uncalibrated);
  EXPECT_EQ(to_message(SegmentCalibrationStatus::NotStill), bus::SegmentCalibrationStatus::Failed);
  bus::Command c;
  c.kind = bus::CommandKind::None;
  EXPECT_FALSE(from_message(c));
  c.kind = bus::CommandKind::ReZeroHeading;
  c.hold_s = 1.5;
  ASSERT_TRUE(from_message(c));
  EXPECT_EQ(from_message(c)->kind, FusionCommandKind::ReZeroHeading);
  EXPECT_EQ(from_message(c)->hold_s, 1.5);
}

}  // namespace
}  // namespace twistmocap::nodes
