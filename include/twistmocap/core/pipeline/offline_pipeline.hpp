#pragma once
// The offline pipeline (docs/offline-pipeline.md), pure: recorded sensor streams in, skeleton
// frames out, in the same steps the live fusion takes:
//   raw gyro/acc/mag ─► orientation filter (FilterParams::kind, per sensor, at the raw rate)
//                    ─► accelerometer bias from the calibration's still windows, subtracted, and
//                       the filter run again (raw input, AccBiasCorrectionParams; acc_bias.hpp)
//   earth_R_sensor   ─► slerp to the frame times (frame_rate_hz grid from the first common stamp)
//                    ─► Calibrator (still N-pose then T-pose, found automatically, calibrator.hpp;
//                       or one still pose with the facing from a sensor axis or given:
//                       CalibrationProcedure::one_pose, for vendor recordings)
//                    ─► FrameSolver for every frame (eq. 4, PoE kinematics, ISB and inter-segment angles)
// Without magnetometer (6D) the raw path adds a gyro re-zero at still phases and a one-time
// heading alignment (magnetometer_free.hpp), and the frames get the joint-constraint heading
// correction (heading_constraint.hpp) before they are solved.
// Every frame, including those before calibration ended, is solved with the final calibration
// (offline we may look back); OfflineResult::calibration_end_ns says which frames were the
// calibration phase. No files, clocks or threads: the CLI's `process` command wraps this.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/calibration/acc_bias.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/filters/any_filter.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/fusion/heading_constraint.hpp"
#include "twistmocap/core/pipeline/magnetometer_free.hpp"
#include "twistmocap/core/sim/motion.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/core/pipeline/sensor_streams.hpp"

namespace twistmocap {

/// Accelerometer-bias correction of raw input (docs/offline-pipeline.md, docs/calibration.md): the
/// calibration's still windows (N-pose, T-pose) give each sensor's observable bias components
/// (arm sensors: the two perpendicular to the forward axis; the others: along gravity), which are
/// subtracted from its accelerometer before the filter runs again. Filter-agnostic: it corrects
/// the filter's input.
struct AccBiasCorrectionParams {
  /// Estimate and subtract. Default true (measured gain: docs/calibration.md).
  bool enabled = true;
  AccBiasParams estimator{};
  /// The calibration windows are first looked for in this much of the recording (a first filter
  /// pass over that prefix only), then in 4× as much, then in the whole recording [s]. Default 15.
  double search_s = 15.0;
  /// Each sensor's own still ranges in this long after the calibration's last window join the fit
  /// (gyro integrated from the first window on): a still pose other than N and T — an arm held
  /// forward — observes the component the N→T turn cannot, the one along the forward axis. The
  /// longer, the more gyro drift (and gyro scale error) enters the rotations; 0: the
  /// calibration windows only [s]. Default 60.
  double later_still_s = 60.0;
  StillDetectionParams still{};  ///< how the later still ranges are found
  /// At most this many later still ranges per sensor (the earliest). Default 40.
  std::size_t max_later_windows = 40;
};

struct OfflinePipelineParams {
  FilterParams filter{};                  ///< which orientation filter, with its parameters; raw input only
  AccBiasCorrectionParams acc_bias{};     ///< raw input only
  double frame_rate_hz = 40.0;            ///< skeleton frame rate [Hz], > 0
  CalibrationProcedure procedure{};       ///< default: N-pose, then T-pose (facing from the arms); one_pose(…): one still N-pose
  CalibratorParams calibrator{};
  FrameSolverParams solver{};
  /// Magnetometer-free (6D) runs: correct each segment's heading relative to its parent from the
  /// 1- and 2-DoF joint constraints (heading_constraint.hpp) before solving; nullopt = off.
  std::optional<HeadingConstraintParams> heading_constraint;
  /// Magnetometer-free (6D) runs on raw input: each 6D filter's heading starts from its own
  /// sensor's x axis, so the sensors share no earth frame and no static pose can tell a heading
  /// offset from a mount turned about the segment's long axis. With a value, the headings are
  /// aligned once from acc + magnetometer averaged over this many seconds from the start (a
  /// still start in a clean field; the magnetometer is not used after it) and passed to the
  /// calibration as procedure.common_R_earth. nullopt = no alignment (needs sensors that already
  /// share an earth frame, e.g. after the q_I step of align_earth_frames).
  std::optional<double> start_heading_alignment_s;
  /// Magnetometer-free (6D) runs on raw input: in 6D the heading drift is the gyro bias about
  /// the vertical, so re-zero the gyro at still phases before filtering (remove_still_gyro_bias).
  std::optional<StillGyroBiasParams> still_gyro_bias;
};

/// Runs the chosen filter (params.filter) over one sensor's raw samples. Output: one earth_R_sensor per input
/// sample (same stamps); samples before the filter is initialised, or NaN input before that,
/// give a NaN quaternion (the frame solver then flags the segment NonFinite); a rejected sample
/// repeats the previous estimate. The first sample's dt is taken as the median sample spacing.
/// `rejected` (optional) receives the number of samples the filter rejected.
QuaternionStream filter_stream(const RawStream& raw, const OfflinePipelineParams& params,
                               std::size_t* rejected = nullptr);

/// Progress of a long run: fraction done in [0, 1] (called at most ~100 times).
using ProgressFn = std::function<void(double)>;

/// One sensor's accelerometer bias as the pipeline estimated it.
struct SensorAccBias {
  SensorId sensor = 0;
  AccBiasEstimate estimate;  ///< status, observed components (others 0), their σ, window flags
  bool applied = false;      ///< subtracted from the sensor's accelerometer (ok and something observed)
};

/// The accelerometer-bias step on its own: the still windows the Calibrator takes on the filtered
/// streams (a prefix of params.acc_bias.search_s first), then estimate_acc_bias per mapped stream
/// from its raw samples in them and in its own later still ranges (gyro integrated between them,
/// its bias from the calibration windows). One entry per mapped stream with increasing stamps, in
/// order; empty when the calibration does not complete. Throws as run_offline_pipeline does.
std::vector<SensorAccBias> estimate_acc_biases(const SensorMap& map, const std::vector<RawStream>& streams,
                                               const OfflinePipelineParams& params);

struct OfflineResult {
  CalibrationReport calibration;  ///< the Calibrator's report (ok or not)
  bool calibrated = false;        ///< the Calibrator completed (its report may still list problems)
  /// Stamp of the frame at which the Calibrator completed; frames at or before it are the
  /// calibration phase. The last frame's stamp when it never completed.
  std::int64_t calibration_end_ns = 0;
  std::vector<SkeletonFrame> frames;
  /// Input problems (plain words): sensors in the streams but not in the map, mapped sensors
  /// without a stream, streams whose stamps do not increase.
  std::vector<std::string> problems;
  /// Raw input with params.acc_bias.enabled: the estimate of every mapped sensor (estimate_acc_biases).
  std::vector<SensorAccBias> acc_bias;
};

/// Receives each frame in time order (and whether it lies in the calibration phase) instead of
/// storing it in OfflineResult::frames: constant memory for long recordings.
using FrameSink = std::function<void(const SkeletonFrame& frame, bool calibration_phase)>;

/// Quaternion input → frames. Streams of unmapped sensors are ignored (and listed in problems).
/// Throws std::invalid_argument for a non-positive frame rate or when no mapped stream has two
/// samples in a common time range.
OfflineResult run_offline_pipeline(const BodyModel& model, const SensorMap& map,
                                   const std::vector<QuaternionStream>& streams,
                                   const OfflinePipelineParams& params = {}, const ProgressFn& progress = {});
/// Same, frames to `sink` (OfflineResult::frames stays empty).
OfflineResult run_offline_pipeline(const BodyModel& model, const SensorMap& map,
                                   const std::vector<QuaternionStream>& streams, const OfflinePipelineParams& params,
                                   const ProgressFn& progress, const FrameSink& sink);

/// Raw input: the accelerometer-bias step (params.acc_bias), filter_stream on every stream with the
/// applied biases subtracted (together the first half of the progress), then the above.
OfflineResult run_offline_pipeline(const BodyModel& model, const SensorMap& map,
                                   const std::vector<RawStream>& streams,
                                   const OfflinePipelineParams& params = {}, const ProgressFn& progress = {});
OfflineResult run_offline_pipeline(const BodyModel& model, const SensorMap& map, const std::vector<RawStream>& streams,
                                   const OfflinePipelineParams& params, const ProgressFn& progress,
                                   const FrameSink& sink);

/// Ground truth as a skeleton frame: segment poses and joint positions by forward kinematics of
/// the true state (root where the motion puts it), both kinds of angles from its joint rotations,
/// everything Measured.
SkeletonFrame truth_frame(const BodyModel& model, const BodyState& state, std::int64_t stamp_ns,
                          const IsbParams& isb = {});

}  // namespace twistmocap
