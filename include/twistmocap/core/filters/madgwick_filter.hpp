#pragma once
// Madgwick's gradient-descent orientation filter (S. Madgwick, "An efficient orientation filter for
// inertial and inertial/magnetic sensor arrays", report 2010; Madgwick, Harrison, Vaidyanathan,
// ICORR 2011): gyro integration q̇ = ½ q ⊗ ω, minus β times the normalised gradient of the
// accelerometer (and magnetometer) objective function. The project's baseline filter.
// Added around it, shared with the complementary filter: gyro bias learned at rest, acceleration and
// magnetic disturbance rejection, and a 6D mode (no magnetometer, heading free).

#include "twistmocap/core/filters/orientation_filter.hpp"

namespace twistmocap {

struct MadgwickParams {
  double beta = 0.1;                   ///< gradient step gain β, rad/s (Madgwick: √(3/4)·gyro error); 0.1
  bool use_magnetometer = true;        ///< false → 6D (IMU) filter: heading integrates the gyro only; true
  EarthFrame earth_frame = EarthFrame::Enu;  ///< frame of earth_R_sensor; ENU
  double gravity_m_s2 = 9.81;          ///< expected |acc| at rest, m/s²; 9.81
  bool reject_acc = true;              ///< skip the correction step when |acc| deviates from g; true
  double acc_rejection_threshold = 0.1;  ///< relative deviation | |acc|/g − 1 | beyond which acc is rejected; 10 %
  bool init_from_first_sample = true;  ///< first valid sample sets the orientation (acc, and mag if used); true
  /// Length of the magnetic reference b in the objective (unit-free, the measured field is normalised):
  /// 1 as in the report (|b| = 1); 0.5 reproduces x-io's C code of 2011–2012 (used by BROAD's example
  /// code), whose variable `_2bx` holds b_x, halving the magnetometer's weight against gravity. Default 1.
  double mag_reference_scale = 1.0;
  RestBiasParams rest{};               ///< gyro bias at rest
  MagRejectionParams mag{};            ///< magnetic disturbance rejection
};

struct MadgwickState {
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
  bool initialized = false;
  RestBiasState rest{};
  MagRejectionState mag{};
};

struct MadgwickOutput {
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyr_bias_rad_s = Eigen::Vector3d::Zero();
  FilterHealth health{};
};

class MadgwickFilter {
 public:
  explicit MadgwickFilter(const MadgwickParams& params = {});

  /// One update with a sample taken dt_s after the previous one. A bad sample (NaN/Inf, zero acc,
  /// dt ≤ 0 or not finite) is skipped: state unchanged, health.input_rejected set.
  MadgwickOutput update(const MargSample& sample, double dt_s);

  const MadgwickParams& params() const { return params_; }
  const MadgwickState& state() const { return state_; }
  void set_state(const MadgwickState& s) { state_ = s; }
  void reset() { state_ = MadgwickState{}; }

 private:
  MadgwickParams params_;
  MadgwickState state_;
};

/// Madgwick's objective-function Jacobian: J(q) = ∂f/∂q with f(q) = Rᵀ(q)·d − s written in the report's
/// polynomial form (eq. 25: 2d_x(½ − q_y² − q_z²) + …), q = (w, x, y, z). Exposed for a numerical test.
Eigen::Matrix<double, 3, 4> madgwick_jacobian(const Eigen::Quaterniond& q, const Eigen::Vector3d& d);
/// f(q) + s = Rᵀ(q)·d in the same polynomial form (equals Rᵀd for unit q).
Eigen::Vector3d madgwick_rotate_to_sensor(const Eigen::Quaterniond& q, const Eigen::Vector3d& d);

}  // namespace twistmocap
