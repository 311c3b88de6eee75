#pragma once
// Our Skeleton / Calibration messages as ROS 2 messages (tf, tf_static, joint_states): pure
// functions, the one place that knows how our body tree, frames and stamps look in ROS terms.
//
// Frames (REP 103 axes, as our segment frames, DESIGN §4): "<prefix><segment name>" with the
// segment names of segment.hpp, exactly the link names of io::body_model_urdf with
// UrdfOptions::prefix = <prefix>; the prefix is bus::ros2_frame_prefix(namespace), e.g.
// "twistmocap/subject1/". A TransformStamped maps child coordinates into its parent frame
// (header.frame_id = parent, child_frame_id = child).
//
// Time: builtin_interfaces/Time from our int64 nanosecond stamps. The skeleton's stamp is the
// frame's sensor time; in live use the IMU hosts stamp with CLOCK_REALTIME, i.e. ROS system
// time (RCL_SYSTEM_TIME, nanoseconds since the Unix epoch), so ROS nodes on the same
// (NTP/PTP-synchronised) network can compare it with their own now().

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/ros2_messages.hpp"

namespace twistmocap::nodes {

/// ns since the epoch → ROS time: sec = ⌊ns / 10⁹⌋, nanosec = the rest in [0, 10⁹), so negative
/// stamps too are exact (−1 ns = {−1 s, 999 999 999 ns}). Throws std::out_of_range when the
/// seconds do not fit builtin_interfaces' int32 (before 1901 or after 2038-01-19).
bus::ros2::Time ros2_time(std::int64_t stamp_ns);
/// The inverse (for tests and for stamps coming from ROS).
std::int64_t stamp_ns(const bus::ros2::Time& t);

/// "<prefix><segment name>", e.g. "twistmocap/subject1/left_shank" (the URDF link name).
std::string ros2_segment_frame(std::string_view prefix, std::size_t segment);
/// "<prefix>imu_<sensor id>".
std::string ros2_imu_frame(std::string_view prefix, std::uint32_t sensor_id);

/// What a frame's tf carries.
enum class TfScope : std::uint8_t {
  AllSegments,  ///< world → pelvis and every segment relative to its parent segment
  RootOnly,     ///< world → pelvis only (robot_state_publisher draws the rest from joint_states)
};

/// Appends the skeleton's transforms to `out` (cleared first): world_frame → "<prefix>pelvis"
/// with the pelvis's world pose, then, following the body tree (kJointParent, JointId order),
/// each segment relative to its parent segment (parent_T_child = world_T_parent⁻¹ ·
/// world_T_child), stamped with frame_stamp_ns. A segment whose pose is not valid, or whose
/// parent's is not, gets no transform in this message: ROS users then see that frame's last
/// transform age — lookups at newer stamps fail with an extrapolation error, RViz marks the link
/// "No transform" and so its subtree lacks a path to the world — rather than a pose we do not
/// have. (A valid child of such a segment still gets its transform to it: that relative pose is
/// known.) Returns the number of segments skipped so. No allocation when `out` is reused
/// frame after frame while the set of valid segments stays the same.
std::size_t skeleton_tf(const bus::Skeleton& skeleton, std::string_view prefix, std::string_view world_frame,
                        TfScope scope, bus::ros2::TFMessage& out);

/// The skeleton's joint_states into `out`: header.stamp from frame_stamp_ns, frame_id empty,
/// name = io::urdf_joint_names() (not prefixed, as in the URDF), position =
/// io::urdf_joint_positions of parent_R_child = world_R_parent⁻¹ · world_R_child [rad];
/// velocity and effort empty. Only the joints whose parent and child segments are both valid
/// are listed (a JointState may name a subset: robot_state_publisher keeps the others' last
/// positions); returns the number of URDF joints left out. Reused: no allocation, as skeleton_tf.
std::size_t skeleton_joint_state(const bus::Skeleton& skeleton, bus::ros2::JointState& out);

/// The calibration's fixed sensor frames: for each segment with status Calibrated,
/// "<prefix><segment>" → "<prefix>imu_<sensor id>", rotation segment_R_sensor (the inverse of
/// the mount rotation sensor_R_segment: it maps sensor coordinates into the segment frame, so
/// world_R_segment · segment_R_sensor is the sensor's orientation in the world), translation
/// zero — the calibration does not tell where on the segment the IMU sits, so its frame is drawn
/// at the segment origin (the proximal joint centre). Stamped with the calibration's stamp_ns.
std::vector<bus::ros2::TransformStamped> calibration_tf_static(const bus::Calibration& calibration,
                                                               std::string_view prefix);

}  // namespace twistmocap::nodes
