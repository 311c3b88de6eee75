#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

std::optional<SegmentId> segment_from_name(std::string_view n) {
  for (std::size_t i = 0; i < kSegmentCount; ++i)
    if (kSegmentNames[i] == n) return static_cast<SegmentId>(i);
  return std::nullopt;
}

std::optional<JointId> joint_from_name(std::string_view n) {
  for (std::size_t i = 0; i < kJointCount; ++i)
    if (kJointNames[i] == n) return static_cast<JointId>(i);
  return std::nullopt;
}

}  // namespace twistmocap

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

}  // namespace twistmocap
