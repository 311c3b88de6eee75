#pragma once
// OpenSim motion file (.mot) of joint angles in Rajagopal 2015 coordinates (opensim_coordinates.hpp),
// in the layout OpenSim's own IK tool writes (docs/file-formats.md, "Exports"):
//
//   Coordinates
//   version=1
//   nRows=<frames>
//   nColumns=<1 + coordinates>
//   inDegrees=yes
//   <two free-text lines>
//   endheader
//   time<TAB>pelvis_tilt<TAB>…
//   0.025<TAB>-1.5<TAB>…
//
// time in seconds (t_ns · 1e-9), rotations in degrees, pelvis_tx/ty/tz in metres (ground axes).

#include <span>
#include <string>

#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/io/opensim_coordinates.hpp"

namespace twistmocap::io {

/// One row per frame. A coordinate is a column when it is Measured in at least one frame (so a
/// lower-body recording has no arm columns); in the other frames it is written NaN.
std::string format_opensim_mot(std::span<const SkeletonFrame> frames, const RajagopalParams& params = {});

}  // namespace twistmocap::io
