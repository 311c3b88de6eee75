#pragma once
// Madgwick's gradient-descent orientation filter (S. Madgwick, "An efficient orientation filter for
// inertial and inertial/magnetic sensor arrays", report 2010; Madgwick, Harrison, Vaidyanathan,
// ICORR 2011): gyro integration q̇ = ½ q ⊗ ω, minus β times the normalised gradient of the
// accelerometer (and magnetometer) objective function. The project's baseline filter.
// The rest (bias at rest, acc and magnetic disturbance rejection, 6D) is the shared update path,
// filter_base.hpp.

#include "twistmocap/core/filters/filter_base.hpp"

namespace twistmocap {

struct MadgwickParams : CommonFilterParams {
  double beta = 0.1;  ///< gradient step gain β, rad/s (Madgwick: √(3/4)·gyro error); 0.1
  /// Length of the magnetic reference b in the objective (unit-free, the measured field is normalised):
  /// 1 as in the report (|b| = 1); 0.5 reproduces x-io's C code of 2011–2012 (used by BROAD's example
  /// code), whose variable `_2bx` holds b_x, halving the magnetometer's weight against gravity. Default 1.
  double mag_reference_scale = 1.0;
};

/// Madgwick's step: one Euler step of q̇ = ½ q ⊗ (0, ω) − β ∇f/|∇f| (the gradient only with acc_ok).
struct MadgwickCorrection {
  static Eigen::Quaterniond correct(const MadgwickParams& p, const Eigen::Quaterniond& q, const CorrectionInput& in);
};

extern template class FilterBase<MadgwickParams, MadgwickCorrection>;
class MadgwickFilter : public FilterBase<MadgwickParams, MadgwickCorrection> {
 public:
  using FilterBase::FilterBase;
};
using MadgwickState = FilterState;

/// Madgwick's objective-function Jacobian: J(q) = ∂f/∂q with f(q) = Rᵀ(q)·d − s written in the report's
/// polynomial form (eq. 25: 2d_x(½ − q_y² − q_z²) + …), q = (w, x, y, z). Exposed for a numerical test.
Eigen::Matrix<double, 3, 4> madgwick_jacobian(const Eigen::Quaterniond& q, const Eigen::Vector3d& d);
/// f(q) + s = Rᵀ(q)·d in the same polynomial form (equals Rᵀd for unit q).
Eigen::Vector3d madgwick_rotate_to_sensor(const Eigen::Quaterniond& q, const Eigen::Vector3d& d);

}  // namespace twistmocap
