#pragma once
// The dashboard's JSON (docs/dashboard.md "Protocol"): what the page needs that the bus topics do
// not say — the body model to draw, the dashboard's own view of the sensor streams, the session —
// and the page's commands in. Pure functions; the node (dashboard_node.hpp) moves them.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap::nodes {

/// `/twistmocap/dashboard/model` entry of one subject: segments (name, label, sensor id, the
/// distal end in the segment frame, a drawing radius) and joints (ISB angle names and planes).
std::string dashboard_model_json(std::uint32_t subject_id, const BodyModel& model, const SensorMap& sensors);

/// A command from the page (`/twistmocap/command`, JSON) → our Command topic's fields.
struct DashboardCommand {
  std::uint32_t subject_id = 0;
  bus::CommandKind kind = bus::CommandKind::None;
  std::string action;  ///< as sent: "calibrate_npose", …
  double hold_s = 0.0;
};
/// A session-control message (`/twistmocap/dashboard/control`).
struct DashboardControl {
  enum class Action { StartRecording, StopRecording, ResetRom, ResetGait } action = Action::StopRecording;
  std::optional<std::uint32_t> subject_id;
  std::optional<double> height_m;
  std::string trial, notes;
};
/// Throws std::invalid_argument with a message for the page (bad JSON, unknown action, bad field).
DashboardCommand parse_dashboard_command(std::string_view json);
DashboardControl parse_dashboard_control(std::string_view json);
std::string_view action_name(bus::CommandKind kind);

/// One sensor as the dashboard sees its stream (not the fusion's verdict: that is Status).
struct SensorStreamView {
  std::uint32_t sensor_id = 0;
  std::string segment;                 ///< "" when the map does not know the sensor
  double rate_hz = 0.0;                ///< over the last second
  double latency_ms_p50 = 0.0;         ///< receive − publish stamp, recent samples
  double latency_ms_max = 0.0;
  std::uint64_t received = 0;
  std::int64_t last_publish_stamp_ns = 0;
  double silent_ms = 0.0;              ///< since the last sample arrived
  std::uint32_t filter_flags = 0;
};
struct SubjectSensorsView {
  std::uint32_t subject_id = 0;
  std::vector<SensorStreamView> sensors;
};
std::string sensors_json(std::int64_t stamp_ns, const std::vector<SubjectSensorsView>& subjects);

struct TrialEntry {
  std::string trial, file;
  std::int64_t started_ns = 0;
  double duration_s = 0.0;
  std::uint64_t messages = 0;
  bool complete = false;
  std::string error;
};
struct SessionView {
  bool recording = false;
  std::string file;
  std::int64_t started_ns = 0;
  std::uint64_t messages_written = 0;
  std::uint32_t subject_id = 0;
  double height_m = 0.0;
  std::string trial, notes;
  std::vector<TrialEntry> trials;
  std::string record_dir;
  std::string error;
};
std::string session_json(const SessionView& s);

struct DashboardEvent {
  std::int64_t stamp_ns = 0;
  std::string kind;  ///< command_sent | command_refused | fusion_ack | calibration | recording_started | recording_stopped | error
  std::optional<std::uint32_t> subject_id;
  std::string action;
  std::optional<std::uint64_t> sequence;
  std::string message;
};
std::string event_json(const DashboardEvent& e);

/// A file name for a recording: `<dir>/subject<id>_<trial>_<UTC yyyymmdd-hhmmss>.mcap`, the
/// trial label reduced to [A-Za-z0-9_-] (a label never escapes the directory).
std::string recording_path(const std::string& dir, std::uint32_t subject_id, std::string_view trial, std::int64_t now_ns);

}  // namespace twistmocap::nodes
