#pragma once
// The dashboard participant (`twistmocap dashboard`, docs/dashboard.md): subscribes the
// skeleton, status, calibration and IMU topics and serves them to browsers over a Foxglove
// WebSocket server (web/foxglove_server.hpp) — the topics as their CDR bytes with ros2msg
// schemas (so Foxglove and Lichtblick can connect too), plus JSON channels of its own: the body
// model to draw, its view of every sensor stream, live range of motion, gait cycles, the session
// and events. Operator connections (token) command the fusion over our Command topic and start
// and stop recordings, made by a RecorderNode inside this process.
//
// Threading: reader callbacks and the server's client messages enqueue; run()'s loop (or
// start()'s thread) converts, analyses and publishes. IMU samples only update counters in the
// callback (a few hundred per second per subject: not worth a queue).
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/recorder_node.hpp"
#include "twistmocap/web/foxglove_server.hpp"

namespace twistmocap::nodes {

struct DashboardNodeParams {
  BodyModel body;                      ///< default body model of every subject (until a height is set)
  SensorMap sensors;                   ///< sensor id → segment (health panel, model)
  std::string record_dir = ".";        ///< recordings started from the page go here
  RecorderNodeParams recorder;         ///< template of those recordings (compression, ros2); path/metadata set per trial
  std::uint32_t source_id = 0;         ///< this dashboard's id in the Commands it sends (0: pid)
  std::optional<double> duration_s;    ///< run() stops after this long
  double sensors_period_s = 0.2;       ///< the sensors channel's rate
  double rom_period_s = 0.5;
  double gait_period_s = 1.0;
  double session_period_s = 1.0;
  double ack_timeout_s = 3.0;          ///< no fusion reaction to a command within this → an error event
  bool tf = true;                      ///< also serve /tf (Foxglove/Lichtblick 3D panel)
  std::string ros2_namespace_pattern = "/twistmocap/subject{subject}";  ///< tf frame prefixes, as the bridge's
};

struct DashboardCounters {
  std::uint64_t skeletons = 0, statuses = 0, calibrations = 0, imu_samples = 0;
  std::uint64_t commands_sent = 0, commands_rejected = 0;  ///< rejected: bad JSON / unknown action
  std::uint64_t recordings = 0;
  std::uint64_t queue_high_water = 0;
};

class DashboardNode {
 public:
  /// Creates the readers and the Command writer and adds the channels to `server`. Throws BusError.
  DashboardNode(bus::Participant& participant, web::FoxgloveServer& server, DashboardNodeParams params,
                Clock clock = realtime_ns);
  ~DashboardNode();
  DashboardNode(const DashboardNode&) = delete;
  DashboardNode& operator=(const DashboardNode&) = delete;

  void run();   ///< until stop() or the duration; stops a recording in progress (file closed)
  void start();
  void stop();
  void join();
  DashboardCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace twistmocap::nodes
