#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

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

TEST(FastAtan2, SmallAnglesKeepTheirRelativePrecision) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.5, 1.0), e(-300.0, 0.0);
  double worst = 0.0;
  for (int i = 0; i < 200'000; ++i) {
    const double x = (i % 2 ? -1.0 : 1.0) * u(rng);
    const double y = (i % 3 ? 1.0 : -1.0) * std::pow(10.0, e(rng)) * std::abs(x);  // |result| ≤ 1 or near ±π
    const double ref = std::atan2(y, x);
    if (std::abs(ref) < 1.0) worst = std::max(worst, std::abs(fast_atan2(y, x) - ref) / std::abs(ref));
  }
  EXPECT_LT(worst, 4e-16);  // the bound documented in fast_atan2.hpp
}

TEST(FastAtan2, BatchEqualsTheScalarFunctionBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 46u, 47u, 101u}) {
    std::vector<double> y(n), x(n), out(n, -7.0);
    for (std::size_t i = 0; i < n; ++i) y[i] = u(rng), x[i] = u(rng);
    // Special arguments anywhere, including the padded tail.
    const double sy[] = {0.0, -0.0, inf, 1.0, nan, 1e300, 0x1p1021, 1e-310};
    const double sx[] = {-0.0, -3.0, -inf, 0.0, 1.0, 1e300, 0x1p1022, -1e-310};
    for (std::size_t k = 0; k < 8 && k * 7 < n; ++k) y[k * 7] = sy[k], x[k * 7] = sx[k];
    if (n) y[n - 1] = 0.0, x[n - 1] = 0.0;
    twistmocap::fast_atan2_batch(y, x, out);
    for (std::size_t i = 0; i < n; ++i) {
      const double s = fast_atan2(y[i], x[i]);
      if (std::isnan(s)) {
        EXPECT_TRUE(std::isnan(out[i])) << i;
      } else {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(out[i]), std::bit_cast<std::uint64_t>(s)) << "n " << n << " i " << i;
      }
    }
  }
}

TEST(FastAtan2, HugeArgumentsGoToTheLibrary) {
  EXPECT_DOUBLE_EQ(fast_atan2(1e308, 1.5e308), std::atan2(1e308, 1.5e308));  // hi + c·lo would overflow
  EXPECT_DOUBLE_EQ(fast_atan2(-1.7e308, -1.7e308), -3 * std::numbers::pi / 4);
}
