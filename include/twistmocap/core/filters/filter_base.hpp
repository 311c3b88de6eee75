#pragma once
// The one update path every orientation filter runs. A filter is its parameters plus its
// correction step; everything around the step is here, once:
//   input check → rest detector / gyro bias → initialisation from the first sample →
//   acc rejection → magnetic disturbance rejection → the filter's step → health.
// A new filter writes `struct XParams : CommonFilterParams {…}`, `struct XCorrection { static
// Eigen::Quaterniond correct(const XParams&, const Eigen::Quaterniond&, const CorrectionInput&); }`
// and `class XFilter : public FilterBase<XParams, XCorrection>` (+ the explicit instantiation, see
// FilterBase::update). No virtual call, no allocation, no clock: time comes in as dt.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "twistmocap/core/filters/orientation_filter.hpp"

namespace twistmocap {

/// Parameters the update path reads, the same for every filter (each filter's params derive from it).
struct CommonFilterParams {
  bool use_magnetometer = true;          ///< false → 6D: acc only, heading integrates the gyro; true
  EarthFrame earth_frame = EarthFrame::Enu;  ///< frame of earth_R_sensor; ENU
  double gravity_m_s2 = 9.81;            ///< expected |acc| at rest, m/s²; 9.81
  bool reject_acc = true;                ///< skip the acc (and mag) correction when |acc| deviates from g; true
  /// Relative deviation | |acc|/g − 1 | from which on acc is rejected (at it: rejected); 10 %.
  double acc_rejection_threshold = 0.1;
  bool init_from_first_sample = true;    ///< first valid sample sets the orientation (acc, and mag if used); true
  RestBiasParams rest{};                 ///< gyro bias at rest
  MagRejectionParams mag{};              ///< magnetic disturbance rejection
};

/// Everything a filter's update changes. Copyable: state() / set_state() replay bit for bit.
struct FilterState {
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
  bool initialized = false;
  RestBiasState rest{};
  MagRejectionState mag{};
};

/// What the update path hands a filter's correction step, after its checks.
struct CorrectionInput {
  Eigen::Vector3d gyr_rad_s;      ///< bias-corrected angular rate, sensor frame, rad/s
  const Eigen::Vector3d& acc_m_s2;  ///< specific force, sensor frame (finite, non-zero)
  const Eigen::Vector3d* mag_uT;  ///< the magnetometer sample if it is used and accepted, else nullptr
  bool acc_ok;                    ///< false: acc rejected, integrate the gyro only (mag_uT is then unused)
  double dt_s;                    ///< > 0
};

/// One update of `state` with `sample`, taken dt_s after the previous one; `correct(q, input)`
/// returns the filter's new estimate from the previous one q. A bad sample (NaN/Inf, zero acc,
/// dt ≤ 0 or not finite) is skipped: state unchanged, health.input_rejected set.
template <class Correct>
FilterOutput update_orientation(const CommonFilterParams& p, FilterState& state, const MargSample& sample,
                                double dt_s, Correct&& correct) {
  FilterOutput out;
  if (!usable_sample(sample, dt_s)) {
    out.earth_R_sensor = state.earth_R_sensor;
    out.gyr_bias_rad_s = state.rest.bias_rad_s;
    out.health.initialized = state.initialized;
    out.health.input_rejected = true;
    return out;
  }
  const Eigen::Vector3d& acc = sample.acc_m_s2;
  const bool have_mag = p.use_magnetometer && sample.mag_uT && sample.mag_uT->norm() > 1e-12;
  const bool still = update_rest_bias(p.rest, state.rest, sample.gyr_rad_s, acc, dt_s);
  if (!state.initialized) {
    if (p.init_from_first_sample) state.earth_R_sensor = initial_orientation(sample, have_mag, p.earth_frame);
    state.initialized = true;
  } else {
    const Eigen::Quaterniond& q = state.earth_R_sensor;
    const Eigen::Vector3d w = sample.gyr_rad_s - state.rest.bias_rad_s;
    // One rule for every filter: the threshold itself is rejected (the complementary gain is 0 there).
    const bool acc_ok = !p.reject_acc || std::abs(acc.norm() / p.gravity_m_s2 - 1.0) < p.acc_rejection_threshold;
    bool mag_ok = false;
    if (have_mag) {
      mag_ok = accept_mag(p.mag, state.mag, *sample.mag_uT, dip_reference_up(state.mag, acc, q, w, dt_s), dt_s);
      out.health.mag_rejected = !mag_ok;
    }
    out.health.acc_rejected = !acc_ok;
    out.health.mag_used = acc_ok && mag_ok;
    const CorrectionInput in{w, acc, mag_ok ? &*sample.mag_uT : nullptr, acc_ok, dt_s};
    state.earth_R_sensor = correct(q, in);
  }
  out.earth_R_sensor = state.earth_R_sensor;
  out.gyr_bias_rad_s = state.rest.bias_rad_s;
  out.health.initialized = true;
  out.health.still = still;
  out.health.bias_converged = state.rest.total_still_s >= p.rest.converged_rest_time_s;
  return out;
}

/// A filter: its params, the shared state, the shared update path around Correction::correct.
template <class Params, class Correction>
class FilterBase {
 public:
  explicit FilterBase(const Params& params = {}) : params_(params) {}

  /// One update with a sample taken dt_s after the previous one (see update_orientation).
  FilterOutput update(const MargSample& sample, double dt_s);

  const Params& params() const { return params_; }
  const FilterState& state() const { return state_; }
  void set_state(const FilterState& s) { state_ = s; }
  void reset() { state_ = FilterState{}; }

 private:
  Params params_;
  FilterState state_;
};

// Out of line so that each filter's update path is compiled once, in that filter's .cpp (`template
// class FilterBase<XParams, XCorrection>;` there, `extern template` in its header), not in every user.
template <class Params, class Correction>
FilterOutput FilterBase<Params, Correction>::update(const MargSample& sample, double dt_s) {
  return update_orientation(params_, state_, sample, dt_s, [this](const Eigen::Quaterniond& q, const CorrectionInput& in) {
    return Correction::correct(params_, q, in);
  });
}

}  // namespace twistmocap
