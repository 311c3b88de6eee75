#pragma once
// The export files of docs/file-formats.md ("Exports": OpenSim .mot, OpenSense .sto, BVH, range of
// motion as CSV and JSON) as options any command can add, and one call that writes them from the
// command's skeleton frames. `export` uses both on a skeleton CSV; `process` can on its own frames.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap::cli {

struct ExportOptions {
  std::string mot;       ///< OpenSim .mot, Rajagopal 2015 coordinates
  std::string sto;       ///< OpenSense orientation table
  std::string bvh;       ///< BVH motion
  std::string rom_csv;   ///< range-of-motion summary, CSV
  std::string rom_json;  ///< range-of-motion summary, JSON
  double bvh_units_per_m = 1.0;
  bool any() const { return !(mot.empty() && sto.empty() && bvh.empty() && rom_csv.empty() && rom_json.empty()); }
};

/// --mot, --sto, --bvh, --bvh-units-per-m, --rom-csv, --rom-json, in the option group "Exports".
void add_export_options(CLI::App& cmd, ExportOptions& o);

/// Writes every file asked for; frames with stamp_ns ≤ calibration_end_ns are the calibration phase
/// (left out of the range of motion only: OpenSense calibrates on the first frame). Returns the
/// paths written. Throws std::runtime_error when a file cannot be written.
std::vector<std::string> write_exports(const ExportOptions& o, const BodyModel& model,
                                       const std::vector<SkeletonFrame>& frames, std::int64_t calibration_end_ns);

}  // namespace twistmocap::cli
