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
