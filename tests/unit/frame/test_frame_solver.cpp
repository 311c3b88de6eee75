// FrameSolver against ground truth: noise-free readings simulated from known segment
// orientations and known (random) mounts and headings, calibrated exactly.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"

// Counts heap allocations, to check that solve(…, frame&) allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}
// GCC 12 mistakes the replaced pair below for a new/free mismatch.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace twistmocap;

namespace {

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}
Eigen::Quaterniond about(double deg, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()));
}
SensorId sensor_of(SegmentId s) { return 100 + static_cast<SensorId>(index(s)); }

/// A subject with a sensor on every segment, each with a random mount and a random heading
/// offset, and the exact calibration of them.
struct Rig {
  BodyModel model = make_body_model(1.75);
  SensorMap map;
  Calibration calibration;

  explicit Rig(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const auto seg = static_cast<SegmentId>(s);
      map.assign(sensor_of(seg), seg);
      SensorCalibration c;
      c.sensor = sensor_of(seg);
      c.sensor_R_segment = random_rotation(rng);
      c.world_R_earth = Eigen::Quaterniond(Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitZ()));
      calibration.segments[s] = c;
    }
  }

  /// world_R_segment for a pose (joint rotations) and a root orientation.
  std::array<Eigen::Quaterniond, kSegmentCount> world_R(const JointRotations& r,
                                                         const Eigen::Quaterniond& world_R_pelvis) const {
    std::array<Eigen::Quaterniond, kSegmentCount> w;
    w[0] = world_R_pelvis;
    for (JointId j : model.order) w[index(child(j))] = w[index(model.joint(j).parent)] * r[index(j)];
    return w;
  }

  /// What each IMU reports: earth_R_sensor = world_R_earthᵀ · world_R_segment · sensor_R_segmentᵀ.
  std::vector<SensorReading> readings(const JointRotations& r, const Eigen::Quaterniond& world_R_pelvis) const {
    const auto w = world_R(r, world_R_pelvis);
    std::vector<SensorReading> out;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const SensorCalibration& c = *calibration.segments[s];
      out.push_back({c.sensor, c.world_R_earth.conjugate() * w[s] * c.sensor_R_segment.conjugate()});
    }
    return out;
  }
};

JointRotations random_pose(std::mt19937& rng) {
  JointRotations r;
  for (auto& q : r) q = random_rotation(rng);
  return r;
}

JointRotations identity_pose() {
  JointRotations r;
  r.fill(Eigen::Quaterniond::Identity());
  return r;
}

void expect_angles_equal(const IsbAngles& a, const IsbAngles& b, double tol) {
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto va = isb_joint(a, static_cast<JointId>(j)), vb = isb_joint(b, static_cast<JointId>(j));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(va.deg[k], vb.deg[k], tol) << name(static_cast<JointId>(j)) << k;
  }
}

}  // namespace

TEST(FrameSolver, NoiseFreeReadingsReproduceTheTruth) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Rig rig(seed);
    std::mt19937 rng(seed + 1000);
    const JointRotations truth = random_pose(rng);
    const Eigen::Quaterniond world_R_pelvis = random_rotation(rng);
    const FrameSolver solver(rig.model, rig.map, rig.calibration);
    const auto readings = rig.readings(truth, world_R_pelvis);
    const SkeletonFrame f = solver.solve(42, readings);

    EXPECT_EQ(f.stamp_ns, 42);
    EXPECT_EQ(f.rejected.total(), 0u);
    EXPECT_EQ(f.measured_segments(), kSegmentCount);
    EXPECT_TRUE(f.root_valid());
    const auto w = rig.world_R(truth, world_R_pelvis);
    const Kinematics k =
        forward_kinematics(rig.model, truth, SE3(world_R_pelvis.toRotationMatrix(), Eigen::Vector3d::Zero()));
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      EXPECT_EQ(f.segments[s].validity, Validity::Measured);
      EXPECT_EQ(f.segments[s].position_validity, Validity::Measured);
      EXPECT_EQ(f.segments[s].reason, Reason::Ok);
      EXPECT_TRUE(f.segments[s].world_T_segment.rotation().isApprox(w[s].toRotationMatrix(), 1e-9));
      EXPECT_LT((f.segment_tip[s] - k.segment_tip[s]).norm(), 1e-9);
      EXPECT_EQ(f.segment_tip_validity[s], Validity::Measured);
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      EXPECT_LT((f.joint_position[j] - k.joint_position[j]).norm(), 1e-9);
      EXPECT_EQ(f.angle_validity[j], Validity::Measured);
      EXPECT_LT(f.parent_R_child[j].angularDistance(truth[j]), 1e-9);
    }
    expect_angles_equal(f.isb, isb_angles(truth), 1e-6);
    EXPECT_NEAR(f.inter_segment.left_elbow_deg, inter_segment_angles(truth).left_elbow_deg, 1e-7);
  }
}

TEST(FrameSolver, Knee90GivesNinetyDegreesAndTheAnkleBehindTheKnee) {
  const Rig rig(3);
  IsbAngles pose;
  pose.right_knee.flexion_deg = 90.0;
  const Eigen::Quaterniond facing = about(73.0, Eigen::Vector3d::UnitZ());  // subject turned: angles don't care
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  const SkeletonFrame f = solver.solve(0, rig.readings(isb_pose(pose), facing));
  EXPECT_NEAR(f.isb.right_knee.flexion_deg, 90.0, 1e-6);
  EXPECT_NEAR(f.inter_segment.right_knee_deg, 90.0, 1e-6);
  EXPECT_NEAR(f.isb.left_knee.flexion_deg, 0.0, 1e-6);
  EXPECT_NEAR(f.inter_segment.left_knee_deg, 0.0, 1e-6);
  // Independent geometry: the shank, hanging straight down in the N-pose, now points backwards.
  const Eigen::Vector3d shank = f.joint_position[index(JointId::RightAnkle)] - f.joint_position[index(JointId::RightKnee)];
  const Eigen::Vector3d backwards = facing * -Eigen::Vector3d::UnitX();
  EXPECT_NEAR(shank.norm(), rig.model.segment(SegmentId::RightShank).length_m, 1e-9);
  EXPECT_NEAR(shank.normalized().dot(backwards), 1.0, 1e-9);
}

TEST(FrameSolver, NanQuaternionFlagsThatSegmentOnly) {
  const Rig rig(4);
  std::mt19937 rng(4);
  const JointRotations truth = random_pose(rng);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  auto readings = rig.readings(truth, Eigen::Quaterniond::Identity());
  const std::size_t fa = index(SegmentId::LeftForearm);
  readings[fa].earth_R_sensor.x() = std::numeric_limits<double>::quiet_NaN();
  const SkeletonFrame f = solver.solve(0, readings);
  EXPECT_EQ(f.segments[fa].validity, Validity::Invalid);
  EXPECT_EQ(f.segments[fa].reason, Reason::NonFinite);
  ASSERT_EQ(f.rejected.count, 1u);
  EXPECT_EQ(f.rejected.items[0].sensor, sensor_of(SegmentId::LeftForearm));
  EXPECT_EQ(f.rejected.items[0].reason, Reason::NonFinite);
  const auto w = rig.world_R(truth, Eigen::Quaterniond::Identity());
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    EXPECT_TRUE(f.segments[s].world_T_segment.matrix().allFinite());
    if (s == fa) continue;
    EXPECT_EQ(f.segments[s].validity, Validity::Measured) << name(static_cast<SegmentId>(s));
    EXPECT_TRUE(f.segments[s].world_T_segment.rotation().isApprox(w[s].toRotationMatrix(), 1e-9));
  }
  // The hand keeps its measured orientation but its position hangs off the unknown forearm.
  EXPECT_EQ(f.segment(SegmentId::LeftHand).position_validity, Validity::Invalid);
  EXPECT_EQ(f.segment(SegmentId::LeftForearm).position_validity, Validity::Measured);  // at the elbow
  EXPECT_EQ(f.angles_validity(JointId::LeftElbow), Validity::Invalid);
  EXPECT_EQ(f.angles_validity(JointId::LeftWrist), Validity::Invalid);
  EXPECT_EQ(f.angles_validity(JointId::RightElbow), Validity::Measured);
  EXPECT_EQ(f.segment(SegmentId::RightHand).position_validity, Validity::Measured);
  EXPECT_NEAR(f.isb.right_knee.flexion_deg, isb_angles(truth).right_knee.flexion_deg, 1e-6);
}

TEST(FrameSolver, NonUnitBeyondToleranceIsFlaggedWithinIsNormalised) {
  const Rig rig(5);
  std::mt19937 rng(5);
  const JointRotations truth = random_pose(rng);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  auto readings = rig.readings(truth, Eigen::Quaterniond::Identity());
  readings[index(SegmentId::RightShank)].earth_R_sensor.coeffs() *= 1.1;
  readings[index(SegmentId::LeftShank)].earth_R_sensor.coeffs() *= 1.0 + 5e-4;
  readings[index(SegmentId::Head)].earth_R_sensor.coeffs().setZero();
  const SkeletonFrame f = solver.solve(0, readings);
  EXPECT_EQ(f.segment(SegmentId::RightShank).validity, Validity::Invalid);
  EXPECT_EQ(f.segment(SegmentId::RightShank).reason, Reason::NonUnit);
  EXPECT_EQ(f.segment(SegmentId::Head).reason, Reason::NonUnit);
  EXPECT_EQ(f.rejected.count, 2u);
  EXPECT_EQ(f.angles_validity(JointId::RightKnee), Validity::Invalid);
  EXPECT_EQ(f.segment(SegmentId::LeftShank).validity, Validity::Measured);
  const auto w = rig.world_R(truth, Eigen::Quaterniond::Identity());
  EXPECT_TRUE(f.segment(SegmentId::LeftShank)
                  .world_T_segment.rotation()
                  .isApprox(w[index(SegmentId::LeftShank)].toRotationMatrix(), 1e-9));
}

TEST(FrameSolver, UnknownAndDuplicateSensorsAreReported) {
  const Rig rig(6);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  auto readings = rig.readings(identity_pose(), Eigen::Quaterniond::Identity());
  readings.push_back({9999, Eigen::Quaterniond::Identity()});
  readings.push_back({sensor_of(SegmentId::Torso), about(90, Eigen::Vector3d::UnitX())});  // a second one
  const SkeletonFrame f = solver.solve(0, readings);
  ASSERT_EQ(f.rejected.count, 2u);
  EXPECT_EQ(f.rejected.items[0].sensor, 9999u);
  EXPECT_EQ(f.rejected.items[0].reason, Reason::UnknownSensor);
  EXPECT_EQ(f.rejected.items[1].reason, Reason::DuplicateReading);
  EXPECT_EQ(f.measured_segments(), kSegmentCount);
  EXPECT_NEAR(f.isb.waist.flexion_deg, 0.0, 1e-6);  // the first torso reading was used
  // More garbage than the list holds: counted, never overflowing.
  std::vector<SensorReading> flood(100, SensorReading{12345, Eigen::Quaterniond::Identity()});
  const SkeletonFrame g = solver.solve(0, flood);
  EXPECT_EQ(g.rejected.count, RejectedInputs::kCapacity);
  EXPECT_EQ(g.rejected.total(), 100u);
}

TEST(FrameSolver, MissingSensorsAreInferredFromTheParent) {
  Rig rig(7);
  // Left foot: no sensor at all. Left shank: mapped, but no reading this frame.
  SensorMap map;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (static_cast<SegmentId>(s) != SegmentId::LeftFoot) map.assign(sensor_of(static_cast<SegmentId>(s)), static_cast<SegmentId>(s));
  std::mt19937 rng(7);
  const JointRotations truth = random_pose(rng);
  const FrameSolver solver(rig.model, map, rig.calibration);
  std::vector<SensorReading> readings;
  for (const auto& r : rig.readings(truth, Eigen::Quaterniond::Identity()))
    if (r.sensor != sensor_of(SegmentId::LeftShank) && r.sensor != sensor_of(SegmentId::LeftFoot))
      readings.push_back(r);
  const SkeletonFrame f = solver.solve(0, readings);
  EXPECT_EQ(f.rejected.total(), 0u);
  const auto& shank = f.segment(SegmentId::LeftShank);
  const auto& thigh = f.segment(SegmentId::LeftThigh);
  EXPECT_EQ(shank.validity, Validity::InferredFromParent);
  EXPECT_EQ(shank.reason, Reason::NoReading);
  EXPECT_EQ(f.segment(SegmentId::LeftFoot).validity, Validity::InferredFromParent);
  EXPECT_EQ(f.segment(SegmentId::LeftFoot).reason, Reason::NoSensor);
  EXPECT_TRUE(shank.world_T_segment.rotation().isApprox(thigh.world_T_segment.rotation(), 1e-12));
  EXPECT_NEAR(f.isb.left_knee.flexion_deg, 0.0, 1e-9);
  EXPECT_NEAR(f.inter_segment.left_knee_deg, 0.0, 1e-9);
  EXPECT_EQ(f.angles_validity(JointId::LeftKnee), Validity::InferredFromParent);
  EXPECT_EQ(f.angles_validity(JointId::LeftHip), Validity::Measured);
  EXPECT_EQ(f.joint_position_validity[index(JointId::LeftAnkle)], Validity::InferredFromParent);
  EXPECT_EQ(f.joint_position_validity[index(JointId::LeftKnee)], Validity::Measured);
  EXPECT_EQ(f.segment(SegmentId::RightFoot).validity, Validity::Measured);
}

TEST(FrameSolver, PelvisMissingLeavesTheRootUnknown) {
  const Rig rig(8);
  std::mt19937 rng(8);
  const JointRotations truth = random_pose(rng);
  const Eigen::Quaterniond world_R_pelvis = random_rotation(rng);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  auto readings = rig.readings(truth, world_R_pelvis);
  readings.erase(readings.begin());  // the pelvis reading
  const SkeletonFrame f = solver.solve(0, readings);
  EXPECT_FALSE(f.root_valid());
  EXPECT_EQ(f.segment(SegmentId::Pelvis).validity, Validity::Invalid);
  EXPECT_EQ(f.segment(SegmentId::Pelvis).reason, Reason::NoReading);
  const auto w = rig.world_R(truth, world_R_pelvis);
  for (std::size_t s = 1; s < kSegmentCount; ++s) {
    EXPECT_EQ(f.segments[s].validity, Validity::Measured);  // own sensors: absolute orientation still right
    EXPECT_TRUE(f.segments[s].world_T_segment.rotation().isApprox(w[s].toRotationMatrix(), 1e-9));
    EXPECT_EQ(f.segments[s].position_validity, Validity::Invalid);
  }
  for (JointId j : {JointId::Waist, JointId::LeftHip, JointId::RightHip})
    EXPECT_EQ(f.angles_validity(j), Validity::Invalid);
  EXPECT_EQ(f.angles_validity(JointId::RightKnee), Validity::Measured);
  EXPECT_NEAR(f.isb.right_knee.flexion_deg, isb_angles(truth).right_knee.flexion_deg, 1e-6);
}

TEST(FrameSolver, UncalibratedSensorIsFlagged) {
  Rig rig(9);
  Calibration cal = rig.calibration;
  cal.segments[index(SegmentId::RightForearm)].reset();
  cal.segments[index(SegmentId::LeftForearm)]->sensor = 4242;  // calibration of another sensor
  cal.segments[index(SegmentId::Head)]->world_R_earth.w() = std::numeric_limits<double>::infinity();
  const FrameSolver solver(rig.model, rig.map, cal);
  const SkeletonFrame f = solver.solve(0, rig.readings(identity_pose(), Eigen::Quaterniond::Identity()));
  for (SegmentId s : {SegmentId::RightForearm, SegmentId::LeftForearm, SegmentId::Head}) {
    EXPECT_EQ(f.segment(s).validity, Validity::InferredFromParent);
    EXPECT_EQ(f.segment(s).reason, Reason::NotCalibrated);
  }
  EXPECT_EQ(f.rejected.count, 3u);
  for (const auto& r : f.rejected.view()) EXPECT_EQ(r.reason, Reason::NotCalibrated);
}

TEST(FrameSolver, AllGarbageNeverCrashesAndStaysFinite) {
  const Rig rig(10);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<SensorReading> readings;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    readings.push_back({sensor_of(static_cast<SegmentId>(s)), s % 2 ? Eigen::Quaterniond(nan, 0, 0, 0)
                                                                   : Eigen::Quaterniond(inf, 1, 0, 0)});
  const SkeletonFrame f = solver.solve(0, readings);
  EXPECT_EQ(f.measured_segments(), 0u);
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    EXPECT_EQ(f.segments[s].validity, Validity::Invalid);
    EXPECT_TRUE(f.segments[s].world_T_segment.matrix().allFinite());
    EXPECT_TRUE(f.segment_tip[s].allFinite());
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(f.angle_validity[j], Validity::Invalid);
    for (double d : isb_joint(f.isb, static_cast<JointId>(j)).deg) EXPECT_TRUE(std::isfinite(d));
  }
  const SkeletonFrame empty = solver.solve(0, {});
  EXPECT_EQ(empty.segment(SegmentId::Torso).reason, Reason::ParentInvalid);
  EXPECT_EQ(empty.segment(SegmentId::Pelvis).reason, Reason::NoReading);
}

TEST(FrameSolver, SolveIntoAFrameDoesNotAllocate) {
  const Rig rig(11);
  std::mt19937 rng(11);
  const FrameSolver solver(rig.model, rig.map, rig.calibration);
  const auto readings = rig.readings(random_pose(rng), random_rotation(rng));
  SkeletonFrame f;
  solver.solve(0, readings, f);  // warm-up
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) solver.solve(i, readings, f);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(f.measured_segments(), kSegmentCount);
}

TEST(FrameSolver, RejectsAnInvalidBodyModel) {
  const Rig rig(12);
  BodyModel bad = rig.model;
  bad.segments[index(SegmentId::LeftThigh)].length_m = -1.0;
  EXPECT_THROW(FrameSolver(bad, rig.map, rig.calibration), std::invalid_argument);
}
