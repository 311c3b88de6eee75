#pragma once
// Range of motion of one trial, per ISB joint angle (docs/file-formats.md, "Exports"): minimum,
// maximum and range over the frames that count, and the left/right asymmetry of each bilateral
// angle, defined as
//
//   asymmetry = |range_L − range_R| / max(range_L, range_R) · 100 %
//
// (0 %: both sides moved through the same range; 100 %: one side did not move at all).
// Frames that count: after the calibration phase (stamp > calibration_end_ns), the joint's angle
// validity Measured, and — for the first and third angle of a joint — not at gimbal lock, where
// those two angles carry a convention (joint_angles.hpp), not a measurement.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap {

/// Anatomical plane of a Z-X-Y joint's angles (sequence order); the shoulder's Y-X-Y angles have none.
enum class AnglePlane : std::uint8_t { Sagittal, Frontal, Transverse, None };
std::string_view to_string(AnglePlane p);

struct AngleRangeOfMotion {
  JointId joint = JointId::Waist;
  int component = 0;            ///< 0..2: the ISB angle in sequence order (isb_joint())
  std::string_view angle;       ///< its name, e.g. "flexion"
  AnglePlane plane = AnglePlane::None;
  std::size_t frames = 0;       ///< frames that counted
  double min_deg = std::numeric_limits<double>::quiet_NaN();  ///< NaN when no frame counted
  double max_deg = std::numeric_limits<double>::quiet_NaN();
  double range_deg = std::numeric_limits<double>::quiet_NaN();  ///< max − min
  /// Bilateral joints: asymmetry_pct(range left, range right), the same on both sides' entries;
  /// NaN for the midline joints (waist, neck) or when a side has no frame.
  double asymmetry_pct = std::numeric_limits<double>::quiet_NaN();
};

struct RangeOfMotion {
  std::size_t frames = 0;        ///< all frames given
  std::size_t trial_frames = 0;  ///< of them after the calibration phase
  /// 14 joints × 3 angles, in skeleton-CSV order (joint index, then component).
  std::array<AngleRangeOfMotion, 3 * kJointCount> angles{};
};

/// |range_left − range_right| / max(range_left, range_right) · 100 [%]; 0 when both are 0, NaN
/// when either is NaN.
double asymmetry_pct(double range_left_deg, double range_right_deg);

/// The other side's joint (LeftKnee ↔ RightKnee, …); the joint itself for waist and neck.
JointId contralateral(JointId j);

/// Frames with stamp_ns ≤ calibration_end_ns are the calibration phase and do not count.
RangeOfMotion range_of_motion(std::span<const SkeletonFrame> frames, std::int64_t calibration_end_ns);

}  // namespace twistmocap
