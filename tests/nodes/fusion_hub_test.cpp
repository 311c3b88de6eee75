// twistmocap/imu_hub into the fusion node, and out of the IMU node, on fake buses
// (tests/support/fake_participant.hpp): no DDS, a manual clock for the fusion.
// - The same motion delivered as hub samples and as per-sensor samples gives the same
//   Skeleton, Calibration and Status messages, value for value (including a silent sensor).
// - A hub's deadline miss / lost writer counts for the sensors its last sample carried, as the
//   per-sensor events of those sensors do.
// - Malformed hub samples (an element of another subject, more than 32 elements) are dropped
//   whole and counted; nothing of them reaches a subject, and the fusion goes on.
// - The IMU node in hub mode writes one hub sample per tick carrying exactly what per-sensor
//   mode writes per sensor.
#include <algorithm>
#include <map>
#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "support/fake_participant.hpp"
#include "support/posed_sensors.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/imu_node.hpp"

namespace twistmocap::nodes {
namespace {

constexpr std::int64_t kPeriod = 25'000'000;
constexpr std::uint32_t kSubject = 4;
constexpr std::uint32_t kHub = 77;

FusionNodeParams fast_params() {
  FusionNodeParams p;
  p.source_id = 42;
  p.calibrator = test::quick_calibrator();
  return p;
}

/// A fusion node on a fake bus, fed either per sensor (twistmocap/imu) or per hub.
struct Rig {
  test::FakeParticipant bus;
  BodyModel model = make_body_model(1.75);
  std::vector<SensorMount> mounts = make_mounts(model, default_sensor_map(), Placement::Random, 11);
  std::int64_t now = 20'000'000'000;
  std::uint64_t seq = 0;
  bool as_hub;
  FusionNode node;

  explicit Rig(bool hub) : as_hub(hub), node(bus, model, default_sensor_map(), fast_params(), [this] { return now; }) {}

  std::vector<bus::ImuSample> samples(const test::SegmentOrientations& pose, std::optional<SensorId> silent) const {
    std::vector<bus::ImuSample> out;
    for (const auto& m : mounts) {
      if (silent && m.sensor == *silent) continue;
      bus::ImuSample s;
      s.subject_id = kSubject;
      s.sensor_id = m.sensor;
      s.sequence_number = seq;
      s.sensor_stamp_ns = s.publish_stamp_ns = now;
      s.earth_R_sensor = bus::to_wire(test::earth_R_sensor(m, pose));
      s.filter_flags = bus::filter_flag::initialized;
      out.push_back(s);
    }
    return out;
  }
  void tick(const test::SegmentOrientations& pose, std::optional<SensorId> silent = {}) {
    if (as_hub) {
      bus::ImuHubSample h;
      h.subject_id = kSubject;
      h.hub_id = kHub;
      h.sequence_number = seq;
      h.publish_stamp_ns = now;
      h.samples = samples(pose, silent);
      bus.deliver(h);
    } else {
      for (const auto& s : samples(pose, silent)) bus.deliver(s);
    }
    ++seq;
    node.spin_once();
    now += kPeriod;
  }
  void hold(const test::SegmentOrientations& pose, double seconds, std::optional<SensorId> silent = {}) {
    for (int k = 0; k < static_cast<int>(seconds * 40 + 0.5); ++k) tick(pose, silent);
  }
  /// Calibration, then the left elbow flexing and extending, with one sensor silent for a while.
  void motion() {
    hold(test::reference_pose(CalibrationPose::NPose), 1.5);
    hold(test::reference_pose(CalibrationPose::TPose), 1.5);
    hold(test::reference_pose(CalibrationPose::NPose), 0.25);
    for (int k = 0; k <= 40; ++k) tick(test::left_elbow_flexed(2.0 * k));
    hold(test::left_elbow_flexed(80.0), 0.5, SensorId{5});
    for (int k = 40; k >= 0; --k) tick(test::left_elbow_flexed(2.0 * k));
  }
  /// What the transport says about the sensors (per sensor) or the hub carrying them.
  void event(bus::ReaderEventKind kind, const std::vector<SensorId>& sensors) {
    bus::ReaderEvent e;
    e.kind = kind;
    if (as_hub) {
      e.key = {kSubject, kHub};
      bus.deliver_event<bus::ImuHubSample>(e);
    } else {
      for (SensorId s : sensors) {
        e.key = {kSubject, s};
        bus.deliver_event<bus::ImuSample>(e);
      }
    }
  }
};

std::vector<SensorId> all_sensors(const Rig& r) {
  std::vector<SensorId> ids;
  for (const auto& m : r.mounts) ids.push_back(m.sensor);
  return ids;
}

TEST(FusionHub, HubSamplesGiveTheSameMessagesAsPerSensorSamples) {
  Rig per_sensor(false), hub(true);
  per_sensor.motion();
  hub.motion();

  const auto& a = per_sensor.bus.written<bus::Skeleton>();
  const auto& b = hub.bus.written<bus::Skeleton>();
  ASSERT_EQ(a.size(), static_cast<std::size_t>(per_sensor.seq));  // one per tick, none lost
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(b[k], a[k]) << "frame " << k;
  // It is a real motion, calibrated, with the silent sensor flagged: not trivially equal.
  EXPECT_TRUE(a.back().calibrated);
  EXPECT_NEAR(a[a.size() - 31].joints[index(JointId::LeftElbow)].isb_first_deg, 60.0, 1e-5);  // extending, k = 30
  EXPECT_TRUE(std::any_of(a.begin(), a.end(),
                          [](const bus::Skeleton& s) { return s.segments[index(SegmentId::LeftForearm)].stale; }));
  EXPECT_EQ(hub.bus.written<bus::Calibration>(), per_sensor.bus.written<bus::Calibration>());
  ASSERT_FALSE(hub.bus.written<bus::Calibration>().empty());
  EXPECT_EQ(hub.bus.written<bus::Status>(), per_sensor.bus.written<bus::Status>());

  const FusionCounters ca = per_sensor.node.counters(), cb = hub.node.counters();
  EXPECT_EQ(cb.samples_received, ca.samples_received);
  EXPECT_EQ(cb.subjects.at(kSubject).samples, ca.subjects.at(kSubject).samples);
  EXPECT_EQ(cb.subjects.at(kSubject).frames, ca.subjects.at(kSubject).frames);
  EXPECT_EQ(cb.hub_samples_received, hub.seq);
  EXPECT_EQ(cb.hub_samples_rejected, 0u);
  EXPECT_EQ(ca.hub_samples_received, 0u);
}

// A hub that stops: its deadline miss and its lost writer mark every sensor of its last sample,
// exactly as the per-sensor events of those sensors do.
TEST(FusionHub, HubEventsMarkTheSensorsOfItsLastSample) {
  Rig per_sensor(false), hub(true);
  const SensorId left_out = 12;  // not in the hub's last sample: no event for it
  for (Rig* r : {&per_sensor, &hub}) {
    r->hold(test::reference_pose(CalibrationPose::NPose), 0.5);
    r->hold(test::reference_pose(CalibrationPose::NPose), 0.25, left_out);
    std::vector<SensorId> carried;
    for (SensorId s : all_sensors(*r))
      if (s != left_out) carried.push_back(s);
    r->event(bus::ReaderEventKind::DeadlineMissed, carried);
    r->node.spin_once();
    r->event(bus::ReaderEventKind::InstanceNoWriters, carried);
    r->node.spin_once();
  }
  bus::Command status;
  status.subject_id = kSubject;
  status.source_id = 5;
  status.sequence_number = 1;
  status.kind = bus::CommandKind::RequestStatus;
  per_sensor.bus.deliver(status);
  hub.bus.deliver(status);
  per_sensor.node.spin_once();
  hub.node.spin_once();

  const bus::Status& sa = per_sensor.bus.written<bus::Status>().back();
  const bus::Status& sb = hub.bus.written<bus::Status>().back();
  EXPECT_EQ(sb, sa);
  for (const auto& m : hub.mounts) {
    const bus::SensorHealth& h = sb.sensors[index(m.segment)];
    // The carried sensors: the transport's one report. The left-out one: no report, but the
    // fusion's own count of its 0.25 s of silence (5 periods of 50 ms).
    EXPECT_EQ(h.deadline_missed, m.sensor == left_out ? 5u : 1u) << "sensor " << m.sensor;
    EXPECT_EQ(h.alive, m.sensor == left_out) << "sensor " << m.sensor;
  }
}

TEST(FusionHub, EventsOfAnUnknownHubChangeNothing) {
  Rig hub(true);
  hub.hold(test::reference_pose(CalibrationPose::NPose), 0.25);
  bus::ReaderEvent e;
  e.kind = bus::ReaderEventKind::InstanceNoWriters;
  e.key = {kSubject, kHub + 1};  // another hub of the subject, never seen
  hub.bus.deliver_event<bus::ImuHubSample>(e);
  e.key = {kSubject + 1, kHub};  // another subject
  hub.bus.deliver_event<bus::ImuHubSample>(e);
  hub.hold(test::reference_pose(CalibrationPose::NPose), 0.05);
  const bus::Status& st = hub.bus.written<bus::Status>().back();
  for (const auto& h : st.sensors) {
    EXPECT_TRUE(h.alive) << h.sensor_id;
    EXPECT_EQ(h.deadline_missed, 0u) << h.sensor_id;
  }
}

TEST(FusionHub, MalformedHubSamplesAreCountedAndDroppedWhole) {
  Rig hub(true);
  hub.hold(test::reference_pose(CalibrationPose::NPose), 0.25);
  const FusionCounters before = hub.node.counters();

  // One element of another subject: the whole hub sample goes.
  bus::ImuHubSample foreign;
  foreign.subject_id = kSubject;
  foreign.hub_id = kHub;
  foreign.samples = hub.samples(test::reference_pose(CalibrationPose::NPose), {});
  for (auto& s : foreign.samples) s.sequence_number = 1'000'000;
  foreign.samples[3].subject_id = kSubject + 1;
  hub.bus.deliver(foreign);
  // 33 elements (the wire bound is 32), all of the right subject.
  bus::ImuHubSample too_long = foreign;
  too_long.samples[3].subject_id = kSubject;
  while (too_long.samples.size() <= bus::kMaxHubSamples) too_long.samples.push_back(too_long.samples.front());
  hub.bus.deliver(too_long);
  // A hub sample for a subject none of whose elements claims it.
  bus::ImuHubSample mismatched = foreign;
  mismatched.subject_id = kSubject + 9;
  for (auto& s : mismatched.samples) s.subject_id = kSubject;
  hub.bus.deliver(mismatched);
  hub.node.spin_once();

  const FusionCounters after = hub.node.counters();
  EXPECT_EQ(after.hub_samples_rejected, 3u);
  EXPECT_EQ(after.hub_samples_received, before.hub_samples_received + 3);
  EXPECT_EQ(after.samples_received, before.samples_received);  // no element got through
  EXPECT_EQ(after.subjects.at(kSubject).samples, before.subjects.at(kSubject).samples);
  EXPECT_EQ(after.subjects.count(kSubject + 1), 0u);
  EXPECT_EQ(after.subjects.count(kSubject + 9), 0u);

  // Exactly 32 is fine (the bound), and the fusion goes on as before.
  const std::size_t frames = hub.bus.written<bus::Skeleton>().size();
  hub.hold(test::reference_pose(CalibrationPose::NPose), 0.25);
  EXPECT_EQ(hub.bus.written<bus::Skeleton>().size(), frames + 10);
  EXPECT_EQ(hub.node.counters().hub_samples_rejected, 3u);
  EXPECT_EQ(hub.node.counters().subjects.at(kSubject).rejected, 0u);
}

TEST(FusionHub, ThirtyTwoElementsAreAccepted) {
  Rig hub(true);
  bus::ImuHubSample h;
  h.subject_id = kSubject;
  h.hub_id = kHub;
  h.samples = hub.samples(test::reference_pose(CalibrationPose::NPose), {});
  // 15 mapped sensors and 17 unknown ones: the hub is well formed; the unknown sensors are the
  // fusion's ordinary rejections, counted per subject as per-sensor samples of them would be.
  for (std::uint32_t id = 100; h.samples.size() < bus::kMaxHubSamples; ++id) {
    bus::ImuSample s = h.samples.front();
    s.sensor_id = id;
    h.samples.push_back(s);
  }
  hub.bus.deliver(h);
  hub.node.spin_once();
  const FusionCounters c = hub.node.counters();
  EXPECT_EQ(c.hub_samples_rejected, 0u);
  EXPECT_EQ(c.samples_received, bus::kMaxHubSamples);
}

// ---- the IMU node in hub mode ----------------------------------------------------------------

/// Runs an IMU node (quaternion source, real time) on its own fake bus for `seconds`.
struct ImuRun {
  test::FakeParticipant bus;
  ImuNode node;
  ImuRun(std::shared_ptr<const BodyModel> model, std::shared_ptr<const MotionSource> motion,
         std::vector<SensorMount> mounts, ImuNodeParams p)
      : node(bus, std::move(model), std::move(motion), std::move(mounts), p) {}
};

TEST(ImuNodeHub, OneHubSamplePerTickCarriesWhatPerSensorModeWrites) {
  auto model = std::make_shared<const BodyModel>(make_body_model(1.75));
  BuiltinMotionParams mp;
  mp.start_position_m.z() = standing_root_height(*model);
  std::shared_ptr<const MotionSource> motion = make_builtin_motion("full_body", mp);
  ASSERT_TRUE(motion);
  const auto mounts = make_mounts(*model, default_sensor_map(), Placement::Random, 5);
  ImuNodeParams p;
  p.source = ImuSource::Quaternion;
  p.subject_id = 3;
  p.duration_s = 0.25;
  // Both on one motion clock starting at one grid point ahead: the same ticks, equal samples.
  p.motion_epoch_ns = next_grid_point(realtime_ns() + 100'000'000, kPeriod);
  p.stop_sensor = SensorId{7};        // silent from 0.1 s on: left out of the hub samples
  p.stop_at_s = 0.1;
  ImuNodeParams hp = p;
  hp.hub = true;
  hp.hub_id = 9;
  ImuRun per_sensor(model, motion, mounts, p), hub(model, motion, mounts, hp);
  std::thread t([&] { per_sensor.node.run(); });
  hub.node.run();
  t.join();

  EXPECT_TRUE(per_sensor.bus.written<bus::ImuHubSample>().empty());
  EXPECT_TRUE(hub.bus.written<bus::ImuSample>().empty());
  const auto& hubs = hub.bus.written<bus::ImuHubSample>();
  ASSERT_EQ(hubs.size(), 10u);  // 0.25 s at 40 Hz
  EXPECT_EQ(hubs.front().samples.at(0).sensor_stamp_ns, *p.motion_epoch_ns);
  const ImuNodeCounters c = hub.node.counters();
  EXPECT_EQ(c.hub_samples_published, hubs.size());
  std::size_t elements = 0;
  std::map<std::int64_t, std::vector<bus::ImuSample>> per_tick;  // per-sensor mode, by sensor stamp
  for (bus::ImuSample s : per_sensor.bus.written<bus::ImuSample>()) {
    s.publish_stamp_ns = 0;
    per_tick[s.sensor_stamp_ns].push_back(s);
  }
  std::size_t compared = 0;
  for (std::size_t k = 0; k < hubs.size(); ++k) {
    const bus::ImuHubSample& h = hubs[k];
    EXPECT_EQ(h.subject_id, 3u);
    EXPECT_EQ(h.hub_id, 9u);
    EXPECT_EQ(h.sequence_number, k);
    elements += h.samples.size();
    const std::int64_t tick = h.samples.at(0).sensor_stamp_ns;
    const bool stopped = tick - *p.motion_epoch_ns >= 100'000'000;
    EXPECT_EQ(h.samples.size(), stopped ? 14u : 15u) << "hub sample " << k;
    std::vector<bus::ImuSample> elems;
    for (bus::ImuSample s : h.samples) {
      EXPECT_EQ(s.subject_id, h.subject_id);
      EXPECT_EQ(s.publish_stamp_ns, h.publish_stamp_ns);
      EXPECT_EQ(s.sensor_stamp_ns, tick);
      s.publish_stamp_ns = 0;
      elems.push_back(s);
    }
    if (const auto it = per_tick.find(tick); it != per_tick.end()) {
      EXPECT_EQ(elems, it->second) << "tick " << tick;
      ++compared;
    }
  }
  EXPECT_EQ(c.samples_published, elements);
  EXPECT_EQ(compared, hubs.size());
  EXPECT_EQ(per_tick.size(), hubs.size());
}

TEST(ImuNodeHub, MoreThanThirtyTwoSensorsAreRefused) {
  auto model = std::make_shared<const BodyModel>(make_body_model(1.75));
  std::shared_ptr<const MotionSource> motion = make_builtin_motion("full_body", BuiltinMotionParams{});
  auto mounts = make_mounts(*model, default_sensor_map(), Placement::Tidy, 1);
  const auto base = mounts;
  for (std::uint32_t copy = 1; mounts.size() <= bus::kMaxHubSamples; ++copy)
    for (SensorMount m : base) {
      m.sensor += 100 * copy;
      mounts.push_back(m);
    }
  ImuNodeParams p;
  p.source = ImuSource::Quaternion;
  p.hub = true;
  test::FakeParticipant bus;
  EXPECT_THROW(ImuNode(bus, model, motion, mounts, p), std::invalid_argument);
  p.hub = false;
  EXPECT_NO_THROW(ImuNode(bus, model, motion, mounts, p));
}

}  // namespace
}  // namespace twistmocap::nodes
