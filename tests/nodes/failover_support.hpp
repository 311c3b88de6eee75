#pragma once
// Shared by the failover and fusion-restart process tests: the built CLI as child processes
// (posix_spawn; SIGKILL on demand, SIGTERM + wait at the end), and an in-process reader of
// Skeleton and Calibration that stamps each arrival on the steady clock.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"

#ifndef TWISTMOCAP_CLI
#error "TWISTMOCAP_CLI"
#endif
#ifndef TWISTMOCAP_TEST_DOMAIN_ID
#error "TWISTMOCAP_TEST_DOMAIN_ID"
#endif

extern char** environ;

namespace twistmocap::failover_test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline const std::string kDomain = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID);

inline std::string vendor_name(bus::Vendor v) { return v == bus::Vendor::FastDds ? "fastdds" : "cyclone"; }

/// A child process of the CLI; killed (SIGKILL) if still running at destruction.
class Process {
 public:
  Process(const std::vector<std::string>& args, const fs::path& log) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> argv{const_cast<char*>(TWISTMOCAP_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, TWISTMOCAP_CLI, &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() { kill_now(); }
  bool running() const { return pid_ > 0; }
  /// SIGKILL (no goodbye on the wire: the failover case) and reap.
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
    killed_any = true;
  }
  /// SIGTERM, then wait up to `grace` (then SIGKILL); returns the output.
  std::string stop(std::chrono::milliseconds grace = 5s) {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      const auto end = Clock::now() + grace;
      int status = 0;
      while (::waitpid(pid_, &status, WNOHANG) == 0) {
        if (Clock::now() > end) {
          kill_now();
          break;
        }
        std::this_thread::sleep_for(20ms);  // a child's exit has no fd to wait on without pidfd
      }
      pid_ = -1;
    }
    return output();
  }
  std::string output() const {
    std::ifstream f(log_);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static inline bool killed_any = false;

 private:
  pid_t pid_ = -1;
  fs::path log_;
};

struct Arrival {
  Clock::time_point at;
  bus::Skeleton skeleton;
};

/// Skeleton (best effort, as a dashboard) and Calibration readers on one participant.
class Watcher {
 public:
  explicit Watcher(bus::Vendor vendor) {
    bus::BusOptions o;
    o.vendor = vendor;
    o.domain_id = TWISTMOCAP_TEST_DOMAIN_ID;
    o.discovery = bus::Discovery::Localhost;
    o.name = "failover_watcher";
    participant_ = bus::make_participant(o);
    bus::ReaderOptions<bus::Skeleton> so;
    so.qos = bus::QosProfile::SkeletonBestEffort;
    so.on_sample = [this](const bus::Skeleton& s) {
      const auto now = Clock::now();
      {
        std::lock_guard lock(mutex_);
        skeletons_.push_back({now, s});
      }
      cv_.notify_all();
    };
    skeleton_reader_ = participant_->make_reader<bus::Skeleton>(so);
    bus::ReaderOptions<bus::Calibration> co;
    co.on_sample = [this](const bus::Calibration& c) {
      {
        std::lock_guard lock(mutex_);
        calibrations_.push_back(c);
      }
      cv_.notify_all();
    };
    calibration_reader_ = participant_->make_reader<bus::Calibration>(co);
  }
  ~Watcher() {
    calibration_reader_.reset();
    skeleton_reader_.reset();
  }
  /// Waits until pred(skeletons, calibrations) holds.
  bool wait(const std::function<bool(const std::vector<Arrival>&, const std::vector<bus::Calibration>&)>& pred,
            std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return pred(skeletons_, calibrations_); });
  }
  std::vector<Arrival> skeletons() const {
    std::lock_guard lock(mutex_);
    return skeletons_;
  }
  std::vector<bus::Calibration> calibrations() const {
    std::lock_guard lock(mutex_);
    return calibrations_;
  }

 private:
  std::unique_ptr<bus::Participant> participant_;
  std::unique_ptr<bus::Reader<bus::Skeleton>> skeleton_reader_;
  std::unique_ptr<bus::Reader<bus::Calibration>> calibration_reader_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Arrival> skeletons_;
  std::vector<bus::Calibration> calibrations_;
};

/// Largest difference of the valid ISB angles of two skeletons [deg] (+inf if none compared).
inline double largest_angle_difference(const bus::Skeleton& a, const bus::Skeleton& b) {
  double worst = -1.0;
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    const auto &x = a.joints[j], &y = b.joints[j];
    if (!x.isb_valid || !y.isb_valid) continue;
    worst = std::max({worst, std::abs(x.isb_first_deg - y.isb_first_deg), std::abs(x.isb_second_deg - y.isb_second_deg),
                      std::abs(x.isb_third_deg - y.isb_third_deg)});
  }
  return worst < 0.0 ? INFINITY : worst;
}

// The IMU's motion (`--motion still --loop --still-start-s 2 --calibration-still 1.5`): N-pose
// 2 + 1.5 s, 1.2 s to the T-pose, T-pose 1.5 s, 1.2 s back, then N-pose 1 + 5 s: 13.4 s a
// loop. The posture is the N-pose, unchanging, from 7.4 s to 3.5 s of the next loop; the first
// automatic calibration completes at the T-pose's end (6.2 s).
inline constexpr double kLoopS = 13.4;
inline double motion_time_s(std::int64_t stamp_ns, std::int64_t epoch_ns) {
  return std::fmod(static_cast<double>(stamp_ns - epoch_ns) * 1e-9, kLoopS);
}
/// In the still N-pose with at least 1.8 s of it left (a failover fits in, with margin). The
/// start keeps 0.8 s from the transition's end at 7.4 s: the IMU's loop restarts on its tick,
/// so over the bench's ~12 loops this computed motion time drifts by up to a few ticks a loop.
inline bool kill_window(double t) { return t > 8.2 || t < 1.7; }
inline bool in_still_n_pose(double t) { return t > 8.15 || t < 3.45; }

inline std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// `twistmocap imu` on the looping still motion, from `epoch_ns`.
inline std::vector<std::string> imu_args(bus::Vendor v, std::int64_t epoch_ns, double duration_s) {
  return {"imu",      "--dds",          vendor_name(v), "--domain",           kDomain, "--source", "quaternion",
          "--motion", "still",          "--loop",       "--still-start-s",    "2",     "--calibration-still",
          "1.5",      "--epoch-ns",     std::to_string(epoch_ns), "--duration", std::to_string(duration_s),
          "--quiet"};
}

inline std::vector<std::string> fusion_args(bus::Vendor v, std::uint32_t source, std::int32_t strength,
                                            std::vector<std::string> more = {}) {
  std::vector<std::string> a = {"fusion",   "--dds",        vendor_name(v),         "--domain", kDomain,
                                "--source-id", std::to_string(source), "--strength", std::to_string(strength)};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

struct Percentiles {
  double median = 0, p90 = 0, max = 0;
};
inline Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1)]; };
  p.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  p.p90 = at(0.9);
  p.max = v.back();
  return p;
}

}  // namespace twistmocap::failover_test
