#pragma once
// A subject's body model (paper §II): joint centres and DoF axes in the reference pose,
// segment lengths, and the tree. Constant after loading (the Pinocchio model/data split):
// per-frame results live in separate values.
//
// Reference pose = the anatomical N-pose (standing, arms at the sides, palms forward).
// Every segment frame coincides with the root frame there (DESIGN §4): x forward, y left, z up;
// the root frame sits at the pelvis (midpoint of the hip joint centres).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "twistmocap/core/lie/se3.hpp"
#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

/// One rotational degree of freedom of a joint, as the per-DoF rotation chain uses it.
struct Dof {
  std::string name;      ///< e.g. "flexion", "abduction", "internal_rotation"
  Eigen::Vector3d axis;  ///< unit axis in the reference pose (root frame)
};

struct JointModel {
  SegmentId parent = SegmentId::Pelvis;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< r_j: centre in the root frame, reference pose [m]
  /// DoF of paper §II in chain order (shoulder 3, elbow 2, wrist 2, waist 3, neck 3, hip 3,
  /// knee 1, ankle 1). The twist kinematics itself treats each joint as one 3-DoF twist.
  std::vector<Dof> dofs;
};

struct SegmentModel {
  double length_m = 0.0;  ///< proximal joint → distal end (the next joint, or the tip)
  /// Distal end (segment tip: head vertex, finger tip, toe; or the child joint) relative to
  /// the proximal joint centre, in the reference pose [m]. For the pelvis: relative to the root.
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
};

struct BodyModel {
  std::string subject;  ///< free text, e.g. a pseudonymous id
  double height_m = 0.0;
  std::array<JointModel, kJointCount> joints;
  std::array<SegmentModel, kSegmentCount> segments;
  /// Joints ordered so that each joint's parent segment is moved before the joint
  /// (validated on construction); forward kinematics is one pass in this order.
  std::array<JointId, kJointCount> order;

  const JointModel& joint(JointId j) const { return joints[index(j)]; }
  const SegmentModel& segment(SegmentId s) const { return segments[index(s)]; }
  /// ξ_j = [−ω × r_j; ω] for unit axis ω through the joint centre (paper eq. 2).
  Twist twist(JointId j, const Eigen::Vector3d& unit_axis) const {
    return joint_twist(unit_axis, joint(j).centre);
  }
};

}  // namespace twistmocap
