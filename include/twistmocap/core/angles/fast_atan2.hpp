#pragma once
// atan2 for the per-frame angle code: a frame needs 46 of them (three per joint for the ISB
// angles, four more for the elbow and knee inter-segment angles), and with the C library's
// correctly rounded atan2 they dominated the frame's cost.
//
// Accuracy bound (tested in tests/unit/angles/test_fast_atan2.cpp against std::atan2 over
// 10⁶ random arguments spanning 60 decades): |fast_atan2(y, x) − atan2(y, x)| < 5e-16 rad
// absolute (about one ulp of π), and relative error < 4e-16 for |result| < 1 (tiny angles
// keep their relative precision). Same bound for the batched form, which runs the same kernel.
//
// Method: with lo = min(|x|, |y|), hi = max, θ = atan(lo/hi) ∈ [0, π/4] is reduced to
// the nearest of the three angles 0, π/8, π/4 by  θ = atan c + atan u,  u = (lo − c·hi)/(hi + c·lo),
// c ∈ {0, tan π/8, 1}, so |u| ≤ tan(π/16) < 0.2 — one division, no table. atan u = u + u³ P(u²)
// with P the degree-6 Chebyshev fit of (atan √z/√z − 1)/z on z ∈ [0, 0.04] (mpmath, 50 digits;
// fit error 1.1e-15 in P, 8.5e-18 in atan u). The quadrant follows from the signs and which of
// |x|, |y| is larger. Every step is a select, not a branch, so a loop over many arguments
// vectorises (fast_atan2_batch) and the unpredictable signs of real data cost no mispredictions.

#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>

namespace twistmocap {

namespace fast_atan2_detail {

inline constexpr double kTanPi8 = 0.41421356237309503;   ///< tan(π/8), rounded: the middle reduction point c
inline constexpr double kAtanTanPi8 = 0.39269908169872414;  ///< atan(kTanPi8) of that double, correctly rounded
inline constexpr double kTanPi16 = 0.198912367379658;     ///< switch 0 → c (any value near tan(π/16) will do)
inline constexpr double kTan3Pi16 = 0.6681786379192989;   ///< switch c → 1 (near tan(3π/16))
/// From |x| + |y| ≥ this on, hi + c·lo could overflow: such arguments go to std::atan2.
inline constexpr double kLargeArgument = 0x1p1020;

/// P(z), z = u², |u| ≤ 0.2: atan u = u + u·z·P(z).
inline double atan_poly(double z) {
  return -0.3333333333333323 +
         z * (0.1999999999974516 +
              z * (-0.14285714183588433 +
                   z * (0.11111095735136392 +
                        z * (-0.09089803585618467 + z * (0.07651288365096777 + z * -0.05902161747132724)))));
}

/// atan2 for arguments with 0 < |x| + |y| < kLargeArgument (otherwise the result is meaningless).
inline double atan2_finite(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double hi = swap ? ay : ax, lo = swap ? ax : ay;
  const bool to_one = lo > kTan3Pi16 * hi, to_mid = lo > kTanPi16 * hi;
  const double c = to_one ? 1.0 : to_mid ? kTanPi8 : 0.0;
  const double base = to_one ? std::numbers::pi / 4 : to_mid ? kAtanTanPi8 : 0.0;
  const double u = (lo - c * hi) / (hi + c * lo);  // exactly lo/hi when c = 0
  const double z = u * u;
  const double a = base + (u + u * z * atan_poly(z));
  // a → π/2 − a when swapped, then → π − that when x < 0; written as ±a + constant so that
  // only constants are selected (a conditional subtraction would not be if-converted under
  // the default -ftrapping-math, and the loop would not vectorise). ±a + 0 is exactly a.
  const double b = (swap ? -a : a) + (swap ? std::numbers::pi / 2 : 0.0);
  const double r = (x < 0.0 ? -b : b) + (x < 0.0 ? std::numbers::pi : 0.0);
  return std::copysign(r, y);
}

/// Both zero, either infinite or huge, or NaN: atan2_finite does not apply.
inline bool special(double y, double x) {
  const double s = std::abs(x) + std::abs(y);
  return !(s > 0.0 && s < kLargeArgument);  // also true for NaN
}

}  // namespace fast_atan2_detail

/// atan2(y, x) in [−π, π], within the bound above of std::atan2. Zeros, infinities, NaN and
/// arguments beyond 2¹⁰²⁰ give std::atan2's result.
inline double fast_atan2(double y, double x) {
  if (fast_atan2_detail::special(y, x)) return std::atan2(y, x);
  return fast_atan2_detail::atan2_finite(y, x);
}

/// out[i] = fast_atan2(y[i], x[i]) for every i (same kernel, same results). For many
/// independent arguments at once: the loop has no branches and vectorises. Sizes must match.
void fast_atan2_batch(std::span<const double> y, std::span<const double> x, std::span<double> out);

}  // namespace twistmocap
