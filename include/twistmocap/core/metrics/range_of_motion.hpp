#pragma once
// Range of motion of one trial, per ISB joint angle (docs/file-formats.md, "Exports"): minimum,
// maximum and range over the frames that count, and the left/right asymmetry of each bilateral
// angle, defined as
//
//   asymmetry = |range_L − range_R| / max(range_L, range_R) · 100 %
//
// (0 %: both sides moved through the same range; 100 %: one side did not move at all).
// Frames that count: trial frames (after the calibration phase), and for each angle the joint's
// angle validity Measured, the value finite and — for the first and third angle of a joint — not
// at gimbal lock, where those two angles carry a convention (joint_angles.hpp), not a measurement.
// One definition of these rules: RangeOfMotionAccumulator (frame by frame, for a live view); the
// batch range_of_motion() feeds it.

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

/// Range of motion frame by frame, in constant memory and time per frame (no allocation): for a
/// live view that publishes result() now and then.
///
/// Which frames are trial frames is the caller's word, `calibrated`: a SkeletonFrame carries no
/// mark of its own (an uncalibrated segment only shows as Reason::NotCalibrated, and a frame solved
/// with a stale calibration looks calibrated). Live, pass the Skeleton topic's `calibrated` flag
/// (FusedFrame::calibrated), and false while a calibration pose is held if the trial should leave
/// it out; offline, stamp > OfflineResult::calibration_end_ns (what range_of_motion() passes).
/// One joint's ISB angles in one frame, as a frame or the Skeleton topic has them (the topic's
/// isb_*_deg, isb_gimbal_lock and isb_valid — which is also true for InferredFromParent angles:
/// the wire does not tell them from Measured).
struct JointAngleSample {
  std::array<double, 3> deg{};  ///< in sequence order (isb_joint)
  bool gimbal_lock = false;
  bool measured = false;        ///< angle validity Measured
};
using JointAngleSamples = std::array<JointAngleSample, kJointCount>;

class RangeOfMotionAccumulator {
 public:
  RangeOfMotionAccumulator();
  /// Counts the frame in `frames`, and when `calibrated` in `trial_frames` and in the angles.
  void add(const SkeletonFrame& frame, bool calibrated);
  /// The same from the angles alone (indexed by JointId).
  void add(const JointAngleSamples& joints, bool calibrated);
  /// Minimum, maximum, range and asymmetry of the frames added since construction or reset().
  RangeOfMotion result() const;
  void reset();

 private:
  RangeOfMotion rom_;  // labels, counts, min and max; range and asymmetry filled by result()
};

/// Frames with stamp_ns ≤ calibration_end_ns are the calibration phase and do not count.
RangeOfMotion range_of_motion(std::span<const SkeletonFrame> frames, std::int64_t calibration_end_ns);

}  // namespace twistmocap
