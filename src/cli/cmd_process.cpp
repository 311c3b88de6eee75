// twistmocap process: recorded sensor streams → skeleton stream (CSV). Raw data go through the
// orientation filter first; calibration comes from the still N-pose and T-pose at the start,
// found automatically; then kinematics and both kinds of joint angles per frame
// (core/pipeline/offline_pipeline.hpp, docs/offline-pipeline.md). --6d: without magnetometer
// (core/pipeline/magnetometer_free.hpp, core/fusion/heading_constraint.hpp).

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli_enums.hpp"
#include "commands.hpp"
#include "session_input.hpp"  // process SESSION.mcap (owner: record helper)
#include "subject_options.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/io/body_model_yaml.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/sensor_map_yaml.hpp"
#include "twistmocap/io/sensor_streams_csv.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::cli {
namespace {

enum class InputStream : std::uint8_t { Raw, Quaternion, Auto };
constexpr std::array<EnumName<InputStream>, 3> kInputStreamNames{{
    {"raw", InputStream::Raw},
    {"quaternion", InputStream::Quaternion},
    {"auto", InputStream::Auto},
}};

struct ProcessOptions {
  std::vector<std::string> inputs;
  std::string out;
  FilterKind filter = kDefaultFilterKind;
  InputStream input = InputStream::Auto;
  SubjectOptions subject;
  double frame_rate_hz = 40.0;
  bool six_d = false;                 ///< filter without magnetometer
  bool no_heading_constraint = false;  ///< 6D without the joint-constraint heading correction
  double heading_time_constant_s = HeadingConstraintParams{}.time_constant_s;
  bool no_start_alignment = false;     ///< 6D without the one-time heading alignment at the start
  bool no_still_gyro_bias = false;     ///< 6D without re-zeroing the gyro at still phases
  bool no_acc_bias = false;
  bool quiet = false;
  SessionProcessOptions session;  ///< SESSION.mcap input (session_input.hpp)
};

// The pipeline's parameters from the options (the filter choice, 6D, the frame rate).
OfflinePipelineParams pipeline_params(const ProcessOptions& o) {
  OfflinePipelineParams params;
  params.filter.kind = o.filter;
  params.frame_rate_hz = o.frame_rate_hz;
  if (o.six_d) {
    set_use_magnetometer(params.filter, false);
    if (!o.no_start_alignment) params.start_heading_alignment_s = 0.5;
    if (!o.no_still_gyro_bias) params.still_gyro_bias.emplace();
    if (!o.no_heading_constraint) {
      params.heading_constraint.emplace();
      params.heading_constraint->time_constant_s = o.heading_time_constant_s;
    }
  }
  params.acc_bias.enabled = !o.no_acc_bias;
  return params;
}

struct Inputs {
  std::optional<std::string> raw, quaternions, body, sensors;
};

// A directory (raw.csv, quaternions.csv, body.yaml, sensors.yaml inside), or files: CSV streams
// told apart by their header, body.yaml / sensors.yaml by name.
Inputs resolve(const ProcessOptions& o) {
  namespace fs = std::filesystem;
  Inputs in;
  std::optional<fs::path> dir;
  for (const auto& p : o.inputs) {
    if (fs::is_directory(p)) {
      if (o.inputs.size() != 1) throw io::InputError(p, "give either one directory or files, not both");
      dir = fs::path(p);
      for (const char* f : {"raw.csv", "quaternions.csv", "body.yaml", "sensors.yaml"}) {
        const fs::path q = *dir / f;
        if (!fs::exists(q)) continue;
        const std::string s = q.string();
        if (std::string(f) == "raw.csv") in.raw = s;
        else if (std::string(f) == "quaternions.csv") in.quaternions = s;
        else if (std::string(f) == "body.yaml") in.body = s;
        else in.sensors = s;
      }
      continue;
    }
    if (!fs::exists(p)) throw io::InputError(p, "no such file or directory");
    const fs::path path(p);
    if (path.extension() == ".yaml" || path.extension() == ".yml") {
      if (path.filename().string().starts_with("sensors")) in.sensors = p;
      else in.body = p;
      continue;
    }
    const auto kind = io::detect_stream_kind(p);
    auto& slot = kind == io::StreamKind::Raw ? in.raw : in.quaternions;
    if (slot) throw io::InputError(p, "a second " + std::string(kind == io::StreamKind::Raw ? "raw" : "quaternion") +
                                          " stream file (merge them into one)");
    slot = p;
    dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  }
  // body.yaml / sensors.yaml beside the stream files, unless given.
  if (dir) {
    if (!in.body && fs::exists(*dir / "body.yaml")) in.body = (*dir / "body.yaml").string();
    if (!in.sensors && fs::exists(*dir / "sensors.yaml")) in.sensors = (*dir / "sensors.yaml").string();
  }
  if (!o.subject.body_file.empty()) in.body = o.subject.body_file;
  if (!o.subject.sensors_file.empty()) in.sensors = o.subject.sensors_file;
  return in;
}

int run_process(const ProcessOptions& o) {
  // A recorded session (twistmocap record): session_input.hpp does the rest.
  if (o.inputs.size() == 1 && is_session_file(o.inputs[0]))
    return run_process_session(o.inputs[0], o.out, o.subject, pipeline_params(o), o.input == InputStream::Raw,
                               o.session, o.quiet);
  const Inputs in = resolve(o);
  bool use_raw = false;
  switch (o.input) {
    case InputStream::Raw:
      if (!in.raw) throw io::InputError("--input raw", "no raw stream (raw.csv) among the inputs");
      use_raw = true;
      break;
    case InputStream::Quaternion:
      if (!in.quaternions) throw io::InputError("--input quaternion", "no quaternion stream (quaternions.csv) among the inputs");
      break;
    case InputStream::Auto:
      if (!in.quaternions && !in.raw) throw io::InputError("process", "no sensor stream (raw.csv or quaternions.csv) found");
      use_raw = !in.quaternions;
      break;
  }
  if (!in.sensors) throw io::InputError("process", "no sensor map: put sensors.yaml beside the streams or pass --sensors");

  const SensorMap map = io::load_sensor_map(*in.sensors);
  BodyModel model;
  if (o.subject.height_m) model = make_body_model(*o.subject.height_m);
  else if (in.body) model = io::load_body_model(*in.body);
  else model = make_body_model(SubjectOptions::kDefaultHeightM);
  const OfflinePipelineParams params = pipeline_params(o);

  const bool tty = !o.quiet && isatty(2) != 0;
  int last = -1;
  ProgressFn progress;
  if (tty)
    progress = [&last](double f) {
      const int pct = static_cast<int>(f * 100.0);
      if (pct == last) return;
      last = pct;
      fmt::print(stderr, "\rprocess: {:3}%", pct);
    };

  // Frames are formatted as they are solved (no frame array: less memory, half the page faults).
  std::string csv = io::skeleton_csv_header();
  csv += '\n';
  std::size_t frames = 0;
  const FrameSink sink = [&csv, &frames](const SkeletonFrame& f, bool calibration_phase) {
    ++frames;
    io::append_skeleton_csv_row(csv, f, calibration_phase);
  };
  OfflineResult r;
  try {
    r = use_raw ? run_offline_pipeline(model, map, io::read_raw_csv(*in.raw), params, progress, sink)
                : run_offline_pipeline(model, map, io::read_quaternion_csv(*in.quaternions), params, progress, sink);
  } catch (const std::invalid_argument& e) {
    if (tty) fmt::print(stderr, "\n");
    throw io::InputError(use_raw ? *in.raw : *in.quaternions, e.what());
  }
  if (tty) fmt::print(stderr, "\n");
  for (const auto& p : r.problems) fmt::print(stderr, "process: warning: {}\n", p);
  if (!r.calibrated) {
    fmt::print(stderr,
               "twistmocap: calibration failed: no still N-pose followed by a still T-pose found in the data "
               "(docs/offline-pipeline.md)\n");
    return 1;
  }
  for (const auto& p : r.calibration.problems) fmt::print(stderr, "process: calibration: {}\n", p);

  io::write_text_file(o.out, csv);
  if (!o.quiet)
    fmt::print("processed {} frames ({} input{}), calibration {} at t = {:.3f} s, facing {:.1f} deg -> {}\n", frames,
               use_raw ? "raw" : "quaternion", use_raw ? fmt::format(", filter {}{}", name(o.filter), o.six_d ? " 6D" : "") : "",
               r.calibration.ok ? "ok" : "with problems", static_cast<double>(r.calibration_end_ns) * 1e-9,
               r.calibration.facing_rad * kDegPerRad, o.out);
  return 0;
}

}  // namespace

void register_process(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ProcessOptions>();
  CLI::App* cmd = app.add_subcommand(
      "process",
      "Sensor streams -> skeleton stream (CSV): orientation filter (raw input), calibration from the still\n"
      "N-pose and T-pose at the start (found automatically), kinematics, ISB and inter-segment angles.\n"
      "Input: a directory written by `simulate` (raw.csv, quaternions.csv, body.yaml, sensors.yaml) or\n"
      "the files themselves. Formats: docs/file-formats.md.");
  cmd->add_option("inputs", opt->inputs, "a recording directory, or raw/quaternion CSV files (and YAML files)")
      ->required();
  cmd->add_option("--out", opt->out, "skeleton CSV to write")->required();
  enum_names(cmd->add_option("--filter", opt->filter, "orientation filter for raw input"), kFilterNames,
             name(opt->filter));
  enum_names(cmd->add_option("--input", opt->input,
                             "which stream to use: raw, quaternion, or auto (quaternions when present, else raw)"),
             kInputStreamNames, name_in(kInputStreamNames, opt->input));
  add_subject_options(*cmd, opt->subject, SubjectDefaults::Recording);
  cmd->add_option("--frame-rate-hz", opt->frame_rate_hz, "skeleton frame rate [Hz]")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  auto* six_d = cmd->add_flag("--6d", opt->six_d,
                              "magnetometer-free: the filter (raw input) runs without magnetometer after a "
                              "one-time heading alignment at the start and with the gyro re-zeroed at still "
                              "phases; the child heading of knees, ankles, elbows and wrists is corrected from "
                              "the joint constraints (also for quaternion input). docs/accuracy.md");
  cmd->add_flag("--no-heading-constraint", opt->no_heading_constraint,
                "with --6d: no joint-constraint heading correction (every segment drifts on its own)")
      ->needs(six_d);
  cmd->add_flag("--no-start-alignment", opt->no_start_alignment,
                "with --6d: do not align the sensors' headings from the magnetometer in the first 0.5 s "
                "(then they must share an earth frame already)")
      ->needs(six_d);
  cmd->add_flag("--no-still-gyro-bias", opt->no_still_gyro_bias,
                "with --6d: do not re-zero the gyro bias at still phases before filtering")
      ->needs(six_d);
  cmd->add_option("--heading-time-constant-s", opt->heading_time_constant_s,
                  "with --6d: time constant of the joint-constraint heading correction [s]")
      ->check(CLI::Range(0.05, 600.0))
      ->needs(six_d)
      ->capture_default_str();
  cmd->add_flag("--no-acc-bias", opt->no_acc_bias,
                "raw input: do not estimate and subtract the accelerometer bias from the calibration poses");
  cmd->add_flag("--quiet,-q", opt->quiet, "no summary line and no progress");
  add_session_process_options(*cmd, opt->session);
  cmd->callback([opt, &exit_code]() { exit_code = run_process(*opt); });
}

}  // namespace twistmocap::cli
