#include "twistmocap/core/metrics/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twistmocap {

AngleAccuracy compare_angles(std::span<const double> truth, std::span<const double> est) {
  const std::size_t n = std::min(truth.size(), est.size());
  AngleAccuracy a;
  // Two passes: means first, then centred sums (numerically safer than raw sums of squares).
  double st = 0, se = 0;
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(truth[i]) || !std::isfinite(est[i])) continue;
    ++a.samples;
    st += truth[i];
    se += est[i];
    tmin = std::min(tmin, truth[i]);
    tmax = std::max(tmax, truth[i]);
  }
  if (a.samples == 0) {
    a.mean_abs_diff_deg = a.rmse_deg = a.max_abs_diff_deg = a.correlation = std::numeric_limits<double>::quiet_NaN();
    return a;
  }
  const double mt = st / static_cast<double>(a.samples), me = se / static_cast<double>(a.samples);
  double sad = 0, ssd = 0, ctt = 0, cee = 0, cte = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(truth[i]) || !std::isfinite(est[i])) continue;
    const double d = est[i] - truth[i];
    sad += std::abs(d);
    ssd += d * d;
    a.max_abs_diff_deg = std::max(a.max_abs_diff_deg, std::abs(d));
    ctt += (truth[i] - mt) * (truth[i] - mt);
    cee += (est[i] - me) * (est[i] - me);
    cte += (truth[i] - mt) * (est[i] - me);
  }
  const double m = static_cast<double>(a.samples);
  a.mean_abs_diff_deg = sad / m;
  a.rmse_deg = std::sqrt(ssd / m);
  a.correlation = (ctt > 0 && cee > 0) ? cte / std::sqrt(ctt * cee) : std::numeric_limits<double>::quiet_NaN();
  a.truth_range_deg = tmax - tmin;
  return a;
}

std::vector<double> resample(std::span<const std::int64_t> t, std::span<const double> y,
                             std::span<const std::int64_t> at) {
  std::vector<double> out(at.size(), std::numeric_limits<double>::quiet_NaN());
  const std::size_t n = std::min(t.size(), y.size());
  if (n == 0) return out;
  std::size_t j = 0;
  for (std::size_t i = 0; i < at.size(); ++i) {
    const std::int64_t x = at[i];
    if (x < t[0] || x > t[n - 1]) continue;
    while (j + 1 < n && t[j + 1] < x) ++j;
    if (t[j] == x || j + 1 >= n) {
      out[i] = t[j] == x ? y[j] : std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const double u = static_cast<double>(x - t[j]) / static_cast<double>(t[j + 1] - t[j]);
    out[i] = (1.0 - u) * y[j] + u * y[j + 1];  // NaN propagates
  }
  return out;
}

}  // namespace twistmocap
