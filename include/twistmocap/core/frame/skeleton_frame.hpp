#pragma once
// One skeleton frame: what the fusion computes from one set of calibrated sensor readings
// (segment poses, joint positions, segment tips, both kinds of joint angles), with the
// validity of every quantity and the inputs that were rejected. A plain value of fixed size:
// filling one allocates nothing (FrameSolver::solve into a caller's frame).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/lie/se3.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap {

/// How far a quantity can be trusted. Ordered: a derived quantity takes the worst of its inputs.
enum class Validity : std::uint8_t {
  Measured,            ///< from a valid, calibrated reading (for derived values: all inputs measured)
  InferredFromParent,  ///< no usable sensor: the segment rigidly follows its parent (angles then 0)
  Invalid,             ///< unknown: bad reading, or depends on a segment whose orientation is unknown
};
constexpr Validity worst(Validity a, Validity b) { return a > b ? a : b; }

/// Why a segment is not Measured, or why an input was rejected.
enum class Reason : std::uint8_t {
  Ok,
  NoSensor,          ///< no sensor mapped to the segment
  NoReading,         ///< sensor mapped, but no reading for it in this frame
  NotCalibrated,     ///< sensor mapped, but the calibration has no (or a non-finite, or another sensor's) entry
  NonFinite,         ///< the quaternion has a NaN or infinite component
  NonUnit,           ///< |‖q‖ − 1| beyond FrameSolverParams::unit_norm_tolerance
  ParentInvalid,     ///< no usable sensor, and the parent it would follow is Invalid
  UnknownSensor,     ///< (rejected input) the sensor id is not in the sensor map
  DuplicateReading,  ///< (rejected input) a second reading for the same sensor in one frame; the first is used
};

std::string_view to_string(Validity v);
/// A short human-readable text, e.g. "no reading this frame".
std::string_view to_string(Reason r);

struct SegmentState {
  SE3 world_T_segment;  ///< origin at the proximal joint centre (pelvis: the root, at the world origin)
  Validity validity = Validity::Invalid;           ///< of the orientation
  Validity position_validity = Validity::Invalid;  ///< of the origin: worst over the chain from the root
  Reason reason = Reason::NoReading;               ///< why not Measured (Ok when Measured)
};

struct RejectedInput {
  SensorId sensor = 0;
  Reason reason = Reason::Ok;
};

/// Inputs not used in the frame, with the reason; fixed capacity (excess only counted).
struct RejectedInputs {
  static constexpr std::size_t kCapacity = 32;
  std::array<RejectedInput, kCapacity> items{};
  std::size_t count = 0;     ///< entries in `items`
  std::size_t overflow = 0;  ///< rejected inputs beyond kCapacity (not listed)

  void clear() { count = overflow = 0; }
  void push(SensorId sensor, Reason reason) {
    if (count < kCapacity) items[count++] = {sensor, reason};
    else ++overflow;
  }
  std::span<const RejectedInput> view() const { return {items.data(), count}; }
  std::size_t total() const { return count + overflow; }
};

struct SkeletonFrame {
  std::int64_t stamp_ns = 0;
  std::array<SegmentState, kSegmentCount> segments{};
  std::array<Eigen::Vector3d, kJointCount> joint_position{};     ///< joint centres, world frame [m]
  std::array<Validity, kJointCount> joint_position_validity{};   ///< worst over the chain to the joint
  std::array<Eigen::Vector3d, kSegmentCount> segment_tip{};      ///< distal ends, world frame [m]
  std::array<Validity, kSegmentCount> segment_tip_validity{};
  JointRotations parent_R_child{};                               ///< the joint rotations used
  InterSegmentAngles inter_segment{};                            ///< paper §IV angles [deg]
  IsbAngles isb{};                                               ///< clinical angles [deg]
  /// Validity of joint j's angles (both kinds): the worst of its parent's and child's orientation.
  std::array<Validity, kJointCount> angle_validity{};
  RejectedInputs rejected{};

  const SegmentState& segment(SegmentId s) const { return segments[index(s)]; }
  Validity angles_validity(JointId j) const { return angle_validity[index(j)]; }
  bool root_valid() const { return segments[0].validity == Validity::Measured; }
  std::size_t measured_segments() const {
    std::size_t n = 0;
    for (const auto& s : segments) n += s.validity == Validity::Measured;
    return n;
  }
};

}  // namespace twistmocap
