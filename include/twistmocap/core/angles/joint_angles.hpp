#pragma once
// Clinical joint angles per the ISB recommendations (docs/joint-angles.md has the full table):
//   hip, ankle, waist (pelvis–thorax), neck:  Wu et al. 2002, J Biomech 35:543 (JCS)
//   knee: Grood & Suntay 1983 JCS (Wu 2002 does not cover the knee; same JCS pattern)
//   shoulder (humerothoracic, Y-X-Y), elbow (Z-X-Y), wrist (Z-X-Y): Wu et al. 2005, J Biomech 38:981
// The JCS of two segments with a floating axis is the intrinsic Cardan sequence Z-X-Y of the
// distal segment's rotation relative to the proximal one (cardan.hpp), in ISB axes (isb.hpp).
//
// Every angle is 0 in the N-pose (all segment frames aligned), in degrees, and named after its
// positive direction. Left and right share the definitions: the left side is mirrored first,
// so the same anatomical motion gives the same sign on both sides.
//
// Gimbal lock: when the middle angle is within IsbParams::gimbal_lock_margin_deg of a
// singularity (shoulder: elevation near 0° or 180°, as in the N-pose itself; Z-X-Y joints:
// middle angle near ±90°), `gimbal_lock` is set and the first and third angles, which are then
// ill-defined individually, share their well-defined sum by a fixed convention: the shoulder's
// plane of elevation := 0 (the axial rotation keeps the whole turn); for Z-X-Y joints the third
// angle := 0 (flexion keeps it).

#include <array>
#include <string_view>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

struct IsbParams {
  /// Distance [deg] of the middle angle from a singularity below which `gimbal_lock` is
  /// set and the lock convention applies (0: only at exact numerical singularity).
  double gimbal_lock_margin_deg = 1.0;
};

/// Pelvis–thorax (waist) or thorax–head (neck), Z-X-Y.
struct SpineAngles {
  double flexion_deg = 0.0;          ///< forward bending positive (−rotation about Z)
  double lateral_bending_deg = 0.0;  ///< to the right positive (about the floating X axis)
  double axial_rotation_deg = 0.0;   ///< to the left positive (about the distal Y axis)
  bool gimbal_lock = false;
};

/// Thorax–humerus, Y-X-Y (Wu 2005 HT1–HT3).
struct ShoulderAngles {
  double plane_of_elevation_deg = 0.0;  ///< 0° abduction (frontal plane), +90° forward flexion
  double elevation_deg = 0.0;           ///< ≥ 0: angle between thorax and humerus long axes
  double internal_rotation_deg = 0.0;   ///< humeral axial rotation, internal positive
  bool gimbal_lock = false;             ///< elevation near 0°/180°: plane of elevation undefined (set 0)
};

/// Humerus–forearm, Z-X-Y (Wu 2005 EL1–EL3).
struct ElbowAngles {
  double flexion_deg = 0.0;    ///< flexion positive
  double varus_deg = 0.0;      ///< carrying angle: forearm towards the midline (varus) positive
  double pronation_deg = 0.0;  ///< forearm axial rotation, pronation positive
  bool gimbal_lock = false;
};

/// Forearm–hand, Z-X-Y (Wu 2005 wrist).
struct WristAngles {
  double flexion_deg = 0.0;           ///< palmar flexion positive
  double ulnar_deviation_deg = 0.0;   ///< ulnar deviation positive, radial negative
  double pronation_deg = 0.0;         ///< axial rotation of the hand, pronation positive
  bool gimbal_lock = false;
};

/// Pelvis–femur, Z-X-Y (Wu 2002 hip JCS).
struct HipAngles {
  double flexion_deg = 0.0;            ///< flexion positive
  double adduction_deg = 0.0;          ///< adduction positive, abduction negative
  double internal_rotation_deg = 0.0;  ///< internal rotation positive
  bool gimbal_lock = false;
};

/// Femur–tibia, Z-X-Y (Grood & Suntay 1983).
struct KneeAngles {
  double flexion_deg = 0.0;            ///< flexion positive (−rotation about Z)
  double varus_deg = 0.0;              ///< adduction (varus) positive
  double internal_rotation_deg = 0.0;  ///< tibial internal rotation positive
  bool gimbal_lock = false;
};

/// Tibia–calcaneus (foot), Z-X-Y (Wu 2002 ankle JCS).
struct AnkleAngles {
  double dorsiflexion_deg = 0.0;       ///< dorsiflexion positive, plantarflexion negative
  double inversion_deg = 0.0;          ///< inversion positive, eversion negative
  double internal_rotation_deg = 0.0;  ///< internal rotation (adduction) of the foot positive
  bool gimbal_lock = false;
};

/// ISB angles of all 14 joints.
struct IsbAngles {
  SpineAngles waist, neck;
  ShoulderAngles left_shoulder, right_shoulder;
  ElbowAngles left_elbow, right_elbow;
  WristAngles left_wrist, right_wrist;
  HipAngles left_hip, right_hip;
  KneeAngles left_knee, right_knee;
  AnkleAngles left_ankle, right_ankle;
};

// Relative rotations → angles. Arguments are parent_R_child in our axes (forward_kinematics.hpp);
// they need not be exactly unit (normalised inside). `side` is the side of the joint.
SpineAngles spine_angles(const Eigen::Quaterniond& proximal_R_distal, const IsbParams& p = {});
ShoulderAngles shoulder_angles(const Eigen::Quaterniond& thorax_R_humerus, Side side, const IsbParams& p = {});
ElbowAngles elbow_angles(const Eigen::Quaterniond& humerus_R_forearm, Side side, const IsbParams& p = {});
WristAngles wrist_angles(const Eigen::Quaterniond& forearm_R_hand, Side side, const IsbParams& p = {});
HipAngles hip_angles(const Eigen::Quaterniond& pelvis_R_femur, Side side, const IsbParams& p = {});
KneeAngles knee_angles(const Eigen::Quaterniond& femur_R_tibia, Side side, const IsbParams& p = {});
AnkleAngles ankle_angles(const Eigen::Quaterniond& tibia_R_foot, Side side, const IsbParams& p = {});

/// All joints (side and kind from the joint id).
IsbAngles isb_angles(const JointRotations& parent_R_child, const IsbParams& p = {});

/// parent_R_child of every joint as a rotation matrix (our axes, orthonormal), as forward
/// kinematics builds them.
using JointRotationMatrices = std::array<Eigen::Matrix3d, kJointCount>;

/// isb_angles() and inter_segment_angles() of one frame together, from the joint rotation
/// matrices the frame already has: all atan2 of the frame in one fast_atan2_batch, and each
/// shoulder's inter-segment angle taken from its ISB elevation (the same angle between the long
/// axes, from the same numbers). Equal to the quaternion-based functions to rounding.
void frame_angles(const JointRotationMatrices& parent_R_child, const IsbParams& p, IsbAngles& isb,
                  InterSegmentAngles& inter_segment);

// Angles → parent_R_child (the exact inverse away from gimbal lock; `gimbal_lock` is ignored).
Eigen::Quaterniond isb_rotation(const SpineAngles& a);
Eigen::Quaterniond isb_rotation(const ShoulderAngles& a, Side side);
Eigen::Quaterniond isb_rotation(const ElbowAngles& a, Side side);
Eigen::Quaterniond isb_rotation(const WristAngles& a, Side side);
Eigen::Quaterniond isb_rotation(const HipAngles& a, Side side);
Eigen::Quaterniond isb_rotation(const KneeAngles& a, Side side);
Eigen::Quaterniond isb_rotation(const AnkleAngles& a, Side side);

/// The pose (all joint rotations) that has these angles: builds canonical poses.
JointRotations isb_pose(const IsbAngles& a);

/// Uniform read access for tables, CSV columns and the wire: the joint's three angles in its
/// sequence order, their names (snake_case, without `_deg`) and the lock flag.
struct IsbJointView {
  std::array<double, 3> deg{};
  std::array<std::string_view, 3> names{};
  bool gimbal_lock = false;
};
IsbJointView isb_joint(const IsbAngles& a, JointId j);

}  // namespace twistmocap
