#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "twistmocap/core/metrics/accuracy.hpp"

using namespace twistmocap;

TEST(Accuracy, ConstantOffsetGivesItsSizeAndPerfectCorrelation) {
  std::vector<double> truth, est;
  for (int i = 0; i < 100; ++i) {
    truth.push_back(30.0 * std::sin(0.1 * i));
    est.push_back(truth.back() + 2.0);
  }
  const auto a = compare_angles(truth, est);
  EXPECT_EQ(a.samples, 100u);
  EXPECT_NEAR(a.mean_abs_diff_deg, 2.0, 1e-12);
  EXPECT_NEAR(a.rmse_deg, 2.0, 1e-12);
  EXPECT_NEAR(a.correlation, 1.0, 1e-12);
}

TEST(Accuracy, MatchesHandComputedValues) {
  // truth 0,1,2,3; estimate 0,2,1,3: diffs 0,1,-1,0 → MAD 0.5, RMSE sqrt(0.5); r = 0.8.
  const std::vector<double> truth{0, 1, 2, 3}, est{0, 2, 1, 3};
  const auto a = compare_angles(truth, est);
  EXPECT_NEAR(a.mean_abs_diff_deg, 0.5, 1e-12);
  EXPECT_NEAR(a.rmse_deg, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(a.correlation, 0.8, 1e-12);
  EXPECT_NEAR(a.max_abs_diff_deg, 1.0, 1e-12);
  EXPECT_NEAR(a.truth_range_deg, 3.0, 1e-12);
}

TEST(Accuracy, NonFinitePairsAreSkippedAndConstantCurvesHaveNoCorrelation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> truth{1, 1, nan, 1}, est{1, 1, 5, nan};
  const auto a = compare_angles(truth, est);
  EXPECT_EQ(a.samples, 2u);
  EXPECT_TRUE(std::isnan(a.correlation));
  EXPECT_EQ(a.rmse_deg, 0.0);
}

TEST(Resample, LinearInsideNanOutside) {
  const std::vector<std::int64_t> t{0, 10, 20};
  const std::vector<double> y{0, 1, 3};
  const std::vector<std::int64_t> at{-1, 0, 5, 10, 15, 20, 21};
  const auto r = resample(t, y, at);
  EXPECT_TRUE(std::isnan(r[0]));
  EXPECT_DOUBLE_EQ(r[1], 0.0);
  EXPECT_DOUBLE_EQ(r[2], 0.5);
  EXPECT_DOUBLE_EQ(r[3], 1.0);
  EXPECT_DOUBLE_EQ(r[4], 2.0);
  EXPECT_DOUBLE_EQ(r[5], 3.0);
  EXPECT_TRUE(std::isnan(r[6]));
}
