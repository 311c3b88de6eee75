#pragma once
// The fusion participant (DESIGN §1): subscribes ImuSample of any number of subjects (a subject
// appears with its first sample of a mapped sensor) — per sensor on twistmocap/imu and, from
// body-worn hubs, batched on twistmocap/imu_hub (each element is taken as a per-sensor sample;
// a hub's missed deadline / lost writer counts for every sensor its last sample carried), assembles frames per subject
// (FrameAssembler: slerp to the frame time, bounded wait, stale/missing flags, bad-sample
// verdicts), calibrates (automatically from the first still N-pose → T-pose, or on Command),
// solves each frame (FrameSolver: PoE kinematics, ISB and inter-segment angles) and publishes
// Skeleton (exclusive ownership, strength settable for hot standby), Calibration (transient
// local, on every new calibration) and Status (~2 Hz and on change).
//
// The logic is core's SubjectFusion (one per subject); this class enqueues, converts
// (fusion_messages.hpp) and writes.
//
// Threading: the middleware callbacks only convert, stamp the arrival and enqueue; run() (the
// caller's thread, or start()'s owned thread) does all computation and publishing. stop() is
// thread-safe.
//
// Latency: a frame is solved and written as soon as the sample that completes it has been
// taken from the queue (not after the rest of the batch); frames released by their bounded
// wait and Status reports are due at the earliest deadline of any subject, kept up to date per
// sample, so a wake-up costs the subjects it touches, not all of them.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::nodes {

struct FusionNodeParams {
  std::uint32_t source_id = 1;            ///< this participant's id in Skeleton/Status/Calibration
  std::int32_t ownership_strength = 0;    ///< Skeleton writer strength (highest live writer wins)
  FrameAssemblerParams assembler{};       ///< frame rate, bounded wait, stale threshold, bad-sample limits
  FrameSolverParams solver{};
  CalibratorParams calibrator{};          ///< still-window detection
  /// Calibrate from the first still N-pose then T-pose (the built-in motions begin so).
  /// false: wait for a Command.
  bool auto_calibrate = true;
  double status_period_s = 0.5;           ///< Status at least this often per subject [s]
  /// Only these subjects are fused (empty: all).
  std::vector<std::uint32_t> subjects;
  /// DDS partition of the ImuSample reader (empty: the default one). Scale-out over several
  /// fusions (docs/scale-out.md): each reads the partition of its subjects' IMU writers, and
  /// nothing of the others' reaches it. Outputs (Skeleton, Calibration, Status) and the Command
  /// reader stay in the default partition, so every dashboard and recorder sees all subjects.
  /// Rule: with a partition set, a Command alone does not make a subject this fusion's (every
  /// fusion sees every Command) — only its first sample does, or being listed in `subjects`;
  /// otherwise each fusion would answer a command for a subject with Status/Calibration.
  std::string imu_partition;
  /// Follow the latched Calibration topic of peer fusions (hot standby, restart; docs/failover.md):
  /// a peer's calibration of a subject is adopted when it is newer than the one in force here
  /// (should_adopt in fusion_messages.hpp), and re-announced with its origin unchanged.
  bool follow_peer_calibration = true;
  /// Non-empty: keep each subject's calibration in force in DIR/subject_<id>.calibration
  /// (io/calibration_state.hpp; rewritten atomically on every change, removed on a reset) and
  /// restore it at start. A state file and a peer's latched calibration compete by the same
  /// rule: the newest (stamp) wins. Malformed files are ignored with a warning.
  std::string state_dir;
  /// For this long after start [s], a subject's uncalibrated skeletons are not written (Status
  /// is): a restarted fusion would otherwise take the skeletons over from its calibrated standby
  /// (higher strength) before the standby's latched calibration reached it. 0 = write at once.
  double hold_uncalibrated_s = 0.0;
  /// Warnings (a state file ignored or not written); called on the constructing or loop thread.
  std::function<void(const std::string&)> on_warning;
  /// Topic names (empty: the standard ones; tests use unique names).
  std::string imu_topic, skeleton_topic, calibration_topic, command_topic, status_topic;
  std::string imu_hub_topic;  ///< empty: twistmocap/imu_hub
  /// Called on the fusion's loop thread after each Skeleton / Calibration written (e.g. the
  /// ROS 2 bridge in the same process: no extra DDS hop). Must not block.
  std::function<void(const bus::Skeleton&)> on_skeleton;
  std::function<void(const bus::Calibration&)> on_calibration;
};

/// What the node did, per subject (for tests, the CLI's exit summary, bench).
struct FusionSubjectCounters {
  std::uint64_t samples = 0;            ///< samples offered to the assembler
  std::uint64_t rejected = 0;           ///< of those, rejected (bad sample or unknown sensor)
  std::uint64_t frames = 0;             ///< skeletons published
  std::uint64_t frames_incomplete = 0;
  std::uint64_t calibrations = 0;       ///< Calibration messages published
  std::uint64_t calibrations_adopted = 0;  ///< of peers' (topic) or the state file's, put in force
  /// Origin of the calibration in force (or of the last reset): who computed it, when.
  std::uint32_t calibration_source_id = 0;
  std::int64_t calibration_stamp_ns = 0;
  bool calibrated = false;
  bus::FusionState state = bus::FusionState::WaitingForSensors;
};

struct FusionCounters {
  std::uint64_t samples_received = 0;   ///< all ImuSamples taken from the queue (hub elements included)
  std::uint64_t hub_samples_received = 0;  ///< ImuHubSamples received, malformed ones included
  /// ImuHubSamples dropped whole: more than bus::kMaxHubSamples elements, or an element of
  /// another subject than the hub's (none of their elements reaches the subjects)
  std::uint64_t hub_samples_rejected = 0;
  std::uint64_t samples_ignored = 0;    ///< subject not fused, or an unknown sensor of a not-yet-seen subject
  std::uint64_t peer_calibrations_received = 0;  ///< Calibration messages read (ours echoed included)
  std::uint64_t peer_calibrations_refused = 0;   ///< newer, but not fitting the sensor map (restore_calibration)
  std::uint64_t skeleton_write_failures = 0;
  std::uint64_t queue_high_water = 0;   ///< most samples waiting at once
  std::map<std::uint32_t, FusionSubjectCounters> subjects;
};

/// Where a frame's time goes inside the fusion, for frames completed by an arriving sample
/// (those released by the bounded wait are not counted): the stages of `twistmocap bench`.
struct FusionStageStats {
  LatencyStats receive;  ///< completing sample: publish stamp → the reader callback here (the DDS hop)
  LatencyStats queue;    ///< callback → taken by the fusion loop (wake-up, the batch before it)
  LatencyStats solve;    ///< taken → frame assembled and solved (calibrated frames: FrameSolver)
  LatencyStats write;    ///< solved → Skeleton converted and written
  std::uint64_t frames = 0;  ///< frames counted
};

class FusionNode {
 public:
  /// model and sensors are used for every subject. Throws std::invalid_argument when the
  /// model does not validate or the map is empty; BusError when an endpoint cannot be made.
  FusionNode(bus::Participant& participant, BodyModel model, SensorMap sensors, FusionNodeParams params = {},
             Clock clock = realtime_ns);
  ~FusionNode();
  FusionNode(const FusionNode&) = delete;
  FusionNode& operator=(const FusionNode&) = delete;

  /// Until stop(): waits for input or the next deadline, then spin_once().
  void run();
  /// Processes the input queued so far and everything due at clock(), on the caller's thread,
  /// then returns (tests with a manual clock; an embedding loop). Not while run() is running.
  void spin_once();
  void start();
  void stop();
  /// Offers a sample as if it had arrived on the IMU topic (thread-safe; e.g. ROS 2 Imu input
  /// converted in the same process). Validated and counted like any other.
  void offer(const bus::ImuSample& sample);
  void join();

  FusionCounters counters() const;
  FusionStageStats stage_stats() const;
  const FusionNodeParams& params() const { return params_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  FusionNodeParams params_;
  std::thread thread_;
};

}  // namespace twistmocap::nodes
