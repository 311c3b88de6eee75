#include "soak_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <regex>
#include <sstream>

namespace twistmocap::cli {

double student_t_975(double dof) {
  static constexpr std::array<double, 30> kTable{12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                                 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                                 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                                 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (!(dof >= 1.0)) return kTable[0];
  // Fractional dof below 30 (effective n): round down, the wider (safe) side.
  if (dof < 30.0) return kTable[static_cast<std::size_t>(std::floor(dof)) - 1];
  // Cornish–Fisher expansion of t in powers of 1/ν around z (Abramowitz & Stegun 26.7.5).
  const double z = 1.959963984540054, z2 = z * z, v = dof;
  const double g1 = (z2 * z + z) / 4.0;
  const double g2 = (5 * z2 * z2 * z + 16 * z2 * z + 3 * z) / 96.0;
  const double g3 = (3 * z2 * z2 * z2 * z + 19 * z2 * z2 * z + 17 * z2 * z - 15 * z) / 384.0;
  return z + g1 / v + g2 / (v * v) + g3 / (v * v * v);
}

LineFit fit_line(std::span<const double> x, std::span<const double> y, bool correct_autocorrelation) {
  LineFit f;
  const std::size_t n = std::min(x.size(), y.size());
  f.n = n;
  if (n < 3) return f;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0)) return f;
  f.valid = true;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ssr = 0, lag = 0, prev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - (f.intercept + f.slope * x[i]);
    ssr += r * r;
    if (i > 0) lag += r * prev;
    prev = r;
  }
  const double dof = static_cast<double>(n - 2);
  f.residual_sd = std::sqrt(ssr / dof);
  f.lag1_autocorrelation = ssr > 0 ? lag / ssr : 0.0;
  const double se = std::sqrt(ssr / dof / sxx);
  double inflation = 1.0, n_eff = static_cast<double>(n);
  if (correct_autocorrelation && f.lag1_autocorrelation > 0) {
    const double r1 = std::min(f.lag1_autocorrelation, 0.99);  // a staircase: r1 → 1, keep it finite
    inflation = std::sqrt((1 + r1) / (1 - r1));
    n_eff = std::max(3.0, static_cast<double>(n) * (1 - r1) / (1 + r1));
  }
  const double half = student_t_975(n_eff - 2) * se * inflation;
  f.slope_ci95_low = f.slope - half;
  f.slope_ci95_high = f.slope + half;
  return f;
}

namespace {
std::uint64_t count_of(const std::string& text, const std::string& needle) {
  std::uint64_t c = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++c;
  return c;
}
}  // namespace

SanitizerReport parse_sanitizer_log(const std::string& log_text) {
  SanitizerReport r;
  r.leak_report = log_text.find("ERROR: LeakSanitizer: detected memory leaks") != std::string::npos;
  r.exit_stats = log_text.find("AddressSanitizer exit stats:") != std::string::npos;
  r.asan_errors = count_of(log_text, "ERROR: AddressSanitizer:");
  r.ubsan_errors = count_of(log_text, ": runtime error: ");
  static const std::regex summary(R"(SUMMARY: (?:Address|Leak)Sanitizer: (\d+) byte\(s\) leaked in (\d+) allocation\(s\))");
  std::smatch m;
  if (std::regex_search(log_text, m, summary)) {
    r.leaked_bytes = std::stoull(m[1].str());
    r.leaked_allocations = std::stoull(m[2].str());
  }
  if (r.leak_report) {
    // The first leak's stack: the lines after its "Direct/Indirect leak of" header, up to 8 frames.
    const auto at = log_text.find(" leak of ");
    if (at != std::string::npos) {
      std::istringstream in(log_text.substr(log_text.rfind('\n', at) + 1));
      std::string line;
      for (int k = 0; std::getline(in, line) && k < 9; ++k) {
        if (k > 0 && line.find('#') == std::string::npos) break;
        r.first_leak_frames += line + "\n";
      }
    }
  }
  return r;
}

std::map<std::uint32_t, EchoSubjectCounts> parse_echo_summary(const std::string& log_text) {
  std::map<std::uint32_t, EchoSubjectCounts> out;
  static const std::regex line(R"(subject (\d+): frames (\d+),.* gaps (\d+) \((\d+) frames missing\))");
  for (auto it = std::sregex_iterator(log_text.begin(), log_text.end(), line); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out[static_cast<std::uint32_t>(std::stoul(m[1].str()))] = {std::stoull(m[2].str()), std::stoull(m[3].str()),
                                                               std::stoull(m[4].str())};
  }
  return out;
}

std::map<std::uint32_t, std::uint64_t> parse_fusion_summary(const std::string& log_text) {
  std::map<std::uint32_t, std::uint64_t> out;
  static const std::regex line(R"(subject (\d+): (\d+) skeletons \()");
  for (auto it = std::sregex_iterator(log_text.begin(), log_text.end(), line); it != std::sregex_iterator(); ++it)
    out[static_cast<std::uint32_t>(std::stoul((*it)[1].str()))] = std::stoull((*it)[2].str());
  return out;
}

std::optional<std::uint64_t> parse_imu_summary(const std::string& log_text) {
  static const std::regex line(R"(twistmocap imu: (\d+) samples published)");
  std::smatch m;
  if (!std::regex_search(log_text, m, line)) return std::nullopt;
  return std::stoull(m[1].str());
}

}  // namespace twistmocap::cli
