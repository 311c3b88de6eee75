// BROAD's error metrics (Laidig et al. 2021), reimplemented from their definitions.
#include "twistmocap/core/filters/orientation_error.hpp"

#include <cmath>
#include <stdexcept>

#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {

OrientationError orientation_error(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& reference) {
  // Error in the earth frame: est = q_err ⊗ ref.
  const Eigen::Quaterniond e = estimate.normalized() * reference.normalized().conjugate();
  const double w = std::abs(e.w()), x = e.x(), y = e.y(), z = std::abs(e.z());
  OrientationError out;
  // atan2 forms of 2·acos(|w|), 2·atan(|z/w|), 2·acos(√(w²+z²)): equal for unit q, accurate near 0.
  out.total_rad = 2.0 * std::atan2(std::sqrt(x * x + y * y + z * z), w);
  out.heading_rad = 2.0 * std::atan2(z, w);
  out.inclination_rad = 2.0 * std::atan2(std::sqrt(x * x + y * y), std::sqrt(w * w + z * z));
  return out;
}

OrientationRmse orientation_rmse(const std::vector<Eigen::Quaterniond>& estimate,
                                 const std::vector<Eigen::Quaterniond>& reference, const std::vector<bool>& use) {
  if (estimate.size() != reference.size() || (!use.empty() && use.size() != estimate.size())) {
    throw std::invalid_argument("orientation_rmse: estimate, reference and mask sizes differ");
  }
  double st = 0.0, sh = 0.0, si = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    if (!use.empty() && !use[i]) continue;
    const auto& a = estimate[i].coeffs();
    const auto& b = reference[i].coeffs();
    if (!a.allFinite() || !b.allFinite() || a.norm() < 1e-12 || b.norm() < 1e-12) continue;
    const OrientationError e = orientation_error(estimate[i], reference[i]);
    st += e.total_rad * e.total_rad;
    sh += e.heading_rad * e.heading_rad;
    si += e.inclination_rad * e.inclination_rad;
    ++n;
  }
  OrientationRmse out;
  out.samples = n;
  if (n == 0) {
    out.total_deg = out.heading_deg = out.inclination_deg = std::nan("");
    return out;
  }
  out.total_deg = std::sqrt(st / n) * kDegPerRad;
  out.heading_deg = std::sqrt(sh / n) * kDegPerRad;
  out.inclination_deg = std::sqrt(si / n) * kDegPerRad;
  return out;
}

}  // namespace twistmocap
