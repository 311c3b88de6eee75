// `twistmocap soak`'s arithmetic against known data: the least-squares slope of a line with a
// known slope plus noise, the coverage of its 95 % interval (independent noise, and correlated
// noise where the uncorrected interval is the control that fails), the t quantiles, and the log
// parsers against the text the children's own printers write.

#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "soak_support.hpp"
#include "twistmocap/nodes/echo_node.hpp"

namespace twistmocap::cli {
namespace {

struct Series {
  std::vector<double> x, y;
};

/// y = 50 000 + slope·x + noise, x = 0..n−1 [s]; noise AR(1): e_i = phi·e_{i−1} + N(0, sd).
Series make_series(double slope, double sd, double phi, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sd);
  Series s;
  double e = 0;
  for (int i = 0; i < n; ++i) {
    e = phi * e + g(rng);
    s.x.push_back(i);
    s.y.push_back(50'000.0 + slope * i + e);
  }
  return s;
}

TEST(SoakFit, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(student_t_975(1), 12.706, 1e-3);
  EXPECT_NEAR(student_t_975(10), 2.228, 1e-3);
  EXPECT_NEAR(student_t_975(30), 2.042, 1e-3);
  EXPECT_NEAR(student_t_975(60), 2.000, 1e-3);
  EXPECT_NEAR(student_t_975(120), 1.980, 1e-3);
  EXPECT_NEAR(student_t_975(1e6), 1.960, 1e-3);
  EXPECT_NEAR(student_t_975(10.7), 2.228, 1e-3);  // fractional dof: rounded down (wider)
}

TEST(SoakFit, ExactLineHasItsSlopeAndNoSpread) {
  std::vector<double> x{0, 1, 2, 3, 4, 5}, y;
  for (double v : x) y.push_back(3.0 + 2.0 * v);
  const LineFit f = fit_line(x, y);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.slope, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept, 3.0, 1e-12);
  EXPECT_NEAR(f.residual_sd, 0.0, 1e-9);
  EXPECT_NEAR(f.slope_ci95_low, 2.0, 1e-9);
  EXPECT_NEAR(f.slope_ci95_high, 2.0, 1e-9);
}

TEST(SoakFit, TooFewPointsOrOneInstantAreInvalid) {
  EXPECT_FALSE(fit_line(std::vector<double>{0, 1}, std::vector<double>{1, 2}).valid);
  EXPECT_FALSE(fit_line(std::vector<double>{5, 5, 5}, std::vector<double>{1, 2, 3}).valid);
}

// 10 minutes at 1 Hz, a growth of 30 KB/min (0.5 KB/s) under 20 KB of white noise: the slope is
// found, the residual spread is the noise's, and the 95 % interval holds the truth in ~95 % of runs.
TEST(SoakFit, KnownSlopeWithWhiteNoiseIsCoveredAtNinetyFivePercent) {
  const double slope = 0.5, sd = 20.0;
  int covered = 0;
  const int runs = 400;
  for (int r = 0; r < runs; ++r) {
    const Series s = make_series(slope, sd, 0.0, 600, 1000u + static_cast<unsigned>(r));
    const LineFit f = fit_line(s.x, s.y);
    ASSERT_TRUE(f.valid);
    // SE of the slope = sd / √Sxx = 20 / √(600·(600²−1)/12) ≈ 0.0047 KB/s: 5 SE is far outside.
    EXPECT_NEAR(f.slope, slope, 0.024);
    EXPECT_NEAR(f.residual_sd, sd, 3.0);
    covered += f.slope_ci95_low <= slope && slope <= f.slope_ci95_high;
  }
  const double coverage = static_cast<double>(covered) / runs;
  EXPECT_GT(coverage, 0.92);  // binomial SD at 400 runs ≈ 0.011
  EXPECT_LT(coverage, 0.98);
}

// RSS a second apart is correlated (it moves in steps and stays): AR(1) noise with phi = 0.9. The
// textbook interval (the control, correction off) covers the true slope in well under half the
// runs; the corrected one close to 95 %.
TEST(SoakFit, CorrelatedNoiseNeedsTheWiderInterval) {
  const double slope = 0.5;
  int covered = 0, covered_naive = 0;
  const int runs = 400;
  for (int r = 0; r < runs; ++r) {
    const Series s = make_series(slope, 10.0, 0.9, 600, 5000u + static_cast<unsigned>(r));
    const LineFit f = fit_line(s.x, s.y), naive = fit_line(s.x, s.y, false);
    EXPECT_GT(f.lag1_autocorrelation, 0.7);
    EXPECT_NEAR(f.slope, naive.slope, 1e-12);  // the estimate is the same; only its interval differs
    covered += f.slope_ci95_low <= slope && slope <= f.slope_ci95_high;
    covered_naive += naive.slope_ci95_low <= slope && slope <= naive.slope_ci95_high;
  }
  EXPECT_GT(static_cast<double>(covered) / runs, 0.88);
  EXPECT_LT(static_cast<double>(covered_naive) / runs, 0.6);
}

// A flat process as /proc shows it: a level that steps up one page and back now and then.
TEST(SoakFit, FlatStaircaseIntervalHoldsZero) {
  std::vector<double> x, y;
  for (int i = 0; i < 480; ++i) {
    x.push_back(120 + i);
    y.push_back(40'000.0 + ((i / 37) % 3 == 1 ? 4.0 : 0.0) + ((i / 91) % 2 ? 8.0 : 0.0));
  }
  const LineFit f = fit_line(x, y);
  ASSERT_TRUE(f.valid);
  EXPECT_LE(f.slope_ci95_low, 0.0);
  EXPECT_GE(f.slope_ci95_high, 0.0);
  EXPECT_LT(std::abs(f.slope * 60.0), 1.0);  // KB/min
}

TEST(SoakLogs, LeakSanitizerReportIsCountedWithItsStack) {
  const std::string log =
      "twistmocap fusion: 1 samples received\n"
      "\n=================================================================\n"
      "==4242==ERROR: LeakSanitizer: detected memory leaks\n\n"
      "Direct leak of 48 byte(s) in 2 object(s) allocated from:\n"
      "    #0 0x7f00 in operator new(unsigned long) ../../../../src/libsanitizer/asan/asan_new_delete.cpp:95\n"
      "    #1 0x5500 in twistmocap::nodes::FusionNode::run() src/nodes/fusion_node.cpp:120\n"
      "\nIndirect leak of 16 byte(s) in 1 object(s) allocated from:\n"
      "    #0 0x7f00 in malloc\n\n"
      "SUMMARY: AddressSanitizer: 64 byte(s) leaked in 3 allocation(s).\n";
  const SanitizerReport r = parse_sanitizer_log(log);
  EXPECT_TRUE(r.leak_report);
  EXPECT_EQ(r.leaked_bytes, 64u);
  EXPECT_EQ(r.leaked_allocations, 3u);
  EXPECT_EQ(r.asan_errors, 0u);
  EXPECT_NE(r.first_leak_frames.find("FusionNode::run"), std::string::npos);
  EXPECT_EQ(r.first_leak_frames.find("malloc"), std::string::npos);  // only the first leak's stack
}

TEST(SoakLogs, CleanExitShowsExitStatsAndNoLeak) {
  const SanitizerReport clean = parse_sanitizer_log("done\nAddressSanitizer exit stats:\nStats: 10M malloced\n");
  EXPECT_FALSE(clean.leak_report);
  EXPECT_TRUE(clean.exit_stats);
  // Control: a log without the statistics proves nothing (a SIGKILLed process runs no check).
  const SanitizerReport killed = parse_sanitizer_log("twistmocap imu: subject 1\n");
  EXPECT_FALSE(killed.leak_report);
  EXPECT_FALSE(killed.exit_stats);
  const SanitizerReport ub = parse_sanitizer_log("src/x.cpp:3:5: runtime error: signed integer overflow\n"
                                                 "==1==ERROR: AddressSanitizer: heap-use-after-free on address\n");
  EXPECT_EQ(ub.ubsan_errors, 1u);
  EXPECT_EQ(ub.asan_errors, 1u);
}

// The echo summary as echo_node's own printer writes it: 10 frames sent, sequence 5 never arrived.
TEST(SoakLogs, EchoSummaryFromItsPrinter) {
  nodes::EchoSummary s;
  auto& a = s.subjects[3];
  a.subject_id = 3;
  for (std::uint64_t q = 0; q < 10; ++q)
    if (q != 5) a.stream.add(q, static_cast<std::int64_t>(q) * 25'000'000, 1'000'000);
  auto& b = s.subjects[12];
  b.subject_id = 12;
  for (std::uint64_t q = 100; q < 140; ++q) b.stream.add(q, static_cast<std::int64_t>(q) * 25'000'000, 1'000'000);
  s.skeletons = 49;
  std::ostringstream out;
  nodes::print_summary(out, s);
  const auto c = parse_echo_summary(out.str());
  ASSERT_EQ(c.size(), 2u) << out.str();
  EXPECT_EQ(c.at(3).frames, 9u);
  EXPECT_EQ(c.at(3).gaps, 1u);
  EXPECT_EQ(c.at(3).missing, 1u);
  EXPECT_EQ(c.at(12).frames, 40u);
  EXPECT_EQ(c.at(12).missing, 0u);
}

TEST(SoakLogs, FusionAndImuEndLines) {
  // The formats of cmd_fusion.cpp and cmd_imu.cpp's end lines.
  const auto f = parse_fusion_summary(
      "twistmocap fusion: 9000 samples received (0 ignored), 2 subject(s)\n"
      "  subject 1: 2400 skeletons (3 incomplete), 0 samples rejected, calibrated, state tracking\n"
      "  subject 2: 2398 skeletons (0 incomplete), 0 samples rejected, not calibrated, state calibrating\n");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.at(1), 2400u);
  EXPECT_EQ(f.at(2), 2398u);
  EXPECT_EQ(parse_imu_summary("twistmocap imu: 36000 samples published in 2400 ticks (0 late, 0 write failures), "
                              "stopped by signal\n"),
            36000u);
  EXPECT_FALSE(parse_imu_summary("twistmocap imu: subject 1, 15 sensor(s)\n").has_value());
}

}  // namespace
}  // namespace twistmocap::cli
