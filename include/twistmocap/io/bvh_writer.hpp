#pragma once
// BVH export of the skeleton motion, for Blender and MotionBuilder (docs/file-formats.md,
// "Exports"); the reader is bvh.hpp, and reading an export back with it gives the joint rotations
// that were written (tested to 1e-6°).
//
// Hierarchy = our body model: one BVH joint per segment, named after it (pelvis, torso, head,
// left_upper_arm, …), OFFSET = the proximal joint centre relative to the parent segment's origin
// in the N-pose, End Sites at the head, hand and foot tips. Rest pose (all channels 0) = N-pose.
// Channels: the root `Xposition Yposition Zposition Zrotation Yrotation Xrotation`, every other
// joint `Zrotation Yrotation Xrotation` (R = Rz · Ry · Rx about the parent's axes, degrees: the
// CMU order; its singularity is ±90° about the vertical axis, rare for human joints).
// Axes (Y up, as both importers expect): X left, Y up, Z forward — bvh_R_world().

#include <span>
#include <string>

#include <Eigen/Core>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/io/bvh.hpp"

namespace twistmocap::io {

struct BvhExportParams {
  /// File length units per metre: 1 = metres (Blender's default), 100 = centimetres (MotionBuilder).
  double units_per_metre = 1.0;
  /// Frame Time when there are fewer than two frames [s]; otherwise the median frame spacing.
  double default_frame_time_s = 0.025;
};

/// BVH axes from our world axes: v_bvh = bvh_R_world · v_world (x forward → Z, y left → X, z up → Y).
Eigen::Matrix3d bvh_R_world();

/// The file: hierarchy from `model`, one motion line per frame (frames as given: BVH has one
/// frame time, the median spacing, so gaps in the stamps are not represented). Segments that are
/// not Measured are written as the frame has them (inferred: following the parent; invalid: a
/// finite placeholder).
std::string format_bvh(const BodyModel& model, std::span<const SkeletonFrame> frames, const BvhExportParams& params = {});

/// The mapping under which bvh.hpp reads our export back: every segment follows the BVH joint of
/// its name with no rest offset, the root position is the pelvis joint's, axes and units as written.
BvhMapping twistmocap_bvh_mapping(const BvhExportParams& params = {});

}  // namespace twistmocap::io
