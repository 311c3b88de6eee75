// Skeleton / Calibration → tf, joint_states, tf_static: the body tree walked in JointId order
// (every parent before its children), relative poses from the world poses on the wire.

#include "twistmocap/nodes/ros2_messages.hpp"

#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/io/urdf.hpp"

namespace twistmocap::nodes {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

void set_frame(std::string& out, std::string_view prefix, std::string_view name) {
  out.assign(prefix);
  out.append(name);
}

/// parent_T_child from the two world poses on the wire (rotation renormalised: tf2 rejects
/// quaternions off unit norm, and rounding must not accumulate there).
bus::ros2::Transform relative(const bus::SegmentPose& parent, const bus::SegmentPose& child) {
  const Eigen::Quaterniond world_R_parent = bus::to_eigen(parent.world_R_segment).normalized();
  const Eigen::Quaterniond world_R_child = bus::to_eigen(child.world_R_segment).normalized();
  const Eigen::Vector3d p =
      world_R_parent.conjugate() * (bus::to_eigen(child.world_p_segment) - bus::to_eigen(parent.world_p_segment));
  return {bus::to_wire(p), bus::to_wire((world_R_parent.conjugate() * world_R_child).normalized())};
}

}  // namespace

bus::ros2::Time ros2_time(std::int64_t stamp_ns) {
  std::int64_t sec = stamp_ns / kNsPerS;
  std::int64_t rest = stamp_ns % kNsPerS;
  if (rest < 0) {  // C++ division truncates toward zero: floor it
    rest += kNsPerS;
    --sec;
  }
  if (sec < std::numeric_limits<std::int32_t>::min() || sec > std::numeric_limits<std::int32_t>::max())
    throw std::out_of_range("stamp " + std::to_string(stamp_ns) +
                            " ns is outside builtin_interfaces/Time (int32 seconds)");
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rest)};
}

std::int64_t stamp_ns(const bus::ros2::Time& t) {
  return static_cast<std::int64_t>(t.sec) * kNsPerS + static_cast<std::int64_t>(t.nanosec);
}

std::string ros2_segment_frame(std::string_view prefix, std::size_t segment) {
  std::string s;
  set_frame(s, prefix, kSegmentNames.at(segment));
  return s;
}

std::string ros2_imu_frame(std::string_view prefix, std::uint32_t sensor_id) {
  return std::string(prefix) + "imu_" + std::to_string(sensor_id);
}

std::size_t skeleton_tf(const bus::Skeleton& skeleton, std::string_view prefix, std::string_view world_frame,
                        TfScope scope, bus::ros2::TFMessage& out) {
  const bus::ros2::Time stamp = ros2_time(skeleton.frame_stamp_ns);
  const auto& seg = skeleton.segments;
  std::size_t used = 0, skipped = 0;
  auto next = [&]() -> bus::ros2::TransformStamped& {
    if (out.transforms.size() <= used) out.transforms.resize(used + 1);
    bus::ros2::TransformStamped& t = out.transforms[used++];
    t.header.stamp = stamp;
    return t;
  };
  const bus::SegmentPose& pelvis = seg[index(SegmentId::Pelvis)];
  if (pelvis.valid) {
    bus::ros2::TransformStamped& t = next();
    t.header.frame_id.assign(world_frame);
    set_frame(t.child_frame_id, prefix, name(SegmentId::Pelvis));
    t.transform = {pelvis.world_p_segment, bus::to_wire(bus::to_eigen(pelvis.world_R_segment).normalized())};
  } else {
    ++skipped;
  }
  if (scope == TfScope::AllSegments) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const SegmentId p = parent(static_cast<JointId>(j)), c = child(static_cast<JointId>(j));
      if (!seg[index(p)].valid || !seg[index(c)].valid) {
        ++skipped;
        continue;
      }
      bus::ros2::TransformStamped& t = next();
      set_frame(t.header.frame_id, prefix, name(p));
      set_frame(t.child_frame_id, prefix, name(c));
      t.transform = relative(seg[index(p)], seg[index(c)]);
    }
  }
  out.transforms.resize(used);  // shrinking keeps the capacity (and the strings of the kept ones)
  return skipped;
}

std::size_t skeleton_joint_state(const bus::Skeleton& skeleton, bus::ros2::JointState& out) {
  const auto& seg = skeleton.segments;
  JointRotations parent_R_child;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const SegmentId p = parent(static_cast<JointId>(j)), c = child(static_cast<JointId>(j));
    parent_R_child[j] = (bus::to_eigen(seg[index(p)].world_R_segment).normalized().conjugate() *
                         bus::to_eigen(seg[index(c)].world_R_segment).normalized())
                            .normalized();
  }
  const auto q = io::urdf_joint_positions(parent_R_child);
  const auto& names = io::urdf_joint_names();
  out.header.stamp = ros2_time(skeleton.frame_stamp_ns);
  out.header.frame_id.clear();
  out.velocity.clear();
  out.effort.clear();
  out.position.clear();
  std::size_t used = 0, skipped = 0;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const SegmentId p = parent(static_cast<JointId>(j)), c = child(static_cast<JointId>(j));
    const bool known = seg[index(p)].valid && seg[index(c)].valid;
    for (std::size_t k = 3 * j; k < 3 * j + 3; ++k) {
      if (!known) {
        ++skipped;
        continue;
      }
      if (out.name.size() <= used) out.name.emplace_back();
      out.name[used++] = names[k];
      out.position.push_back(q[k]);
    }
  }
  out.name.resize(used);
  return skipped;
}

std::vector<bus::ros2::TransformStamped> calibration_tf_static(const bus::Calibration& calibration,
                                                               std::string_view prefix) {
  std::vector<bus::ros2::TransformStamped> out;
  const bus::ros2::Time stamp = ros2_time(calibration.stamp_ns);
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const bus::SegmentCalibration& c = calibration.segments[s];
    if (c.status != bus::SegmentCalibrationStatus::Calibrated) continue;
    bus::ros2::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = ros2_segment_frame(prefix, s);
    t.child_frame_id = ros2_imu_frame(prefix, c.sensor_id);
    // v_sensor = sensor_R_segment · v_segment, and the transform maps child (sensor)
    // coordinates into the parent (segment) frame: its rotation is the inverse.
    t.transform.rotation = bus::to_wire(bus::to_eigen(c.sensor_R_segment).normalized().conjugate());
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace twistmocap::nodes
