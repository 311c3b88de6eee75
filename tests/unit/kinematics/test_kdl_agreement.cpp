// orocos-kdl, given the same tree of per-DoF joints, must produce our segment frames and tips.
// This validates the benchmark's KDL model (so its timings compare like with like) and gives a
// third, external implementation agreeing with the product of exponentials.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kdl_body.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/kinematics/rotation_chain.hpp"

using namespace twistmocap;

TEST(KdlAgreement, SegmentFramesAndTipsMatchProductOfExponentials) {
  SegmentLengths meas;
  meas.length_m[index(SegmentId::RightThigh)] = 0.47;
  for (const BodyModel& m : {make_body_model(1.75), make_body_model(1.58, meas)}) {
    bench::KdlBody kdl(m);
    EXPECT_EQ(kdl.chain_count(), 6u);  // waist, neck, two arms, two legs
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-std::acos(-1.0) / 2, std::acos(-1.0) / 2);
    for (int pose = 0; pose < 20; ++pose) {
      DofAngles a{};
      for (auto& j : a)
        for (auto& x : j) x = u(rng);
      const Kinematics ours = forward_kinematics(m, dof_angles_to_rotations(m, a));
      std::array<KDL::Frame, kSegmentCount> frames;
      std::array<KDL::Vector, kSegmentCount> tips;
      kdl.forward(a, frames);
      kdl.tips(frames, tips);
      for (std::size_t s = 0; s < kSegmentCount; ++s) {
        const SE3& g = ours.world_T_segment[s];
        for (int r = 0; r < 3; ++r) {
          EXPECT_NEAR(frames[s].p(r), g.translation()(r), 1e-9) << kSegmentNames[s];
          EXPECT_NEAR(tips[s](r), ours.segment_tip[s](r), 1e-9) << kSegmentNames[s];
          for (int c = 0; c < 3; ++c) EXPECT_NEAR(frames[s].M(r, c), g.rotation()(r, c), 1e-9) << kSegmentNames[s];
        }
      }
    }
  }
}
