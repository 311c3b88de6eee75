// twistmocap demo: the whole distributed pipeline on this machine, on loopback, in an
// isolated domain — the main job a newcomer runs. Starts, as separate processes,
//   twistmocap fusion   (calibrates automatically from the motion's still N-/T-pose)
//   twistmocap imu      (a simulated subject: raw gyro/acc/mag → onboard filter → 40 Hz)
//   twistmocap echo     (the live terminal view)
// and, in this process, a recorder of the skeleton stream. At the end it prints the accuracy
// of every joint angle against the simulated truth (the paper's Table I form) and a latency
// summary (IMU sample written → skeleton received).

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "commands.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/metrics/accuracy.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/sim/noise_model.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;
std::atomic<bool> g_demo_stop{false};
void on_demo_signal(int) { g_demo_stop = true; }

struct Recorded {
  std::int64_t stamp_ns;
  bool calibrated;
  bus::Skeleton skeleton;
};

struct Row {
  std::string name;
  AngleAccuracy acc;
};

}  // namespace

void register_demo(CLI::App& app, int& exit_code) {
  struct Opts {
    std::string motion = "full_body";
    std::string dds;
    std::string fusion_dds, echo_dds;
    std::string source = "raw";
    std::string noise = "mpu9250_cal";
    std::string placement = "random";
    std::uint64_t seed = 1;
    int domain = -1;
    bool quiet = false;
    double min_range_deg = 10.0;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "demo",
      "Run the whole pipeline on this machine, on loopback, in an isolated DDS domain: a simulated\n"
      "subject's IMU node, the fusion participant and the live view as separate processes, one of\n"
      "the paper's protocols including the calibration pose; ends with the accuracy table against\n"
      "the simulated truth and a latency summary. Nothing to configure.");
  sub->add_option("--motion", o->motion, "Built-in motion: " + [] {
    std::string s;
    for (auto n : builtin_motion_names()) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
  }())->capture_default_str();
  sub->add_option("--dds", o->dds, "DDS vendor of all processes: fastdds | cyclone (default: $TWISTMOCAP_DDS, else fastdds)");
  sub->add_option("--fusion-dds", o->fusion_dds, "Vendor of the fusion process only (cross-vendor demo)");
  sub->add_option("--echo-dds", o->echo_dds, "Vendor of the live view only");
  sub->add_option("--source", o->source, "IMU node input: raw (simulated gyro/acc/mag through the onboard filter) | quaternion (true orientations)")
      ->check(CLI::IsMember({"raw", "quaternion"}))
      ->capture_default_str();
  sub->add_option("--noise", o->noise, "Sensor noise profile (raw source)")->capture_default_str();
  sub->add_option("--placement", o->placement, "Sensor placement: tidy | random (any mount orientation)")
      ->check(CLI::IsMember({"tidy", "random"}))
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of the noise and of random placement")->capture_default_str();
  sub->add_option("--domain", o->domain, "DDS domain id (default: 200 + pid mod 30, an isolated domain)")
      ->check(CLI::Range(0, 232));
  sub->add_flag("--quiet", o->quiet, "No live view, only the final tables");
  sub->callback([o, &exit_code] {
    ::signal(SIGINT, on_demo_signal);
    ::signal(SIGTERM, on_demo_signal);
    const bus::Vendor vendor = o->dds.empty() ? bus::default_vendor() : bus::parse_vendor(o->dds);
    const bus::Vendor v_fusion = o->fusion_dds.empty() ? vendor : bus::parse_vendor(o->fusion_dds);
    const bus::Vendor v_echo = o->echo_dds.empty() ? vendor : bus::parse_vendor(o->echo_dds);
    if (!noise_profile(o->noise)) throw CLI::ValidationError("--noise", "unknown noise profile '" + o->noise + "'");
    const auto motion = make_builtin_motion(o->motion);  // throws for an unknown name
    const double duration_s = motion->duration_s();
    const int domain = o->domain >= 0 ? o->domain : 200 + static_cast<int>(::getpid() % 30);
    const std::string d = std::to_string(domain);
    const std::string exe = self_executable();
    const std::string vi(bus::name(vendor)), vf(bus::name(v_fusion)), ve(bus::name(v_echo));

    std::printf("twistmocap demo: motion '%s' (%.0f s, starts with the still N-pose and T-pose), %s sensors, "
                "%s input%s\n  processes: imu (%s) → fusion (%s) → echo (%s), DDS domain %d, loopback only\n\n",
                o->motion.c_str(), duration_s, o->placement.c_str(), o->source.c_str(),
                o->source == "raw" ? (", noise " + o->noise).c_str() : "", vi.c_str(), vf.c_str(), ve.c_str(), domain);
    std::fflush(stdout);

    // The recorder: this process's own participant, reliable reader of the skeleton stream.
    bus::BusOptions bo;
    bo.vendor = v_echo;
    bo.domain_id = domain;
    bo.name = "twistmocap-demo-recorder";
    auto participant = bus::make_participant(bo);
    std::mutex m;
    std::vector<Recorded> recorded;
    nodes::StreamStats stats;
    bus::ReaderOptions<bus::Skeleton> ro;
    ro.qos = bus::QosProfile::SkeletonReliable;
    ro.on_sample = [&](const bus::Skeleton& k) {
      const std::int64_t now = nodes::realtime_ns();
      std::lock_guard lk(m);
      recorded.push_back({k.frame_stamp_ns, k.calibrated, k});
      stats.add(k.frame_sequence, now, now - k.first_sample_publish_stamp_ns);
    };
    auto reader = participant->make_reader<bus::Skeleton>(ro);

    const std::string log_dir = "/tmp/twistmocap-demo-" + std::to_string(::getpid());
    std::filesystem::create_directories(log_dir);
    ChildProcess fusion({exe, "fusion", "--dds", vf, "--domain", d},
                        {ChildProcess::Output::File, log_dir + "/fusion.log", {}});
    // Motion time 0 two seconds from now, on a frame tick: every process has discovered the
    // others by then, and the recorder knows which motion time each frame stamp is.
    const std::int64_t period = 25'000'000;
    const std::int64_t epoch = (nodes::realtime_ns() / period + 80) * period;
    ChildProcess echo;
    if (!o->quiet) {
      echo = ChildProcess({exe, "echo", "--dds", ve, "--domain", d, "--duration",
                           std::to_string(static_cast<int>(duration_s + 6))},
                          {ChildProcess::Output::Inherit, {}, {}});
    }
    ChildProcess imu({exe, "imu", "--dds", vi, "--domain", d, "--motion", o->motion, "--source", o->source,
                      "--noise", o->noise, "--placement", o->placement, "--seed", std::to_string(o->seed),
                      "--epoch-ns", std::to_string(epoch), "--quiet"},
                     {ChildProcess::Output::File, log_dir + "/imu.log", {}});
    const auto limit = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s + 30.0);
    std::optional<int> imu_rc;
    while (!g_demo_stop && std::chrono::steady_clock::now() < limit) {
      if ((imu_rc = imu.poll())) break;
      if (auto f = fusion.poll()) {
        std::fprintf(stderr, "twistmocap demo: the fusion process ended early (exit %d); see %s/fusion.log\n", *f,
                     log_dir.c_str());
        break;
      }
      std::this_thread::sleep_for(50ms);
    }
    std::this_thread::sleep_for(300ms);  // the last frames in flight
    imu.stop();
    if (!o->quiet) echo.stop();
    fusion.stop();
    reader.reset();
    participant.reset();
    if (imu_rc && *imu_rc != 0) {
      std::fprintf(stderr, "twistmocap demo: the IMU process failed (exit %d); see %s/imu.log\n", *imu_rc,
                   log_dir.c_str());
      exit_code = 1;
      return;
    }

    // ---- accuracy against the simulated truth ----
    double settle_s = 0.0;
    for (const auto& ph : motion->phases())
      if (ph.label == "n_pose" || ph.label == "t_pose") settle_s = std::max(settle_s, ph.end_s);
    settle_s += 1.0;  // calibration happens on the still poses; evaluate the movements after them
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> curves;  // name → (truth, est)
    std::vector<std::string> order;
    std::size_t used = 0;
    for (const auto& r : recorded) {
      const double t = static_cast<double>(r.stamp_ns - epoch) * 1e-9;
      if (t < settle_s || t > duration_s || !r.calibrated) continue;
      ++used;
      const BodyState truth = motion->state(t);
      const IsbAngles isb = isb_angles(truth.parent_R_child);
      const InterSegmentAngles inter = inter_segment_angles(truth.parent_R_child);
      for (std::size_t j = 0; j < kJointCount; ++j) {
        const auto jid = static_cast<JointId>(j);
        const auto& js = r.skeleton.joints[j];
        const IsbJointView v = isb_joint(isb, jid);
        const double est[3] = {js.isb_first_deg, js.isb_second_deg, js.isb_third_deg};
        for (int c = 0; c < 3; ++c) {
          const std::string key = std::string(name(jid)) + " " + std::string(v.names[c]);
          auto [it, fresh] = curves.try_emplace(key);
          if (fresh) order.push_back(key);
          it->second.first.push_back(v.deg[c]);
          it->second.second.push_back(js.isb_valid && !v.gimbal_lock && !js.isb_gimbal_lock ? est[c] : NAN);
        }
        if (const double* ia = inter_segment_angle(inter, jid)) {
          const std::string key = std::string(name(jid)) + " inter-segment";
          auto [it, fresh] = curves.try_emplace(key);
          if (fresh) order.push_back(key);
          it->second.first.push_back(*ia);
          it->second.second.push_back(js.inter_segment_valid ? js.inter_segment_deg : NAN);
        }
      }
    }
    std::printf("\n== Accuracy against the simulated truth (%zu frames after the calibration poses; angles "
                "that moved ≥ %.0f°) ==\n", used, o->min_range_deg);
    std::printf("  %-34s %7s %9s %9s %8s %7s\n", "angle", "range°", "MAD°", "RMSE°", "r", "n");
    std::size_t shown = 0;
    for (const auto& key : order) {
      const auto& [tr, es] = curves[key];
      const AngleAccuracy a = compare_angles(tr, es);
      if (a.truth_range_deg < o->min_range_deg) continue;
      ++shown;
      std::printf("  %-34s %7.1f %9.2f %9.2f %8.4f %7zu\n", key.c_str(), a.truth_range_deg, a.mean_abs_diff_deg,
                  a.rmse_deg, a.correlation, a.samples);
    }
    if (shown == 0) std::printf("  (no calibrated frames were received — see %s/*.log)\n", log_dir.c_str());
    std::printf("  (paper Table I, real subjects vs optical mocap: elbow 1.5–2.6°, knee 3.1–4.2° mean difference, "
                "r 0.90–0.96)\n");

    // ---- latency ----
    const auto& lat = stats.latency();
    std::printf("\n== Latency: IMU sample written → skeleton received (this host, separate processes) ==\n");
    std::printf("  frames %llu, lost %llu, rate %.2f Hz, p50 %.0f µs, p99 %.0f µs, max %.0f µs\n",
                static_cast<unsigned long long>(stats.frames()), static_cast<unsigned long long>(stats.missing()),
                stats.rate_hz(), lat.percentile(0.5) / 1e3, lat.percentile(0.99) / 1e3, lat.max() / 1e3);
    std::printf("  logs: %s\n", log_dir.c_str());
    exit_code = (shown > 0 && !g_demo_stop) ? 0 : 1;
  });
}

}  // namespace twistmocap::cli
