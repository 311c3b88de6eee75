#include "twistmocap/core/sim/noise_model.hpp"

#include <cmath>

#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {

namespace {
constexpr double kG = 9.80665;  // standard gravity: datasheets give accelerometer figures in g
}  // namespace

double AxisNoise::white_sigma(double rate_hz) const {
  return std::sqrt(density * density * rate_hz / 2.0 + rms * rms);
}

bool AxisNoise::is_zero() const {
  return density == 0.0 && rms == 0.0 && turn_on_sigma.isZero() && bias_instability == 0.0;
}

std::vector<std::string_view> noise_profile_names() { return {"none", "mpu9250", "mpu9250_cal"}; }

std::optional<NoiseProfile> noise_profile(std::string_view name) {
  if (name == "none") return NoiseProfile{"none", "no noise, no bias", {}, {}, {}};
  if (name == "mpu9250" || name == "mpu9250_cal") {
    // TDK InvenSense MPU-9250 Product Specification, document PS-MPU-9250A-01, revision 1.0
    // (2014-01-17): Table 1 gyroscope — rate noise spectral density 0.01 °/s/√Hz, initial ZRO
    // tolerance ±5 °/s; Table 2 accelerometer — noise power spectral density 300 µg/√Hz,
    // zero-g initial calibration tolerance ±60 mg (x, y) and ±80 mg (z).
    // Tolerances "±" are read as 3σ of a normal distribution.
    // Not in the datasheet (assumed, typical Allan-deviation floors of this class of consumer
    // MEMS parts): gyro bias instability 10 °/h, accelerometer bias instability 0.1 mg, τ = 100 s.
    // Magnetometer (AK8963 inside the MPU-9250): 0.15 µT/LSB at 16 bit (datasheet §2.3); noise is
    // not specified there, we assume 0.3 µT RMS per axis (≈ 2 LSB); hard-iron offsets are taken
    // as calibrated away (turn-on σ 0).
    NoiseProfile p;
    p.name = std::string(name);
    p.gyro.density = 0.01 * kRadPerDeg;
    p.gyro.turn_on_sigma = Eigen::Vector3d::Constant(5.0 / 3.0 * kRadPerDeg);
    p.gyro.bias_instability = 10.0 / 3600.0 * kRadPerDeg;
    p.acc.density = 300e-6 * kG;
    p.acc.turn_on_sigma = Eigen::Vector3d(60e-3 / 3.0, 60e-3 / 3.0, 80e-3 / 3.0) * kG;
    p.acc.bias_instability = 0.1e-3 * kG;
    p.mag.rms = 0.3;
    p.source =
        "TDK InvenSense MPU-9250 Product Specification PS-MPU-9250A-01 rev 1.0: gyro 0.01 deg/s/rtHz, "
        "ZRO +-5 deg/s; accel 300 ug/rtHz, zero-g +-60/+-80 mg (read as 3 sigma); bias instability "
        "10 deg/h and 0.1 mg, tau 100 s, and mag noise 0.3 uT RMS assumed (not in the datasheet)";
    if (name == "mpu9250_cal") {
      // The same part after the usual start-up calibration (gyro averaged at rest, accelerometer
      // six-position calibrated): residual turn-on biases 0.1 °/s and 5 mg (assumed).
      p.gyro.turn_on_sigma = Eigen::Vector3d::Constant(0.1 * kRadPerDeg);
      p.acc.turn_on_sigma = Eigen::Vector3d::Constant(5e-3 * kG);
      p.source += "; _cal: residual turn-on biases after start-up calibration 0.1 deg/s, 5 mg (assumed)";
    }
    return p;
  }
  return std::nullopt;
}

}  // namespace twistmocap
