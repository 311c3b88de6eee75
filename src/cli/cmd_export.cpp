// twistmocap export: a skeleton CSV (of `process`, `simulate`'s truth.csv or `echo --record`) as the
// files clinical and animation tools read — OpenSim .mot, OpenSense .sto, BVH — and a range-of-motion
// summary (docs/file-formats.md, "Exports").
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "exports.hpp"
#include "subject_options.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::cli {
namespace {

struct ExportCommandOptions {
  std::string skeleton;
  SubjectOptions subject;
  std::optional<std::uint32_t> subject_id;  ///< echo --record files: which subject
  ExportOptions exports;
  bool quiet = false;
};

int run_export(const ExportCommandOptions& o) {
  if (!o.exports.any())
    throw CLI::ValidationError("export", "nothing to write: give at least one of --mot, --sto, --bvh, --rom-csv, --rom-json");
  const BodyModel model = load_body(o.subject);
  const std::vector<io::SkeletonCsvRow> rows = io::read_skeleton_rows(o.skeleton);
  // One subject per export: a live recording (echo --record) may hold several.
  std::set<std::uint32_t> subjects;
  for (const auto& r : rows) subjects.insert(r.stream.subject_id);
  if (o.subject_id && !subjects.count(*o.subject_id))
    throw io::InputError(o.skeleton, fmt::format("no frames of subject {} (the file has {})", *o.subject_id,
                                                 fmt::join(subjects, ", ")));
  if (!o.subject_id && subjects.size() > 1)
    throw io::InputError(o.skeleton, fmt::format("frames of subjects {}: choose one with --subject",
                                                 fmt::join(subjects, ", ")));
  std::vector<SkeletonFrame> frames;
  frames.reserve(rows.size());
  std::int64_t calibration_end_ns = std::numeric_limits<std::int64_t>::min();
  for (const auto& r : rows) {
    if (o.subject_id && r.stream.subject_id != *o.subject_id) continue;
    frames.push_back(io::skeleton_frame_from_row(r));
    if (r.calibration_phase) calibration_end_ns = std::max(calibration_end_ns, r.t_ns);
  }
  const auto written = write_exports(o.exports, model, frames, calibration_end_ns);
  if (!o.quiet) {
    const auto trial = std::count_if(frames.begin(), frames.end(),
                                     [&](const SkeletonFrame& f) { return f.stamp_ns > calibration_end_ns; });
    fmt::print("{}: {} frames ({} after the calibration phase)\n", o.skeleton, frames.size(), trial);
    for (const auto& w : written) fmt::print("  -> {}\n", w);
  }
  return 0;
}

}  // namespace

void register_export(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ExportCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Write a skeleton CSV (process, simulate's truth.csv, echo --record) as an OpenSim .mot (Rajagopal\n"
      "2015 coordinates), an OpenSense .sto orientation table, a BVH motion and a range-of-motion summary\n"
      "(CSV, JSON; after the calibration phase). docs/file-formats.md, \"Exports\".");
  cmd->add_option("skeleton", opt->skeleton, "skeleton CSV")->required()->check(CLI::ExistingFile);
  add_export_options(*cmd, opt->exports);
  add_body_options(*cmd, opt->subject);  // BVH offsets; a height-scaled body by default
  cmd->add_option("--subject", opt->subject_id, "the subject to export from a recording of several (echo --record)");
  cmd->add_flag("--quiet,-q", opt->quiet, "no summary on stdout");
  cmd->callback([opt, &exit_code] { exit_code = run_export(*opt); });
}

}  // namespace twistmocap::cli
