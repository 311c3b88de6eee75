#pragma once
// The per-trial range-of-motion summary (core/metrics/range_of_motion.hpp) as CSV and JSON
// (docs/file-formats.md, "Exports").
//
// CSV: joint,side,angle,plane,frames,min_deg,max_deg,range_deg,asymmetry_pct — one line per ISB
// angle (42), in skeleton-CSV order; `nan` where no frame counted (asymmetry: midline joints).
// JSON: {"frames", "trial_frames", "asymmetry": "<definition>", "angles": [{"joint", "side",
// "angle", "plane", "frames", "min_deg", "max_deg", "range_deg", "asymmetry_pct"}, …]}; null
// for what is not finite, and for the plane of the shoulder's angles.

#include <string>

#include "twistmocap/core/metrics/range_of_motion.hpp"

namespace twistmocap::io {

std::string format_range_of_motion_csv(const RangeOfMotion& rom);
std::string format_range_of_motion_json(const RangeOfMotion& rom);

}  // namespace twistmocap::io
