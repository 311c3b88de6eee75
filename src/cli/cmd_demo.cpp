// twistmocap demo: the whole distributed pipeline on this machine, on loopback, in an
// isolated domain — the main job a newcomer runs. Starts, as separate processes,
//   twistmocap fusion   (calibrates automatically from the motion's still N-/T-pose)
//   twistmocap imu      (a simulated subject: raw gyro/acc/mag → onboard filter → 40 Hz)
//   twistmocap echo     (the live terminal view)
// and, in this process, a recorder of the skeleton stream. At the end it prints the accuracy
// of every joint angle against the simulated truth (the paper's Table I form) and a latency
// summary (IMU sample written → skeleton received). With --record the same process also records
// every topic to a session file (nodes/recorder_node.hpp).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "child_process.hpp"
#include "cli_enums.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/metrics/accuracy.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/recorder_node.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;
constexpr std::int64_t kFramePeriodNs = 25'000'000;  // 40 Hz
constexpr double kDemoHeightM = 1.75;                 // the fusion's default body (subject_options.hpp)

struct DemoOptions {
  std::string motion = "full_body";
  std::optional<bus::Vendor> vendor, fusion_vendor, echo_vendor;
  nodes::ImuSource source = nodes::ImuSource::Raw;
  std::string noise = "mpu9250_cal";
  Placement placement = Placement::Random;
  std::uint64_t seed = 1;
  std::optional<int> domain;
  bool ros2 = false;
  bus::Discovery discovery = bus::Discovery::Localhost;
  std::string interface_address;
  bool quiet = false;
  double min_range_deg = 10.0;
  std::string record;  ///< --record: the session file (empty: none)
  bool dashboard = false;  ///< --dashboard: also the web dashboard; the motion loops until Ctrl-C
  int dashboard_port = 8765;
  std::string dashboard_bind = "127.0.0.1";
};

struct Recorded {
  std::int64_t stamp_ns;
  bool calibrated;
  bus::Skeleton skeleton;
};

/// What the recorder received; written under the Wakeup's lock, read after the reader is gone.
struct Recording {
  std::vector<Recorded> frames;
  nodes::StreamStats stats;
  std::int64_t last_stamp_ns = 0;
};

/// Truth and estimate of every angle over the recorded frames after the calibration poses;
/// prints the table and returns how many angles it showed.
std::size_t print_accuracy(const MotionSource& motion, const Recording& rec, std::int64_t epoch_ns,
                           double min_range_deg, const std::string& log_dir) {
  const double duration_s = motion.duration_s();
  double settle_s = 0.0;
  for (const auto& ph : motion.phases())
    if (ph.label == "n_pose" || ph.label == "t_pose") settle_s = std::max(settle_s, ph.end_s);
  settle_s += 1.0;  // calibration happens on the still poses; evaluate the movements after them
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> curves;  // name → (truth, est)
  std::vector<std::string> order;
  auto curve = [&](const std::string& key) -> auto& {
    auto [it, fresh] = curves.try_emplace(key);
    if (fresh) order.push_back(key);
    return it->second;
  };
  std::size_t used = 0;
  for (const auto& r : rec.frames) {
    const double t = static_cast<double>(r.stamp_ns - epoch_ns) * 1e-9;
    if (t < settle_s || t > duration_s || !r.calibrated) continue;
    ++used;
    const BodyState truth = motion.state(t);
    const IsbAngles isb = isb_angles(truth.parent_R_child);
    const InterSegmentAngles inter = inter_segment_angles(truth.parent_R_child);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto jid = static_cast<JointId>(j);
      const auto& js = r.skeleton.joints[j];
      const IsbJointView v = isb_joint(isb, jid);
      const double est[3] = {js.isb_first_deg, js.isb_second_deg, js.isb_third_deg};
      for (int c = 0; c < 3; ++c) {
        auto& [tr, es] = curve(std::string(name(jid)) + " " + std::string(v.names[c]));
        tr.push_back(v.deg[c]);
        es.push_back(js.isb_valid && !v.gimbal_lock && !js.isb_gimbal_lock ? est[c] : NAN);
      }
      if (const double* ia = inter_segment_angle(inter, jid)) {
        auto& [tr, es] = curve(std::string(name(jid)) + " inter-segment");
        tr.push_back(*ia);
        es.push_back(js.inter_segment_valid ? js.inter_segment_deg : NAN);
      }
    }
  }
  fmt::print("\n== Accuracy against the simulated truth ({} frames after the calibration poses; angles "
             "that moved ≥ {:.0f}°) ==\n",
             used, min_range_deg);
  fmt::print("  {:<34} {:>7} {:>9} {:>9} {:>8} {:>7}\n", "angle", "range°", "MAD°", "RMSE°", "r", "n");
  std::size_t shown = 0;
  for (const auto& key : order) {
    const auto& [tr, es] = curves[key];
    const AngleAccuracy a = compare_angles(tr, es);
    if (a.truth_range_deg < min_range_deg) continue;
    ++shown;
    fmt::print("  {:<34} {:7.1f} {:9.2f} {:9.2f} {:8.4f} {:7}\n", key, a.truth_range_deg, a.mean_abs_diff_deg,
               a.rmse_deg, a.correlation, a.samples);
  }
  if (shown == 0) fmt::print("  (no calibrated frames were received — see {}/*.log)\n", log_dir);
  fmt::print("  (paper Table I, real subjects vs optical mocap: elbow 1.5–2.6°, knee 3.1–4.2° mean difference, "
             "r 0.90–0.96)\n");
  return shown;
}

void print_latency(const nodes::StreamStats& stats, const std::string& log_dir) {
  const auto& lat = stats.latency();
  fmt::print("\n== Latency: IMU sample written → skeleton received (this host, separate processes) ==\n");
  fmt::print("  frames {}, lost {}, rate {:.2f} Hz, p50 {:.0f} µs, p99 {:.0f} µs, max {:.0f} µs\n", stats.frames(),
             stats.missing(), stats.rate_hz(), static_cast<double>(lat.percentile(0.5)) / 1e3,
             static_cast<double>(lat.percentile(0.99)) / 1e3, static_cast<double>(lat.max()) / 1e3);
  fmt::print("  logs: {}\n", log_dir);
}

int run_demo(const DemoOptions& o) {
  // Signals and child exits wake the waits below; installed before any thread exists.
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); }, [&wake] { wake.notify(); });
  const bus::Vendor vendor = o.vendor.value_or(bus::default_vendor());
  const bus::Vendor v_fusion = o.fusion_vendor.value_or(vendor);
  const bus::Vendor v_echo = o.echo_vendor.value_or(vendor);
  const auto motion = make_builtin_motion(o.motion);  // --motion is checked at parsing
  const double duration_s = motion->duration_s();
  // With --ros2 the default is the domain ROS 2 nodes use ($ROS_DOMAIN_ID, else 0), so that RViz or
  // Foxglove started with defaults sees the subject; otherwise an isolated domain.
  const int domain = o.domain ? *o.domain
                     : o.ros2 ? bus::ros_domain_id_from_environment().value_or(0)
                              : 200 + static_cast<int>(::getpid() % 30);
  const std::string d = std::to_string(domain);
  const std::string exe = self_executable();
  const std::string vi(bus::name(vendor)), vf(bus::name(v_fusion)), ve(bus::name(v_echo));
  const std::string source(name_in(kImuSourceNames, o.source)), placement(name_in(kPlacementNames, o.placement));

  fmt::print("twistmocap demo: motion '{}' ({:.0f} s, starts with the still N-pose and T-pose), {} sensors, "
             "{} input{}\n  processes: imu ({}) → fusion ({}) → echo ({}), DDS domain {}, {}\n",
             o.motion, duration_s, placement, source, o.source == nodes::ImuSource::Raw ? ", noise " + o.noise : "",
             vi, vf, ve, domain,
             o.discovery == bus::Discovery::Localhost ? std::string("loopback only")
                                                      : fmt::format("{} discovery on {}", bus::name(o.discovery),
                                                                    o.interface_address));
  if (o.ros2)
    fmt::print("  ROS 2: rt/tf, rt/tf_static, /twistmocap/subject1/joint_states and "
               "/twistmocap/subject1/robot_description on ROS_DOMAIN_ID {} (frames twistmocap/subject1/…)\n",
               domain);
  fmt::print("\n");
  std::fflush(stdout);

  // The recorder: this process's own participant, reliable reader of the skeleton stream.
  bus::BusOptions bo;
  bo.vendor = v_echo;
  bo.domain_id = domain;
  bo.discovery = o.discovery;
  bo.interface_address = o.interface_address;
  bo.name = "twistmocap-demo-recorder";
  try {
    bus::validate(bo);
  } catch (const bus::BusError& e) {
    throw std::invalid_argument(e.what());  // a usage error: exit 2
  }
  // Every child joins the bus as the recorder does.
  std::vector<std::string> bus_args = {"--domain", d, "--discovery", std::string(bus::name(o.discovery))};
  if (!o.interface_address.empty()) bus_args.insert(bus_args.end(), {"--interface", o.interface_address});
  auto with_bus = [&](std::vector<std::string> args) {
    args.insert(args.end(), bus_args.begin(), bus_args.end());
    return args;
  };
  auto participant = bus::make_participant(bo);
  Recording rec;
  std::int64_t first_pass_end_ns = 0;  // set once the epoch is known, before the IMU starts
  bus::ReaderOptions<bus::Skeleton> ro;
  ro.qos = bus::QosProfile::SkeletonReliable;
  ro.on_sample = [&](const bus::Skeleton& k) {
    const std::int64_t now = nodes::realtime_ns();
    wake.update([&] {
      // With --dashboard the motion loops for as long as the clinician watches: the accuracy
      // table needs the first pass only, so later frames are counted, not kept.
      if (!first_pass_end_ns || k.frame_stamp_ns <= first_pass_end_ns) rec.frames.push_back({k.frame_stamp_ns, k.calibrated, k});
      rec.stats.add(k.frame_sequence, now, now - k.first_sample_publish_stamp_ns);
      rec.last_stamp_ns = std::max(rec.last_stamp_ns, k.frame_stamp_ns);
    });
  };
  auto reader = participant->make_reader<bus::Skeleton>(ro);
  // --record: every topic into a session file, on this process's participant (ready before the
  // IMU process starts; docs/recording.md).
  std::unique_ptr<nodes::RecorderNode> recorder;
  if (!o.record.empty()) {
    nodes::RecorderNodeParams rp;
    rp.path = o.record;
    rp.ros2 = o.ros2;
    rp.metadata.subject_ids = {1};
    rp.metadata.height_m = kDemoHeightM;
    rp.metadata.body_model_yaml = nodes::body_model_yaml(kDemoHeightM);
    rp.metadata.sensor_map_yaml = nodes::sensor_map_yaml(default_sensor_map());
    rp.metadata.trials = {o.motion};
    rp.metadata.notes = fmt::format("twistmocap demo: motion {}, {} input, noise {}, {} placement, seed {}", o.motion,
                                    source, o.noise, placement, o.seed);
    try {
      recorder = std::make_unique<nodes::RecorderNode>(*participant, rp);
    } catch (const io::McapWriteError& e) {
      fmt::print(stderr, "twistmocap demo: cannot write {}\n", e.what());
      return 1;
    }
    recorder->start();
  }

  const std::string log_dir = "/tmp/twistmocap-demo-" + std::to_string(::getpid());
  std::filesystem::create_directories(log_dir);
  std::vector<std::string> fusion_args = with_bus({exe, "fusion", "--dds", vf});
  if (o.ros2) fusion_args.push_back("--ros2");
  ChildProcess fusion(fusion_args, {ChildProcess::Output::File, log_dir + "/fusion.log", {}});
  // Motion time 0 two seconds from now, on a frame tick: every process has discovered the
  // others by then, and the recorder knows which motion time each frame stamp is.
  ChildProcess dashboard;
  if (o.dashboard) {
    const std::string url_file = log_dir + "/dashboard.url";
    dashboard = ChildProcess(with_bus({exe, "dashboard", "--dds", ve, "--bind", o.dashboard_bind, "--port",
                                       std::to_string(o.dashboard_port), "--url-file", url_file, "--record-dir",
                                       log_dir + "/sessions", "--quiet"}),
                             {ChildProcess::Output::File, log_dir + "/dashboard.log", {}});
    std::string url;
    for (int i = 0; i < 100 && url.empty(); ++i) {
      if (dashboard.poll()) break;
      std::ifstream f(url_file);
      std::getline(f, url);
      if (url.empty()) std::this_thread::sleep_for(50ms);
    }
    if (url.empty()) {
      fmt::print(stderr, "twistmocap demo: the dashboard did not start (port {} in use?); see {}/dashboard.log\n",
                 o.dashboard_port, log_dir);
      return 1;
    }
    fmt::print("  dashboard: open {} in a browser (operator link: it may calibrate and record)\n"
               "  the motion repeats until Ctrl-C; the accuracy table is of its first pass\n\n",
               url);
    std::fflush(stdout);
  }
  const std::int64_t epoch = (nodes::realtime_ns() / kFramePeriodNs + 80) * kFramePeriodNs;
  if (o.dashboard)
    wake.update([&] { first_pass_end_ns = epoch + static_cast<std::int64_t>((duration_s + 1.0) * 1e9); });
  ChildProcess echo;
  if (!o.quiet) {
    std::vector<std::string> echo_args = {exe, "echo", "--dds", ve};
    if (!o.dashboard) echo_args.insert(echo_args.end(), {"--duration", std::to_string(static_cast<int>(duration_s + 6))});
    echo = ChildProcess(with_bus(echo_args), {ChildProcess::Output::Inherit, {}, {}});
  }
  std::vector<std::string> imu_args = {exe, "imu", "--dds", vi, "--motion", o.motion, "--source", source, "--noise",
                                       o.noise, "--placement", placement, "--seed", std::to_string(o.seed),
                                       "--epoch-ns", std::to_string(epoch), "--quiet"};
  if (o.dashboard) imu_args.push_back("--loop");
  ChildProcess imu(with_bus(imu_args), {ChildProcess::Output::File, log_dir + "/imu.log", {}});

  // Until the IMU process has played the motion (or the fusion process died, or a signal); with
  // the dashboard until a signal.
  std::optional<int> imu_rc, fusion_rc;
  const double run_s = o.dashboard ? 7.0 * 24 * 3600 : duration_s + 30.0;
  wake.wait_until(std::chrono::steady_clock::now() + std::chrono::duration<double>(run_s), [&] {
    imu_rc = imu.poll();
    fusion_rc = fusion.poll();
    return imu_rc || fusion_rc;
  });
  if (fusion_rc && !imu_rc)
    fmt::print(stderr, "twistmocap demo: the fusion process ended early (exit {}); see {}/fusion.log\n", *fusion_rc,
               log_dir);
  // The skeletons of the last samples are still on their way: wait for the frame one tick before
  // the motion's end (the last whole frame), not for a guessed time.
  if (imu_rc == 0) {
    const auto ticks = static_cast<std::int64_t>(std::floor(duration_s * 1e9 / static_cast<double>(kFramePeriodNs)));
    const std::int64_t last_frame = epoch + (ticks - 1) * kFramePeriodNs;
    wake.wait_for(2s, [&] { return rec.last_stamp_ns >= last_frame; });
  }
  imu.stop();
  echo.stop();
  fusion.stop();
  dashboard.stop();
  if (recorder) {
    recorder->stop();
    recorder->join();
    fmt::print("\n== Recorded to {} ==\n{}", o.record, nodes::format_counters(recorder->counters()));
    if (!recorder->error().empty()) {
      fmt::print(stderr, "twistmocap demo: recording failed: {}\n", recorder->error());
      return 1;
    }
    recorder.reset();
  }
  reader.reset();
  participant.reset();
  if (imu_rc && *imu_rc != 0) {
    fmt::print(stderr, "twistmocap demo: the IMU process failed (exit {}); see {}/imu.log\n", *imu_rc, log_dir);
    return 1;
  }
  const std::size_t shown = print_accuracy(*motion, rec, epoch, o.min_range_deg, log_dir);
  print_latency(rec.stats, log_dir);
  return (shown > 0 && (o.dashboard || !wake.stop_requested())) ? 0 : 1;
}

}  // namespace

void register_demo(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DemoOptions>();
  auto* sub = app.add_subcommand(
      "demo",
      "Run the whole pipeline on this machine, on loopback, in an isolated DDS domain: a simulated\n"
      "subject's IMU node, the fusion participant and the live view as separate processes, one of\n"
      "the paper's protocols including the calibration pose; ends with the accuracy table against\n"
      "the simulated truth and a latency summary. Nothing to configure.");
  sub->add_option("--motion", o->motion, "Built-in motion")
      ->check(CLI::IsMember(builtin_motion_names()))
      ->capture_default_str();
  add_vendor_option(*sub, "--dds", o->vendor, "DDS vendor of all processes (default: $TWISTMOCAP_DDS, else fastdds)");
  add_vendor_option(*sub, "--fusion-dds", o->fusion_vendor, "Vendor of the fusion process only (cross-vendor demo)");
  add_vendor_option(*sub, "--echo-dds", o->echo_vendor, "Vendor of the live view only");
  enum_names(sub->add_option("--source", o->source,
                             "IMU node input: raw (simulated gyro/acc/mag through the onboard filter) | quaternion "
                             "(true orientations)"),
             kImuSourceNames, name_in(kImuSourceNames, o->source));
  sub->add_option("--noise", o->noise, "Sensor noise profile (raw source)")
      ->check(CLI::IsMember(noise_names()))
      ->capture_default_str();
  enum_names(sub->add_option("--placement", o->placement, "Sensor placement: tidy | random (any mount orientation)"),
             kPlacementNames, name_in(kPlacementNames, o->placement));
  sub->add_option("--seed", o->seed, "Seed of the noise and of random placement")->capture_default_str();
  sub->add_option("--domain", o->domain,
                  "DDS domain id (default: 200 + pid mod 30, an isolated domain; with --ros2 $ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  sub->add_flag("--ros2", o->ros2,
                "The fusion also publishes for ROS 2 (fusion --ros2): tf, tf_static, joint_states and robot_description "
                "of subject 1 under /twistmocap/subject1 (docs/ros2.md)");
  enum_names(sub->add_option("--discovery", o->discovery,
                             "How the processes find each other: localhost (loopback only, default) | subnet "
                             "(multicast on --interface, e.g. for ROS 2 tools on the network)"),
             kDiscoveryNames, bus::name(o->discovery));
  sub->add_option("--interface", o->interface_address, "IPv4 address of the interface (subnet discovery)");
  sub->add_flag("--quiet", o->quiet, "No live view, only the final tables");
  sub->add_flag("--dashboard", o->dashboard,
                "Also run the web dashboard (docs/dashboard.md) and print its link; the motion then repeats "
                "until Ctrl-C");
  sub->add_option("--dashboard-port", o->dashboard_port, "The dashboard's TCP port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  sub->add_option("--dashboard-bind", o->dashboard_bind, "The dashboard's address (default loopback only)")
      ->capture_default_str();
  sub->add_option("--record", o->record,
                  "Also record every topic of the run to this session file (.mcap, docs/recording.md)");
  sub->callback([o, &exit_code] { exit_code = guarded("demo", [&] { return run_demo(*o); }); });
}

}  // namespace twistmocap::cli
