#pragma once
// Helpers for the process tests of IMU restarts and clock offsets (imu_restart_test.cpp,
// clock_offset_process_test.cpp): the built CLI as child processes (killable with SIGKILL), and
// a loopback Skeleton reader in the test that keeps each frame with its arrival time.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nodes_test_support.hpp"
#include "twistmocap/bus/messages.hpp"
#include "twistmocap/nodes/clock.hpp"

#ifndef TWISTMOCAP_CLI
#error "TWISTMOCAP_CLI"
#endif

extern char** environ;

namespace twistmocap::nodes::test {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The CLI to run: this build's, or for the controls another one (a build without the change
/// under test) from the environment: TWISTMOCAP_TEST_FUSION_CLI for `fusion` processes.
inline std::string cli_for(const std::string& command) {
  if (command == "fusion")
    if (const char* e = std::getenv("TWISTMOCAP_TEST_FUSION_CLI"); e && *e) return e;
  return TWISTMOCAP_CLI;
}

/// One CLI process, stdout / stderr to files; SIGKILLed if still running when destroyed.
class CliProcess {
 public:
  CliProcess(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag)
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    const std::string exe = cli_for(args.empty() ? "" : args.front());
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  CliProcess(const CliProcess&) = delete;
  CliProcess& operator=(const CliProcess&) = delete;
  ~CliProcess() { kill9(); }
  bool running() const { return pid_ > 0; }
  /// SIGKILL and reap; returns the wall time of the kill (realtime_ns).
  std::int64_t kill9() {
    const std::int64_t t = realtime_ns();
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
      killed_any = true;
    }
    return t;
  }
  std::string out() const { return slurp(out_); }
  std::string err() const { return slurp(err_); }
  static inline bool killed_any = false;

 private:
  pid_t pid_ = -1;
  fs::path out_, err_;
};

/// What the test keeps of a skeleton, with its arrival on the reader's wall clock.
struct SkeletonSeen {
  std::uint32_t subject = 0;
  std::int64_t arrival_ns = 0;
  std::uint64_t sequence = 0;
  std::int64_t stamp_ns = 0;
  bool calibrated = false;
  std::array<bool, bus::kSegments> valid{}, stale{};
  std::array<bus::JointState, bus::kJoints> joints{};
};

/// A reliable Skeleton reader on loopback, keeping every frame of `subject` (0: of every subject).
/// One participant per test process: several readers of one vendor in one process are not
/// what the nodes do.
class SkeletonLog {
 public:
  SkeletonLog(bus::Vendor vendor, std::uint32_t subject, int domain) {
    bus::BusOptions bo = loopback(vendor, "skeleton_log");
    bo.domain_id = domain;
    participant_ = bus::make_participant(bo);
    bus::ReaderOptions<bus::Skeleton> o;
    o.qos = bus::QosProfile::SkeletonReliable;
    o.on_sample = [this, subject](const bus::Skeleton& k) {
      if (subject != 0 && k.subject_id != subject) return;
      SkeletonSeen s;
      s.subject = k.subject_id;
      s.arrival_ns = realtime_ns();
      s.sequence = k.frame_sequence;
      s.stamp_ns = k.frame_stamp_ns;
      s.calibrated = k.calibrated;
      for (std::size_t i = 0; i < bus::kSegments; ++i) {
        s.valid[i] = k.segments[i].valid;
        s.stale[i] = k.segments[i].stale;
      }
      s.joints = k.joints;
      std::lock_guard lock(mutex_);
      seen_.push_back(s);
    };
    reader_ = participant_->make_reader<bus::Skeleton>(o);
  }
  /// The frames kept (of `subject` only, unless 0).
  std::vector<SkeletonSeen> seen(std::uint32_t subject = 0) const {
    std::lock_guard lock(mutex_);
    if (subject == 0) return seen_;
    std::vector<SkeletonSeen> v;
    for (const auto& s : seen_)
      if (s.subject == subject) v.push_back(s);
    return v;
  }
  /// Waits (polling) until pred holds for the newest frame (of `subject`, unless 0); returns it.
  template <class Pred>
  std::optional<SkeletonSeen> wait_for(Pred pred, std::chrono::milliseconds timeout, std::uint32_t subject = 0) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard lock(mutex_);
        for (auto it = seen_.rbegin(); it != seen_.rend(); ++it)
          if (subject == 0 || it->subject == subject) {
            if (pred(*it)) return *it;
            break;
          }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return std::nullopt;
  }

 private:
  std::unique_ptr<bus::Participant> participant_;
  std::unique_ptr<bus::Reader<bus::Skeleton>> reader_;
  mutable std::mutex mutex_;
  std::vector<SkeletonSeen> seen_;
};

/// "calibrated 1 valid 111…, stale 000…" of the newest frame (for failure messages).
inline std::string describe(const std::vector<SkeletonSeen>& seen) {
  if (seen.empty()) return "no skeleton received";
  const SkeletonSeen& s = seen.back();
  std::string v, st;
  for (std::size_t i = 0; i < bus::kSegments; ++i) {
    v += s.valid[i] ? '1' : '0';
    st += s.stale[i] ? '1' : '0';
  }
  return std::to_string(seen.size()) + " skeletons, newest: calibrated " + (s.calibrated ? "1" : "0") + " valid " + v +
         " stale " + st;
}

inline const char* vendor_name(bus::Vendor v) { return v == bus::Vendor::FastDds ? "fastdds" : "cyclone"; }

}  // namespace twistmocap::nodes::test
