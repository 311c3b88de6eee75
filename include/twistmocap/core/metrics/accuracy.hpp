#pragma once
// Agreement between an estimated and a true angle curve, in the form of the paper's Table I:
// mean absolute difference, RMSE and Pearson correlation.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace twistmocap {

struct AngleAccuracy {
  std::size_t samples = 0;        ///< pairs used (both values finite)
  double mean_abs_diff_deg = 0;   ///< mean |estimate − truth|
  double rmse_deg = 0;            ///< sqrt(mean (estimate − truth)²)
  double max_abs_diff_deg = 0;
  double correlation = 0;         ///< Pearson r; NaN when either curve is constant
  double truth_range_deg = 0;     ///< max − min of the truth (how much the angle moved)
};

/// Compares two equally sampled curves; pairs where either value is not finite are skipped.
/// Precondition: equal lengths (shorter length used otherwise).
AngleAccuracy compare_angles(std::span<const double> truth_deg, std::span<const double> estimate_deg);

/// Linear interpolation of (t, y) samples onto the times `at`; times outside [t.front(), t.back()]
/// or next to a non-finite value give NaN. Precondition: t strictly increasing.
std::vector<double> resample(std::span<const std::int64_t> t_ns, std::span<const double> y,
                             std::span<const std::int64_t> at_ns);

}  // namespace twistmocap
