#pragma once
// Our skeleton in the generalized coordinates of OpenSim's full-body model of Rajagopal et al.
// 2015 ("Full-body musculoskeletal model for muscle-driven simulation of human gait", IEEE TBME
// 63:2068; Rajagopal2015.osim, the model OpenSense's examples use). Chosen over gait2392 because
// it has arms (arm_*, elbow_flex, pro_sup, wrist_*) and a knee whose angle is positive in flexion,
// like ours. The table with every coordinate's mapping and sign: docs/file-formats.md, "Exports".
//
// Axes: OpenSim's ground and body frames are X anterior, Y up, Z right — ISB's axes (isb.hpp) —
// and every body frame coincides with ground when all coordinates are 0: the anatomical standing
// pose, palms forward, which is our N-pose. A model coordinate is the angle of the model's own
// rotation sequence (Rajagopal's CustomJoints: intrinsic Z, X, Y; the left side's X and Y axes
// negated, i.e. sagittally mirrored) of our joint rotation parent_R_child expressed in those axes.

#include <array>
#include <cstddef>
#include <string_view>

#include <Eigen/Core>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap::io {

/// OpenSim ground axes from our world axes: v_opensim = opensim_R_world · v_world, a rotation of
/// −90° about x (x forward → X, z up → Y, y left → −Z). The same change applies to segment axes.
Eigen::Matrix3d opensim_R_world();

enum class CoordinateUnit : unsigned char { Degrees, Metres };

struct RajagopalCoordinate {
  std::string_view name;  ///< as in Rajagopal2015.osim
  CoordinateUnit unit;
  JointId joint;          ///< whose angle validity applies (pelvis_*: unused, the pelvis segment's)
  bool pelvis;            ///< pelvis_tilt … pelvis_tz: from the pelvis pose in the world
};

/// The coordinates we supply, in the model's order. Left out: mtp_angle_r/l (we have no toes).
/// The neck (Rajagopal has none), the elbow's carrying angle, the wrist's axial rotation and the
/// knee's secondary rotations (coupled to knee_angle in the model) have no coordinate.
inline constexpr std::size_t kRajagopalCoordinateCount = 35;
const std::array<RajagopalCoordinate, kRajagopalCoordinateCount>& rajagopal_coordinates();

struct RajagopalParams {
  /// The model's pelvis origin relative to our root (mid-hip), in the pelvis's OpenSim axes [m].
  /// Default from Rajagopal2015.osim (unscaled): the hip joints sit at (−0.0563, −0.0785, ±0.0773)
  /// in the pelvis frame, so the origin is 5.6 cm in front of and 7.9 cm above mid-hip.
  Eigen::Vector3d mid_hip_to_pelvis_origin_m{0.0563, 0.0785, 0.0};
};

/// One frame in model coordinates: degrees for rotations, metres for pelvis_tx/ty/tz (OpenSim
/// ground axes), and the validity of each (pelvis rotations: the pelvis orientation's; pelvis
/// translations: its position's; the others: the joint's angle validity).
struct RajagopalPose {
  std::array<double, kRajagopalCoordinateCount> value{};
  std::array<Validity, kRajagopalCoordinateCount> validity{};
};
RajagopalPose rajagopal_pose(const SkeletonFrame& frame, const RajagopalParams& params = {});

}  // namespace twistmocap::io
