#pragma once
// The inter-segment angles the paper reports (§IV, Fig. 4 and 6): the geometric angle
// between the long axes of two adjacent segments, in degrees.
//
// Long axis = the segment's z axis, which is vertical in the N-pose for every segment
// (DESIGN §4: all segment frames coincide with the root frame there). So each angle is 0°
// in the N-pose and equals the flexion the paper plots: elbow (upper arm–forearm),
// knee (thigh–shank), shoulder (trunk–upper arm: the arm's angle from the trunk's downward
// axis; it equals the ISB humerothoracic elevation). Unsigned, in [0°, 180°]: a knee
// hyperextended by 5° and one flexed by 5° both give 5°; use the ISB angles for the sign.

#include <Eigen/Geometry>

#include "twistmocap/core/kinematics/forward_kinematics.hpp"

namespace twistmocap {

struct InterSegmentAngles {
  double left_shoulder_deg = 0.0;   ///< trunk – left upper arm
  double right_shoulder_deg = 0.0;  ///< trunk – right upper arm
  double left_elbow_deg = 0.0;      ///< left upper arm – left forearm
  double right_elbow_deg = 0.0;     ///< right upper arm – right forearm
  double left_knee_deg = 0.0;       ///< left thigh – left shank
  double right_knee_deg = 0.0;      ///< right thigh – right shank
};

/// The angle [deg] between the parent's and the child's long (z) axes, given parent_R_child.
/// atan2(|z × Rz|, z · Rz): accurate near 0° and 180°. q need not be exactly unit.
double long_axis_angle_deg(const Eigen::Quaterniond& parent_R_child);

/// All six, from the joint rotations (shoulders, elbows, knees).
InterSegmentAngles inter_segment_angles(const JointRotations& parent_R_child);

/// The joints the six angles belong to, in the order of the struct's fields.
inline constexpr std::array<JointId, 6> kInterSegmentJoints = {
    JointId::LeftShoulder, JointId::RightShoulder, JointId::LeftElbow,
    JointId::RightElbow,   JointId::LeftKnee,      JointId::RightKnee};

/// Field by joint (one of kInterSegmentJoints); nullptr for other joints.
const double* inter_segment_angle(const InterSegmentAngles& a, JointId j);

}  // namespace twistmocap
