#pragma once
// atan2 for the per-frame angle code: about three per joint dominated the frame's cost with
// the C library's correctly rounded atan2. Same result to within ~1 ulp (tested against
// std::atan2), several times cheaper.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace twistmocap {

/// atan(k/8), k = 0 … 8 (values of Python's math.atan, correctly rounded).
inline constexpr std::array<double, 9> kAtanEighths = {
    0.0,                 0.12435499454676144, 0.24497866312686414, 0.35877067027057225, 0.4636476090008061,
    0.5585993153435624,  0.6435011087932844,  0.7188299996216245,  0.7853981633974483};

/// atan2(y, x) in (−π, π]. Reduction: t = min/max ∈ [0, 1], c = the nearest k/8,
/// atan t = atan c + atan u with u = (t − c)/(1 + t c), |u| ≤ 1/16; atan u by its Taylor series
/// to u¹³ (truncation < |u|¹⁵/15 < 6e-20). Zeros, infinities and NaN go to std::atan2.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  // Both zero, either infinite or NaN (then the sum is not below infinity): library semantics.
  if (hi == 0.0 || !(ax + ay < std::numeric_limits<double>::infinity())) return std::atan2(y, x);
  const double t = lo / hi;
  const int k = static_cast<int>(t * 8.0 + 0.5);
  const double c = 0.125 * k;
  const double u = (t - c) / (1.0 + t * c);
  const double u2 = u * u;
  const double series =
      u * (1.0 + u2 * (-1.0 / 3 + u2 * (1.0 / 5 + u2 * (-1.0 / 7 + u2 * (1.0 / 9 + u2 * (-1.0 / 11 + u2 / 13))))));
  // Quadrant fix-ups as selects, not branches: the signs of real data are unpredictable.
  double a = kAtanEighths[static_cast<std::size_t>(k)] + series;
  a = ay > ax ? std::numbers::pi / 2 - a : a;
  a = x < 0.0 ? std::numbers::pi - a : a;
  return std::copysign(a, y);
}

}  // namespace twistmocap
