// The pure ROS 2 conversions: time arithmetic against hand-computed values, frame names as
// literals, tf / joint_states / tf_static of a hand-built skeleton and calibration.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/io/urdf.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"

namespace twistmocap::nodes {
namespace {

using bus::ros2::Time;

TEST(Ros2Time, FloorDivisionNanosecondsAlwaysInRange) {
  EXPECT_EQ(ros2_time(0), (Time{0, 0}));
  EXPECT_EQ(ros2_time(1), (Time{0, 1}));
  EXPECT_EQ(ros2_time(999'999'999), (Time{0, 999'999'999}));
  EXPECT_EQ(ros2_time(1'000'000'000), (Time{1, 0}));
  EXPECT_EQ(ros2_time(1'765'800'000'123'456'789), (Time{1'765'800'000, 123'456'789}));
  EXPECT_EQ(ros2_time(-1), (Time{-1, 999'999'999}));
  EXPECT_EQ(ros2_time(-999'999'999), (Time{-1, 1}));
  EXPECT_EQ(ros2_time(-1'000'000'000), (Time{-1, 0}));
  EXPECT_EQ(ros2_time(-1'000'000'001), (Time{-2, 999'999'999}));
  constexpr std::int64_t max_s = std::numeric_limits<std::int32_t>::max();
  constexpr std::int64_t min_s = std::numeric_limits<std::int32_t>::min();
  EXPECT_EQ(ros2_time(max_s * 1'000'000'000 + 999'999'999), (Time{std::numeric_limits<std::int32_t>::max(), 999'999'999}));
  EXPECT_EQ(ros2_time(min_s * 1'000'000'000), (Time{std::numeric_limits<std::int32_t>::min(), 0}));
  EXPECT_THROW((void)ros2_time((max_s + 1) * 1'000'000'000), std::out_of_range);
  EXPECT_THROW((void)ros2_time(min_s * 1'000'000'000 - 1), std::out_of_range);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> any(min_s * 1'000'000'000, max_s * 1'000'000'000);
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t ns = any(rng);
    const Time t = ros2_time(ns);
    ASSERT_LT(t.nanosec, 1'000'000'000u) << ns;
    ASSERT_EQ(stamp_ns(t), ns);
  }
}

TEST(Ros2Frames, NamesAreTheUrdfLinkNames) {
  EXPECT_EQ(ros2_segment_frame("twistmocap/subject1/", 10), "twistmocap/subject1/left_shank");
  EXPECT_EQ(ros2_segment_frame("", 0), "pelvis");
  EXPECT_EQ(ros2_imu_frame("twistmocap/subject1/", 12), "twistmocap/subject1/imu_12");
  io::UrdfOptions o;
  o.prefix = "p/q/";
  const std::string urdf = io::body_model_urdf(make_body_model(1.7), o);
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    EXPECT_NE(urdf.find("<link name=\"" + ros2_segment_frame("p/q/", s) + "\""), std::string::npos) << s;
}

bus::Skeleton two_segment_skeleton() {
  bus::Skeleton k;
  k.frame_stamp_ns = -1'500'000'000;  // stamps before the epoch are exact too
  k.calibrated = true;
  for (auto& s : k.segments) s.valid = true;  // identity poses at the origin
  // pelvis at (1, 2, 0), turned 90° about z; torso 0.3 m above it, turned a further 90° about y
  const Eigen::Quaterniond rz(Eigen::AngleAxisd(std::acos(0.0), Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond ry(Eigen::AngleAxisd(std::acos(0.0), Eigen::Vector3d::UnitY()));
  k.segments[0] = {{1, 2, 0}, bus::to_wire(rz), true, false};
  k.segments[1] = {{1, 2, 0.3}, bus::to_wire(rz * ry), true, false};
  return k;
}

TEST(Ros2Tf, RelativePosesByHand) {
  bus::ros2::TFMessage m;
  const bus::Skeleton k = two_segment_skeleton();
  EXPECT_EQ(skeleton_tf(k, "s/", "map", TfScope::AllSegments, m), 0u);
  ASSERT_EQ(m.transforms.size(), kSegmentCount);
  const auto& root = m.transforms[0];
  EXPECT_EQ(root.header.frame_id, "map");
  EXPECT_EQ(root.child_frame_id, "s/pelvis");
  EXPECT_EQ(root.header.stamp, (Time{-2, 500'000'000}));
  EXPECT_EQ(root.transform.translation, (bus::Vector3{1, 2, 0}));
  const auto& torso = m.transforms[1];
  EXPECT_EQ(torso.header.frame_id, "s/pelvis");
  EXPECT_EQ(torso.child_frame_id, "s/torso");
  // 0.3 m up in the world is 0.3 m up in the pelvis frame (a turn about z keeps z)
  EXPECT_NEAR(torso.transform.translation.x, 0.0, 1e-15);
  EXPECT_NEAR(torso.transform.translation.y, 0.0, 1e-15);
  EXPECT_NEAR(torso.transform.translation.z, 0.3, 1e-15);
  const Eigen::Quaterniond q = bus::to_eigen(torso.transform.rotation);
  EXPECT_NEAR(q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(std::acos(0.0), Eigen::Vector3d::UnitY()))), 0.0,
              1e-12);
  // head: identity world pose, parent torso at (1,2,0.3): torso_p_head = torso_R_worldᵀ · (−1,−2,−0.3)
  const auto& head = m.transforms[2];
  EXPECT_EQ(head.child_frame_id, "s/head");
  const Eigen::Vector3d expected =
      bus::to_eigen(k.segments[1].world_R_segment).conjugate() * Eigen::Vector3d(-1, -2, -0.3);
  EXPECT_NEAR((bus::to_eigen(head.transform.translation) - expected).norm(), 0.0, 1e-15);
  // the same message again reuses its transforms: same content
  const bus::ros2::TFMessage first = m;
  skeleton_tf(k, "s/", "map", TfScope::AllSegments, m);
  EXPECT_EQ(m, first);
  EXPECT_EQ(skeleton_tf(k, "s/", "map", TfScope::RootOnly, m), 0u);
  ASSERT_EQ(m.transforms.size(), 1u);
  EXPECT_EQ(m.transforms[0], first.transforms[0]);
}

TEST(Ros2JointState, AllJointsNamedAsTheUrdfWithTheirAngles) {
  bus::ros2::JointState js;
  bus::Skeleton k = two_segment_skeleton();
  EXPECT_EQ(skeleton_joint_state(k, js), 0u);
  EXPECT_EQ(std::vector<std::string>(io::urdf_joint_names().begin(), io::urdf_joint_names().end()), js.name);
  ASSERT_EQ(js.position.size(), io::kUrdfJointCount);
  EXPECT_TRUE(js.velocity.empty());
  EXPECT_TRUE(js.effort.empty());
  EXPECT_EQ(js.header.stamp, (Time{-2, 500'000'000}));
  EXPECT_TRUE(js.header.frame_id.empty());
  // waist: torso turned +90° about the pelvis's y, the waist's flexion axis (docs/ros2.md)
  EXPECT_EQ(js.name[0], "waist_flexion");
  EXPECT_NEAR(js.position[0], std::acos(0.0), 1e-12);
  EXPECT_NEAR(js.position[1], 0.0, 1e-12);
  EXPECT_NEAR(js.position[2], 0.0, 1e-12);
}

TEST(Ros2TfStatic, SegmentToSensorIsTheInverseMountRotation) {
  bus::Calibration c;
  c.stamp_ns = 5'000'000'001;
  const Eigen::Quaterniond mount = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized();
  c.segments[10] = {21, bus::SegmentCalibrationStatus::Calibrated, bus::to_wire(mount), {}};
  c.segments[3] = {7, bus::SegmentCalibrationStatus::Pending, bus::to_wire(mount), {}};
  c.segments[4] = {8, bus::SegmentCalibrationStatus::Failed, bus::to_wire(mount), {}};
  const auto t = calibration_tf_static(c, "x/");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].header.frame_id, "x/left_shank");
  EXPECT_EQ(t[0].child_frame_id, "x/imu_21");
  EXPECT_EQ(t[0].header.stamp, (Time{5, 1}));
  EXPECT_EQ(t[0].transform.translation, bus::Vector3{});
  // a vector along the sensor's x axis, in segment coordinates, is sensor_R_segmentᵀ · x
  const Eigen::Vector3d x_in_segment = bus::to_eigen(t[0].transform.rotation) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((mount * x_in_segment - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace twistmocap::nodes
