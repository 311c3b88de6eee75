#pragma once
// What `twistmocap soak` computes from what it sampled and what its children printed, as plain
// functions so that tests can check them against known data: the least-squares line through a
// process's RSS series (with an interval that stays honest when successive samples are
// correlated, as RSS samples a second apart are), and the counts in the children's logs.

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>

namespace twistmocap::cli {

/// y = intercept + slope·x fitted by ordinary least squares.
struct LineFit {
  bool valid = false;     ///< ≥ 3 points and x not all equal
  std::size_t n = 0;
  double slope = 0, intercept = 0;
  /// 95 % interval of the slope: slope ± t·SE·inflation, with t Student's 0.975 quantile at the
  /// effective degrees of freedom. The residuals' lag-1 autocorrelation r1 > 0 widens it by
  /// √((1+r1)/(1−r1)) and shrinks n to n(1−r1)/(1+r1) (the AR(1) variance inflation of a trend
  /// estimate); without it, 600 RSS samples that move in page-sized steps would give an interval
  /// far too narrow, and "flat" would be judged on noise.
  double slope_ci95_low = 0, slope_ci95_high = 0;
  double residual_sd = 0;          ///< √(Σ residual² / (n−2))
  double lag1_autocorrelation = 0; ///< of the residuals, in x order
};

/// The fit of points (x[i], y[i]); x in increasing order. `correct_autocorrelation` false gives
/// the textbook interval of independent residuals (the tests' control).
LineFit fit_line(std::span<const double> x, std::span<const double> y, bool correct_autocorrelation = true);

/// Student's t 0.975 quantile for `dof` ≥ 1 degrees of freedom (a table to 30, then the
/// Cornish–Fisher expansion around the normal quantile; error < 1e-3).
double student_t_975(double dof);

/// What a sanitizer wrote into a process's log.
struct SanitizerReport {
  bool leak_report = false;              ///< "ERROR: LeakSanitizer: detected memory leaks"
  std::uint64_t leaked_bytes = 0, leaked_allocations = 0;  ///< its SUMMARY line
  bool exit_stats = false;               ///< ASan's exit statistics (ASAN_OPTIONS=atexit=1): the
                                         ///< at-exit handlers ran, so the leak check ran too
  std::uint64_t asan_errors = 0;         ///< "ERROR: AddressSanitizer:" reports (not leaks)
  std::uint64_t ubsan_errors = 0;        ///< "runtime error:" lines (UBSan)
  std::string first_leak_frames;         ///< the first leak's stack (first few "#n" lines)
};
SanitizerReport parse_sanitizer_log(const std::string& log_text);

/// The end lines of the children (cmd_imu.cpp, cmd_fusion.cpp, echo_node.cpp print_summary).
struct EchoSubjectCounts {
  std::uint64_t frames = 0, gaps = 0, missing = 0;
};
/// "  subject N: frames F, … gaps G (M frames missing), …" → per subject.
std::map<std::uint32_t, EchoSubjectCounts> parse_echo_summary(const std::string& log_text);
/// "  subject N: S skeletons (I incomplete), …" → skeletons published per subject.
std::map<std::uint32_t, std::uint64_t> parse_fusion_summary(const std::string& log_text);
/// "twistmocap imu: S samples published …" → S.
std::optional<std::uint64_t> parse_imu_summary(const std::string& log_text);

}  // namespace twistmocap::cli
