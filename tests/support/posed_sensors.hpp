#pragma once
// What strapped-on sensors report while a subject holds a pose — exact, no motion, no noise —
// for tests of the fusion logic (core SubjectFusion, the fusion node on a fake bus):
//   earth_R_sensor = world_R_earthᵀ · world_R_segment · segment_R_sensor      (DESIGN §5)
// with each sensor's mount (sensor_R_segment, world_R_earth) from the simulator's placement.

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"

namespace twistmocap::test {

/// The live calibrator's windows shortened for tests of held poses: 0.5 s still, 0.2 s settle.
inline CalibratorParams quick_calibrator() {
  CalibratorParams p;
  p.still_duration_ns = 500'000'000;
  p.settle_ns = 200'000'000;
  p.min_samples = 15;
  return p;
}

/// world_R_segment of every segment.
using SegmentOrientations = std::array<Eigen::Quaterniond, kSegmentCount>;

/// A calibration pose with the subject facing `facing_rad` about world z (x = 0).
inline SegmentOrientations reference_pose(CalibrationPose pose, double facing_rad = 0.0) {
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(facing_rad, Eigen::Vector3d::UnitZ()));
  SegmentOrientations out;
  for (std::size_t s = 0; s < kSegmentCount; ++s) out[s] = turn * reference_orientation(pose, static_cast<SegmentId>(s));
  return out;
}

/// The N-pose with the left elbow flexed by `flexion_deg` (forearm and hand follow).
inline SegmentOrientations left_elbow_flexed(double flexion_deg, double facing_rad = 0.0) {
  SegmentOrientations out = reference_pose(CalibrationPose::NPose, facing_rad);
  ElbowAngles a;
  a.flexion_deg = flexion_deg;
  const Eigen::Quaterniond flex = isb_rotation(a, Side::Left);
  out[index(SegmentId::LeftForearm)] = out[index(SegmentId::LeftUpperArm)] * flex;
  out[index(SegmentId::LeftHand)] = out[index(SegmentId::LeftForearm)];
  return out;
}

/// What the sensor on `mount` reports for the given segment orientations.
inline Eigen::Quaterniond earth_R_sensor(const SensorMount& mount, const SegmentOrientations& pose) {
  return (mount.world_R_earth.conjugate() * pose[index(mount.segment)] * mount.sensor_R_segment.conjugate())
      .normalized();
}

}  // namespace twistmocap::test
