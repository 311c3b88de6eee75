#pragma once
// The recorder participant (`twistmocap record`, docs/recording.md): subscribes every twistmocap
// topic — and, with `ros2`, the ROS 2 topics the fusion or the bridge publish (rt/tf,
// rt/tf_static, and per subject <ns>/joint_states and <ns>/robot_description) — and writes each
// sample with its receive and source stamps to a session file (session.hpp: MCAP, CDR).
//
// Readers: the QoS table's own reader profiles (bus/qos.hpp), the reliable ones for everything
// but ImuSample: SkeletonReliable (keep last 40), the latched Calibration / Status (a recorder
// started late still gets the one in force), CommandQueue, the ROS profiles. ImuSample is
// best effort on the wire (ImuStream): a reliable reader would not match its writers, so a
// sample lost on the network is lost for the recorder as for the fusion. "Lossless" for it
// means: whatever reached this host is written, and each gap in a sensor's sequence numbers is
// counted (sequence_gaps / missing) so the file says what it lacks.
//
// Crash safety: the writer thread flushes (McapWriter::flush: the open chunk out, fflush) every
// flush_period_s (≤ 250 ms), so a SIGKILL loses at most that much. stop() (SIGINT/SIGTERM in
// the CLI) drains the queue and closes the file with its summary.
//
// Threading: reader callbacks stamp and enqueue; the node's loop (run(), or start()'s thread)
// encodes and writes. A write error (disk full) ends the loop; error() then says why.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/io/mcap_writer.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/session.hpp"

namespace twistmocap::nodes {

struct RecorderNodeParams {
  std::string path;                    ///< the session file (.mcap)
  io::McapWriterOptions mcap{};        ///< compression, chunk size
  SessionMetadata metadata;            ///< written first (start_time_ns, vendor, domain filled if 0/empty)
  std::optional<double> duration_s;    ///< run() stops after this long
  double flush_period_s = 0.2;         ///< ≤ 0.25 s: what a SIGKILL may lose
  /// Also the ROS 2 topics: rt/tf, rt/tf_static and, for every subject seen (in
  /// metadata.subject_ids or on our topics), <ns>/joint_states and <ns>/robot_description.
  bool ros2 = false;
  std::string ros2_namespace_pattern = "/twistmocap/subject{subject}";  ///< as the bridge's
  /// DDS topic names (empty: the standard ones; tests use unique names).
  std::string imu_topic, skeleton_topic, calibration_topic, command_topic, status_topic;
  std::string imu_hub_topic;  ///< twistmocap/imu_hub: hubs' samples, recorded as they came (one message per hub sample)
  std::string tf_topic, tf_static_topic;
};

/// Per channel (DDS topic).
struct RecorderTopicCounters {
  std::uint64_t received = 0;       ///< samples taken from the reader
  std::uint64_t written = 0;        ///< written to the file
  std::uint64_t sequence_gaps = 0;  ///< holes in a key's sequence numbers (topics that have them)
  std::uint64_t missing = 0;        ///< numbers those holes skipped
  std::uint64_t out_of_order = 0;   ///< a number at or below the key's last (repeats, restarts)
};

struct RecorderCounters {
  std::map<std::string, RecorderTopicCounters> topics;  ///< by DDS topic
  std::uint64_t messages_written = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t flushes = 0;
  std::uint64_t queue_high_water = 0;
  std::uint64_t lost_reported = 0;   ///< SampleLost events from the middleware (reliable gaps)
};

class RecorderNode {
 public:
  /// Creates the file (metadata record first) and the readers. Throws io::McapWriteError (file)
  /// or BusError (endpoints).
  RecorderNode(bus::Participant& participant, RecorderNodeParams params, Clock clock = realtime_ns);
  ~RecorderNode();
  RecorderNode(const RecorderNode&) = delete;
  RecorderNode& operator=(const RecorderNode&) = delete;

  /// Until stop(), the duration, or a write error; then drains, closes the file and returns.
  void run();
  void start();
  void stop();
  void join();

  /// Waits until at least `count` messages are written; false on timeout (tests).
  bool wait_written(std::uint64_t count, std::chrono::milliseconds timeout) const;
  RecorderCounters counters() const;
  /// The write error that ended the recording (empty: none).
  std::string error() const;
  /// True once run() has closed the file.
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
};

/// The counters as text lines (per topic received / written / gaps).
std::string format_counters(const RecorderCounters& c);

}  // namespace twistmocap::nodes
