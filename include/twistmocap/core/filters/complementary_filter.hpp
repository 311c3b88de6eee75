#pragma once
// Adaptive-gain complementary filter after the paper's reference [10]: Y. Tian, H. Wei, J. Tan,
// "An adaptive-gain complementary filter for real-time human motion tracking with MARG sensors in
// free-living environments", IEEE TNSRE 21(2):254–264, 2013. Structure:
//   1. q_ω = q̂ ⊗ exp((ω − b̂)Δt)                       gyro integration (prediction)
//   2. q_∇ = Gauss–Newton fit of acc (and mag) from q_ω  the "measurement" quaternion
//   3. q̂ = normalise((1 − k) q_ω + k q_∇)               complementary fusion
// with a gain k that adapts to the measured dynamics: it falls when |acc| departs from g and when
// the rotation rate is high (the accelerometer then sees more than gravity). docs/filters.md says
// exactly which parts are the paper's and which are our reading of it.

#include "twistmocap/core/filters/filter_base.hpp"

namespace twistmocap {

/// acc_rejection_threshold (CommonFilterParams) is where the acc weight reaches 0.
struct ComplementaryParams : CommonFilterParams {
  double gain_rate_per_s = 2.0;        ///< convergence rate of the fusion at rest, 1/s: k₀ = 1 − exp(−rate·Δt); 2.0
  double acc_soft_threshold = 0.02;    ///< | |acc|/g − 1 | up to which the acc weight stays 1, falling linearly to
                                       ///< 0 at acc_rejection_threshold (fraction); 2 %
  double gyr_reference_rad_s = 3.0;    ///< rate weight 1 / (1 + (|ω|/ω_ref)²), rad/s; 3 rad/s
  double mag_weight = 1.0;             ///< weight of the magnetometer residuals in the Gauss–Newton fit; 1
  int gauss_newton_iterations = 2;     ///< Gauss–Newton iterations per sample, from q_ω; 2
  double gauss_newton_damping = 1e-6;  ///< Levenberg damping λ in (JᵀJ + λI): keeps yaw fixed in 6D; 1e-6
};

/// Tian's step: gyro prediction q_ω, Gauss–Newton measurement quaternion q_∇, blend with the gain k.
struct ComplementaryCorrection {
  static Eigen::Quaterniond correct(const ComplementaryParams& p, const Eigen::Quaterniond& q,
                                    const CorrectionInput& in);
};

extern template class FilterBase<ComplementaryParams, ComplementaryCorrection>;
class ComplementaryFilter : public FilterBase<ComplementaryParams, ComplementaryCorrection> {
 public:
  using FilterBase::FilterBase;
};
using ComplementaryState = FilterState;

/// The adaptive gain k = (1 − exp(−rate·Δt)) · w_acc · w_gyr, see ComplementaryParams (w_acc = 1 when
/// reject_acc is false).
double complementary_gain(const ComplementaryParams& p, double acc_norm_m_s2, double gyr_norm_rad_s, double dt_s);

/// Gauss–Newton estimate of earth_R_sensor from acc (and mag, if given) started from q0: minimises
/// |e_z − R â|² + w_m² |b − R m̂|² over R = q0·exp(δ), b = the measured field's horizontal magnitude
/// along north plus its vertical part (Madgwick's reference, eq. 45–46). `iterations` steps.
Eigen::Quaterniond gauss_newton_acc_mag(const Eigen::Quaterniond& q0, const Eigen::Vector3d& acc,
                                        const Eigen::Vector3d* mag, EarthFrame frame, double mag_weight,
                                        int iterations, double damping);

}  // namespace twistmocap
