// DashboardNode between real loopback participants (each vendor) and a real WebSocket client:
// the bytes browsers get are the topics' CDR, the operator's commands reach the Command topic and
// a read-only client's do not, recordings started from the page hold what was published, and the
// live range of motion is that of the published angles.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "../dds/dds_test_support.hpp"
#include "../web/ws_test_client.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/dashboard_node.hpp"
#include "twistmocap/nodes/session.hpp"

namespace twistmocap::nodes {
namespace {

using namespace std::chrono_literals;
using bus::test::Collector;
using bus::test::loopback;
using nlohmann::json;
using test::WsTestClient;

constexpr const char* kToken = "dashboard-test-token-0001";

/// A fully valid calibrated skeleton of subject 1 with the left knee flexed `knee_deg`.
bus::Skeleton skeleton(std::uint64_t seq, double knee_deg) {
  bus::Skeleton k;
  k.subject_id = 1;
  k.source_id = 7;
  k.frame_sequence = seq;
  k.frame_stamp_ns = 1'000'000'000 + static_cast<std::int64_t>(seq) * 25'000'000;
  k.fusion_state = bus::FusionState::Tracking;
  k.calibrated = true;
  for (auto& s : k.segments) {
    s.world_R_segment = {1, 0, 0, 0};
    s.valid = true;
  }
  for (auto& j : k.joints) {
    j.position_valid = true;
    j.isb_valid = true;
  }
  k.joints[index(JointId::LeftKnee)].isb_first_deg = knee_deg;
  k.segments[3].world_p_segment = {0.1 * static_cast<double>(seq), 0.2, 0.3};
  return k;
}

class DashboardNodeTest : public ::testing::TestWithParam<bus::Vendor> {
 protected:
  void SetUp() override {
    record_dir_ = std::filesystem::temp_directory_path() / ("dashboard_node_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(record_dir_);
    dashboard_ = bus::make_participant(loopback(GetParam(), "dashboard"));
    peer_ = bus::make_participant(loopback(GetParam(), "peer"));
    web::FoxgloveServerOptions so;
    so.ws.port = 0;
    so.operator_token = kToken;
    server_ = std::make_unique<web::FoxgloveServer>(so);
    DashboardNodeParams p;
    p.body = make_body_model(1.75);
    p.sensors = default_sensor_map();
    p.record_dir = record_dir_.string();
    p.source_id = 4242;
    p.rom_period_s = 0.1;
    node_ = std::make_unique<DashboardNode>(*dashboard_, *server_, p);
    server_->start();
    node_->start();
  }
  void TearDown() override {
    node_->stop();
    node_->join();
    node_.reset();
    server_->stop();
    std::filesystem::remove_all(record_dir_);
  }
  std::string uri(bool with_token) const {
    return "ws://127.0.0.1:" + std::to_string(server_->port()) + "/" + (with_token ? std::string("?token=") + kToken : "");
  }
  /// Connects and reads serverInfo + advertise; topic → channel id.
  std::map<std::string, std::uint32_t> connect(WsTestClient& c, bool with_token) {
    EXPECT_TRUE(c.connect(uri(with_token), "foxglove.websocket.v1", 5s)) << c.error();
    std::map<std::string, std::uint32_t> channels;
    for (int i = 0; i < 10 && channels.size() < 10; ++i) {
      auto m = c.receive(2s);
      if (!m) break;
      if (m->binary) continue;
      const json j = json::parse(m->data);
      if (j["op"] == "advertise")
        for (const auto& ch : j["channels"]) channels[ch["topic"]] = ch["id"];
    }
    return channels;
  }
  static void subscribe(WsTestClient& c, std::uint32_t sub, std::uint32_t channel) {
    c.send_text(json{{"op", "subscribe"}, {"subscriptions", {{{"id", sub}, {"channelId", channel}}}}}.dump());
  }
  static void publish(WsTestClient& c, std::uint32_t channel, const std::string& topic, const std::string& payload) {
    c.send_text(json{{"op", "advertise"},
                     {"channels", {{{"id", channel}, {"topic", topic}, {"encoding", "json"}, {"schemaName", "x"}}}}}
                    .dump());
    std::string b(1, '\x01');
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((channel >> (8 * i)) & 0xFF));
    c.send_binary(b + payload);
  }
  /// Next message-data payload of subscription `sub` satisfying pred, within `timeout`.
  static std::optional<std::string> next_data(WsTestClient& c, std::uint32_t sub,
                                              const std::function<bool(const std::string&)>& pred,
                                              std::chrono::milliseconds timeout = 10s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      auto m = c.receive(200ms);
      if (!m || !m->binary || m->data.size() < 13) continue;
      std::uint32_t id = 0;
      for (int i = 0; i < 4; ++i) id |= static_cast<std::uint32_t>(static_cast<unsigned char>(m->data[1 + i])) << (8 * i);
      if (id != sub) continue;
      std::string payload = m->data.substr(13);
      if (pred(payload)) return payload;
    }
    return std::nullopt;
  }

  std::filesystem::path record_dir_;
  std::unique_ptr<bus::Participant> dashboard_, peer_;
  std::unique_ptr<web::FoxgloveServer> server_;
  std::unique_ptr<DashboardNode> node_;
};

TEST_P(DashboardNodeTest, BrowsersGetTheTopicsCdrAndTheLatchedCalibration) {
  auto cal_writer = peer_->make_writer<bus::Calibration>();
  bus::Calibration cal;
  cal.subject_id = 1;
  cal.sequence_number = 3;
  cal.pose = bus::CalibrationPose::NPose;
  cal.segments[2].status = bus::SegmentCalibrationStatus::Calibrated;
  ASSERT_TRUE(cal_writer->wait_for_matched(1, bus::test::kTimeout));
  ASSERT_TRUE(cal_writer->write(cal));
  std::this_thread::sleep_for(500ms);  // the dashboard holds it before the browser connects

  WsTestClient c;
  auto ch = connect(c, false);
  ASSERT_TRUE(ch.count("/twistmocap/skeleton") && ch.count("/twistmocap/calibration"));
  subscribe(c, 1, ch["/twistmocap/calibration"]);
  const auto got_cal = next_data(c, 1, [](const std::string&) { return true; });
  ASSERT_TRUE(got_cal);
  const auto expected_cal = bus::cdr::encode(cal);
  EXPECT_EQ(*got_cal, std::string(reinterpret_cast<const char*>(expected_cal.data()), expected_cal.size()));

  subscribe(c, 2, ch["/twistmocap/skeleton"]);
  std::this_thread::sleep_for(300ms);
  auto writer = peer_->make_writer<bus::Skeleton>();
  ASSERT_TRUE(writer->wait_for_matched(1, bus::test::kTimeout));
  const bus::Skeleton k = skeleton(17, 42.5);
  const auto bytes = bus::cdr::encode(k);
  const std::string expected(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::optional<std::string> got;
  for (int i = 0; i < 20 && !got; ++i) {
    writer->write(k);
    got = next_data(c, 2, [](const std::string&) { return true; }, 500ms);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, expected);
  EXPECT_EQ(bus::cdr::decode<bus::Skeleton>(std::span(reinterpret_cast<const std::byte*>(got->data()), got->size())), k);
}

TEST_P(DashboardNodeTest, OperatorCommandsReachTheCommandTopicReadOnlyOnesDoNot) {
  Collector<bus::Command> commands;
  auto reader = peer_->make_reader<bus::Command>(commands.options(""));
  WsTestClient ro;
  auto ch = connect(ro, false);
  subscribe(ro, 1, ch["/twistmocap/dashboard/events"]);
  std::this_thread::sleep_for(1s);  // reader matched
  publish(ro, 5, "/twistmocap/command", R"({"subject_id":3,"action":"calibrate_tpose","hold_s":2})");
  EXPECT_FALSE(commands.wait_samples(1, 1500ms)) << "a read-only connection's command reached the bus";

  WsTestClient op;
  auto ch2 = connect(op, true);
  subscribe(op, 1, ch2["/twistmocap/dashboard/events"]);
  std::this_thread::sleep_for(200ms);
  publish(op, 5, "/twistmocap/command", R"({"subject_id":3,"action":"calibrate_tpose","hold_s":2})");
  ASSERT_TRUE(commands.wait_samples(1, bus::test::kTimeout));
  const bus::Command c = commands.samples().front();
  EXPECT_EQ(c.subject_id, 3u);
  EXPECT_EQ(c.kind, bus::CommandKind::StartTPoseCalibration);
  EXPECT_DOUBLE_EQ(c.hold_s, 2.0);
  EXPECT_EQ(c.source_id, 4242u);
  const auto sent = next_data(op, 1, [](const std::string& p) { return json::parse(p)["kind"] == "command_sent"; });
  ASSERT_TRUE(sent);
  EXPECT_EQ(json::parse(*sent)["sequence"], std::to_string(c.sequence_number));

  // Bad input: an error event, nothing on the bus, the node alive.
  publish(op, 6, "/twistmocap/command", R"({"subject_id":3,"action":"explode"})");
  EXPECT_TRUE(next_data(op, 1, [](const std::string& p) {
    const json j = json::parse(p);
    return j["kind"] == "error" && j["message"].get<std::string>().find("unknown action") != std::string::npos;
  }));
  publish(op, 7, "/twistmocap/command", "not json");
  EXPECT_FALSE(commands.wait_samples(2, 1s));
}

TEST_P(DashboardNodeTest, RecordingFromThePageHoldsWhatWasPublished) {
  WsTestClient op;
  auto ch = connect(op, true);
  subscribe(op, 1, ch["/twistmocap/dashboard/session"]);
  auto writer = peer_->make_writer<bus::Skeleton>();
  ASSERT_TRUE(writer->wait_for_matched(1, bus::test::kTimeout));
  // A trial label with path characters stays inside the record directory.
  publish(op, 8, "/twistmocap/dashboard/control",
          R"({"action":"start_recording","subject_id":1,"height_m":1.62,"trial":"walk 1/../../x","notes":"shoes off"})");
  const auto started = next_data(op, 1, [](const std::string& p) { return json::parse(p)["recording"] == true; });
  ASSERT_TRUE(started);
  const std::string file = json::parse(*started)["file"];
  EXPECT_EQ(std::filesystem::path(file).parent_path(), record_dir_);
  EXPECT_NE(file.find("walk_1_______x"), std::string::npos) << file;
  std::this_thread::sleep_for(1s);  // the recorder's readers match
  for (std::uint64_t i = 0; i < 50; ++i) {
    writer->write(skeleton(i, static_cast<double>(i)));
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(1s);
  publish(op, 8, "/twistmocap/dashboard/control", R"({"action":"stop_recording"})");
  const auto stopped = next_data(op, 1, [](const std::string& p) {
    const json j = json::parse(p);
    return j["recording"] == false && !j["trials"].empty();
  });
  ASSERT_TRUE(stopped);
  const json trial = json::parse(*stopped)["trials"][0];
  EXPECT_EQ(trial["complete"], true);
  EXPECT_EQ(trial["trial"], "walk 1/../../x");

  const SessionContents s = read_session(file);
  EXPECT_FALSE(s.truncated);
  ASSERT_EQ(s.skeletons.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(s.skeletons[i].message.frame_sequence, i);
  ASSERT_TRUE(s.metadata);
  EXPECT_EQ(s.metadata->subject_ids, std::vector<std::uint32_t>{1});
  ASSERT_TRUE(s.metadata->height_m);
  EXPECT_DOUBLE_EQ(*s.metadata->height_m, 1.62);
  EXPECT_EQ(s.metadata->notes, "shoes off");
  EXPECT_EQ(s.metadata->trials, std::vector<std::string>{"walk 1/../../x"});
}

TEST_P(DashboardNodeTest, RangeOfMotionIsThatOfThePublishedAngles) {
  WsTestClient c;
  auto ch = connect(c, true);
  subscribe(c, 1, ch["/twistmocap/dashboard/rom"]);
  auto writer = peer_->make_writer<bus::Skeleton>();
  ASSERT_TRUE(writer->wait_for_matched(1, bus::test::kTimeout));
  std::this_thread::sleep_for(500ms);
  // Left knee flexion 5 … 65°, every 25 ms frame.
  for (std::uint64_t i = 0; i <= 60; ++i) {
    writer->write(skeleton(i, 5.0 + static_cast<double>(i)));
    std::this_thread::sleep_for(3ms);
  }
  const auto rom = next_data(c, 1, [](const std::string& p) {
    const json j = json::parse(p);
    if (j["subjects"].empty()) return false;
    for (const auto& a : j["subjects"][0]["angles"])
      if (a["joint"] == "left_knee" && a["component"] == 0 && a["frames"] == 61) return true;
    return false;
  });
  ASSERT_TRUE(rom);
  const json parsed = json::parse(*rom);
  for (const auto& a : parsed["subjects"][0]["angles"]) {
    if (a["joint"] != "left_knee" || a["component"] != 0) continue;
    EXPECT_DOUBLE_EQ(a["min_deg"].get<double>(), 5.0);
    EXPECT_DOUBLE_EQ(a["max_deg"].get<double>(), 65.0);
    EXPECT_DOUBLE_EQ(a["range_deg"].get<double>(), 60.0);
    EXPECT_DOUBLE_EQ(a["asymmetry_pct"].get<double>(), 100.0);  // the right knee stayed at 0
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, DashboardNodeTest, ::testing::Values(bus::Vendor::FastDds, bus::Vendor::Cyclone),
                         [](const auto& info) { return std::string(bus::name(info.param)); });

}  // namespace
}  // namespace twistmocap::nodes
