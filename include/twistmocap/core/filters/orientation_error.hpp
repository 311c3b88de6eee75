#pragma once
// Orientation error metrics as the BROAD benchmark defines them (Laidig et al., Data 2021, 6, 72):
// the error quaternion in the earth frame, q_err = q_est ⊗ q_ref⁻¹, split into a rotation about the
// vertical (heading) and one about a horizontal axis (inclination). Because q_err = q_head ⊗ q_incl
// with q_head = (cos ψ/2, 0, 0, sin ψ/2) and q_incl = (c, a, b, 0) gives w = cos(ψ/2)·c and
// z = sin(ψ/2)·c, the heading error is 2·atan(|z/w|) and the inclination error 2·acos(√(w² + z²)).

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace twistmocap {

/// Error angles of one estimate against one reference, rad.
struct OrientationError {
  double total_rad = 0.0;        ///< angle of q_err, in [0, π]
  double heading_rad = 0.0;      ///< angle of the vertical-axis part, in [0, π]
  double inclination_rad = 0.0;  ///< angle of the horizontal-axis part, in [0, π]
};

/// Errors of earth_R_sensor estimate against reference (both in the same z-up earth frame). Inputs are
/// normalised; q and −q give the same result.
OrientationError orientation_error(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& reference);

/// RMS of the three errors, degrees, over the samples that count.
struct OrientationRmse {
  double total_deg = 0.0;
  double heading_deg = 0.0;
  double inclination_deg = 0.0;
  std::size_t samples = 0;  ///< how many samples entered the RMS
};

/// RMSE over samples i with use[i] true (use may be empty → all) and both quaternions finite and
/// non-zero (BROAD marks optical dropouts with NaN). Sizes must agree (else std::invalid_argument).
OrientationRmse orientation_rmse(const std::vector<Eigen::Quaterniond>& estimate,
                                 const std::vector<Eigen::Quaterniond>& reference, const std::vector<bool>& use);

}  // namespace twistmocap
