#pragma once
// Sensor-to-segment calibration from static poses (paper eq. 4, DESIGN §5).
//
// Model, per sensor i on segment s:
//   world_R_segment = world_R_earth_i · earth_i_R_sensor · sensor_R_segment
// In a known static pose P every world_R_segment is known (reference_orientation), so one
// still window gives the product world_R_earth_i · (…) · sensor_R_segment but not its split:
// for any yaw ψ, (Rz(ψ)·world_R_earth_i, sensor_R_segment') fits equally well. The subject's
// facing (which fixes world_R_earth) therefore comes from
//   (a) a second pose: the arm sensors' rotation between N- and T-pose is an abduction about
//       the subject's anterior axis, seen in the earth frame — it points where the subject faces
//       (calibrate); or
//   (b) outside knowledge: a facing given in the earth frame (calibrate_with_facing).
// Both assume one common earth frame for all IMUs; the paper's q_I step (all IMUs held in one
// common orientation before mounting) measures the heading offsets when they differ
// (align_earth_frames), and its result can be passed to either function.
//
// Pure functions plus one stateful class (Calibrator) that finds the still windows in a live
// stream. No clocks, no I/O: time comes in as an argument, problems go out as values.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/calibration/calibration.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/lie/unit_quaternion.hpp"

namespace twistmocap {

/// The known poses a subject stands still in.
///   NPose: the anatomical reference pose (standing, arms at the sides, palms forward);
///          every world_R_segment is the identity by definition (body_model.hpp).
///   TPose: as the N-pose but with both arms (upper arm, forearm, hand) abducted 90° about the
///          anterior (x) axis to horizontal, palms still forward (thumbs up): left Rx(+90°),
///          right Rx(−90°) (mirrored).
enum class CalibrationPose : std::uint8_t { NPose, TPose };

/// world_R_segment of segment s in the given pose (world x = subject's facing, z up).
Eigen::Quaterniond reference_orientation(CalibrationPose pose, SegmentId s);

/// Rotation about the vertical (world/earth z) by angle rad.
Eigen::Quaterniond yaw_rotation(double angle_rad);
/// Heading of a rotation: the yaw of the rotated x axis projected on the horizontal plane,
/// atan2(y, x) in (−π, π]. nullopt when the rotated x axis is within ~6° of vertical
/// (horizontal projection shorter than 0.1), where the heading is ill defined.
std::optional<double> heading_of(const Eigen::Quaterniond& q);

// ---------------------------------------------------------------------------------------
// Quaternion averaging

/// Result of averaging the valid samples of a window.
struct QuaternionMean {
  Eigen::Quaterniond mean = Eigen::Quaterniond::Identity();  ///< unit; w ≥ 0
  std::size_t used = 0;      ///< valid samples averaged
  std::size_t rejected = 0;  ///< samples skipped: non-finite or | |q| − 1 | > unit_norm_tolerance
  double spread_rad = 0.0;   ///< largest angle between a used sample and the mean
};

/// Average rotation of unit quaternions by the eigenvector method of Markley, Cheng, Crassidis
/// and Oshman, "Averaging Quaternions", J. Guidance, Control, and Dynamics 30(4), 2007: the
/// eigenvector of the largest eigenvalue of M = Σ q qᵀ (4×4). Sign-invariant (q and −q are the
/// same rotation), so no hemisphere bookkeeping is needed. Invalid samples are skipped and
/// counted; valid ones are normalized first. used == 0 → mean is the identity.
QuaternionMean average_quaternions(const std::vector<Eigen::Quaterniond>& samples,
                                   double unit_norm_tolerance = kUnitNormTolerance);

// ---------------------------------------------------------------------------------------
// Batch calibration

/// Every field: meaning, unit, default.
struct CalibratorParams {
  /// Fewest valid samples a sensor needs in a window. Default 10 (a quarter of a 1 s window at
  /// 40 Hz): a best-effort stream on an overloaded host or network may deliver well under half
  /// of its samples, and the mean of 10 still samples is already far inside max_spread_rad.
  std::size_t min_samples = 10;
  /// Stillness: a window whose samples deviate from their mean by more than this angle is
  /// "not still" for that sensor [rad]. Default 3° (a still subject with a good filter shows
  /// well under 1°; a slow sway a few degrees).
  double max_spread_rad = 0.05235987755982988;
  /// A sample with | |q| − 1 | above this is rejected (not a rotation) [-]. Default 0.01.
  double unit_norm_tolerance = kUnitNormTolerance;
  /// Two-pose facing: the observed horizontal part of the arm sensors' rotation must reach this
  /// fraction of the expected one (1 for a perfect N↔T change) [-]. Default 0.5: an arm raised
  /// only to ~45° instead of 90°, or the same pose twice, is reported as too similar.
  double min_facing_signal = 0.5;
  /// Two-pose: if the trunk (torso, else pelvis) sensor shows the subject turning about the
  /// vertical between the windows, remove that turn before reading the facing, and use the
  /// turned heading for the second window's mount estimate. Default true.
  bool compensate_trunk_turn = true;

  // Live detection (Calibrator only) ---------------------------------------------------
  /// Length of the still window the Calibrator looks for [ns]. Default 1 s.
  std::int64_t still_duration_ns = 1'000'000'000;
  /// How often the Calibrator tests for stillness [ns]. Default 100 ms.
  std::int64_t check_interval_ns = 100'000'000;
  /// Once a still window is found, the Calibrator waits this long (still all the time) and takes
  /// the window then, so that the slow end of the motion into the pose — already inside the
  /// spread limit but not yet at rest — has left the window [ns]. Default 0.5 s.
  std::int64_t settle_ns = 500'000'000;
  /// Two-pose: the second still window is accepted only when some sensor whose segment moves
  /// between the two poses has turned at least this much since the first window [rad].
  /// Default 45°.
  double min_pose_change_rad = 0.7853981633974483;
};

/// One pose, still: the earth_R_sensor samples of each sensor over the window.
struct StaticWindow {
  CalibrationPose pose = CalibrationPose::NPose;
  std::map<SensorId, std::vector<Eigen::Quaterniond>> earth_R_sensor;
};

/// Per sensor: common_R_earth_i, the heading offset (rotation about z) that takes IMU i's own
/// earth frame to the common earth frame. A sensor without an entry is taken to report in the
/// common frame already (identity).
using EarthAlignment = std::map<SensorId, Eigen::Quaterniond>;

/// How one segment's calibration went.
enum class SegmentCalibrationStatus : std::uint8_t {
  NoSensor,       ///< no sensor mapped to the segment (allowed)
  Calibrated,     ///< calibration.segments[s] holds the result
  Missing,        ///< mapped sensor has no valid sample in any window
  TooFewSamples,  ///< fewer than min_samples valid samples in every window that had some
  NotStill,       ///< spread above max_spread_rad in every window that had enough samples
  NoHeading,      ///< two-pose facing unresolved: nothing calibrated
};

/// Statistics of one sensor in one window.
struct WindowStats {
  std::size_t used = 0;      ///< valid samples
  std::size_t rejected = 0;  ///< NaN / non-unit samples skipped
  double spread_rad = 0.0;   ///< see QuaternionMean
  bool usable = false;       ///< enough samples and still: the window contributed
};

struct SegmentCalibrationReport {
  SegmentCalibrationStatus status = SegmentCalibrationStatus::NoSensor;
  std::optional<SensorId> sensor;
  WindowStats first;   ///< the first (or only) window
  WindowStats second;  ///< two-pose only
  /// Two-pose, both windows usable: angle between the mount rotations estimated from each
  /// window alone [rad]; how well the subject matched the two reference poses. NaN otherwise.
  double pose_mismatch_rad = std::numeric_limits<double>::quiet_NaN();
};

struct CalibrationReport {
  Calibration calibration;
  /// True when every mapped sensor is calibrated, the facing is resolved, and no sample was
  /// rejected and no unmapped sensor was seen: nothing in `problems`.
  bool ok = false;
  /// One line each, plain words (sensor id, segment name, what, the numbers).
  std::vector<std::string> problems;
  std::array<SegmentCalibrationReport, kSegmentCount> segments{};
  /// The subject's facing (anterior direction) in the common earth frame: the yaw of world x
  /// seen from earth, world_R_earth = Rz(−facing_rad) · common_R_earth_i [rad].
  double facing_rad = 0.0;
  bool facing_resolved = false;
  /// Two-pose: observed / expected horizontal rotation of the arm sensors (≈ 1 when good).
  double facing_signal = std::numeric_limits<double>::quiet_NaN();
  /// Two-pose: number of sensors that contributed to the facing.
  std::size_t facing_sensors = 0;
  /// Two-pose: the subject's turn about the vertical between the windows, from the trunk
  /// sensor (0 when not compensated) [rad].
  double trunk_turn_rad = 0.0;
};

/// Two-pose calibration (facing from the arm abduction between the poses; needs at least one
/// calibrated arm sensor — upper arm, forearm or hand — whose reference orientation differs
/// between the two poses). Mount rotations are averaged over both windows. Segments whose
/// sensors are usable in only one window are calibrated from that one (and flagged).
CalibrationReport calibrate(const SensorMap& map, const StaticWindow& first, const StaticWindow& second,
                            const CalibratorParams& params = {}, const EarthAlignment& common_R_earth = {});

/// Single-pose calibration with the subject's facing given in the common earth frame
/// (from the setup, a compass, or facing_from_sensor_axis).
CalibrationReport calibrate_with_facing(const SensorMap& map, const StaticWindow& window,
                                        double facing_in_earth_rad, const CalibratorParams& params = {},
                                        const EarthAlignment& common_R_earth = {});

/// Yaw in the earth frame of a sensor axis projected on the horizontal plane, e.g. the
/// forward-pointing axis of a trunk sensor worn in a known way: gives calibrate_with_facing a
/// facing without a second pose. nullopt when that axis is near vertical (see heading_of).
std::optional<double> facing_from_sensor_axis(const Eigen::Quaterniond& earth_R_sensor,
                                              const Eigen::Vector3d& forward_in_sensor);

struct EarthAlignmentReport {
  EarthAlignment common_R_earth;  ///< the reference sensor maps to the identity
  bool ok = false;
  std::vector<std::string> problems;
  /// Per sensor: the tilt left after removing the heading offset [rad]; large when the IMUs were
  /// not really held in one orientation (or a filter's gravity estimate is off).
  std::map<SensorId, double> tilt_residual_rad;
};

/// The paper's q_I step: with all IMUs held still in one common orientation (e.g. side by side
/// in a box), common_R_earth_i = yaw part of earth_ref_R_sensor · (earth_i_R_sensor)⁻¹.
/// The common frame is the reference sensor's earth frame. max_tilt_rad: tilt residual above
/// which a sensor is reported (its heading offset is still returned).
EarthAlignmentReport align_earth_frames(const std::map<SensorId, std::vector<Eigen::Quaterniond>>& held_together,
                                        SensorId reference, const CalibratorParams& params = {},
                                        double max_tilt_rad = 0.05235987755982988);

/// Re-zero heading: the subject now faces a new direction and that shall become world +x.
/// From the trunk segment's current earth_R_sensor (trunk must be calibrated), every sensor's
/// world_R_earth is turned by the trunk's current heading; mount rotations are unchanged.
/// nullopt when the trunk has no calibration or its heading is ill defined (bent to horizontal).
std::optional<Calibration> rezero_heading(const Calibration& calibration, SegmentId trunk,
                                          const Eigen::Quaterniond& earth_R_sensor_of_trunk);

// ---------------------------------------------------------------------------------------
// Live calibration

/// The subject's facing read from one sensor's axis in the still pose (OpenSense's base IMU and
/// base heading axis): that axis of the sensor on `segment`, projected on the horizontal, points
/// where the subject faces. Error left: the horizontal angle between that axis and the subject's
/// true forward direction (how the sensor was strapped on).
struct FacingFromAxis {
  SegmentId segment = SegmentId::Pelvis;
  Eigen::Vector3d axis_in_sensor = Eigen::Vector3d::UnitX();  ///< any length > 0
};

/// Single-pose calibration with the facing from a sensor axis: the mean earth_R_sensor of the
/// sensor on axis.segment in the window (in the common frame, common_R_earth applied) gives the
/// facing (facing_from_sensor_axis), then calibrate_with_facing. When that sensor is unmapped,
/// absent, or its axis near vertical, the report has facing_resolved false, every segment
/// NoHeading, and a problem line saying why.
CalibrationReport calibrate_with_facing_axis(const SensorMap& map, const StaticWindow& window,
                                             const FacingFromAxis& axis, const CalibratorParams& params = {},
                                             const EarthAlignment& common_R_earth = {});

/// What to do: two poses (second set) or one pose with a given facing (facing_from_axis, else
/// facing_in_earth_rad).
struct CalibrationProcedure {
  CalibrationPose first = CalibrationPose::NPose;
  std::optional<CalibrationPose> second = CalibrationPose::TPose;
  double facing_in_earth_rad = 0.0;  ///< used only when second and facing_from_axis are empty
  std::optional<FacingFromAxis> facing_from_axis;  ///< used only when second is empty
  EarthAlignment common_R_earth;

  /// One still pose, facing given in the common earth frame.
  static CalibrationProcedure one_pose(CalibrationPose pose, double facing_in_earth_rad) {
    CalibrationProcedure p;
    p.first = pose;
    p.second.reset();
    p.facing_in_earth_rad = facing_in_earth_rad;
    return p;
  }
  /// One still pose, facing from a sensor axis (OpenSense-style).
  static CalibrationProcedure one_pose(CalibrationPose pose, FacingFromAxis axis) {
    CalibrationProcedure p = one_pose(pose, 0.0);
    p.facing_from_axis = axis;
    return p;
  }
};

struct TimedQuaternion {
  std::int64_t t_ns = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

/// Everything the Calibrator accumulates (copyable, for replays and regression tests).
struct CalibratorState {
  enum class Phase : std::uint8_t { WaitingFirst, WaitingSecond, Done };
  Phase phase = Phase::WaitingFirst;
  std::map<SensorId, std::deque<TimedQuaternion>> recent;  ///< last still_duration_ns per mapped sensor
  std::optional<std::int64_t> first_t_ns;  ///< first sample seen (for "observed a full window")
  std::int64_t next_check_ns = 0;
  std::optional<std::int64_t> still_since_ns;  ///< first check at which the current candidate was still
  /// The current candidate has been still since the first full window observed (the stream
  /// began mid-hold); then last_still is its newest still window, taken if the hold ends
  /// before settle_ns.
  bool held_since_start = false;
  std::optional<StaticWindow> last_still;
  std::optional<StaticWindow> first_window;
  std::optional<CalibrationReport> result;
  std::size_t unmapped_samples = 0;      ///< samples from sensors not in the map (ignored)
  std::size_t out_of_order_samples = 0;  ///< per-sensor timestamps not increasing (ignored)
};

/// Fed samples as they arrive; finds the still window(s) itself and calibrates.
/// Still window = the last still_duration_ns, observed in full, in which every mapped sensor
/// that reported with ≥ 2 samples stayed within max_spread_rad of its mean and at least one
/// sensor has min_samples; it is taken once every check for settle_ns has found one — or, when
/// the stream began mid-hold (still from the first full window on) and the hold ends sooner,
/// its last still window is taken then. In two-pose mode the second window must also differ from the first
/// by min_pose_change_rad on a sensor whose segment moves between the poses (a mapped set
/// without any such sensor gets a report right after the first window, flagging it).
class Calibrator {
 public:
  Calibrator(SensorMap map, CalibrationProcedure procedure, CalibratorParams params = {});

  /// One sample of sensor `sensor` at time t_ns (any monotonic clock, per sensor increasing).
  void add(SensorId sensor, std::int64_t t_ns, const Eigen::Quaterniond& earth_R_sensor);

  CalibratorState::Phase phase() const { return state_.phase; }
  /// The report, once the procedure has completed (ok or not).
  const std::optional<CalibrationReport>& result() const { return state_.result; }

  const CalibratorState& state() const { return state_; }
  void set_state(const CalibratorState& s) { state_ = s; }
  void reset() { state_ = CalibratorState{}; }

  const CalibratorParams& params() const { return params_; }
  const CalibrationProcedure& procedure() const { return procedure_; }

 private:
  std::optional<StaticWindow> still_window(std::int64_t t_ns, CalibrationPose pose) const;
  bool differs_from_first(const StaticWindow& w) const;

  SensorMap map_;
  CalibrationProcedure procedure_;
  CalibratorParams params_;
  CalibratorState state_;
};

}  // namespace twistmocap
