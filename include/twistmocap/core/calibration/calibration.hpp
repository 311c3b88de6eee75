#pragma once
// The result of sensor-to-segment calibration (paper eq. 4, DESIGN §5), as a plain value:
//   world_R_segment(t) = world_R_earth · earth_R_sensor(t) · sensor_R_segment
// earth_R_sensor is what the IMU reports; sensor_R_segment is its mount rotation;
// world_R_earth is a rotation about the vertical that turns the IMU's earth frame into the
// world frame whose x axis is the subject's facing at calibration.
// The estimator that produces it lives in calibrator.hpp.

#include <array>
#include <optional>

#include <Eigen/Geometry>

#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap {

struct SensorCalibration {
  SensorId sensor = 0;
  Eigen::Quaterniond sensor_R_segment = Eigen::Quaterniond::Identity();  ///< mount rotation
  Eigen::Quaterniond world_R_earth = Eigen::Quaterniond::Identity();     ///< heading (about z)
};

/// Per segment: the calibration of the sensor on it, if it has one and was calibrated.
struct Calibration {
  std::array<std::optional<SensorCalibration>, kSegmentCount> segments{};

  /// world_R_segment for a reported earth_R_sensor of the segment's sensor.
  static Eigen::Quaterniond segment_orientation(const SensorCalibration& c,
                                                const Eigen::Quaterniond& earth_R_sensor) {
    return c.world_R_earth * earth_R_sensor * c.sensor_R_segment;
  }
};

}  // namespace twistmocap
