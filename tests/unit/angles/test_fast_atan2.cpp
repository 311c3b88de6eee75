#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "twistmocap/core/angles/fast_atan2.hpp"

using twistmocap::fast_atan2;

TEST(FastAtan2, MatchesTheLibraryWithinAnUlpOrTwo) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-30.0, 30.0);
  double worst = 0.0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double y = u(rng) * std::pow(10.0, i % 2 ? e(rng) : 0.0);
    const double x = u(rng) * std::pow(10.0, i % 3 ? 0.0 : e(rng));
    const double ref = std::atan2(y, x);
    worst = std::max(worst, std::abs(fast_atan2(y, x) - ref));
  }
  EXPECT_LT(worst, 5e-16);  // ~1 ulp of π
}

TEST(FastAtan2, QuadrantsAxesAndSpecialValues) {
  const double pi = std::numbers::pi, inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(fast_atan2(1.0, 1.0), pi / 4);
  EXPECT_DOUBLE_EQ(fast_atan2(1.0, -1.0), 3 * pi / 4);
  EXPECT_DOUBLE_EQ(fast_atan2(-1.0, -1.0), -3 * pi / 4);
  EXPECT_DOUBLE_EQ(fast_atan2(-1.0, 1.0), -pi / 4);
  EXPECT_DOUBLE_EQ(fast_atan2(2.0, 0.0), pi / 2);
  EXPECT_DOUBLE_EQ(fast_atan2(-2.0, 0.0), -pi / 2);
  EXPECT_DOUBLE_EQ(fast_atan2(0.0, -3.0), pi);
  EXPECT_DOUBLE_EQ(fast_atan2(-0.0, -3.0), -pi);
  EXPECT_EQ(fast_atan2(0.0, 0.0), 0.0);
  EXPECT_EQ(fast_atan2(5.0, inf), 0.0);
  EXPECT_DOUBLE_EQ(fast_atan2(inf, 1.0), pi / 2);
  EXPECT_TRUE(std::isnan(fast_atan2(std::nan(""), 1.0)));
  EXPECT_DOUBLE_EQ(fast_atan2(1e-300, 1.0), 1e-300);  // tiny angles keep their relative precision
}
