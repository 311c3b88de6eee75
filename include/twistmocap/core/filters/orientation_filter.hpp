#pragma once
// What every orientation filter of an IMU node shares: the earth frame as a type, the raw sample,
// the health flags, and the two helpers every filter uses for robustness — rest detection with
// gyro-bias learning, and the magnetic reference (norm, dip) that magnetic disturbances are judged by.
// Conventions: earth_R_sensor maps sensor coordinates to earth coordinates (v_earth = q * v_sensor);
// the accelerometer measures specific force, so at rest acc = earth_R_sensorᵀ · (0, 0, +g).

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace twistmocap {

/// Earth frames with z up (our world is z up, DESIGN §4). Enu: x east, y north. Nwu: x north, y west.
enum class EarthFrame { Enu, Nwu };

/// Unit vector of magnetic north's horizontal direction in the given earth frame.
Eigen::Vector3d earth_north(EarthFrame frame);

/// One raw IMU sample. mag absent (std::nullopt) → a 6D update for that sample.
struct MargSample {
  Eigen::Vector3d gyr_rad_s = Eigen::Vector3d::Zero();  ///< angular rate, sensor frame, rad/s
  Eigen::Vector3d acc_m_s2 = Eigen::Vector3d::Zero();   ///< specific force, sensor frame, m/s²
  std::optional<Eigen::Vector3d> mag_uT;                ///< magnetic field, sensor frame, µT (any unit works:
                                                        ///< only direction and ratio to the learned norm matter)
};

/// Health of one update, for nodes to publish (CONVENTIONS: health as values).
struct FilterHealth {
  bool initialized = false;     ///< orientation has been set from a valid sample (or set_state)
  bool input_rejected = false;  ///< sample had NaN/Inf, zero acc or dt ≤ 0: update skipped, state unchanged
  bool still = false;           ///< rest detected (gyro bias is being learned)
  bool bias_converged = false;  ///< enough rest time accumulated for the bias estimate to have settled
  bool acc_rejected = false;    ///< |acc| deviated from g beyond the threshold: acc correction skipped
  bool mag_rejected = false;    ///< |mag| or dip deviated from the learned reference: mag correction skipped
  bool mag_used = false;        ///< this update corrected heading with the magnetometer
};

/// What every filter's update returns.
struct FilterOutput {
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();  ///< the estimate after this sample
  FilterHealth health{};
  Eigen::Vector3d gyr_bias_rad_s = Eigen::Vector3d::Zero();  ///< the gyro bias the update subtracted, rad/s
};

/// Rest detector and gyroscope bias estimator parameters (shared by every filter).
struct RestBiasParams {
  bool enabled = true;                ///< learn the gyro bias at rest; default on
  double lowpass_tau_s = 0.5;         ///< time constant of the low-pass filters the detector looks at, s; 0.5
  double gyr_threshold_rad_s = 0.035; ///< rest if |low-passed gyro| (incl. bias) stays below, rad/s; 2°/s
  double acc_threshold_m_s2 = 0.5;    ///< rest if |acc − low-passed acc| stays below, m/s²; 0.5
  double min_rest_time_s = 1.5;       ///< the conditions must hold this long before "still", s; 1.5
  double bias_tau_s = 3.0;            ///< time constant of the bias low-pass while still, s; 3
  double converged_rest_time_s = 9.0; ///< accumulated still time after which the bias counts as converged, s; 3τ
  double max_bias_rad_s = 0.1;        ///< bias estimates are clamped to this norm, rad/s; ≈ 6°/s
};

/// Evolving state of the rest detector / bias estimator. Copyable.
struct RestBiasState {
  Eigen::Vector3d gyr_lp = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_lp = Eigen::Vector3d::Zero();
  bool lp_initialized = false;
  double rest_time_s = 0.0;       ///< how long the rest conditions have held
  double total_still_s = 0.0;     ///< accumulated time spent still (bias updates)
  Eigen::Vector3d bias_rad_s = Eigen::Vector3d::Zero();
};

/// Update the rest detector with one raw gyro/acc sample; learns the bias while still.
/// Returns whether the sensor is still. Inputs must be finite (checked by the filters).
bool update_rest_bias(const RestBiasParams& p, RestBiasState& s, const Eigen::Vector3d& gyr_rad_s,
                      const Eigen::Vector3d& acc_m_s2, double dt_s);

/// Magnetic disturbance detection against a reference learned at start (shared by every filter).
struct MagRejectionParams {
  bool enabled = true;                 ///< reject disturbed magnetometer samples; default on
  double learn_time_s = 1.0;           ///< the reference (norm, dip) is the average over the first valid seconds, s
  double norm_tolerance = 0.1;         ///< disturbed if | |m| / m_ref − 1 | exceeds this (fraction); 10 %
  double dip_tolerance_rad = 0.0873;   ///< disturbed if the dip angle deviates more than this, rad; 5°
  double max_rejection_time_s = 60.0;  ///< after this long continuously disturbed, relearn the reference, s; 60
};

/// State of the magnetic reference. Copyable.
struct MagRejectionState {
  double norm_sum = 0.0, dip_sum_rad = 0.0, learn_time_s = 0.0;
  int learn_count = 0;
  bool learned = false;
  double ref_norm = 0.0;      ///< learned |m| (unit of the input)
  double ref_dip_rad = 0.0;   ///< learned dip: angle of m below the horizontal, rad
  double rejected_time_s = 0.0;
};

/// Dip angle of a sensor-frame field m given the sensor-frame up direction: asin(−m̂·up), rad.
double dip_angle(const Eigen::Vector3d& mag, const Eigen::Vector3d& up_sensor);

/// Judge one magnetometer sample (finite, non-zero); up_sensor = earth_R_sensorᵀ e_z of the current
/// estimate. Returns true if the sample may be used (always true while the reference is learned).
bool accept_mag(const MagRejectionParams& p, MagRejectionState& s, const Eigen::Vector3d& mag,
                const Eigen::Vector3d& up_sensor, double dt_s);

/// Whether a raw sample can be used at all: finite gyro, acc (non-zero) and mag (if any), dt > 0.
/// The update path (filter_base.hpp) skips the update and flags input_rejected otherwise.
bool usable_sample(const MargSample& sample, double dt_s);

/// The first orientation of a filter: from gravity and, with a magnetometer, north.
Eigen::Quaterniond initial_orientation(const MargSample& sample, bool use_mag, EarthFrame frame);

/// earth_R_sensor from one accelerometer sample (inclination; heading chosen so that the sensor's
/// x axis projects onto earth x where possible). Precondition: acc finite and non-zero.
Eigen::Quaterniond orientation_from_acc(const Eigen::Vector3d& acc);
/// earth_R_sensor from acc and mag (TRIAD with gravity exact). Precondition: finite, non-parallel.
Eigen::Quaterniond orientation_from_acc_mag(const Eigen::Vector3d& acc, const Eigen::Vector3d& mag,
                                            EarthFrame frame);

/// The sensor-frame "up" the dip is measured against: the accelerometer while the reference is being
/// learned (the estimate may still be wrong then); afterwards the estimate's earth_R_sensorᵀ e_z turned
/// by this sample's rate ω over dt (u̇ = u × ω, first order), so that it is the up of this sample
/// rather than of the previous one (the accelerometer also sees linear acceleration).
inline Eigen::Vector3d dip_reference_up(const MagRejectionState& s, const Eigen::Vector3d& acc,
                                        const Eigen::Quaterniond& earth_R_sensor, const Eigen::Vector3d& w_rad_s,
                                        double dt_s) {
  if (!s.learned) return acc.normalized();
  const Eigen::Vector3d up = earth_R_sensor.conjugate() * Eigen::Vector3d::UnitZ();
  return (up + dt_s * up.cross(w_rad_s)).normalized();
}

/// q · exp(ω dt) in quaternion form: exact integration of a constant body rate over dt (q̇ = ½ q ⊗ ω).
Eigen::Quaterniond integrate_body_rate(const Eigen::Quaterniond& q, const Eigen::Vector3d& w_rad_s, double dt_s);

}  // namespace twistmocap
