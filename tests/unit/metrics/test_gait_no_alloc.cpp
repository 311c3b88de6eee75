// The live dashboard calls GaitAnalyzer::add and RangeOfMotionAccumulator::add on every skeleton
// frame of every subject: after construction they must not touch the heap, nor must result()
// (which runs 1–2 times a second). This binary replaces the global operator new to count.
#include <gtest/gtest.h>

#include <vector>

#include "support/count_allocations.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/metrics/gait.hpp"
#include "twistmocap/core/metrics/range_of_motion.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"

using namespace twistmocap;

TEST(GaitAnalyzer, AddAndResultDoNotAllocate) {
  const BodyModel model = make_body_model(1.75);
  BuiltinMotionParams mp;
  mp.start_position_m.z() = standing_root_height(model);
  const auto motion = make_builtin_motion("walking", mp);
  std::vector<SkeletonFrame> frames;
  for (std::int64_t t = 0; static_cast<double>(t) * 1e-9 <= motion->duration_s(); t += 25'000'000)
    frames.push_back(truth_frame(model, motion->state(static_cast<double>(t) * 1e-9), t));
  frames[700].isb.left_knee.flexion_deg = NAN;  // a rejected stride on the way
  GaitAnalyzer gait;
  RangeOfMotionAccumulator rom;
  const long before = test::allocations();
  // Twice: the second pass jumps back in time (a replay), which restarts the stream.
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& f : frames) {
      gait.add(f);
      rom.add(f, true);
    }
  const GaitResult g = gait.result();
  const RangeOfMotion r = rom.result();
  const long after = test::allocations();
  EXPECT_EQ(after - before, 0);
  EXPECT_GE(g.left.cycles, 14u);
  EXPECT_GE(g.left.rejected_cycles, 1u);
  EXPECT_EQ(r.trial_frames, 2 * frames.size());
  const long v0 = test::allocations();  // the counter works: a vector allocates
  std::vector<double> v(10);
  EXPECT_GT(test::allocations() - v0, 0);
  EXPECT_EQ(v.size(), 10u);
}
