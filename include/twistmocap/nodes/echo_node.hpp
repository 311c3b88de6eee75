#pragma once
// The echo node: subscribes Skeleton (best effort by default, or reliable), Status and
// Calibration of every subject and shows a live terminal view — per subject the achieved rate,
// end-to-end latency (receive time − the skeleton's first_sample_publish_stamp_ns, p50/p99 over
// the last refresh period), fusion state, key joint angles (ISB knee/hip/elbow flexion and
// shoulder elevation, both sides) and sensor health — and a summary at the end. Optionally
// records every received skeleton to CSV (the skeleton CSV of io/skeleton_csv.hpp with its
// stream and twist columns).
//
// Threading: callbacks enqueue; run() (caller's thread or start()'s) draws and records.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::nodes {

struct EchoNodeParams {
  bool reliable = false;                 ///< SkeletonReliable reader instead of SkeletonBestEffort
  std::optional<double> duration_s;      ///< stop after this long
  std::optional<std::uint64_t> count;    ///< stop after this many skeletons (all subjects)
  std::vector<std::uint32_t> subjects;   ///< only these (empty: all)
  std::string record_csv;                ///< write every received skeleton here (empty: no)
  double refresh_hz = 4.0;               ///< live view refresh
  /// Redraw in place with ANSI escapes (a terminal); false: one plain line per subject every
  /// plain_period_s (logs, pipes).
  bool ansi = false;
  double plain_period_s = 1.0;
  bool live_view = true;                 ///< false: print nothing until the summary
  std::string skeleton_topic, status_topic, calibration_topic;  ///< empty: standard names
};

/// Per subject, at the end.
struct EchoSubjectSummary {
  std::uint32_t subject_id = 0;
  StreamStats stream;                        ///< frames, gaps, rate, latency
  std::optional<bus::Skeleton> last_skeleton;
  std::optional<bus::Status> last_status;
  std::optional<bus::Calibration> last_calibration;
  std::uint64_t calibrations = 0;            ///< Calibration samples received
};

struct EchoSummary {
  std::uint64_t skeletons = 0;
  double elapsed_s = 0.0;
  std::map<std::uint32_t, EchoSubjectSummary> subjects;
  bool stopped_by_count = false;
};

class EchoNode {
 public:
  /// Throws BusError (endpoints) or io::InputError (CSV file cannot be created).
  EchoNode(bus::Participant& participant, EchoNodeParams params, std::ostream& out, Clock clock = realtime_ns);
  ~EchoNode();
  EchoNode(const EchoNode&) = delete;
  EchoNode& operator=(const EchoNode&) = delete;

  /// Runs until duration, count or stop(); returns the summary.
  EchoSummary run();
  void start();
  void stop();
  void join();
  /// The summary so far (thread-safe).
  EchoSummary summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
};

/// The summary as text lines (frames, rate, latency p50/p99/max, gaps per subject).
void print_summary(std::ostream& out, const EchoSummary& summary);

/// One-line text of a fusion state ("tracking", "degraded", …).
const char* to_string(bus::FusionState s);

}  // namespace twistmocap::nodes
