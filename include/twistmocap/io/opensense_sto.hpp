#pragma once
// OpenSense orientation table (.sto) of our calibrated segment orientations, the input of
// OpenSense's IMU placer and IMU inverse kinematics (docs/file-formats.md, "Exports"):
//
//   DataRate=40.000000
//   DataType=Quaternion
//   version=3
//   OpenSimVersion=4.1
//   endheader
//   time<TAB>pelvis_imu<TAB>torso_imu<TAB>…
//   0.025<TAB>w,x,y,z<TAB>…
//
// Each <body>_imu is a virtual IMU aligned with the OpenSim body frame of Rajagopal 2015
// (X anterior, Y up, Z right), so its orientation in OpenSim ground is
//   ground_R_imu = G · world_R_segment · Gᵀ,  G = opensim_R_world() (−90° about x),
// already in OpenSim's Y-up ground: in OpenSense set sensor_to_opensim_rotations = 0 0 0 and
// use base_imu_label = pelvis_imu with base_heading_axis = x.

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap::io {

/// The Rajagopal 2015 body a segment drives: pelvis, torso, humerus_r, radius_r, hand_r, femur_r,
/// tibia_r, calcn_r (and _l); none for the head (part of the model's torso).
std::optional<std::string_view> rajagopal_body(SegmentId s);

/// One row per frame; one column per segment with a body that is Measured in at least one frame;
/// "nan,nan,nan,nan" in frames where it is not. DataRate = 1 / median frame spacing.
std::string format_opensense_sto(std::span<const SkeletonFrame> frames);

}  // namespace twistmocap::io
