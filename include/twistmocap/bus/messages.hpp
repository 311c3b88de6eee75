#pragma once
// The project's messages as plain C++ values (no vendor type). Each mirrors one IDL type in
// idl/ field by field; the backends convert at one place each way. Keys are small integers
// (subject id, sensor id) so that both vendors agree on instance identity (DDS-NOTES.md).
// Stamps are integer nanoseconds: sensor stamps on the sensor's clock, publish stamps on
// the publisher's wall clock (CLOCK_REALTIME), so latency can be computed by any consumer.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace twistmocap::bus {

inline constexpr std::size_t kSegments = 15;  ///< = core kSegmentCount, indexed by SegmentId
inline constexpr std::size_t kJoints = 14;    ///< = core kJointCount, indexed by JointId

/// Unit quaternion, named fields (never an array, so the order can't be mistaken).
struct Quaternion {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
  friend bool operator==(const Quaternion&, const Quaternion&) = default;
};

struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
  friend bool operator==(const Vector3&, const Vector3&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/imu — one orientation sample of one sensor.

/// Health flags of the on-sensor orientation filter (bit mask in ImuSample::filter_flags);
/// one bit per field of core FilterHealth (orientation_filter.hpp).
namespace filter_flag {
inline constexpr std::uint32_t initialized = 1u << 0;     ///< orientation set from a valid sample
inline constexpr std::uint32_t input_rejected = 1u << 1;  ///< last raw sample rejected (NaN, dt ≤ 0)
inline constexpr std::uint32_t still = 1u << 2;           ///< rest detected
inline constexpr std::uint32_t bias_converged = 1u << 3;  ///< gyro bias estimate settled
inline constexpr std::uint32_t acc_rejected = 1u << 4;    ///< high dynamics: gravity correction skipped
inline constexpr std::uint32_t mag_rejected = 1u << 5;    ///< magnetic disturbance: heading correction skipped
inline constexpr std::uint32_t mag_used = 1u << 6;        ///< heading corrected by the magnetometer
}  // namespace filter_flag

struct ImuSample {
  std::uint32_t subject_id = 0;  ///< key
  std::uint32_t sensor_id = 0;   ///< key
  std::uint64_t sequence_number = 0;    ///< per sensor, +1 per sample
  std::int64_t sensor_stamp_ns = 0;   ///< sample time on the sensor's clock
  std::int64_t publish_stamp_ns = 0;  ///< publisher's wall clock at write
  Quaternion earth_R_sensor;          ///< filter output: sensor frame → sensor's earth frame
  std::uint32_t filter_flags = 0;     ///< filter_flag bits
  bool has_gyro = false, has_acc = false, has_mag = false;  ///< which raw fields are set
  Vector3 gyro_rad_s;  ///< raw angular rate, sensor frame
  Vector3 acc_m_s2;    ///< raw specific force, sensor frame
  Vector3 mag_uT;      ///< raw magnetic field, sensor frame, microtesla
  friend bool operator==(const ImuSample&, const ImuSample&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/imu_hub — every sensor of one hub at one instant, in one write.

/// The wire bound of ImuHubSample::samples (sequence<ImuSample, 32> in idl/ImuHubSample.idl):
/// a longer hub sample is not written (Writer::write returns false) and a reader rejects it.
inline constexpr std::size_t kMaxHubSamples = 32;

/// A hub (an Xsens Awinda station, a phone app) that delivers all of a subject's sensors at
/// once publishes this instead of one ImuSample per sensor: one write, one DDS sample, one
/// wake-up of the reader. The fusion treats each element exactly as a twistmocap/imu sample.
struct ImuHubSample {
  std::uint32_t subject_id = 0;  ///< key; every element's subject_id equals it
  std::uint32_t hub_id = 0;      ///< key: which hub of the subject (one subject may wear several)
  std::uint64_t sequence_number = 0;  ///< per hub, +1 per hub sample
  std::int64_t publish_stamp_ns = 0;  ///< publisher's wall clock at write; each element's equals it
  std::vector<ImuSample> samples;     ///< at most kMaxHubSamples, one per sensor
  friend bool operator==(const ImuHubSample&, const ImuHubSample&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/skeleton — one fused full-body frame of one subject.

enum class FusionState : std::uint8_t {
  WaitingForSensors = 0,  ///< not every mapped sensor has reported yet
  Calibrating = 1,        ///< holding a calibration pose
  Tracking = 2,           ///< calibrated, all sensors fresh
  Degraded = 3,           ///< calibrated, some sensors stale or missing
  Uncalibrated = 4,       ///< sensors fresh, no calibration yet
};

struct SegmentPose {
  Vector3 world_p_segment;     ///< segment frame origin in the world frame, metres
  Quaternion world_R_segment;  ///< segment orientation in the world frame
  bool valid = false;          ///< pose computed from a calibrated sensor (or its chain)
  bool stale = false;          ///< its sensor missed the frame: pose held/extrapolated
  friend bool operator==(const SegmentPose&, const SegmentPose&) = default;
};

/// One joint: its centre and its angles, in degrees.
/// - Clinical (ISB, Wu et al. 2002/2005; core joint_angles.hpp): the joint's Cardan/JCS
///   sequence as first/second/third angle, each named after its positive direction in core
///   (e.g. hip: flexion, adduction, internal rotation; shoulder: plane of elevation,
///   elevation, internal rotation). Table per joint in docs/dds.md. Zero in the N-pose.
/// - Inter-segment (paper §IV, core inter_segment_angles.hpp): the angle between the long
///   axes of the two segments, for shoulders, elbows and knees; invalid at other joints.
/// - Twist (paper §III): parent_R_child = exp(θ ω̂), θ = twist_angle_deg ≥ 0, ω = twist_axis
///   (unit) in the parent segment frame (= world frame in the reference pose).
struct JointState {
  Vector3 world_p_joint;  ///< joint centre in the world frame, metres
  bool position_valid = false;
  double isb_first_deg = 0.0;
  double isb_second_deg = 0.0;
  double isb_third_deg = 0.0;
  bool isb_gimbal_lock = false;  ///< first/third share their sum by convention (core docs)
  bool isb_valid = false;
  double inter_segment_deg = 0.0;
  bool inter_segment_valid = false;
  double twist_angle_deg = 0.0;
  Vector3 twist_axis;
  bool twist_valid = false;
  friend bool operator==(const JointState&, const JointState&) = default;
};

struct Skeleton {
  std::uint32_t subject_id = 0;  ///< key
  std::uint32_t source_id = 0;   ///< which fusion participant produced it (hot standby)
  std::uint64_t frame_sequence = 0;
  std::int64_t frame_stamp_ns = 0;           ///< the time the poses refer to (sensor clock)
  std::int64_t oldest_sensor_stamp_ns = 0;   ///< oldest sensor stamp among samples used
  std::int64_t newest_sensor_stamp_ns = 0;   ///< newest sensor stamp among samples used
  std::int64_t first_sample_publish_stamp_ns = 0;  ///< earliest publish stamp of those samples
  /// Publish stamp of the sample that completed the frame (the newest one used; for a frame
  /// released by its bounded wait, the newest that arrived): latency from it is the fusion's own.
  std::int64_t completing_sample_publish_stamp_ns = 0;
  std::int64_t fusion_publish_stamp_ns = 0;  ///< fusion's wall clock at write
  FusionState fusion_state = FusionState::WaitingForSensors;
  bool calibrated = false;
  std::array<SegmentPose, kSegments> segments{};  ///< indexed by SegmentId
  std::array<JointState, kJoints> joints{};       ///< indexed by JointId
  friend bool operator==(const Skeleton&, const Skeleton&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/calibration — the sensor-to-segment calibration in use (transient local).

enum class CalibrationPose : std::uint8_t { None = 0, TPose = 1, NPose = 2, AutoStill = 3 };
enum class SegmentCalibrationStatus : std::uint8_t {
  NoSensor = 0,    ///< no sensor mapped to this segment
  Pending = 1,     ///< sensor mapped, not calibrated yet
  Calibrated = 2,
  Failed = 3,      ///< the sensor moved or reported bad data during the pose
};

struct SegmentCalibration {
  std::uint32_t sensor_id = 0;
  SegmentCalibrationStatus status = SegmentCalibrationStatus::NoSensor;
  Quaternion sensor_R_segment;  ///< mount rotation (paper eq. 4)
  Quaternion world_R_earth;     ///< heading offset: a rotation about the vertical
  friend bool operator==(const SegmentCalibration&, const SegmentCalibration&) = default;
};

struct Calibration {
  std::uint32_t subject_id = 0;  ///< key
  std::uint32_t source_id = 0;
  std::uint64_t sequence_number = 0;    ///< +1 per new calibration of this subject
  std::int64_t stamp_ns = 0;     ///< when it was computed (fusion wall clock)
  CalibrationPose pose = CalibrationPose::None;
  std::array<SegmentCalibration, kSegments> segments{};  ///< indexed by SegmentId
  friend bool operator==(const Calibration&, const Calibration&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/command — requests to the fusion participant.

enum class CommandKind : std::uint8_t {
  None = 0,
  StartTPoseCalibration = 1,
  StartNPoseCalibration = 2,
  ReZeroHeading = 3,     ///< keep mount rotations, re-estimate heading from the trunk
  ResetCalibration = 4,  ///< forget the calibration
  RequestStatus = 5,     ///< publish a Status now
};

struct Command {
  std::uint32_t subject_id = 0;  ///< key
  std::uint32_t source_id = 0;   ///< who sent it
  std::uint64_t sequence_number = 0;    ///< sender's counter, lets the receiver drop repeats
  std::int64_t stamp_ns = 0;
  CommandKind kind = CommandKind::None;
  double hold_s = 0.0;           ///< calibration pose hold time; 0 = fusion's default
  friend bool operator==(const Command&, const Command&) = default;
};

// ---------------------------------------------------------------------------------------
// twistmocap/status — health of one subject's fusion.

struct SensorHealth {
  std::uint32_t sensor_id = 0;
  bool present = false;        ///< a sensor is mapped to this segment
  std::uint64_t received = 0;  ///< samples received (accepted + rejected)
  std::uint64_t accepted = 0;
  std::uint64_t rejected_nan = 0;
  std::uint64_t rejected_non_unit = 0;
  std::uint64_t rejected_sequence = 0;      ///< duplicate or out-of-order sequence/stamp
  std::uint64_t rejected_future_stamp = 0;
  std::uint32_t deadline_missed = 0;        ///< DDS requested-deadline-missed count
  bool stale = false;          ///< no fresh sample for the current frame
  bool alive = false;          ///< a live writer serves this sensor (DDS liveliness)
  std::uint32_t filter_flags = 0;           ///< last sample's filter_flag bits
  std::int64_t last_sensor_stamp_ns = 0;
  friend bool operator==(const SensorHealth&, const SensorHealth&) = default;
};

struct Status {
  std::uint32_t subject_id = 0;  ///< key
  std::uint32_t source_id = 0;
  std::int64_t stamp_ns = 0;
  FusionState fusion_state = FusionState::WaitingForSensors;
  std::uint64_t frames_published = 0;
  std::uint64_t frames_incomplete = 0;       ///< published after the bounded wait, sensors missing
  std::uint64_t rejected_unknown_sensor = 0;  ///< samples for a sensor id not in the map
  std::array<SensorHealth, kSegments> sensors{};  ///< indexed by SegmentId of the sensor
  friend bool operator==(const Status&, const Status&) = default;
};

}  // namespace twistmocap::bus
