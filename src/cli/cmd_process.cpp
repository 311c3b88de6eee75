// twistmocap process: recorded sensor streams → skeleton stream (CSV). Raw data go through the
// orientation filter first; calibration comes from the still N-pose and T-pose at the start,
// found automatically; then kinematics and both kinds of joint angles per frame
// (core/pipeline/offline_pipeline.hpp, docs/offline-pipeline.md). --6d: without magnetometer
// (core/pipeline/magnetometer_free.hpp, core/fusion/heading_constraint.hpp).
// Vendor files (Xsens MT/DOT, APDM, OpenSense .sto; io/vendor_imu.hpp) are recognised by their
// content and calibrated from one still standing pose (OpenSense-style) with the subject's
// heading from a sensor axis or a given facing (run_vendor_process below).

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli_enums.hpp"
#include "commands.hpp"
#include "exports.hpp"
#include "session_input.hpp"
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
#include "twistmocap/io/vendor_imu.hpp"
#include "twistmocap/io/vendor_map_yaml.hpp"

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
  ExportOptions exports;               ///< .mot, .sto, BVH, range of motion from the same frames
  // One-pose calibration and vendor files (vendor_options).
  bool one_pose = false;               ///< one still N-pose; facing from --heading-from or --facing-deg
  bool two_pose = false;               ///< vendor files: N-pose then T-pose instead
  std::string heading_from;            ///< "SEGMENT:AXIS", e.g. "pelvis:-z"
  std::optional<double> facing_deg;    ///< the subject's facing in the earth frame
  std::string vendor_map;              ///< vendor map YAML
  io::StoFrame sto_frame = io::StoFrame::ZUp;
  SessionProcessOptions session;  ///< SESSION.mcap input (session_input.hpp)
};

constexpr std::array<EnumName<io::StoFrame>, 2> kStoFrameNames{{
    {"z-up", io::StoFrame::ZUp},
    {"y-up", io::StoFrame::YUp},
}};

// "pelvis:-z" → the segment's sensor axis (the subject's forward direction).
FacingFromAxis parse_heading_from(const std::string& spec) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos)
    throw io::InputError("--heading-from", "expected SEGMENT:AXIS (e.g. pelvis:-z), got '" + spec + "'");
  const std::string seg = spec.substr(0, colon), axis = spec.substr(colon + 1);
  const auto s = io::segment_from_body_name(seg);
  if (!s) throw io::InputError("--heading-from", "unknown segment '" + seg + "' (our names or OpenSim bodies: pelvis, torso, femur_r, …)");
  FacingFromAxis f;
  f.segment = *s;
  const bool neg = !axis.empty() && axis[0] == '-';
  const std::string a = (!axis.empty() && (axis[0] == '-' || axis[0] == '+')) ? axis.substr(1) : axis;
  if (a == "x") f.axis_in_sensor = Eigen::Vector3d::UnitX();
  else if (a == "y") f.axis_in_sensor = Eigen::Vector3d::UnitY();
  else if (a == "z") f.axis_in_sensor = Eigen::Vector3d::UnitZ();
  else throw io::InputError("--heading-from", "axis must be x, y or z with an optional sign, got '" + axis + "'");
  if (neg) f.axis_in_sensor = -f.axis_in_sensor;
  return f;
}

// The one-pose procedure from --heading-from / --facing-deg (nullopt when neither is given).
std::optional<CalibrationProcedure> one_pose_procedure(const ProcessOptions& o) {
  if (!o.heading_from.empty()) return CalibrationProcedure::one_pose(CalibrationPose::NPose, parse_heading_from(o.heading_from));
  if (o.facing_deg) return CalibrationProcedure::one_pose(CalibrationPose::NPose, *o.facing_deg * kRadPerDeg);
  return std::nullopt;
}

bool wants_one_pose(const ProcessOptions& o, bool vendor_input) {
  return o.one_pose || (vendor_input && !o.two_pose);
}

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

// The calibration procedure: one pose (vendor files by default, or --one-pose) or N + T.
void set_procedure(const ProcessOptions& o, bool vendor_input, OfflinePipelineParams& params) {
  if (!wants_one_pose(o, vendor_input)) return;
  const auto p = one_pose_procedure(o);
  if (!p)
    throw io::InputError("process", "one-pose calibration needs the subject's heading: --heading-from SEGMENT:AXIS "
                                    "(e.g. pelvis:-z: that sensor axis points forward) or --facing-deg DEG "
                                    "(or --two-pose for an N-pose + T-pose recording)");
  params.procedure = *p;
}

struct Inputs {
  std::optional<std::string> raw, quaternions, body, sensors;
  std::vector<std::string> vendor;  ///< vendor exports (Xsens, APDM, OpenSense), by content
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
    if (io::detect_vendor_file(p)) {
      in.vendor.push_back(p);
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

int run_vendor_process(const ProcessOptions& o, const Inputs& in);
int run_and_write(const ProcessOptions& o, const BodyModel& model, const SensorMap& map, const OfflinePipelineParams& params,
                  const std::vector<RawStream>* raw, const std::vector<QuaternionStream>* quaternions,
                  const std::string& source);

int run_process(const ProcessOptions& o) {
  // A recorded session (twistmocap record): session_input.hpp does the rest.
  if (o.inputs.size() == 1 && is_session_file(o.inputs[0]))
    return run_process_session(o.inputs[0], o.out, o.subject, pipeline_params(o), o.input == InputStream::Raw,
                               o.session, o.exports, o.quiet);
  const Inputs in = resolve(o);
  if (!in.vendor.empty()) return run_vendor_process(o, in);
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
  OfflinePipelineParams params = pipeline_params(o);
  set_procedure(o, false, params);
  if (use_raw) {
    const auto raw = io::read_raw_csv(*in.raw);
    return run_and_write(o, model, map, params, &raw, nullptr, *in.raw);
  }
  const auto q = io::read_quaternion_csv(*in.quaternions);
  return run_and_write(o, model, map, params, nullptr, &q, *in.quaternions);
}

// The pipeline on the streams (raw when given, else quaternions), the skeleton CSV written, a summary.
int run_and_write(const ProcessOptions& o, const BodyModel& model, const SensorMap& map, const OfflinePipelineParams& params,
                  const std::vector<RawStream>* raw, const std::vector<QuaternionStream>* quaternions,
                  const std::string& source) {
  const bool use_raw = raw != nullptr;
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
  std::vector<SkeletonFrame> kept;  // only when exports are asked for (they need every frame)
  const FrameSink sink = [&](const SkeletonFrame& f, bool calibration_phase) {
    ++frames;
    io::append_skeleton_csv_row(csv, f, calibration_phase);
    if (o.exports.any()) kept.push_back(f);
  };
  OfflineResult r;
  try {
    r = use_raw ? run_offline_pipeline(model, map, *raw, params, progress, sink)
                : run_offline_pipeline(model, map, *quaternions, params, progress, sink);
  } catch (const std::invalid_argument& e) {
    if (tty) fmt::print(stderr, "\n");
    throw io::InputError(source, e.what());
  }
  if (tty) fmt::print(stderr, "\n");
  for (const auto& p : r.problems) fmt::print(stderr, "process: warning: {}\n", p);
  if (!r.calibrated) {
    fmt::print(stderr, "twistmocap: calibration failed: {} (docs/offline-pipeline.md)\n",
               params.procedure.second ? "no still N-pose followed by a still T-pose found in the data"
                                       : "no still second (all sensors within 3 deg) found in the data");
    return 1;
  }
  for (const auto& p : r.calibration.problems) fmt::print(stderr, "process: calibration: {}\n", p);

  io::write_text_file(o.out, csv);
  const std::vector<std::string> exported =
      o.exports.any() ? write_exports(o.exports, model, kept, r.calibration_end_ns) : std::vector<std::string>{};
  if (!o.quiet) {
    fmt::print("processed {} frames ({} input{}), calibration {} at t = {:.3f} s, facing {:.1f} deg -> {}\n", frames,
               use_raw ? "raw" : "quaternion", use_raw ? fmt::format(", filter {}{}", name(o.filter), o.six_d ? " 6D" : "") : "",
               r.calibration.ok ? "ok" : "with problems", static_cast<double>(r.calibration_end_ns) * 1e-9,
               r.calibration.facing_rad * kDegPerRad, o.out);
    for (const auto& f : exported) fmt::print("exported {}\n", f);
  }
  return 0;
}

// Vendor files: read each (format by content), match sensors to segments (the vendor map, else
// OpenSense's <body>_imu names), then the pipeline with the one-pose calibration by default.
int run_vendor_process(const ProcessOptions& o, const Inputs& in) {
  if (in.raw || in.quaternions)
    throw io::InputError("process", "give either vendor files or twistmocap stream CSVs, not both");
  if (in.sensors)
    throw io::InputError(*in.sensors, "vendor files take a vendor map (--vendor-map), not a sensor map");
  OfflinePipelineParams params = pipeline_params(o);
  set_procedure(o, true, params);  // first: option errors before reading files
  io::VendorReadOptions ro;
  ro.sto_frame = o.sto_frame;
  std::vector<io::VendorRecording> recs;
  for (const auto& f : in.vendor) recs.push_back(io::read_vendor_file(f, ro));
  std::optional<io::VendorMap> vmap;
  if (!o.vendor_map.empty()) vmap = io::load_vendor_map(o.vendor_map);
  io::VendorStreams vs = io::map_vendor_sensors(recs, vmap ? &*vmap : nullptr);
  if (!o.quiet) {
    for (std::size_t i = 0; i < recs.size(); ++i)
      fmt::print("process: {}: {}, {} sensor{}, time from {}\n", in.vendor[i], name(recs[i].format), recs[i].sensors.size(),
                 recs[i].sensors.size() == 1 ? "" : "s", recs[i].time_source);
    for (const auto& a : vs.assignments) fmt::print("process: {}\n", a);
  }
  std::vector<std::string> notes;  // once each (every DOT file says the same)
  for (const auto& r : recs)
    for (const auto& n : r.notes)
      if (std::find(notes.begin(), notes.end(), n) == notes.end()) notes.push_back(n);
  for (const auto& n : notes) fmt::print(stderr, "process: note: {}\n", n);
  for (const auto& u : vs.unmapped) fmt::print(stderr, "process: warning: sensor {} matches no segment (ignored)\n", u);
  if (vs.map.size() == 0)
    throw io::InputError(o.vendor_map.empty() ? "process" : o.vendor_map,
                         "no sensor matched a segment: give a vendor map (--vendor-map, docs/file-formats.md)");

  BodyModel model;
  if (o.subject.height_m) model = make_body_model(*o.subject.height_m);
  else if (in.body) model = io::load_body_model(*in.body);
  else model = make_body_model(SubjectOptions::kDefaultHeightM);

  // Quaternions (the vendor's own fusion) when every mapped sensor has them, else raw.
  const bool all_q = vs.orientation.size() == vs.map.size(), all_raw = vs.raw.size() == vs.map.size();
  bool use_raw = false;
  switch (o.input) {
    case InputStream::Raw:
      if (!all_raw) throw io::InputError("--input raw", "not every mapped sensor has Acc/Gyr samples");
      use_raw = true;
      break;
    case InputStream::Quaternion:
      if (!all_q) throw io::InputError("--input quaternion", "not every mapped sensor has orientation samples");
      break;
    case InputStream::Auto:
      if (!all_q && !all_raw) throw io::InputError("process", "the mapped sensors have neither all orientations nor all Acc/Gyr");
      use_raw = !all_q;
      break;
  }
  const std::string source = in.vendor.size() == 1 ? in.vendor.front() : std::to_string(in.vendor.size()) + " vendor files";
  return use_raw ? run_and_write(o, model, vs.map, params, &vs.raw, nullptr, source)
                 : run_and_write(o, model, vs.map, params, nullptr, &vs.orientation, source);
}

// The options of the one-pose calibration and of vendor files.
void add_vendor_options(CLI::App& cmd, ProcessOptions& o) {
  auto* one = cmd.add_flag("--one-pose", o.one_pose,
                           "calibrate from one still standing N-pose (the first still second) with the heading from "
                           "--heading-from or --facing-deg; the default for vendor files");
  cmd.add_flag("--two-pose", o.two_pose, "vendor files: calibrate from a still N-pose then T-pose instead")->excludes(one);
  auto* hf = cmd.add_option("--heading-from", o.heading_from,
                            "one pose: SEGMENT:AXIS, that segment's sensor axis (x, y, z with a sign) projected on the "
                            "horizontal is the subject's forward direction, e.g. pelvis:-z (OpenSense's base IMU and "
                            "heading axis)");
  cmd.add_option("--facing-deg", o.facing_deg,
                 "one pose: the subject's forward direction as a yaw in the sensors' earth frame [deg] "
                 "(0 = earth x: magnetic north for Xsens MT/APDM, east for Xsens DOT)")
      ->excludes(hf);
  cmd.add_option("--vendor-map", o.vendor_map,
                 "vendor files: YAML saying which file / sensor / column is which segment (docs/file-formats.md); "
                 "OpenSense <body>_imu columns need none")
      ->check(CLI::ExistingFile);
  enum_names(cmd.add_option("--sto-frame", o.sto_frame,
                            "OpenSense .sto: z-up (as OpenSense's readers write it, the vendor's earth frame) or y-up "
                            "(already in OpenSim's ground)"),
             kStoFrameNames, name_in(kStoFrameNames, o.sto_frame));
}

}  // namespace

void register_process(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ProcessOptions>();
  CLI::App* cmd = app.add_subcommand(
      "process",
      "Sensor streams -> skeleton stream (CSV): orientation filter (raw input), calibration from the still\n"
      "N-pose and T-pose at the start (found automatically), kinematics, ISB and inter-segment angles.\n"
      "Input: a directory written by `simulate` (raw.csv, quaternions.csv, body.yaml, sensors.yaml) or\n"
      "the files themselves. Formats: docs/file-formats.md.\n"
      "Vendor files (Xsens MT Manager .txt, Xsens DOT .csv, APDM Opal .csv, OpenSense .sto; told apart by\n"
      "their content) are calibrated from one still standing pose, the first still second (OpenSense-style):\n"
      "  twistmocap process --vendor-map legs.yaml --heading-from pelvis:-z --out skel.csv Pelvis.csv LFemur.csv ...\n"
      "Their orientations are used as they are; --input raw runs Acc/Gyr/Mag through our filter instead.\n"
      "Calibration choices and the error each leaves: docs/calibration.md.");
  cmd->add_option("inputs", opt->inputs,
                  "a recording directory, raw/quaternion CSV files (and YAML files), or vendor files")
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
  add_vendor_options(*cmd, *opt);
  cmd->add_flag("--quiet,-q", opt->quiet, "no summary line and no progress");
  add_export_options(*cmd, opt->exports);
  add_session_process_options(*cmd, opt->session);
  cmd->callback([opt, &exit_code]() { exit_code = run_process(*opt); });
}

}  // namespace twistmocap::cli
