// The dashboard's JSON in and out: commands and controls parsed or refused with a reason, the
// model channel against the body model it describes, file names that stay in their folder.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/dashboard_analysis.hpp"
#include "twistmocap/nodes/dashboard_messages.hpp"

namespace twistmocap::nodes {
namespace {
using nlohmann::json;

TEST(DashboardMessages, CommandsMapToTheCommandTopicsKinds) {
  const DashboardCommand c = parse_dashboard_command(R"({"subject_id":2,"action":"calibrate_npose","hold_s":3.5})");
  EXPECT_EQ(c.subject_id, 2u);
  EXPECT_EQ(c.kind, bus::CommandKind::StartNPoseCalibration);
  EXPECT_DOUBLE_EQ(c.hold_s, 3.5);
  for (auto k : {bus::CommandKind::StartNPoseCalibration, bus::CommandKind::StartTPoseCalibration,
                 bus::CommandKind::ReZeroHeading, bus::CommandKind::ResetCalibration, bus::CommandKind::RequestStatus}) {
    const std::string j = R"({"subject_id":1,"action":")" + std::string(action_name(k)) + "\"}";
    EXPECT_EQ(parse_dashboard_command(j).kind, k) << j;
  }
}

TEST(DashboardMessages, BadCommandsAreRefusedWithAReason) {
  for (const char* bad : {"", "[]", "{}", R"({"action":"calibrate_npose"})", R"({"subject_id":-1,"action":"calibrate_npose"})",
                          R"({"subject_id":1,"action":"fly"})", R"({"subject_id":1,"action":"calibrate_npose","hold_s":-1})",
                          R"({"subject_id":1,"action":"calibrate_npose","hold_s":1e9})",
                          R"({"subject_id":1,"action":"calibrate_npose","hold_s":"3"})", R"({"subject_id":1.5,"action":"x"})"})
    EXPECT_THROW(parse_dashboard_command(bad), std::invalid_argument) << bad;
}

TEST(DashboardMessages, Controls) {
  const DashboardControl c =
      parse_dashboard_control(R"({"action":"start_recording","subject_id":4,"height_m":1.6,"trial":"t","notes":"n"})");
  EXPECT_EQ(c.action, DashboardControl::Action::StartRecording);
  EXPECT_EQ(c.subject_id, 4u);
  EXPECT_DOUBLE_EQ(*c.height_m, 1.6);
  EXPECT_EQ(c.trial, "t");
  EXPECT_EQ(parse_dashboard_control(R"({"action":"reset_rom"})").subject_id, std::nullopt);
  for (const char* bad : {R"({"action":"format_disk"})", R"({"action":"start_recording","height_m":7})",
                          R"({"action":"start_recording","trial":5})", "nope"})
    EXPECT_THROW(parse_dashboard_control(bad), std::invalid_argument) << bad;
  EXPECT_THROW(parse_dashboard_control(R"({"action":"start_recording","notes":")" + std::string(5000, 'x') + "\"}"),
               std::invalid_argument);
}

TEST(DashboardMessages, RecordingPathStaysInItsFolder) {
  // 2026-12-22 04:00:00 UTC
  const std::int64_t t = 1'797'912'000'000'000'000;
  EXPECT_EQ(recording_path("/data/s", 3, "walk 1", t), "/data/s/subject3_walk_1_20261222-040000.mcap");
  EXPECT_EQ(recording_path("/data/s/", 3, "../../etc/passwd", t), "/data/s/subject3_______etc_passwd_20261222-040000.mcap");
  EXPECT_EQ(recording_path("", 1, "", t), "./subject1_trial_20261222-040000.mcap");
}

TEST(DashboardMessages, ModelDescribesTheBodyModelAndSensorMap) {
  const BodyModel m = make_body_model(1.62);
  const SensorMap sensors = default_sensor_map();
  const json j = json::parse(dashboard_model_json(9, m, sensors));
  const json& s = j["subjects"][0];
  EXPECT_EQ(s["subject_id"], 9);
  EXPECT_DOUBLE_EQ(s["height_m"].get<double>(), 1.62);
  ASSERT_EQ(s["segments"].size(), kSegmentCount);
  for (std::size_t i = 0; i < kSegmentCount; ++i) {
    const auto seg = static_cast<SegmentId>(i);
    EXPECT_EQ(s["segments"][i]["name"], name(seg));
    EXPECT_EQ(s["segments"][i]["sensor_id"], sensors.sensor_on(seg).value_or(0));
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(s["segments"][i]["tip_in_segment"][k].get<double>(), m.segments[i].tip[k]);
  }
  ASSERT_EQ(s["joints"].size(), kJointCount);
  const json& knee = s["joints"][index(JointId::LeftKnee)];
  EXPECT_EQ(knee["parent"], index(SegmentId::LeftThigh));
  EXPECT_EQ(knee["child"], index(SegmentId::LeftShank));
  EXPECT_EQ(knee["side"], "left");
  const IsbJointView v = isb_joint(IsbAngles{}, JointId::LeftKnee);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(knee["angles"][c]["name"], v.names[c]);
  EXPECT_EQ(knee["angles"][0]["plane"], "sagittal");
  EXPECT_EQ(s["joints"][index(JointId::LeftShoulder)]["angles"][0]["plane"], "none");  // Y-X-Y: no plane
}

TEST(DashboardMessages, AnalysisJsonHasNullNotNaN) {
  SubjectAnalysis a;
  const SubjectAnalyses list{{1, &a}};
  const json g = json::parse(gait_json(list));  // no frames: NaN everywhere → null, still valid JSON
  EXPECT_TRUE(g["normative"].is_null());
  EXPECT_TRUE(g["subjects"][0]["sides"][0]["stride_s_mean"].is_null());
  EXPECT_EQ(g["subjects"][0]["sides"][0]["curves"][0]["mean_deg"].size(), kGaitCyclePoints);
  const json r = json::parse(rom_json(list));
  EXPECT_TRUE(r["subjects"][0]["angles"].empty());
}

}  // namespace
}  // namespace twistmocap::nodes
