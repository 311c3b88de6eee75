// tf and joint_states of a frame into reused messages allocate nothing while the set of valid
// segments stays the same: the bridge runs them for every skeleton of every subject. (When a
// segment drops out or comes back, the strings of the entries that come and go are made anew.)
#include <gtest/gtest.h>

#include "support/count_allocations.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"

namespace twistmocap::nodes {
namespace {

TEST(Ros2NoAlloc, TfAndJointStatesIntoReusedMessages) {
  const BodyModel model = make_body_model(1.75);
  const auto motion = make_builtin_motion("walking", {});
  std::vector<bus::Skeleton> frames;
  for (int i = 0; i < 100; ++i) {
    const SkeletonFrame f = truth_frame(model, motion->state(0.05 * i), 0);
    bus::Skeleton k;
    k.frame_stamp_ns = 1'765'000'000'000'000'000 + i;
    k.calibrated = true;
    for (std::size_t s = 0; s < kSegmentCount; ++s)
      k.segments[s] = {bus::to_wire(f.segments[s].world_T_segment.translation()),
                       bus::to_wire(Eigen::Quaterniond(f.segments[s].world_T_segment.rotation())), true, false};
    frames.push_back(k);
  }
  bus::ros2::TFMessage tf;
  bus::ros2::JointState js;
  const std::string prefix = "twistmocap/subject1/", world = prefix + "world";
  skeleton_tf(frames[0], prefix, world, TfScope::AllSegments, tf);  // warm-up: the messages get their size
  skeleton_joint_state(frames[0], js);
  const long before = test::allocations();
  std::size_t transforms = 0;
  for (const auto& k : frames) {
    skeleton_tf(k, prefix, world, TfScope::AllSegments, tf);
    skeleton_joint_state(k, js);
    transforms += tf.transforms.size();
  }
  EXPECT_EQ(test::allocations() - before, 0);
  EXPECT_EQ(transforms, 100 * kSegmentCount);  // the work was done
  EXPECT_EQ(tf.transforms.back().child_frame_id, prefix + "right_foot");
}

}  // namespace
}  // namespace twistmocap::nodes
