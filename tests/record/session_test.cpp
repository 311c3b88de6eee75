// The session layout (nodes/session.hpp) and the recorder node (nodes/recorder_node.hpp) on the
// in-process fake participant: what goes in comes out of the file, decoded, in order, stamped,
// gaps counted; a copy taken while recording (what a SIGKILL leaves) reads up to the last flush.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "support/fake_participant.hpp"
#include "twistmocap/bus/qos.hpp"
#include "twistmocap/io/mcap_reader.hpp"
#include "twistmocap/nodes/recorder_node.hpp"
#include "twistmocap/nodes/session.hpp"

namespace twistmocap {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("twistmocap_session_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(SessionLayout, ChannelTopicIsTheRosName) {
  EXPECT_EQ(nodes::session_topic("twistmocap/imu"), "/twistmocap/imu");
  EXPECT_EQ(nodes::session_topic("rt/tf"), "/tf");
  EXPECT_EQ(nodes::session_topic("rt/twistmocap/subject1/joint_states"), "/twistmocap/subject1/joint_states");
  EXPECT_EQ(nodes::session_topic("/already"), "/already");
}

TEST(SessionLayout, OfferedQosProfilesInRosbag2IntegerForm) {
  // ImuStream: best effort, volatile, keep last 4, deadline 50 ms, liveliness lease 1 s.
  const std::string expected =
      "- history: 1\n  depth: 4\n  reliability: 2\n  durability: 2\n"
      "  deadline:\n    sec: 0\n    nsec: 50000000\n"
      "  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n"
      "  liveliness: 1\n"
      "  liveliness_lease_duration:\n    sec: 1\n    nsec: 0\n"
      "  avoid_ros_namespace_conventions: false\n";
  EXPECT_EQ(nodes::offered_qos_profiles_yaml(bus::qos_spec(bus::QosProfile::ImuStream)), expected);
  const std::string latched = nodes::offered_qos_profiles_yaml(bus::qos_spec(bus::QosProfile::CalibrationLatched));
  EXPECT_NE(latched.find("  reliability: 1\n  durability: 1\n"), std::string::npos) << latched;
  EXPECT_NE(latched.find("  deadline:\n    sec: 9223372036\n    nsec: 854775807\n"), std::string::npos) << latched;
}

TEST(SessionLayout, MetadataRoundTrip) {
  nodes::SessionMetadata m;
  m.subject_ids = {3, 7};
  m.height_m = 1.683;
  m.body_model_yaml = "version: 1\nheight_m: 1.683\n";
  m.sensor_map_yaml = "sensors:\n  1: pelvis\n";
  m.notes = "left knee, brace";
  m.trials = {"walk 1", "walk 2"};
  m.vendor = "cyclone";
  m.domain = 12;
  m.start_time_ns = 1'797'372'555'123'456'789;
  m.twistmocap_version = "9.9";
  m.ros2 = true;
  const auto r = nodes::SessionMetadata::from_record(m.to_record(), "x");
  EXPECT_EQ(r.subject_ids, m.subject_ids);
  EXPECT_EQ(r.height_m, m.height_m);
  EXPECT_EQ(r.body_model_yaml, m.body_model_yaml);
  EXPECT_EQ(r.sensor_map_yaml, m.sensor_map_yaml);
  EXPECT_EQ(r.notes, m.notes);
  EXPECT_EQ(r.trials, m.trials);
  EXPECT_EQ(r.vendor, m.vendor);
  EXPECT_EQ(r.domain, m.domain);
  EXPECT_EQ(r.start_time_ns, m.start_time_ns);
  EXPECT_EQ(r.twistmocap_version, "9.9");
  EXPECT_TRUE(r.ros2);
  auto bad = m.to_record();
  bad["height_m"] = "tall";
  EXPECT_THROW(nodes::SessionMetadata::from_record(bad, "x"), std::exception);
}

bus::ImuSample imu(std::uint32_t sensor, std::uint64_t seq) {
  bus::ImuSample s;
  s.subject_id = 1;
  s.sensor_id = sensor;
  s.sequence_number = seq;
  s.sensor_stamp_ns = 1'000'000'000'000 + static_cast<std::int64_t>(seq) * 25'000'000;
  s.publish_stamp_ns = s.sensor_stamp_ns + 1000 + sensor;
  s.earth_R_sensor = {0.5, 0.5, -0.5, 0.5};
  s.has_gyro = true;
  s.gyro_rad_s = {0.1 * sensor, -0.2, static_cast<double>(seq)};
  return s;
}

TEST(RecorderNode, RecordsEveryMessageDecodedInOrderAndCountsGaps) {
  const std::string path = temp_path("record.mcap");
  test::FakeParticipant bus;
  nodes::RecorderNodeParams p;
  p.path = path;
  p.metadata.subject_ids = {1};
  p.metadata.notes = "unit test";
  std::int64_t now = 5'000'000'000;
  nodes::RecorderNode node(bus, p, [&now] { return now++; });  // called under the node's lock only
  node.start();
  std::vector<bus::ImuSample> sent;
  for (std::uint64_t k = 0; k < 10; ++k)
    for (std::uint32_t sensor : {1u, 2u}) {
      if (sensor == 2 && (k == 5 || k == 6)) continue;  // two samples of sensor 2 lost on the way
      sent.push_back(imu(sensor, k));
      bus.deliver(sent.back());
    }
  bus::Skeleton sk;
  sk.subject_id = 1;
  sk.frame_sequence = 4;
  sk.fusion_publish_stamp_ns = 42;
  sk.segments[3].world_R_segment = {0.0, 1.0, 0.0, 0.0};
  bus.deliver(sk);
  bus::Calibration cal;
  cal.subject_id = 1;
  cal.sequence_number = 1;
  cal.stamp_ns = 41;
  cal.segments[0].status = bus::SegmentCalibrationStatus::Calibrated;
  bus.deliver(cal);
  bus::Command cmd;
  cmd.subject_id = 1;
  cmd.kind = bus::CommandKind::ReZeroHeading;
  cmd.stamp_ns = 43;
  bus.deliver(cmd);
  const std::uint64_t total = sent.size() + 3;
  ASSERT_TRUE(node.wait_written(total, 10s));
  node.stop();
  node.join();
  ASSERT_TRUE(node.closed());
  EXPECT_EQ(node.error(), "");
  const nodes::RecorderCounters c = node.counters();
  const auto& imu_c = c.topics.at("twistmocap/imu");
  EXPECT_EQ(imu_c.received, sent.size());
  EXPECT_EQ(imu_c.written, sent.size());
  EXPECT_EQ(imu_c.sequence_gaps, 1u);
  EXPECT_EQ(imu_c.missing, 2u);
  EXPECT_EQ(c.messages_written, total);

  const nodes::SessionContents s = nodes::read_session(path);
  EXPECT_FALSE(s.truncated);
  ASSERT_TRUE(s.metadata);
  EXPECT_EQ(s.metadata->notes, "unit test");
  EXPECT_EQ(s.metadata->subject_ids, std::vector<std::uint32_t>{1});
  ASSERT_EQ(s.imu.size(), sent.size());
  std::uint64_t last_log = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(s.imu[i].message, sent[i]) << i;
    EXPECT_EQ(s.imu[i].publish_time_ns, static_cast<std::uint64_t>(sent[i].publish_stamp_ns));
    EXPECT_EQ(s.imu[i].sequence, i);  // the channel's own counter
    EXPECT_GT(s.imu[i].log_time_ns, last_log);
    last_log = s.imu[i].log_time_ns;
  }
  ASSERT_EQ(s.skeletons.size(), 1u);
  EXPECT_EQ(s.skeletons[0].message, sk);
  EXPECT_EQ(s.skeletons[0].publish_time_ns, 42u);
  ASSERT_EQ(s.calibrations.size(), 1u);
  EXPECT_EQ(s.calibrations[0].message, cal);
  ASSERT_EQ(s.commands.size(), 1u);
  EXPECT_EQ(s.commands[0].message, cmd);
  EXPECT_EQ(s.messages_per_topic.at("/twistmocap/imu"), sent.size());
  const auto by_sensor = nodes::imu_by_sensor(s, 1);
  ASSERT_EQ(by_sensor.size(), 2u);
  EXPECT_EQ(by_sensor.at(2).size(), 8u);

  // The channel metadata rosbag2 reads.
  const io::McapReader r(path);
  bool found = false;
  for (const auto& [id, ch] : r.channels())
    if (ch.topic == "/twistmocap/imu") {
      found = true;
      EXPECT_EQ(ch.message_encoding, "cdr");
      EXPECT_EQ(ch.metadata.at("offered_qos_profiles"),
                nodes::offered_qos_profiles_yaml(bus::qos_spec(bus::QosProfile::ImuStream)));
      EXPECT_EQ(r.schemas().at(ch.schema_id).encoding, "ros2msg");
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(r.profile(), "ros2");
  fs::remove(path);
}

TEST(RecorderNode, HubSamplesAreRecordedAsSentAndReadBackAsTheirSensorsSamples) {
  const std::string path = temp_path("record_hub.mcap");
  test::FakeParticipant bus;
  nodes::RecorderNodeParams p;
  p.path = path;
  std::int64_t now = 5'000'000'000;
  nodes::RecorderNode node(bus, p, [&now] { return now++; });
  node.start();
  std::vector<bus::ImuHubSample> sent;
  for (std::uint64_t k = 0; k < 6; ++k) {
    if (k == 3) continue;  // one hub sample lost on the way
    bus::ImuHubSample h;
    h.subject_id = 1;
    h.hub_id = 7;
    h.sequence_number = k;
    for (std::uint32_t sensor = 1; sensor <= 15; ++sensor) h.samples.push_back(imu(sensor, k));
    h.publish_stamp_ns = h.samples.front().publish_stamp_ns;
    for (auto& e : h.samples) e.publish_stamp_ns = h.publish_stamp_ns;
    sent.push_back(h);
    bus.deliver(h);
  }
  ASSERT_TRUE(node.wait_written(sent.size(), 10s));
  node.stop();
  node.join();
  ASSERT_TRUE(node.closed());
  const auto& hub_c = node.counters().topics.at("twistmocap/imu_hub");
  EXPECT_EQ(hub_c.written, sent.size());
  EXPECT_EQ(hub_c.sequence_gaps, 1u);
  EXPECT_EQ(hub_c.missing, 1u);
  // One MCAP message per hub sample, on its own channel with the writers' QoS ...
  const nodes::SessionContents s = nodes::read_session(path);
  EXPECT_EQ(s.messages_per_topic.at("/twistmocap/imu_hub"), sent.size());
  const io::McapReader r(path);
  bool found = false;
  for (const auto& [id, ch] : r.channels())
    if (ch.topic == "/twistmocap/imu_hub") {
      found = true;
      EXPECT_EQ(r.schemas().at(ch.schema_id).name, "twistmocap_msgs/msg/ImuHubSample");
      EXPECT_EQ(ch.metadata.at("offered_qos_profiles"),
                nodes::offered_qos_profiles_yaml(bus::qos_spec(bus::QosProfile::ImuStream)));
    }
  EXPECT_TRUE(found);
  // ... read back as the per-sensor samples it carried, in order: replay and process see a hub
  // recording as any other.
  ASSERT_EQ(s.imu.size(), sent.size() * 15);
  for (std::size_t i = 0; i < s.imu.size(); ++i) {
    EXPECT_EQ(s.imu[i].message, sent[i / 15].samples[i % 15]) << i;
    EXPECT_EQ(s.imu[i].publish_time_ns, static_cast<std::uint64_t>(sent[i / 15].publish_stamp_ns));
  }
  EXPECT_EQ(nodes::imu_by_sensor(s, 1).at(15).size(), sent.size());
  fs::remove(path);
}

TEST(RecorderNode, ACopyTakenWhileRecordingReadsUpToTheLastFlush) {
  const std::string path = temp_path("live.mcap");
  const std::string copy = temp_path("killed.mcap");
  test::FakeParticipant bus;
  nodes::RecorderNodeParams p;
  p.path = path;
  p.flush_period_s = 0.05;
  nodes::RecorderNode node(bus, p);
  node.start();
  for (std::uint64_t k = 0; k < 200; ++k) bus.deliver(imu(1, k));
  ASSERT_TRUE(node.wait_written(200, 10s));
  // Until a flush after those writes (the loop flushes at most 50 ms after a batch).
  const std::uint64_t flushes = node.counters().flushes;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (node.counters().flushes < flushes + 2 && std::chrono::steady_clock::now() < deadline)
    node.wait_written(1'000'000, 10ms);  // a bounded wait on the node's condition
  ASSERT_GE(node.counters().flushes, flushes + 2);
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing);  // the file as a SIGKILL would leave it
  node.stop();
  node.join();
  const nodes::SessionContents s = nodes::read_session(copy);
  EXPECT_TRUE(s.truncated);
  ASSERT_EQ(s.imu.size(), 200u);
  for (std::uint64_t k = 0; k < 200; ++k) EXPECT_EQ(s.imu[k].message.sequence_number, k);
  ASSERT_TRUE(s.metadata);
  const std::string recovered = temp_path("recovered.mcap");
  EXPECT_EQ(io::recover_mcap(copy, recovered), 200u);
  EXPECT_FALSE(nodes::read_session(recovered).truncated);
  fs::remove(path);
  fs::remove(copy);
  fs::remove(recovered);
}

TEST(RecorderNode, AFullDiskFailsAtConstruction) {
  test::FakeParticipant bus;
  nodes::RecorderNodeParams p;
  p.path = "/dev/full";
  EXPECT_THROW(nodes::RecorderNode(bus, p), io::McapWriteError);
  EXPECT_EQ(bus.readers<bus::ImuSample>(), 0u);
}

}  // namespace
}  // namespace twistmocap
