// LatencyStats percentiles against exact order statistics; StreamStats gaps and rates.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::nodes {
namespace {

TEST(LatencyStats, PercentilesWithinTheBucketResolutionOfTheExactOnes) {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> d(std::log(400'000.0), 0.6);  // ~0.4 ms, long tail
  std::vector<std::int64_t> v;
  LatencyStats s;
  for (int i = 0; i < 20000; ++i) {
    const auto x = static_cast<std::int64_t>(d(rng));
    v.push_back(x);
    s.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double p : {0.01, 0.5, 0.9, 0.99, 0.999}) {
    const auto exact = v[static_cast<std::size_t>(std::ceil(p * v.size())) - 1];
    EXPECT_NEAR(static_cast<double>(s.percentile(p)), static_cast<double>(exact), exact / 64.0 + 1) << p;
    EXPECT_GE(s.percentile(p), exact);  // the bucket's upper edge
  }
  EXPECT_EQ(s.max(), v.back());
  EXPECT_EQ(s.min(), v.front());
  EXPECT_EQ(s.count(), v.size());
  EXPECT_EQ(s.percentile(1.0), v.back());
}

TEST(LatencyStats, SmallValuesAreExactNegativeCountedMergeAdds) {
  LatencyStats a, b;
  for (int i = 0; i < 50; ++i) a.add(i);
  EXPECT_EQ(a.percentile(0.5), 24);
  b.add(-5);
  EXPECT_EQ(b.negative(), 1u);
  EXPECT_EQ(b.max(), 0);
  a.merge(b);
  EXPECT_EQ(a.count(), 51u);
  EXPECT_EQ(a.min(), 0);
  EXPECT_DOUBLE_EQ(LatencyStats{}.mean(), 0.0);
  EXPECT_EQ(LatencyStats{}.percentile(0.5), 0);
}

TEST(StreamStats, CountsGapsMissingFramesOutOfOrderAndRate) {
  StreamStats s;
  const std::int64_t T = 25'000'000;
  std::int64_t t = 1'000'000'000;
  for (std::uint64_t q : {0, 1, 2, 5, 6, 6, 10}) {
    s.add(q, t, 1000);
    t += T;
  }
  EXPECT_EQ(s.frames(), 7u);
  EXPECT_EQ(s.gaps(), 2u);
  EXPECT_EQ(s.missing(), 2u + 3u);
  EXPECT_EQ(s.out_of_order(), 1u);
  EXPECT_NEAR(s.rate_hz(), 40.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.recent_rate_hz(t - T), 7.0);
  EXPECT_DOUBLE_EQ(s.recent_rate_hz(t + 2'000'000'000), 0.0);
  EXPECT_EQ(s.latency().count(), 7u);
  s.reset_window();
  EXPECT_EQ(s.window_latency().count(), 0u);
  EXPECT_EQ(s.latency().count(), 7u);
}

}  // namespace
}  // namespace twistmocap::nodes

// A publish stamp off the wire may be any int64 (fuzz_sample found it): the latency of a
// corrupt stamp saturates instead of overflowing.
TEST(StampDifference, IsExactInRangeAndSaturatesBeyond) {
  using twistmocap::nodes::stamp_difference;
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  EXPECT_EQ(stamp_difference(1'700'000'000'000'000'000, 1'699'999'999'999'000'000), 1'000'000);
  EXPECT_EQ(stamp_difference(5, 9), -4);
  EXPECT_EQ(stamp_difference(1'700'000'000'000'000'000, kMin), kMax);
  EXPECT_EQ(stamp_difference(-1'700'000'000'000'000'000, kMax), kMin);
  EXPECT_EQ(stamp_difference(kMax, 0), kMax);
}
