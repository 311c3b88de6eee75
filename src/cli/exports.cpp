// The export options and writer (exports.hpp).
#include "exports.hpp"

#include "twistmocap/core/metrics/range_of_motion.hpp"
#include "twistmocap/io/bvh_writer.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/opensense_sto.hpp"
#include "twistmocap/io/opensim_mot.hpp"
#include "twistmocap/io/range_of_motion_table.hpp"

namespace twistmocap::cli {

void add_export_options(CLI::App& cmd, ExportOptions& o) {
  const char* g = "Exports";
  cmd.add_option("--mot", o.mot, "write the joint angles as an OpenSim .mot (Rajagopal 2015 coordinates)")->group(g);
  cmd.add_option("--sto", o.sto, "write the segment orientations as an OpenSense .sto (input of IMU IK)")->group(g);
  cmd.add_option("--bvh", o.bvh, "write the skeleton motion as BVH (Blender, MotionBuilder)")->group(g);
  cmd.add_option("--bvh-units-per-m", o.bvh_units_per_m, "BVH length units per metre (100: centimetres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str()
      ->group(g);
  cmd.add_option("--rom-csv", o.rom_csv, "write the range of motion per joint angle (after calibration) as CSV")
      ->group(g);
  cmd.add_option("--rom-json", o.rom_json, "the same as JSON")->group(g);
}

std::vector<std::string> write_exports(const ExportOptions& o, const BodyModel& model,
                                       const std::vector<SkeletonFrame>& frames, std::int64_t calibration_end_ns) {
  std::vector<std::string> written;
  const auto write = [&written](const std::string& path, const std::string& text) {
    io::write_text_file(path, text);
    written.push_back(path);
  };
  if (!o.mot.empty()) write(o.mot, io::format_opensim_mot(frames));
  if (!o.sto.empty()) write(o.sto, io::format_opensense_sto(frames));
  if (!o.bvh.empty()) write(o.bvh, io::format_bvh(model, frames, {.units_per_metre = o.bvh_units_per_m}));
  if (!o.rom_csv.empty() || !o.rom_json.empty()) {
    const RangeOfMotion rom = range_of_motion(frames, calibration_end_ns);
    if (!o.rom_csv.empty()) write(o.rom_csv, io::format_range_of_motion_csv(rom));
    if (!o.rom_json.empty()) write(o.rom_json, io::format_range_of_motion_json(rom));
  }
  return written;
}

}  // namespace twistmocap::cli
