// solve_frame: the per-frame library API end to end, without DDS or files.
//
//   body model from a height → sensor map → two-pose calibration → FrameSolver::solve → angles
//
// The IMU readings are made up here from a known pose, with every sensor strapped on at an odd
// rotation and the subject facing an arbitrary direction of the IMUs' earth frame: the
// calibration must find both, so the printed angles come back as the pose below.
//
// usage: solve_frame [height_m]          (default 1.75)

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"

using namespace twistmocap;

namespace {

/// The pose to recover, in clinical (ISB) angles: everything else is the N-pose (0°).
IsbAngles pose_to_recover() {
  IsbAngles a;
  a.right_hip.flexion_deg = 30.0;
  a.right_knee.flexion_deg = 60.0;
  a.left_elbow.flexion_deg = 90.0;
  a.left_shoulder.plane_of_elevation_deg = 90.0;  // the sagittal plane: forward flexion
  a.left_shoulder.elevation_deg = 45.0;
  a.waist.axial_rotation_deg = 10.0;
  return a;
}

/// How the made-up IMUs see the subject: the subject's facing in the earth frame and each
/// sensor's mount rotation sensor_R_segment (unknown to the calibration).
struct Setup {
  double facing_rad = 35.0 * kRadPerDeg;
  std::vector<Eigen::Quaterniond> sensor_R_segment;  ///< per segment
};

Setup make_setup() {
  Setup s;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (std::size_t i = 0; i < kSegmentCount; ++i)
    s.sensor_R_segment.push_back(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
  return s;
}

/// What sensor i reports when its segment has world_R_segment:
/// earth_R_sensor = earth_R_world · world_R_segment · segment_R_sensor.
Eigen::Quaterniond reading(const Setup& s, std::size_t segment, const Eigen::Quaterniond& world_R_segment) {
  return yaw_rotation(s.facing_rad) * world_R_segment * s.sensor_R_segment[segment].conjugate();
}

/// One second of a still pose at 40 Hz: every sensor's readings.
StaticWindow still_window(const Setup& s, const SensorMap& map, CalibrationPose pose) {
  StaticWindow w;
  w.pose = pose;
  for (std::size_t seg = 0; seg < kSegmentCount; ++seg) {
    const auto id = map.sensor_on(static_cast<SegmentId>(seg));
    if (!id) continue;
    const Eigen::Quaterniond q = reading(s, seg, reference_orientation(pose, static_cast<SegmentId>(seg)));
    w.earth_R_sensor[*id].assign(40, q);
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  const double height_m = argc > 1 ? std::strtod(argv[1], nullptr) : 1.75;
  if (!(height_m > 0.5 && height_m < 2.5)) {
    std::fprintf(stderr, "usage: solve_frame [height_m]   (0.5 < height < 2.5)\n");
    return 2;
  }

  // 1. Body model: segment lengths from the height (anthropometric ratios).
  const BodyModel model = make_body_model(height_m);

  // 2. Sensor map: sensor i + 1 on segment i, all 15 segments.
  SensorMap sensors;
  for (std::size_t s = 0; s < kSegmentCount; ++s) sensors.assign(static_cast<SensorId>(s + 1), static_cast<SegmentId>(s));

  // 3. Calibration from two still poses (N-pose, then T-pose): mount rotations and facing.
  const Setup setup = make_setup();
  const CalibrationReport report = calibrate(sensors, still_window(setup, sensors, CalibrationPose::NPose),
                                             still_window(setup, sensors, CalibrationPose::TPose));
  std::printf("body height %.2f m; calibration %s, facing %.1f deg\n", model.height_m, report.ok ? "ok" : "FAILED",
              report.facing_rad * kDegPerRad);
  for (const auto& p : report.problems) std::printf("  %s\n", p.c_str());
  if (!report.ok) return 1;

  // 4. One frame: the readings of the pose, solved into segment poses and joint angles.
  const JointRotations parent_R_child = isb_pose(pose_to_recover());
  std::array<Eigen::Quaterniond, kSegmentCount> world_R;
  world_R[index(SegmentId::Pelvis)] = Eigen::Quaterniond::Identity();
  for (const JointId j : model.order)
    world_R[index(child(j))] = world_R[index(model.joint(j).parent)] * parent_R_child[index(j)];
  std::vector<SensorReading> readings;
  for (std::size_t s = 0; s < kSegmentCount; ++s) readings.push_back({static_cast<SensorId>(s + 1), reading(setup, s, world_R[s])});

  const FrameSolver solver(model, sensors, report.calibration);
  const SkeletonFrame frame = solver.solve(0, readings);
  std::printf("measured segments %zu of %zu\n\n", frame.measured_segments(), kSegmentCount);

  std::printf("%-16s %-20s %8s\n", "joint", "ISB angle", "deg");
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto id = static_cast<JointId>(j);
    const IsbJointView v = isb_joint(frame.isb, id);
    for (std::size_t k = 0; k < 3; ++k) {
      const double deg = std::abs(v.deg[k]) < 0.005 ? 0.0 : v.deg[k];  // no "-0.00"
      std::printf("%-16s %-20s %8.2f%s\n", std::string(name(id)).c_str(), std::string(v.names[k]).c_str(), deg,
                  frame.angles_validity(id) == Validity::Measured ? "" : "  (not measured)");
    }
  }
  return 0;
}
