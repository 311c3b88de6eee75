#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap {

bool SensorMap::assign(SensorId sensor, SegmentId segment) {
  if (by_segment_[index(segment)] || segment_of(sensor)) return false;
  by_segment_[index(segment)] = sensor;
  return true;
}

std::optional<SegmentId> SensorMap::segment_of(SensorId sensor) const {
  for (std::size_t i = 0; i < kSegmentCount; ++i)
    if (by_segment_[i] == sensor) return static_cast<SegmentId>(i);
  return std::nullopt;
}

std::size_t SensorMap::size() const {
  std::size_t n = 0;
  for (const auto& s : by_segment_) n += s.has_value();
  return n;
}

SensorMap default_sensor_map() {
  SensorMap map;
  for (std::size_t s = 0; s < kSegmentCount; ++s) map.assign(static_cast<SensorId>(s + 1), static_cast<SegmentId>(s));
  return map;
}

}  // namespace twistmocap
