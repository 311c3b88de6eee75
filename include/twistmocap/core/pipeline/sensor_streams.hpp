#pragma once
// Recorded sensor streams as values (what files, recordings and replays hold) and reading them
// at any time: the offline pipeline and the IMU node's replay both use these.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/filters/orientation_filter.hpp"

namespace twistmocap {

/// One sensor's raw samples, time-ordered (t_ns strictly increasing).
struct RawStream {
  SensorId sensor = 0;
  std::vector<std::int64_t> t_ns;
  std::vector<MargSample> samples;  ///< same length as t_ns
};

/// One sensor's orientation samples, time-ordered (t_ns strictly increasing).
struct QuaternionStream {
  SensorId sensor = 0;
  std::vector<std::int64_t> t_ns;
  std::vector<Eigen::Quaterniond> earth_R_sensor;  ///< same length as t_ns
};

/// earth_R_sensor of a stream at time t_ns by slerp between the samples around it; `cursor` is
/// the index of the sample at or before the previous query (start at 0, times non-decreasing
/// for O(1) per call). NaN quaternion outside [t.front(), t.back()] or for an empty stream.
Eigen::Quaterniond sample_at(const QuaternionStream& s, std::int64_t t_ns, std::size_t& cursor);

/// The same stream slerped onto a uniform grid: t0 (the first stamp rounded up to a multiple of
/// the period), t0 + period, … ≤ last stamp.
QuaternionStream resample_stream(const QuaternionStream& s, double rate_hz);

}  // namespace twistmocap
