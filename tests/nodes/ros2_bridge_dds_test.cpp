// The standalone ROS 2 bridge on real participants over loopback, for every vendor pair (bridge
// vendor → ROS reader vendor): our Skeleton and Calibration written by a fusion-like writer, the
// bridge node in between, and a "ROS 2 node" (our participant reading the ROS types) receives
// tf and joint_states equal to the pure conversions of what was sent, and — subscribing late —
// robot_description and tf_static (transient local).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "nodes_test_support.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/io/urdf.hpp"
#include "twistmocap/nodes/ros2_bridge_node.hpp"

namespace twistmocap::nodes {
namespace {

using namespace std::chrono_literals;
using bus::Vendor;
using test::Collector;

struct Combo {
  Vendor bridge, reader;
};
std::string combo_name(const testing::TestParamInfo<Combo>& info) {
  return std::string(bus::name(info.param.bridge)) + "_to_" + std::string(bus::name(info.param.reader));
}

class Ros2BridgeOnTheWire : public testing::TestWithParam<Combo> {};

TEST_P(Ros2BridgeOnTheWire, RosReadersGetWhatTheBridgeMakesOfOurTopics) {
  const Combo combo = GetParam();
  static std::atomic<int> counter{0};
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const test::Topics topics = test::Topics::unique();
  const BodyModel model = make_body_model(1.75);

  Ros2BridgeNodeParams p;
  p.skeleton_topic = topics.skeleton;
  p.calibration_topic = topics.calibration;
  p.bridge.namespace_pattern = "/t" + tag + "/subject{subject}";
  p.bridge.tf_topic = "rt/t" + tag + "/tf";
  p.bridge.tf_static_topic = "rt/t" + tag + "/tf_static";
  const std::string ns = "/t" + tag + "/subject4", prefix = "t" + tag + "/subject4/";

  auto fusion = bus::make_participant(test::loopback(Vendor::FastDds, "fusion"));
  auto bridge_participant = bus::make_participant(test::loopback(combo.bridge, "bridge"));
  auto ros = bus::make_participant(test::loopback(combo.reader, "ros_node"));
  Ros2BridgeNode node(*bridge_participant, model, p);
  node.start();

  Collector<bus::ros2::TFMessage> tf;
  Collector<bus::ros2::JointState> joints;
  auto tf_reader = ros->make_reader<bus::ros2::TFMessage>(tf.options(p.bridge.tf_topic, bus::QosProfile::Ros2Tf));
  auto js_reader =
      ros->make_reader<bus::ros2::JointState>(joints.options("rt" + ns + "/joint_states", bus::QosProfile::Ros2Reliable));

  bus::WriterOptions so;
  so.topic_name = topics.skeleton;
  auto skeleton_writer = fusion->make_writer<bus::Skeleton>(so);
  bus::WriterOptions co;
  co.topic_name = topics.calibration;
  auto calibration_writer = fusion->make_writer<bus::Calibration>(co);
  ASSERT_TRUE(skeleton_writer->wait_for_matched(1, 10s));
  ASSERT_TRUE(calibration_writer->wait_for_matched(1, 10s));
  // the bridge makes the joint_states writer with the subject's first message: wait for the
  // ROS-side tf match only, then send
  ASSERT_TRUE(tf_reader->wait_for_matched(1, 10s));

  bus::Calibration cal;
  cal.subject_id = 4;
  cal.stamp_ns = 1'765'000'000'000'000'123;
  cal.segments[index(SegmentId::LeftForearm)] = {17, bus::SegmentCalibrationStatus::Calibrated,
                                                 bus::to_wire(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5)), {}};
  ASSERT_TRUE(calibration_writer->write(cal));
  ASSERT_TRUE(node.wait_handled(1, 10s));  // subject 4 exists: its joint_states writer too
  ASSERT_TRUE(js_reader->wait_for_matched(1, 10s));

  const auto motion = make_builtin_motion("walking", {});
  const auto skeleton = [&](int i, std::int64_t stamp) {
    const SkeletonFrame f = truth_frame(model, motion->state(0.1 * i), 0);
    bus::Skeleton k;
    k.subject_id = 4;
    k.frame_sequence = static_cast<std::uint64_t>(i);
    k.frame_stamp_ns = stamp;
    k.calibrated = true;
    for (std::size_t s = 0; s < kSegmentCount; ++s)
      k.segments[s] = {bus::to_wire(f.segments[s].world_T_segment.translation()),
                       bus::to_wire(Eigen::Quaterniond(f.segments[s].world_T_segment.rotation())), true, false};
    return k;
  };
  const auto have = [](std::size_t n) { return [n](const auto& v) { return v.size() >= n; }; };
  // Warm-up: a reader matched on its side may not yet be known to the writer (discovery is not
  // symmetric in time), so frames are repeated until both ROS readers have one.
  const std::int64_t t0 = 1'765'000'001'000'000'000;
  for (int k = 0; !(tf.wait_until(have(1), 50ms) && joints.wait_until(have(1), 50ms)); ++k) {
    ASSERT_LT(k, 200) << "no tf / joint_states reached the ROS reader";
    ASSERT_TRUE(skeleton_writer->write(skeleton(0, t0 - 1'000'000'000 + k)));
  }
  std::vector<bus::Skeleton> sent;
  for (int i = 0; i < 20; ++i) {
    sent.push_back(skeleton(i, t0 + i * 25'000'000));
    ASSERT_TRUE(skeleton_writer->write(sent.back()));
  }
  const auto real = [&](const auto& v) {  // the samples of the sent frames (not of the warm-up)
    std::remove_cvref_t<decltype(v)> out;
    for (const auto& m : v) {
      const auto& stamp = [&]() -> const bus::ros2::Time& {
        if constexpr (requires { m.transforms; }) return m.transforms.at(0).header.stamp;
        else return m.header.stamp;
      }();
      if (stamp_ns(stamp) >= t0) out.push_back(m);
    }
    return out;
  };
  ASSERT_TRUE(tf.wait_until([&](const auto& v) { return real(v).size() >= sent.size(); }, 15s));
  ASSERT_TRUE(joints.wait_until([&](const auto& v) { return real(v).size() >= sent.size(); }, 15s));
  const auto tf_got = real(tf.samples());
  const auto js_got = real(joints.samples());
  for (std::size_t i = 0; i < sent.size(); ++i) {  // reliable, in order, equal to the pure conversions
    bus::ros2::TFMessage t;
    skeleton_tf(sent[i], prefix, prefix + "world", TfScope::AllSegments, t);
    EXPECT_EQ(tf_got[i], t) << i;
    bus::ros2::JointState j;
    skeleton_joint_state(sent[i], j);
    EXPECT_EQ(js_got[i], j) << i;
  }

  // late subscribers: the latched URDF and tf_static
  Collector<bus::ros2::String> description;
  Collector<bus::ros2::TFMessage> statics;
  auto rd_reader = ros->make_reader<bus::ros2::String>(
      description.options("rt" + ns + "/robot_description", bus::QosProfile::Ros2Latched));
  auto st_reader =
      ros->make_reader<bus::ros2::TFMessage>(statics.options(p.bridge.tf_static_topic, bus::QosProfile::Ros2TfStatic));
  ASSERT_TRUE(description.wait_until(have(1), 15s));
  ASSERT_TRUE(statics.wait_until(have(1), 15s));
  io::UrdfOptions uo;
  uo.prefix = prefix;
  EXPECT_EQ(description.samples()[0].data, io::body_model_urdf(model, uo));
  ASSERT_EQ(statics.samples()[0].transforms.size(), 1u);
  EXPECT_EQ(statics.samples()[0].transforms[0], calibration_tf_static(cal, prefix)[0]);
  EXPECT_EQ(statics.samples()[0].transforms[0].child_frame_id, prefix + "imu_17");

  node.stop();
  node.join();
  const auto c = node.counters().bridge;
  EXPECT_GE(c.tf.written, sent.size() + 1);
  EXPECT_EQ(c.joint_states.written, c.tf.written);
  EXPECT_EQ(c.tf.write_failures + c.joint_states.write_failures + c.tf_static.write_failures, 0u);
}

INSTANTIATE_TEST_SUITE_P(Vendors, Ros2BridgeOnTheWire,
                         ::testing::Values(Combo{Vendor::FastDds, Vendor::FastDds}, Combo{Vendor::Cyclone, Vendor::Cyclone},
                                           Combo{Vendor::FastDds, Vendor::Cyclone}, Combo{Vendor::Cyclone, Vendor::FastDds}),
                         combo_name);

}  // namespace
}  // namespace twistmocap::nodes
