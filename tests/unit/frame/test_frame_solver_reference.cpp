// FrameSolver::solve (folded calibration, closed-form PoE factors, one batched fast_atan2 for
// all angles) against a straightforward computation from the definitions, sharing none of
// that code: eq. 4 as two quaternion products, each joint's exp(θ ξ̂) by the generic SE3::exp
// of its twist (sin/cos, left Jacobian) multiplied out as eq. 8, the ISB rotation by the
// matrix definition of isb.hpp, and every angle with std::atan2. Random calibrations, poses,
// root orientations, reading orders and missing readings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/isb.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/se3.hpp"
#include "twistmocap/core/lie/units.hpp"

using namespace twistmocap;

namespace {

constexpr double kPoseTol = 1e-9;   // [m], and for rotation matrix entries
constexpr double kAngleTol = 1e-9;  // [deg]; the solver's fast_atan2 is within 5e-16 rad of std::atan2

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

double wrap(double a) {
  if (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  if (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

struct ReferenceFrame {
  std::array<bool, kSegmentCount> has_reading{};
  std::array<SE3, kSegmentCount> world_T_segment;
  std::array<Eigen::Vector3d, kJointCount> joint_position;
  std::array<Eigen::Vector3d, kSegmentCount> segment_tip;
  std::array<std::array<double, 3>, kJointCount> isb_deg;  // in isb_joint() order
  std::array<bool, kJointCount> near_lock{};               // within the margin (+ slack): skip the split angles
  std::array<double, 6> inter_segment_deg;                 // kInterSegmentJoints order
};

/// Angle [deg] between the parent's and the child's z axes.
double long_axis_deg(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d z = R.col(2);
  return std::atan2(Eigen::Vector3d::UnitZ().cross(z).norm(), z.z()) * kDegPerRad;
}

ReferenceFrame reference(const BodyModel& model, const Calibration& cal, const std::vector<SensorReading>& readings,
                         double margin_deg) {
  ReferenceFrame ref;
  std::array<Eigen::Quaterniond, kSegmentCount> world_R;
  for (const SensorReading& r : readings) {
    const std::size_t s = r.sensor - 100;
    const SensorCalibration& c = *cal.segments[s];
    world_R[s] = c.world_R_earth * r.earth_R_sensor.normalized() * c.sensor_R_segment;  // eq. 4
    ref.has_reading[s] = true;
  }
  if (!ref.has_reading[0]) world_R[0] = Eigen::Quaterniond::Identity();
  std::array<Eigen::Matrix3d, kJointCount> parent_R_child;
  for (const JointId j : model.order) {
    const std::size_t p = index(model.joint(j).parent), c = index(child(j));
    if (!ref.has_reading[c]) world_R[c] = world_R[p];  // follows its parent rigidly
    parent_R_child[index(j)] = (world_R[p].conjugate() * world_R[c]).toRotationMatrix();
  }

  // Eq. 8 multiplied out with the generic exponential: prefix_c = prefix_p · exp(θ_j ξ_j),
  // ξ_j = [−ω_j × r_j; ω_j] (eq. 2), world_T_c = prefix_c · g_c(0), g_c(0) = (I, r_j).
  std::array<SE3, kSegmentCount> prefix;
  prefix[0] = SE3(world_R[0].toRotationMatrix(), Eigen::Vector3d::Zero());
  ref.world_T_segment[0] = prefix[0];
  for (const JointId j : model.order) {
    const JointModel& jm = model.joint(j);
    const std::size_t c = index(child(j));
    const Eigen::AngleAxisd aa(parent_R_child[index(j)]);
    prefix[c] = prefix[index(jm.parent)] * SE3::exp(aa.angle() * joint_twist(aa.axis(), jm.centre));
    ref.world_T_segment[c] = prefix[c] * SE3(Eigen::Matrix3d::Identity(), jm.centre);
    ref.joint_position[index(j)] = ref.world_T_segment[c].translation();
  }
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    ref.segment_tip[s] = ref.world_T_segment[s] * model.segments[s].tip;

  // ISB angles (joint_angles.hpp, docs/joint-angles.md), from the definition of the ISB axes.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const Eigen::Matrix3d R = isb_relative_rotation(parent_R_child[j], side(child(jid)));
    if (jid == JointId::LeftShoulder || jid == JointId::RightShoulder) {
      // Y-X-Y on the b ≤ 0 branch: plane, elevation, internal rotation.
      const double elevation = std::atan2(std::hypot(R(0, 1), R(2, 1)), R(1, 1));
      ref.isb_deg[j] = {wrap(std::atan2(R(0, 1), R(2, 1)) + std::numbers::pi) * kDegPerRad, elevation * kDegPerRad,
                        wrap(std::atan2(R(1, 0), -R(1, 2)) + std::numbers::pi) * kDegPerRad};
      ref.near_lock[j] = std::min(elevation, std::numbers::pi - elevation) * kDegPerRad < margin_deg + 0.01;
    } else {
      // Z-X-Y; spine and knee flexion is the negative Z rotation.
      const double sign = jid == JointId::Waist || jid == JointId::Neck || jid == JointId::LeftKnee ||
                                  jid == JointId::RightKnee
                              ? -1.0
                              : 1.0;
      const double b = std::atan2(R(2, 1), std::hypot(R(0, 1), R(1, 1)));
      ref.isb_deg[j] = {sign * std::atan2(-R(0, 1), R(1, 1)) * kDegPerRad, b * kDegPerRad,
                        std::atan2(-R(2, 0), R(2, 2)) * kDegPerRad};
      ref.near_lock[j] = (std::numbers::pi / 2 - std::abs(b)) * kDegPerRad < margin_deg + 0.01;
    }
  }
  for (std::size_t i = 0; i < kInterSegmentJoints.size(); ++i)
    ref.inter_segment_deg[i] = long_axis_deg(parent_R_child[index(kInterSegmentJoints[i])]);
  return ref;
}

}  // namespace

TEST(FrameSolverReference, MatchesTheStraightforwardComputationOnRandomCalibratedFrames) {
  const BodyModel model = make_body_model(1.75);
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi), unit(0.0, 1.0);
  std::size_t compared_angles = 0, measured = 0;
  double worst_pose = 0.0, worst_angle = 0.0;  // reported, to show the margin under the tolerances
  for (int trial = 0; trial < 300; ++trial) {
    SensorMap map;
    Calibration cal;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const auto id = static_cast<SensorId>(100 + s);
      map.assign(id, static_cast<SegmentId>(s));
      SensorCalibration c;
      c.sensor = id;
      c.sensor_R_segment = random_rotation(rng);
      c.world_R_earth = Eigen::Quaterniond(Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitZ()));
      cal.segments[s] = c;
    }
    const FrameSolver solver(model, map, cal);

    // Any readings (they need not come from a consistent pose), slightly off unit norm as a
    // filter's output is; every third frame drops some, every other one is shuffled.
    std::vector<SensorReading> readings;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      if (trial % 3 == 2 && unit(rng) < 0.3) continue;
      const Eigen::Quaterniond q(random_rotation(rng).coeffs() * (1.0 + 1e-4 * (unit(rng) - 0.5)));
      readings.push_back({static_cast<SensorId>(100 + s), q});
    }
    if (trial % 2) std::shuffle(readings.begin(), readings.end(), rng);

    SkeletonFrame f;
    solver.solve(trial, readings, f);
    const ReferenceFrame ref = reference(model, cal, readings, solver.params().isb.gimbal_lock_margin_deg);
    ASSERT_EQ(f.rejected.total(), 0u);

    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      measured += ref.has_reading[s];
      EXPECT_EQ(f.segments[s].validity == Validity::Measured, ref.has_reading[s]);
      const double pose =
          (f.segments[s].world_T_segment.matrix() - ref.world_T_segment[s].matrix()).cwiseAbs().maxCoeff();
      const double tip = (f.segment_tip[s] - ref.segment_tip[s]).norm();
      EXPECT_LT(pose, kPoseTol) << name(static_cast<SegmentId>(s)) << " trial " << trial;
      EXPECT_LT(tip, kPoseTol);
      worst_pose = std::max({worst_pose, pose, tip});
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto jid = static_cast<JointId>(j);
      const double centre = (f.joint_position[j] - ref.joint_position[j]).norm();
      EXPECT_LT(centre, kPoseTol) << name(jid);
      worst_pose = std::max(worst_pose, centre);
      const IsbJointView v = isb_joint(f.isb, jid);
      if (ref.near_lock[j]) continue;  // the split of a ± c is the lock convention's (test_joint_angles)
      EXPECT_FALSE(v.gimbal_lock) << name(jid);
      for (int k = 0; k < 3; ++k) {
        // ±180° are the same angle.
        const double d = std::abs(std::remainder(v.deg[k] - ref.isb_deg[j][k], 360.0));
        EXPECT_LT(d, kAngleTol) << name(jid) << ' ' << v.names[k] << " trial " << trial;
        worst_angle = std::max(worst_angle, d);
        ++compared_angles;
      }
    }
    for (std::size_t i = 0; i < kInterSegmentJoints.size(); ++i) {
      const double d = std::abs(*inter_segment_angle(f.inter_segment, kInterSegmentJoints[i]) - ref.inter_segment_deg[i]);
      EXPECT_LT(d, kAngleTol) << name(kInterSegmentJoints[i]);
      worst_angle = std::max(worst_angle, d);
    }
  }
  std::printf("worst deviation: poses and points %.2g m, angles %.2g deg\n", worst_pose, worst_angle);
  // The comparison covered what it claims: nearly every angle, and frames with missing readings.
  EXPECT_GT(compared_angles, 300u * 3 * kJointCount * 95 / 100);
  EXPECT_LT(measured, 300u * kSegmentCount);
}
