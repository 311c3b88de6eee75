#include "twistmocap/nodes/dashboard_messages.hpp"

#include <cmath>
#include <ctime>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"

namespace twistmocap::nodes {
namespace {

using nlohmann::json;

std::string label_of(std::string_view name) {
  std::string s(name);
  for (char& c : s)
    if (c == '_') c = ' ';
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string side_name(Side s) { return s == Side::Left ? "left" : s == Side::Right ? "right" : "midline"; }

// Drawing radius per segment [m], a fraction of its length within sensible bounds.
double radius_of(SegmentId s, double length_m) {
  if (s == SegmentId::Pelvis) return 0.11;
  if (s == SegmentId::Torso) return 0.13;
  if (s == SegmentId::Head) return 0.09;
  return std::clamp(0.16 * length_m, 0.025, 0.07);
}

std::string stamp(std::int64_t ns) { return std::to_string(ns); }

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json parse_object(std::string_view text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument("not a JSON object");
  return j;
}

std::optional<std::uint32_t> optional_id(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  if (!it->is_number_unsigned() || it->get<std::uint64_t>() > 0xFFFFFFFFull)
    throw std::invalid_argument(std::string("'") + key + "' must be a subject id (0 … 4294967295)");
  return static_cast<std::uint32_t>(it->get<std::uint64_t>());
}

std::string optional_string(const json& j, const char* key, std::size_t max_len) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return {};
  if (!it->is_string()) throw std::invalid_argument(std::string("'") + key + "' must be a string");
  std::string s = it->get<std::string>();
  if (s.size() > max_len) throw std::invalid_argument(std::string("'") + key + "' longer than " + std::to_string(max_len));
  return s;
}

}  // namespace

std::string dashboard_model_json(std::uint32_t subject_id, const BodyModel& model, const SensorMap& sensors) {
  json segs = json::array();
  for (std::size_t i = 0; i < kSegmentCount; ++i) {
    const auto s = static_cast<SegmentId>(i);
    const SegmentModel& m = model.segments[i];
    segs.push_back({{"index", i}, {"name", name(s)}, {"label", label_of(name(s))}, {"side", side_name(side(s))},
                    {"sensor_id", sensors.sensor_on(s).value_or(0)},
                    // Segment frames coincide with the world frame in the reference pose, so the
                    // reference-pose offset is the tip in the segment frame.
                    {"tip_in_segment", {m.tip.x(), m.tip.y(), m.tip.z()}},
                    {"length_m", m.length_m},
                    {"radius_m", radius_of(s, m.length_m)}});
  }
  json joints = json::array();
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const IsbJointView v = isb_joint(IsbAngles{}, jid);
    const bool shoulder = jid == JointId::LeftShoulder || jid == JointId::RightShoulder;
    static constexpr std::array<const char*, 3> kPlanes{"sagittal", "frontal", "transverse"};
    json angles = json::array();
    for (int c = 0; c < 3; ++c)
      angles.push_back({{"component", c}, {"name", v.names[c]}, {"plane", shoulder ? "none" : kPlanes[c]}});
    InterSegmentAngles dummy{};
    const bool has_inter = inter_segment_angle(dummy, jid) != nullptr;
    joints.push_back({{"index", j}, {"name", name(jid)}, {"label", label_of(name(jid))},
                      {"side", side_name(side(child(jid)))}, {"parent", index(parent(jid))},
                      {"child", index(child(jid))}, {"angles", std::move(angles)},
                      {"inter_segment", has_inter ? json(label_of(name(jid)) + " angle") : json(nullptr)}});
  }
  return dump({{"subjects",
                {{{"subject_id", subject_id},
                  {"height_m", model.height_m},
                  {"segments", std::move(segs)},
                  {"joints", std::move(joints)}}}}});
}

std::string_view action_name(bus::CommandKind kind) {
  switch (kind) {
    case bus::CommandKind::StartNPoseCalibration: return "calibrate_npose";
    case bus::CommandKind::StartTPoseCalibration: return "calibrate_tpose";
    case bus::CommandKind::ReZeroHeading: return "rezero_heading";
    case bus::CommandKind::ResetCalibration: return "reset_calibration";
    case bus::CommandKind::RequestStatus: return "request_status";
    case bus::CommandKind::None: break;
  }
  return "none";
}

DashboardCommand parse_dashboard_command(std::string_view text) {
  const json j = parse_object(text);
  DashboardCommand c;
  const auto id = optional_id(j, "subject_id");
  if (!id) throw std::invalid_argument("'subject_id' missing");
  c.subject_id = *id;
  c.action = optional_string(j, "action", 64);
  for (auto k : {bus::CommandKind::StartNPoseCalibration, bus::CommandKind::StartTPoseCalibration,
                 bus::CommandKind::ReZeroHeading, bus::CommandKind::ResetCalibration, bus::CommandKind::RequestStatus})
    if (c.action == action_name(k)) c.kind = k;
  if (c.kind == bus::CommandKind::None)
    throw std::invalid_argument("unknown action '" + c.action +
                                "' (calibrate_npose, calibrate_tpose, rezero_heading, reset_calibration, request_status)");
  if (const auto it = j.find("hold_s"); it != j.end() && !it->is_null()) {
    if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0.0 || it->get<double>() > 60.0)
      throw std::invalid_argument("'hold_s' must be a number of seconds in [0, 60] (0: the fusion's default)");
    c.hold_s = it->get<double>();
  }
  return c;
}

DashboardControl parse_dashboard_control(std::string_view text) {
  const json j = parse_object(text);
  DashboardControl c;
  const std::string action = optional_string(j, "action", 64);
  using A = DashboardControl::Action;
  if (action == "start_recording") c.action = A::StartRecording;
  else if (action == "stop_recording") c.action = A::StopRecording;
  else if (action == "reset_rom") c.action = A::ResetRom;
  else if (action == "reset_gait") c.action = A::ResetGait;
  else
    throw std::invalid_argument("unknown action '" + action + "' (start_recording, stop_recording, reset_rom, reset_gait)");
  c.subject_id = optional_id(j, "subject_id");
  if (const auto it = j.find("height_m"); it != j.end() && !it->is_null()) {
    if (!it->is_number() || !(it->get<double>() >= 0.5 && it->get<double>() <= 2.5))
      throw std::invalid_argument("'height_m' must be a body height in metres (0.5 … 2.5)");
    c.height_m = it->get<double>();
  }
  c.trial = optional_string(j, "trial", 128);
  c.notes = optional_string(j, "notes", 4096);
  return c;
}

std::string sensors_json(std::int64_t stamp_ns, const std::vector<SubjectSensorsView>& subjects) {
  json list = json::array();
  for (const SubjectSensorsView& s : subjects) {
    json sensors = json::array();
    for (const SensorStreamView& v : s.sensors)
      sensors.push_back({{"sensor_id", v.sensor_id}, {"segment", v.segment}, {"rate_hz", v.rate_hz},
                         {"latency_ms_p50", v.latency_ms_p50}, {"latency_ms_max", v.latency_ms_max},
                         {"received", v.received}, {"last_publish_stamp_ns", stamp(v.last_publish_stamp_ns)},
                         {"silent_ms", v.silent_ms}, {"filter_flags", v.filter_flags},
                         // ImuSample carries no battery level; a source that reports one would fill it.
                         {"battery_pct", nullptr}});
    list.push_back({{"subject_id", s.subject_id}, {"sensors", std::move(sensors)}});
  }
  return dump({{"stamp_ns", stamp(stamp_ns)}, {"subjects", std::move(list)}});
}

std::string session_json(const SessionView& s) {
  json trials = json::array();
  for (const TrialEntry& t : s.trials)
    trials.push_back({{"trial", t.trial}, {"file", t.file}, {"started_ns", stamp(t.started_ns)},
                      {"duration_s", t.duration_s}, {"messages", t.messages}, {"complete", t.complete},
                      {"error", t.error}});
  return dump({{"recording", s.recording},
               {"file", s.file},
               {"started_ns", stamp(s.started_ns)},
               {"messages_written", s.messages_written},
               {"subject", {{"subject_id", s.subject_id}, {"height_m", s.height_m}, {"trial", s.trial}, {"notes", s.notes}}},
               {"trials", std::move(trials)},
               {"record_dir", s.record_dir},
               {"error", s.error}});
}

std::string event_json(const DashboardEvent& e) {
  json j{{"stamp_ns", stamp(e.stamp_ns)}, {"kind", e.kind}, {"message", e.message}};
  j["subject_id"] = e.subject_id ? json(*e.subject_id) : json(nullptr);
  if (!e.action.empty()) j["action"] = e.action;
  j["sequence"] = e.sequence ? json(std::to_string(*e.sequence)) : json(nullptr);
  return dump(j);
}

std::string recording_path(const std::string& dir, std::uint32_t subject_id, std::string_view trial, std::int64_t now_ns) {
  std::string label;
  for (char c : trial)
    label.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_');
  if (label.size() > 64) label.resize(64);
  if (label.empty()) label = "trial";
  const std::time_t t = static_cast<std::time_t>(now_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y%m%d-%H%M%S", &tm);
  std::string base = dir.empty() ? std::string(".") : dir;
  if (base.back() != '/') base.push_back('/');
  return base + "subject" + std::to_string(subject_id) + "_" + label + "_" + when + ".mcap";
}

}  // namespace twistmocap::nodes
