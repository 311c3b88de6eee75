#pragma once
// The per-frame pipeline (issue 2 item 7): calibrated sensor readings → one SkeletonFrame.
//
//   1. each reading: known sensor? finite? |‖q‖ − 1| ≤ tolerance (then normalised)? calibrated?
//      Anything else is listed in the frame's rejected inputs and flags its segment.
//   2. world_R_segment = world_R_earth · earth_R_sensor · sensor_R_segment (paper eq. 4, DESIGN §5)
//   3. segments without a usable reading rigidly follow their parent (InferredFromParent; a bad
//      reading makes the segment Invalid, with the parent's orientation as a placeholder);
//      parent_R_child = world_R_parentᵀ · world_R_child
//   4. root pose from the pelvis sensor, pelvis at the world origin. Without it the root
//      orientation is unknown: the pelvis is Invalid (placeholder: identity), so are every
//      position that depends on it and the waist and hip angles; segments with their own
//      readings keep their (absolute, still correct) orientations.
//   5. forward kinematics (product of exponentials, poe_factor), then ISB and inter-segment angles
//      from the rotation matrices the exponentials built (frame_angles).
// Never throws for bad readings and never allocates in solve(frame&).
//
// What is constant per calibration is done once, in the constructor: each segment's eq. 4 is
// linear in earth_R_sensor, so world_R_earth · (·) · sensor_R_segment is kept as one 4×4
// matrix acting on the quaternion's coefficients, and each segment's reason when it has no
// reading is known beforehand.

#include <cstdint>
#include <span>

#include <Eigen/Geometry>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/calibration/calibration.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/core/lie/unit_quaternion.hpp"

namespace twistmocap {

/// One sensor's orientation as its filter reports it.
struct SensorReading {
  SensorId sensor = 0;
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
};

struct FrameSolverParams {
  /// Readings with |‖q‖ − 1| above this are rejected (NonUnit); below it they are normalised.
  double unit_norm_tolerance = kUnitNormTolerance;
  IsbParams isb{};  ///< gimbal-lock margin of the ISB angles
};

class FrameSolver {
 public:
  /// Keeps copies of all three. Throws std::invalid_argument when validate(model) fails.
  /// Calibration entries that are non-finite or belong to another sensor than the map's are
  /// treated as missing (their segment is reported NotCalibrated).
  FrameSolver(const BodyModel& model, const SensorMap& sensors, const Calibration& calibration,
              FrameSolverParams params = {});

  SkeletonFrame solve(std::int64_t stamp_ns, std::span<const SensorReading> readings) const;
  /// Same, into a caller-provided frame (every field overwritten): no heap allocation.
  void solve(std::int64_t stamp_ns, std::span<const SensorReading> readings, SkeletonFrame& out) const;

  const BodyModel& model() const { return model_; }
  const SensorMap& sensors() const { return sensors_; }
  const Calibration& calibration() const { return calibration_; }
  const FrameSolverParams& params() const { return params_; }

 private:
  BodyModel model_;
  SensorMap sensors_;
  Calibration calibration_;
  FrameSolverParams params_;
  std::array<bool, kSegmentCount> calibrated_{};  ///< sensor mapped and a usable calibration for it
  /// world_R_segment.coeffs() = mount_[s] · earth_R_sensor.coeffs() for a unit reading (eq. 4):
  /// L(world_R_earth) · R(sensor_R_segment), the two quaternion products as one matrix.
  std::array<Eigen::Matrix4d, kSegmentCount> mount_{};
  /// Why a segment is not Measured before any reading is seen: NoSensor, NotCalibrated or NoReading.
  std::array<Reason, kSegmentCount> unread_reason_{};
  /// The map's sensor on each segment (mapped_[s] false: none), for a lookup without calls.
  std::array<SensorId, kSegmentCount> sensor_on_{};
  std::array<bool, kSegmentCount> mapped_{};

  /// Index of the segment `sensor` is on, or kSegmentCount when it is not in the map. `hint`:
  /// the segment to try first (readings usually come in segment order).
  std::size_t segment_index(SensorId sensor, std::size_t hint) const;
};

}  // namespace twistmocap
