#pragma once
// One subject's fusion, as a clock-free state machine (DESIGN §1, §2): the logic of the fusion
// participant without the participant. Samples, commands and sensor events go in with the
// caller's "now"; solved frames, the calibration in force and the per-sensor health come out
// as values. The fusion node only enqueues, calls this, converts and writes; tests drive it
// directly with exact times.
//
//   sample ─► FrameAssembler (verdict, buffer, slerp to the frame time, stale flags)
//          ─► Calibrator (while calibrating; every accepted sample at its own stamp, so that
//             samples arriving after their frame still count) ─► Calibration in force
//   frame  ─► FrameSolver (eq. 4, product of exponentials, ISB / inter-segment angles)
//
// Input quaternions are judged once, by the assembler (check_unit_quaternion); the solver sees
// only slerped unit readings. No clock, no thread, no log; no heap allocation per sample or
// per tracked frame (calibration windows and the calibrator's own buffers aside).

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/assembly/frame_assembler.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/core/fusion/heading_constraint.hpp"

namespace twistmocap {

/// Where a subject's fusion stands (the Skeleton and Status topics carry it).
enum class FusionState : std::uint8_t {
  WaitingForSensors,  ///< not every mapped sensor has reported yet
  Calibrating,        ///< a calibration procedure is running (holding a pose)
  Tracking,           ///< calibrated, all sensors fresh
  Degraded,           ///< calibrated, some sensors stale or missing
  Uncalibrated,       ///< sensors fresh, no calibration yet
};

/// How a calibration was started: automatically (first still N-pose, then T-pose), or by a
/// command naming the pose the subject holds first (the other one follows).
enum class CalibrationStart : std::uint8_t { Auto, TPose, NPose };

enum class FusionCommandKind : std::uint8_t {
  StartTPoseCalibration,
  StartNPoseCalibration,
  ReZeroHeading,      ///< keep mount rotations; the trunk's current heading becomes world +x
  ResetCalibration,   ///< forget the calibration (auto mode starts over)
  RequestStatus,      ///< a status report is due now
};

struct FusionCommand {
  FusionCommandKind kind = FusionCommandKind::RequestStatus;
  std::uint32_t source_id = 0;        ///< who sent it: repeats are recognised per source
  std::uint64_t sequence_number = 0;  ///< sender's counter; not above the last seen → ignored
  double hold_s = 0.0;                ///< calibration pose hold time [s]; 0 = the params' default
};

/// One orientation sample as it arrives.
struct OrientationSample {
  SensorId sensor = 0;
  std::uint64_t sequence_number = 0;
  std::int64_t sensor_stamp_ns = 0;   ///< sensor clock
  std::int64_t publish_stamp_ns = 0;  ///< sender's clock at publish (latency accounting)
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
  std::uint32_t filter_flags = 0;     ///< the onboard filter's health bits, passed through
};

/// Everything known about one mapped sensor's health, in one place.
struct SensorHealth {
  SensorId sensor = 0;
  SegmentId segment = SegmentId::Pelvis;
  SensorCounters samples;             ///< offered samples by verdict
  /// Missed deadlines: arrival gaps of more than SubjectFusionParams::deadline_ns (one per
  /// period of silence, as DDS counts them), plus the transport's reports if its readers ask
  /// for a deadline.
  std::uint32_t deadline_missed = 0;
  bool seen = false;                  ///< an accepted sample ever arrived
  bool alive = false;                 ///< a live sender serves it (false after sensor_lost)
  bool stale = false;                 ///< missed the last frame (or never seen)
  std::uint32_t filter_flags = 0;     ///< of the last accepted sample
  std::int64_t last_sensor_stamp_ns = 0;
};

/// A released frame and what the node needs to publish it.
struct FusedFrame {
  std::uint64_t sequence = 0;
  std::int64_t stamp_ns = 0;                    ///< frame time (sensor clock)
  std::int64_t oldest_sensor_stamp_ns = 0;      ///< of the samples used (0: none usable)
  std::int64_t newest_sensor_stamp_ns = 0;
  std::int64_t first_sample_publish_ns = 0;     ///< earliest publish stamp among them
  std::int64_t completing_sample_publish_ns = 0;  ///< publish stamp of the sample that completed it
  FusionState state = FusionState::WaitingForSensors;
  bool calibrated = false;                      ///< `solved` holds this frame's solution
  std::array<bool, kSegmentCount> segment_stale{};  ///< the segment's sensor missed the frame
  SkeletonFrame solved;                         ///< valid when calibrated
};

struct SubjectFusionParams {
  FrameAssemblerParams assembler{};
  CalibratorParams calibrator{};
  FrameSolverParams solver{};
  /// Calibrate from the first still N-pose then T-pose; false: only on command.
  bool auto_calibrate = true;
  /// A sensor whose samples stop arriving for this long misses a deadline, and again for each
  /// further such period (the IMU topic's offered deadline, 2 periods at 40 Hz). Counted here
  /// from arrival times, not by the transport: Fast DDS 2.9's reader deadline costs a scan of
  /// every instance per sample. nullopt = not counted.
  std::optional<std::int64_t> deadline_ns = 50'000'000;
  /// A status report at least this often [ns] …
  std::int64_t status_period_ns = 500'000'000;
  /// … and on a change, but not more often than this [ns].
  std::int64_t status_min_gap_ns = 100'000'000;
  /// Magnetometer-free (6D) sensors: correct each tracked frame's child headings from the 1- and
  /// 2-DoF joint constraints (heading_constraint.hpp); restarts with every new calibration (kept
  /// across a heading re-zero). The sensors must share an earth frame at calibration. nullopt = off.
  std::optional<HeadingConstraintParams> heading_constraint;
};

class SubjectFusion {
 public:
  /// Keeps copies. Throws std::invalid_argument when validate(model) fails, the map is empty,
  /// or a rate/period is not positive.
  SubjectFusion(const BodyModel& model, const SensorMap& map, SubjectFusionParams params = {});

  // --- input -----------------------------------------------------------------------------
  /// Offers one sample; the verdict says whether it will be fused (counted either way).
  SampleVerdict add(const OrientationSample& reading, std::int64_t now_ns);
  /// The next frame, if due at now_ns (complete, or its bounded wait is over), into `out`
  /// (every field overwritten). Call until false: several frames may be due after a pause.
  bool next_frame(std::int64_t now_ns, FusedFrame& out);
  /// A command; false when it was a repeat (same or older sequence from the same source).
  bool command(const FusionCommand& command);
  /// The transport reports a missed deadline / no live sender for this sensor.
  void deadline_missed(SensorId sensor);
  void sensor_lost(SensorId sensor);

  // --- calibration ------------------------------------------------------------------------
  /// The calibration in force (nullopt: none, or reset).
  const std::optional<Calibration>& calibration() const { return calibration_; }
  /// How the calibration in force was started.
  std::optional<CalibrationStart> calibration_start() const { return calibration_start_; }
  /// The calibrator's report for the calibration in force; nullopt after a re-zero or reset,
  /// or when none was ever completed.
  const std::optional<CalibrationReport>& calibration_report() const { return report_; }
  /// +1 on every change of the calibration in force (new, re-zeroed, reset): publish on change.
  std::uint64_t calibration_sequence() const { return calibration_sequence_; }
  /// The procedure running now, if any.
  std::optional<CalibrationStart> calibrating() const { return calibrating_; }
  /// Puts a calibration computed elsewhere in force — a peer fusion's (the latched Calibration
  /// topic: hot standby, restart) or a state file's — exactly as if it had been completed here:
  /// the same mount rotations and heading offsets give the same solved frames. Ends a running
  /// procedure (automatic or commanded: the subject need not hold a pose again); keeps no
  /// report; calibration_sequence() +1. false, and nothing changes, when no segment is
  /// calibrated, a calibrated segment names another sensor than this map's on it, or a rotation is not a finite
  /// unit quaternion (|‖q‖ − 1| > 1e-6).
  bool restore_calibration(const Calibration& c, std::optional<CalibrationStart> start);

  // --- health and status --------------------------------------------------------------------
  FusionState state() const { return state_; }
  /// Mapped sensors in SegmentId order.
  const std::vector<SensorHealth>& sensors() const { return health_; }
  std::uint64_t rejected_unknown_sensor() const { return unknown_sensor_samples_[SampleVerdict::UnknownSensor]; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t frames() const { return frames_; }
  std::uint64_t frames_incomplete() const { return assembler_.frames_incomplete(); }
  /// A status report is due: the period has passed, or something changed (at most every
  /// status_min_gap_ns).
  bool status_due(std::int64_t now_ns) const;
  void status_reported(std::int64_t now_ns);
  /// Earliest time at which something becomes due without new input (a frame's bounded wait
  /// running out, a status report), or nullopt.
  std::optional<std::int64_t> next_deadline(std::int64_t now_ns) const;

  const SensorMap& map() const { return map_; }
  const SubjectFusionParams& params() const { return params_; }

 private:
  void begin_calibration(CalibrationStart start, double hold_s);
  void finish_calibration();
  void set_calibration(Calibration c, std::optional<CalibrationStart> start, std::optional<CalibrationReport> report);
  void reset_calibration();
  std::optional<std::size_t> slot(SensorId s) const;
  void count_missed_deadlines(std::size_t slot, std::int64_t now_ns);  ///< one sensor's
  void count_missed_deadlines(std::int64_t now_ns);                    ///< every sensor's

  BodyModel model_;
  SensorMap map_;
  SubjectFusionParams params_;
  std::optional<SegmentId> trunk_;  ///< heading re-zero reference: torso, else pelvis

  FrameAssembler assembler_;
  std::vector<SensorHealth> health_;
  /// Per health_ slot: when the current deadline period of silence ends (0: no sample yet).
  std::vector<std::int64_t> deadline_due_ns_;
  SensorCounters unknown_sensor_samples_;  ///< samples of sensors not in the map
  std::vector<SensorReading> readings_;  ///< scratch for the solver

  std::optional<Calibrator> calibrator_;
  std::optional<CalibrationStart> calibrating_;
  std::optional<Calibration> calibration_;
  std::optional<CalibrationStart> calibration_start_;
  std::optional<CalibrationReport> report_;
  std::optional<FrameSolver> solver_;
  std::optional<HeadingConstraint> heading_;       ///< params_.heading_constraint, while calibrated
  std::optional<std::int64_t> last_solved_ns_;     ///< stamp of the last frame heading_ saw
  std::uint64_t calibration_sequence_ = 0;
  std::optional<Eigen::Quaterniond> trunk_earth_R_sensor_;  ///< newest usable trunk reading

  std::map<std::uint32_t, std::uint64_t> last_command_sequence_;  ///< per command source
  FusionState state_ = FusionState::WaitingForSensors;
  std::uint64_t samples_ = 0, rejected_ = 0, frames_ = 0;
  bool status_dirty_ = true;
  std::optional<std::int64_t> last_status_ns_;
};

}  // namespace twistmocap
