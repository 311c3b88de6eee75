// twistmocap fusion: the fusion participant — IMU samples of any number of subjects in,
// Skeleton, Calibration and Status out. Thin main around nodes::FusionNode.

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "subject_options.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/ros2_imu_map.hpp"
#include "twistmocap/nodes/echo_node.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/ros2_bridge.hpp"
#include "twistmocap/nodes/ros2_imu_input.hpp"

namespace twistmocap::cli {
namespace {

struct FusionOptions {
  BusCliOptions bus;
  SubjectOptions subject_model;
  std::uint32_t source_id = 1;
  std::int32_t strength = 0;
  bool no_auto_calibrate = false;
  bool no_follow_calibration = false;
  bool follow_calibration = false;
  std::string state_dir;
  std::optional<double> participant_lease_ms;  ///< nullopt: 500 ms with --strength ≠ 0, else the vendor's
  double hold_uncalibrated_ms = 1000.0;
  double frame_rate_hz = 40.0, max_wait_ms = 20.0, stale_ms = 50.0, status_period_s = 0.5;
  std::vector<std::string> subjects;
  std::string partition;
  double duration_s = 0.0;
  bool quiet = false;
  std::string stage_stats;
  // ROS 2 (docs/ros2.md)
  bool ros2 = false;
  nodes::Ros2BridgeParams ros2_bridge;
  bool ros2_tf_root_only = false;
  bool ros2_imu = false;
};

/// The ROS 2 IMU inputs of the sensor map (--ros2-imu); a clear usage error without them.
io::Ros2ImuMap ros2_imu_map(const SubjectOptions& subject) {
  if (subject.sensors_file.empty())
    throw std::invalid_argument(
        "--ros2-imu needs --sensors FILE with a ros2_imu section (example: config/sensors/ros2_imu_example.yaml)");
  auto map = io::load_ros2_imu_map(subject.sensors_file);
  if (!map)
    throw std::invalid_argument("--ros2-imu: " + subject.sensors_file +
                                " has no ros2_imu section (example: config/sensors/ros2_imu_example.yaml)");
  return *map;
}

/// The stage timings as JSON (µs), for `twistmocap bench` and anyone profiling a deployment.
std::string stage_stats_json(const nodes::FusionStageStats& st) {
  nlohmann::ordered_json j = {{"frames", st.frames}};
  auto stage = [&](const char* name, const nodes::LatencyStats& l) {
    j[name] = {{"count", l.count()},
               {"p50_us", static_cast<double>(l.percentile(0.5)) / 1e3},
               {"p99_us", static_cast<double>(l.percentile(0.99)) / 1e3},
               {"max_us", static_cast<double>(l.max()) / 1e3},
               {"mean_us", l.mean() / 1e3}};
  };
  stage("receive", st.receive);
  stage("queue", st.queue);
  stage("solve", st.solve);
  stage("write", st.write);
  return j.dump(2) + "\n";
}

/// A short participant lease for this process, through the vendors' own configuration (the
/// way a user tunes them), before the participant exists. Why: a Fast DDS 2.9 reader hands a
/// Skeleton instance to the standby only when the killed owner's *participant* is dropped —
/// not when its writer's liveliness lease ends, as Cyclone readers do (measured:
/// failover_process_test, 10 s / 20 s = the vendors' default participant leases). Announced
/// 3–4 times per lease so one late announcement on a loaded host does not drop a live fusion.
/// `warning`: the user's Fast DDS profile file is left as it is; `profile`: ours, to remove once
/// the participant exists (Fast DDS reads it then).
struct LeaseConfig {
  std::optional<std::string> warning;
  std::filesystem::path profile;
};
LeaseConfig apply_participant_lease(double lease_ms, bus::Discovery discovery) {
  if (lease_ms <= 0.0) return {};
  // Measured (netns_discovery_server): with this default profile a Discovery Server client
  // fusion matched nothing. Fast DDS only: Cyclone has no server mode.
  if (discovery == bus::Discovery::Server)
    return {fmt::format("--discovery server keeps Fast DDS's default participant lease (20 s): a Fast DDS "
                        "reader fails over to the standby only after it (docs/failover.md)"),
            {}};
  const double announce_ms = std::max(20.0, lease_ms / 3.5);
  const std::string cyclone = fmt::format(
      "<CycloneDDS><Domain><Discovery><LeaseDuration>{:.0f} ms</LeaseDuration><SPDPInterval>{:.0f} ms"
      "</SPDPInterval></Discovery></Domain></CycloneDDS>",
      lease_ms, announce_ms);
  const char* user = std::getenv("CYCLONEDDS_URI");
  // Ours first: a lease the user's own configuration sets wins.
  const std::string uri = user && *user ? cyclone + "," + user : cyclone;
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  if (const char* f = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); f && *f)
    return {fmt::format("FASTRTPS_DEFAULT_PROFILES_FILE is set: with Fast DDS the participant lease is that "
                       "profile's (set leaseDuration ≤ {:.0f} ms there for a failover within 1 s)",
                       lease_ms), {}};
  auto duration = [](double ms) {
    const auto ns = static_cast<std::int64_t>(ms * 1e6);
    return fmt::format("<sec>{}</sec><nanosec>{}</nanosec>", ns / 1'000'000'000, ns % 1'000'000'000);
  };
  const auto path = std::filesystem::temp_directory_path() /
                    fmt::format("twistmocap_fusion_lease_{}.xml", static_cast<long>(::getpid()));
  io::write_text_file(path.string(),
                      fmt::format("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<profiles xmlns=\"http://www.eprosima."
                                  "com/XMLSchemas/fastRTPS_Profiles\">\n  <participant profile_name=\"twistmocap_"
                                  "fusion\" is_default_profile=\"true\"><rtps><builtin><discovery_config>\n"
                                  "    <leaseDuration>{}</leaseDuration>\n    <leaseAnnouncement>{}</leaseAnnouncement>\n"
                                  "  </discovery_config></builtin></rtps></participant>\n</profiles>\n",
                                  duration(lease_ms), duration(announce_ms)));
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 1);
  return {std::nullopt, path};
}

int run_fusion(const FusionOptions& o) {
  StopOnSignal signals(nullptr);
  auto [model, map] = load_subject(o.subject_model);
  nodes::FusionNodeParams p;
  p.source_id = o.source_id;
  p.ownership_strength = o.strength;
  p.auto_calibrate = !o.no_auto_calibrate;
  p.assembler.frame_rate_hz = o.frame_rate_hz;
  p.assembler.max_wait_ns = static_cast<std::int64_t>(o.max_wait_ms * 1e6);
  p.assembler.stale_after_ns = static_cast<std::int64_t>(o.stale_ms * 1e6);
  p.status_period_s = o.status_period_s;
  p.subjects = parse_id_list(o.subjects);
  p.imu_partition = o.partition;
  // Peers' calibrations matter in a hot-standby pair (--strength set): a single fusion has no live
  // peer holding its subjects' calibration. And a Calibration reader is one more reliable reader
  // of every other fusion's writer (scale-out: other wards' fusions).
  p.follow_peer_calibration = o.follow_calibration || (o.strength != 0 && !o.no_follow_calibration);
  p.state_dir = o.state_dir;
  p.hold_uncalibrated_s = o.hold_uncalibrated_ms * 1e-3;
  p.on_warning = [](const std::string& w) {
    fmt::print(stderr, "twistmocap fusion: warning: {}\n", w);
    std::fflush(stderr);
  };

  std::optional<io::Ros2ImuMap> imu_map;
  if (o.ros2_imu) imu_map = ros2_imu_map(o.subject_model);

  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_fusion_" + std::to_string(o.source_id));
  // The short lease only where a failover can happen (a pair: --strength set). A short lease
  // means peers are dropped and rediscovered whenever a loaded host misses three announcements:
  // once, in netns_scaleout on a host at load ~10, that churn hit an assertion inside Fast DDS
  // 2.9's statistics module (OutputTrafficManager) in a single fusion that needed no lease.
  const double lease_ms = o.participant_lease_ms.value_or(o.strength != 0 ? 500.0 : 0.0);
  const LeaseConfig lease = apply_participant_lease(lease_ms, bo.discovery);
  if (lease.warning) p.on_warning(*lease.warning);
  auto participant = bus::make_participant(bo);
  if (!lease.profile.empty()) {
    std::error_code ignored;
    std::filesystem::remove(lease.profile, ignored);
  }
  // --ros2: the bridge writes on the fusion's own participant, called on the fusion's loop right
  // after each Skeleton / Calibration is written — the ROS topics cost no extra DDS hop.
  std::unique_ptr<nodes::Ros2Bridge> bridge;
  if (o.ros2) {
    nodes::Ros2BridgeParams bp = o.ros2_bridge;
    if (o.ros2_tf_root_only) bp.tf_scope = nodes::TfScope::RootOnly;
    bridge = std::make_unique<nodes::Ros2Bridge>(*participant, model, bp);
    p.on_skeleton = [b = bridge.get()](const bus::Skeleton& s) { b->on_skeleton(s); };
    p.on_calibration = [b = bridge.get()](const bus::Calibration& c) { b->on_calibration(c); };
  }
  nodes::FusionNode node(*participant, std::move(model), map, p);
  // --ros2-imu: ROS 2 drivers' sensor_msgs/Imu, converted on the input's worker, offered to the
  // fusion as if they had come on twistmocap/imu (validated and counted alike).
  std::unique_ptr<nodes::Ros2ImuInput> ros2_input;
  if (imu_map) {
    ros2_input = std::make_unique<nodes::Ros2ImuInput>(*participant, *imu_map, FilterParams{},
                                                       [&node](const bus::ImuSample& s) { node.offer(s); });
    ros2_input->start();
  }
  signals.set([&node] { node.stop(); });
  if (!o.quiet) {
    fmt::print("twistmocap fusion: source {}, strength {}, {} mapped sensors, {} calibration, {}\n", o.source_id,
               o.strength, map.size(), p.auto_calibrate ? "automatic (N-pose, then T-pose)" : "on command",
               describe(bo));
    std::fflush(stdout);
  }
  std::thread timer;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  if (o.duration_s > 0)
    timer = std::thread([&] {
      std::unique_lock lock(m);
      if (!cv.wait_for(lock, std::chrono::duration<double>(o.duration_s), [&] { return done; })) node.stop();
    });
  node.run();
  if (ros2_input) ros2_input->stop();  // no more offers into a node that has stopped
  {
    std::lock_guard lock(m);
    done = true;
  }
  cv.notify_all();
  if (timer.joinable()) timer.join();

  const auto c = node.counters();
  if (!o.stage_stats.empty()) io::write_text_file(o.stage_stats, stage_stats_json(node.stage_stats()));
  if (!o.quiet) {
    fmt::print("twistmocap fusion: {} samples received ({} ignored), {} subject(s)\n", c.samples_received,
               c.samples_ignored, c.subjects.size());
    for (const auto& [id, s] : c.subjects)
      fmt::print("  subject {}: {} skeletons ({} incomplete), {} samples rejected, {}, state {}; calibration of "
                 "source {} at {} ns ({} adopted)\n",
                 id, s.frames, s.frames_incomplete, s.rejected, s.calibrated ? "calibrated" : "not calibrated",
                 nodes::to_string(s.state), s.calibration_source_id, s.calibration_stamp_ns, s.calibrations_adopted);
    if (bridge) {
      const auto& b = bridge->counters();
      fmt::print("  ros2: {} tf, {} tf_static, {} joint_states, {} robot_description written ({} failed); {} "
                 "uncalibrated frames without tf\n",
                 b.tf.written, b.tf_static.written, b.joint_states.written, b.robot_description.written,
                 b.tf.write_failures + b.tf_static.write_failures + b.joint_states.write_failures +
                     b.robot_description.write_failures,
                 b.skipped_uncalibrated);
      if (b.subject_errors) fmt::print("  ros2: {} subject(s) without ROS topics, last: {}\n", b.subject_errors, b.last_error);
    }
    if (ros2_input) fmt::print("{}", nodes::describe(ros2_input->counters()));
  }
  if (o.duration_s > 0 && c.samples_received == 0 && !signals.received()) {
    fmt::print(stderr, "twistmocap fusion: no IMU sample received ({}) in {:g} s\n", describe(bo), o.duration_s);
    return 1;
  }
  return 0;
}

}  // namespace
void register_fusion(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "fusion",
      "The fusion participant: subscribes the IMU samples of any number of subjects, assembles 40 Hz frames, "
      "calibrates (automatically from the N-pose then T-pose still phases, or on command), computes the "
      "kinematics and joint angles, and publishes Skeleton, Calibration (transient local) and Status.");
  auto o = std::make_shared<FusionOptions>();
  add_subject_options(*sub, o->subject_model);  // the same for every subject
  sub->add_option("--source-id", o->source_id, "This fusion participant's id (in every Skeleton/Status)")
      ->capture_default_str();
  sub->add_option("--strength", o->strength,
                  "Skeleton ownership strength: run a standby fusion with a lower value; readers follow the "
                  "strongest live one")
      ->capture_default_str();
  sub->add_flag("--no-auto-calibrate", o->no_auto_calibrate, "Calibrate only on a Command (T-/N-pose start)");
  sub->add_option("--state-dir", o->state_dir,
                  "Keep each subject's calibration in DIR/subject_<id>.calibration (rewritten atomically on every "
                  "change) and restore it at start: a restarted fusion tracks without a new N-/T-pose. A peer's "
                  "latched calibration competes with it: the newest wins (docs/failover.md)");
  sub->add_option("--participant-lease-ms", o->participant_lease_ms,
                  "This participant's discovery lease [ms] (announced every lease/3.5): a killed fusion is dropped "
                  "by Fast DDS readers after it, and only then do they take the standby's skeletons (Cyclone "
                  "readers switch after the Skeleton writer's 300 ms liveliness lease). 0 = the vendor's default "
                  "(10 s Cyclone, 20 s Fast DDS; docs/failover.md). Default: 500 with --strength other than 0 (a "
                  "hot-standby pair), else 0")
      ->check(CLI::Range(0.0, 600000.0));
  sub->add_option("--hold-uncalibrated-ms", o->hold_uncalibrated_ms,
                  "For this long after start, write no uncalibrated skeleton (Status still goes out): a restarted "
                  "primary then takes the skeletons back from its standby only once the standby's calibration has "
                  "reached it. 0 = at once")
      ->check(CLI::Range(0.0, 60000.0))
      ->capture_default_str();
  sub->add_flag("--no-follow-calibration", o->no_follow_calibration,
                "With --strength: do not adopt the newer calibrations that peer fusions publish on "
                "twistmocap/calibration (by default the fusions of a pair use the same calibration)");
  sub->add_flag("--follow-calibration", o->follow_calibration,
                "Adopt peers' newer calibrations also without --strength (default: only in a pair)");
  sub->add_option("--frame-rate", o->frame_rate_hz, "Skeleton rate [Hz]")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  sub->add_option("--max-wait-ms", o->max_wait_ms, "Publish an incomplete frame this long after its time [ms]")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--stale-ms", o->stale_ms, "A sensor silent this long is stale [ms]")
      ->check(CLI::Range(1.0, 10000.0))
      ->capture_default_str();
  sub->add_option("--status-period", o->status_period_s, "Status at least this often [s]")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  sub->add_option("--subject", o->subjects, "Fuse only these subject ids, e.g. 1-10 (repeatable; default all)");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--quiet", o->quiet, "No start and end lines");
  sub->add_option("--stage-stats", o->stage_stats,
                  "At exit, write where the frames' time went inside this process as JSON to this file: for "
                  "frames completed by an arriving sample, its DDS hop (publish → callback), the queue (callback "
                  "→ taken), solve and write; p50/p99/max in µs (twistmocap bench reads it)");
  const std::string g = "ROS 2";
  sub->add_flag("--ros2", o->ros2,
                "Also publish for ROS 2 (docs/ros2.md): rt/tf, rt/tf_static, <ns>/joint_states and "
                "<ns>/robot_description (URDF), from this process (no extra hop)")
      ->group(g);
  sub->add_option("--ros2-namespace", o->ros2_bridge.namespace_pattern,
                  "ROS namespace of a subject; {subject} is replaced by its id")
      ->capture_default_str()
      ->group(g);
  sub->add_option("--ros2-world-frame", o->ros2_bridge.world_frame,
                  "tf parent of every pelvis (e.g. map, odom; default <namespace>/world per subject)")
      ->group(g);
  sub->add_flag("--ros2-tf-root-only", o->ros2_tf_root_only,
                "On rt/tf only world -> pelvis: robot_state_publisher draws the rest from joint_states and the URDF")
      ->group(g);
  sub->add_flag("--ros2-imu", o->ros2_imu,
                "Also take sensor_msgs/Imu from ROS 2 IMU drivers, as the ros2_imu section of --sensors says "
                "(config/sensors/ros2_imu_example.yaml)")
      ->group(g);
  sub->add_option("--partition", o->partition,
                  "Read IMU samples only from this DDS partition (the IMU nodes' --partition, e.g. ward-a), so "
                  "several fusions share the subjects and none receives another's samples; wildcards * ? [ ] "
                  "allowed. Skeleton, Calibration, Status and Command stay in the default partition: every "
                  "echo, dashboard and recorder sees all subjects unchanged. A Command alone does not adopt a "
                  "subject here unless --subject lists it (docs/scale-out.md)")
      ->group("DDS");
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("fusion", [&] { return run_fusion(*o); }); });
}

}  // namespace twistmocap::cli
