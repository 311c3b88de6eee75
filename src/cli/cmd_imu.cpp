// twistmocap imu: publish one simulated subject's IMU samples on DDS in real time.
// Thin main: parse → load config → participant → ImuNode → SIGINT/SIGTERM → run().

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "cli_enums.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "subject_options.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/io/bvh.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/sensor_streams_csv.hpp"
#include "twistmocap/nodes/imu_node.hpp"

namespace twistmocap::cli {
namespace {

struct ImuOptions {
  BusCliOptions bus;
  std::uint32_t subject = 1;
  nodes::ImuSource source = nodes::ImuSource::Raw;
  std::string motion = "upper_limb";
  Placement placement = Placement::Tidy;
  std::string noise;  // empty: mpu9250_cal for raw
  std::uint64_t seed = 1;
  SubjectOptions subject_model;
  double rate_hz = 40.0, raw_rate_hz = 200.0;
  FilterKind filter = kDefaultFilterKind;
  bool six_d = false, publish_raw = false, random_headings = false, loop = false;
  double duration_s = 0.0;
  std::vector<std::string> only;
  long long stop_sensor = -1;
  double stop_at_s = 0.0;
  long long epoch_ns = -1;
  double speed = 1.0, calibration_still_s = 2.0, facing_deg = 0.0, still_start_s = kDefaultStillStartS;
  std::string replay;
  std::size_t wait_readers = 0;
  double wait_timeout_s = 10.0;
  bool quiet = false;
  bool hub = false;
  std::uint32_t hub_id = 1;
  std::string partition;
  double clock_offset_ms = 0.0, clock_drift_ppm = 0.0;
};

std::shared_ptr<const MotionSource> load_motion(const ImuOptions& o, const BodyModel& model) {
  const bool is_file = o.motion.size() > 4 && o.motion.substr(o.motion.size() - 4) == ".bvh";
  if (is_file) {
    const io::BvhClip clip = io::read_bvh(o.motion);
    const auto dialect = io::detect_bvh_dialect(clip);
    if (!dialect)
      throw io::InputError(o.motion, "unknown BVH skeleton (the built-in mappings are for CMU and Daz skeletons)");
    io::BvhMotionParams p;
    p.calibration_still_s = o.calibration_still_s;
    p.still_start_s = o.still_start_s;
    p.facing_rad = o.facing_deg * kRadPerDeg;
    return io::make_bvh_motion(clip, *io::builtin_bvh_mapping(*dialect), p);
  }
  BuiltinMotionParams p;
  p.facing_rad = o.facing_deg * kRadPerDeg;
  p.start_position_m.z() = standing_root_height(model);
  p.calibration_still_s = o.calibration_still_s;
  p.still_start_s = o.still_start_s;
  p.speed = o.speed;
  auto m = make_builtin_motion(o.motion, p);
  if (!m) {
    std::string names;
    for (auto n : builtin_motion_names()) names += (names.empty() ? "" : ", ") + std::string(n);
    throw std::invalid_argument("unknown motion '" + o.motion + "' (built-in: " + names + "; or a .bvh file)");
  }
  return m;
}

int run_imu(const ImuOptions& o) {
  StopOnSignal signals(nullptr);
  const auto model = std::make_shared<const BodyModel>(load_body(o.subject_model));
  const SensorMap map = load_sensors(o.subject_model);
  std::vector<QuaternionStream> rec_q;
  std::vector<RawStream> rec_raw;
  if (!o.replay.empty()) {
    if (io::detect_stream_kind(o.replay) == io::StreamKind::Quaternion) rec_q = io::read_quaternion_csv(o.replay);
    else rec_raw = io::read_raw_csv(o.replay);
  }
  const auto motion = o.replay.empty() ? load_motion(o, *model) : std::shared_ptr<const MotionSource>();

  nodes::ImuNodeParams p;
  p.subject_id = o.subject;
  p.source = o.source;
  p.publish_rate_hz = o.rate_hz;
  p.raw_rate_hz = o.raw_rate_hz;
  p.filter = o.filter;
  p.use_magnetometer = !o.six_d;
  p.publish_raw = o.publish_raw;
  const std::string noise_name = o.noise.empty() ? (p.source == nodes::ImuSource::Raw ? "mpu9250_cal" : "none") : o.noise;
  p.noise = *noise_profile(noise_name);  // --noise is checked at parsing
  p.seed = o.seed;
  p.only_sensors = parse_id_list(o.only);
  if (o.stop_sensor >= 0) {
    p.stop_sensor = static_cast<SensorId>(o.stop_sensor);
    p.stop_at_s = o.stop_at_s;
  }
  if (o.duration_s > 0) p.duration_s = o.duration_s;
  p.loop = o.loop;
  if (o.epoch_ns >= 0) p.motion_epoch_ns = o.epoch_ns;
  p.wait_for_readers = o.wait_readers;
  p.wait_for_readers_timeout_s = o.wait_timeout_s;
  p.hub = o.hub;
  p.hub_id = o.hub_id;
  p.partition = o.partition;
  p.clock_offset_ns = static_cast<std::int64_t>(std::llround(o.clock_offset_ms * 1e6));
  p.clock_drift_ppm = o.clock_drift_ppm;
  const auto mounts = make_mounts(*model, map, o.placement, o.seed, o.random_headings);

  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_imu_" + std::to_string(o.subject));
  auto participant = bus::make_participant(bo);
  std::unique_ptr<nodes::ImuNode> node_ptr =
      o.replay.empty() ? std::make_unique<nodes::ImuNode>(*participant, model, motion, mounts, p)
                       : std::make_unique<nodes::ImuNode>(*participant, std::move(rec_q), std::move(rec_raw), p);
  nodes::ImuNode& node = *node_ptr;
  signals.set([&node] { node.stop(); });
  if (!o.quiet) {
    std::size_t n = p.only_sensors.empty() ? mounts.size() : p.only_sensors.size();
    if (!o.replay.empty()) n = p.only_sensors.empty() ? node.mounts().size() : p.only_sensors.size();
    const std::string filter = fmt::format("{} {} filter", name(o.filter), o.six_d ? "6D" : "9D");
    std::string what;
    if (node.params().source == nodes::ImuSource::Quaternion) what = o.replay.empty() ? "true quaternions" : "recorded quaternions";
    else if (!o.replay.empty()) what = "recorded raw → " + filter;
    else what = fmt::format("raw {} Hz → {}, noise {}", static_cast<int>(o.raw_rate_hz), filter, noise_name);
    const std::string sensors = o.hub ? fmt::format("{} sensor(s) as hub {} on twistmocap/imu_hub", n, o.hub_id)
                                      : fmt::format("{} sensor(s)", n);
    if (o.replay.empty())
      fmt::print("twistmocap imu: subject {}, {}, {}, motion {} ({:.1f} s{}), {}\n", o.subject, sensors, what,
                 o.motion, motion->duration_s(), o.loop ? ", looping" : "", describe(bo));
    else
      fmt::print("twistmocap imu: subject {}, {}, {} from {}{}, {}\n", o.subject, sensors, what, o.replay,
                 o.loop ? ", looping" : "", describe(bo));
    std::fflush(stdout);
  }
  node.run();
  const auto c = node.counters();
  if (!o.quiet)
    fmt::print("twistmocap imu: {} samples published{} in {} ticks ({} late, {} write failures){}\n",
               c.samples_published, o.hub ? fmt::format(" in {} hub samples", c.hub_samples_published) : "",
               c.ticks, c.late_ticks, c.write_failures, signals.received() ? ", stopped by signal" : "");
  return 0;
}

}  // namespace

void register_imu(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "imu",
      "Publish a simulated subject's IMU samples on DDS in real time (40 Hz, frame-aligned stamps): raw "
      "gyro/acc/mag through the onboard orientation filter, or the true quaternions. Run several with "
      "--only-sensors (and one --epoch-ns) to split a subject over processes or machines.");
  auto o = std::make_shared<ImuOptions>();
  sub->add_option("--subject", o->subject, "Subject id (the key of every sample)")->capture_default_str();
  enum_names(sub->add_option("--source", o->source,
                             "raw: simulated gyro/acc/mag → onboard filter → quaternion | quaternion: the true "
                             "orientation"),
             kImuSourceNames, name_in(kImuSourceNames, o->source));
  std::string motions;
  for (auto n : builtin_motion_names()) motions += (motions.empty() ? "" : ", ") + std::string(n);
  sub->add_option("--motion", o->motion,
                  "Built-in motion (" + motions + "; each starts with standing still, then the N- and T-pose still "
                  "phases) or a .bvh file")
      ->capture_default_str();
  sub->add_option("--replay", o->replay,
                  "Replay a recorded raw.csv (through the onboard filter) or quaternions.csv (twistmocap simulate) "
                  "instead of simulating")
      ->check(CLI::ExistingFile);
  enum_names(sub->add_option("--placement", o->placement,
                             "Sensor placement: tidy (documented) | random (seeded rotation and spot)"),
             kPlacementNames, name_in(kPlacementNames, o->placement));
  sub->add_option("--noise", o->noise, "Noise profile (default: mpu9250_cal for raw, none for quaternion)")
      ->check(CLI::IsMember(noise_names()));
  sub->add_option("--seed", o->seed, "Seed of the noise and the random placement")->capture_default_str();
  add_subject_options(*sub, o->subject_model);
  sub->add_option("--rate", o->rate_hz, "Publish rate [Hz]")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  sub->add_option("--raw-rate", o->raw_rate_hz, "Raw sampling rate [Hz], a whole multiple of --rate")
      ->check(CLI::Range(1.0, 2000.0))
      ->capture_default_str();
  enum_names(sub->add_option("--filter", o->filter,
                             "Onboard filter: vqf (Laidig & Seel's VQF) | tian (the adaptive complementary "
                             "filter; also 'complementary') | madgwick"),
             kFilterNames, name(o->filter));
  sub->add_flag("--6d", o->six_d, "6D filter (no magnetometer: heading drifts, calibration still works)");
  sub->add_flag("--publish-raw", o->publish_raw, "Also send the raw gyro/acc/mag fields");
  sub->add_flag("--random-headings", o->random_headings,
                "Give each sensor its own earth-frame heading (as 6D filters report; with --source quaternion)");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (default: at the motion's end)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--loop", o->loop, "Restart the motion at its end (runs until stopped or --duration)");
  sub->add_option("--only-sensors", o->only, "Publish only these sensor ids, e.g. 1-8 or 9,10,11 (repeatable)");
  auto* stop = sub->add_option("--stop-sensor", o->stop_sensor, "This sensor id goes silent at --at seconds")
                   ->check(CLI::NonNegativeNumber);
  sub->add_option("--at", o->stop_at_s, "Seconds after start at which --stop-sensor goes silent")
      ->check(CLI::NonNegativeNumber)
      ->needs(stop);
  sub->add_option("--epoch-ns", o->epoch_ns,
                  "CLOCK_REALTIME ns of motion time 0 (give several IMU processes of one subject the same value)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--speed", o->speed, "Motion speed factor (built-in motions)")
      ->check(CLI::Range(0.1, 10.0))
      ->capture_default_str();
  sub->add_option("--still-start-s", o->still_start_s,
                  "Standing still (N-pose) before the calibration poses [s]; 0 = none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--calibration-still", o->calibration_still_s, "Duration of each still calibration pose [s]")
      ->check(CLI::Range(0.5, 30.0))
      ->capture_default_str();
  sub->add_option("--facing", o->facing_deg, "Subject's facing, degrees about the vertical")->capture_default_str();
  auto* wait = sub->add_option("--wait-for-readers", o->wait_readers,
                               "Start the motion only once this many readers (fusion participants) are matched");
  sub->add_option("--wait-timeout", o->wait_timeout_s, "Give up waiting for readers after this long and start [s]")
      ->check(CLI::PositiveNumber)
      ->needs(wait)
      ->capture_default_str();
  auto* hub = sub->add_flag("--hub", o->hub,
                            "Act as a body-worn hub or phone app (Xsens Awinda station, a DOT app) that delivers all "
                            "its sensors at once: one ImuHubSample per tick on twistmocap/imu_hub instead of one "
                            "sample per sensor on twistmocap/imu (one write and one DDS message per tick; the "
                            "fusion reads both topics)");
  sub->add_option("--hub-id", o->hub_id, "With --hub: the hub's id (its key with --subject; one subject may wear "
                                         "several hubs, e.g. with --only-sensors)")
      ->needs(hub)
      ->capture_default_str();
  sub->add_option("--clock-offset-ms", o->clock_offset_ms,
                  "Test aid: stamp the samples as if this host's clock were off by this much [ms] (the fusion "
                  "estimates and corrects offsets beyond 10 ms; docs/time-sync.md)")
      ->check(CLI::Range(-3.6e6, 3.6e6))
      ->group("Clock");
  sub->add_option("--clock-drift-ppm", o->clock_drift_ppm,
                  "Test aid: and as if it ran this many ppm fast (negative: slow) from the start")
      ->check(CLI::Range(-1000.0, 1000.0))
      ->group("Clock");
  sub->add_flag("--quiet", o->quiet, "No start and end lines");
  sub->add_option("--partition", o->partition,
                  "DDS partition of the samples, e.g. ward-a: only a fusion started with the same --partition "
                  "receives them (several fusions share the subjects; docs/scale-out.md). Default: the default "
                  "partition")
      ->group("DDS");
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("imu", [&] { return run_imu(*o); }); });
}

}  // namespace twistmocap::cli
