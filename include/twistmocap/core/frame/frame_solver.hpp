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
//   5. forward_kinematics() (product of exponentials), then ISB and inter-segment angles.
// Never throws for bad readings and never allocates in solve(frame&).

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
};

}  // namespace twistmocap
