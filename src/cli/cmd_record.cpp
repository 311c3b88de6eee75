// twistmocap record: every twistmocap topic (and with --ros2 the ROS 2 ones) into one MCAP
// session file with the session's metadata (docs/recording.md). Thin main around
// nodes::RecorderNode; SIGINT/SIGTERM close the file cleanly.

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "cli_enums.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "subject_options.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/nodes/recorder_node.hpp"

namespace twistmocap::cli {
namespace {

inline constexpr std::array<EnumName<io::McapCompression>, 3> kCompressionNames{{
    {"zstd", io::McapCompression::Zstd},
    {"lz4", io::McapCompression::Lz4},
    {"none", io::McapCompression::None},
}};

struct RecordOptions {
  BusCliOptions bus;
  SubjectOptions subject;
  std::string out;
  double duration_s = 0.0;
  bool ros2 = false;
  std::vector<std::string> subject_ids;
  std::string notes;
  std::vector<std::string> trials;
  io::McapCompression compression = io::McapCompression::Zstd;
  std::size_t chunk_kib = 1024;
  bool quiet = false;
};

int run_record(const RecordOptions& o) {
  StopOnSignal signals(nullptr);
  nodes::RecorderNodeParams p;
  p.path = o.out;
  p.mcap.compression = o.compression;
  p.mcap.chunk_size = o.chunk_kib * 1024;
  if (o.duration_s > 0) p.duration_s = o.duration_s;
  p.ros2 = o.ros2;
  nodes::SessionMetadata& m = p.metadata;
  m.subject_ids = parse_id_list(o.subject_ids);
  m.notes = o.notes;
  m.trials = o.trials;
  // The body model and sensor map as text: the file's own if given (comments and measured
  // lengths kept), else what the other commands would use by default.
  const BodyModel model = load_body(o.subject);  // validates the file: a bad one fails here (exit 2)
  m.height_m = o.subject.height_m ? *o.subject.height_m : model.height_m;
  m.body_model_yaml = !o.subject.body_file.empty() ? io::read_text_file(o.subject.body_file)
                                                    : nodes::body_model_yaml(m.height_m.value_or(SubjectOptions::kDefaultHeightM));
  m.sensor_map_yaml = !o.subject.sensors_file.empty() ? io::read_text_file(o.subject.sensors_file)
                                                       : nodes::sensor_map_yaml(load_sensors(o.subject));

  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_record");
  auto participant = bus::make_participant(bo);
  std::unique_ptr<nodes::RecorderNode> node;
  try {
    node = std::make_unique<nodes::RecorderNode>(*participant, p);
  } catch (const io::McapWriteError& e) {
    fmt::print(stderr, "twistmocap record: cannot write {}\n", e.what());
    return 1;
  }
  signals.set([&node] { node->stop(); });
  if (!o.quiet) {
    fmt::print("twistmocap record: {} -> {} ({}{}), until {}\n", describe(bo), o.out,
               name_in(kCompressionNames, o.compression), o.ros2 ? ", with the ROS 2 topics" : "",
               o.duration_s > 0 ? fmt::format("{:g} s", o.duration_s) : std::string("SIGINT/SIGTERM"));
    std::fflush(stdout);
  }
  node->run();
  const nodes::RecorderCounters c = node->counters();
  const std::string error = node->error();
  if (!o.quiet || !error.empty()) fmt::print("twistmocap record: {}\n{}", o.out, nodes::format_counters(c));
  std::fflush(stdout);
  if (!error.empty()) {
    fmt::print(stderr, "twistmocap record: write failed: {} (the file is readable up to the last flush; "
                       "`twistmocap recover` completes it)\n", error);
    return 1;
  }
  return 0;
}

}  // namespace

void register_record(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "record",
      "Record every twistmocap topic (IMU samples, skeletons, calibration, status, commands; with --ros2 also\n"
      "tf, tf_static, joint_states, robot_description) with receive and source stamps into an MCAP file\n"
      "(ros2 profile, CDR; opens in Foxglove, Lichtblick, `ros2 bag`). Flushed every 0.2 s; SIGINT/SIGTERM\n"
      "close it. docs/recording.md");
  auto o = std::make_shared<RecordOptions>();
  sub->add_option("--out", o->out, "Session file to write (.mcap)")->required();
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--ros2", o->ros2, "Also record the ROS 2 topics (docs/ros2.md)");
  sub->add_option("--subject-id", o->subject_ids,
                  "Subject id(s) of the session, e.g. 1 or 1-3 (metadata; with --ros2 their namespaces are "
                  "subscribed from the start)");
  sub->add_option("--notes", o->notes, "Free-text notes stored in the file");
  sub->add_option("--trial", o->trials, "Trial label (repeatable)");
  enum_names(sub->add_option("--compression", o->compression, "Chunk compression"), kCompressionNames,
             name_in(kCompressionNames, o->compression));
  sub->add_option("--chunk-kib", o->chunk_kib, "Chunk size before compression [KiB]")
      ->check(CLI::Range(16, 65536))
      ->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "No start line and no summary (errors are still printed)");
  add_subject_options(*sub, o->subject);
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("record", [&] { return run_record(*o); }); });
}

}  // namespace twistmocap::cli
