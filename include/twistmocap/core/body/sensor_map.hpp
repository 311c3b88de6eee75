#pragma once
// Which sensor is strapped to which segment. Any subset of segments may lack a sensor;
// a segment carries at most one sensor.

#include <array>
#include <cstdint>
#include <optional>

#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

using SensorId = std::uint32_t;

class SensorMap {
 public:
  /// Returns false (and changes nothing) when the sensor id is already mapped or the
  /// segment already has a sensor.
  bool assign(SensorId sensor, SegmentId segment);
  std::optional<SegmentId> segment_of(SensorId sensor) const;
  std::optional<SensorId> sensor_on(SegmentId segment) const { return by_segment_[index(segment)]; }
  std::size_t size() const;

 private:
  std::array<std::optional<SensorId>, kSegmentCount> by_segment_{};
};

/// The built-in full-body map: sensor ids 1–15 in SegmentId order (config/sensors/full_body.yaml).
SensorMap default_sensor_map();

}  // namespace twistmocap
