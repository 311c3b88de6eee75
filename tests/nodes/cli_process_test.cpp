// The built CLI as separate processes on loopback: `twistmocap imu` (Fast DDS) → `twistmocap
// fusion` (Cyclone) → `twistmocap echo` (Fast DDS, recording CSV); and the one-line errors
// with non-zero exits for bad options, missing files and a bus where nobody publishes.
// Domains: TWISTMOCAP_TEST_DOMAIN_ID for the pipeline, +1 for the empty bus.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifndef TWISTMOCAP_TEST_DOMAIN_ID
#error "TWISTMOCAP_TEST_DOMAIN_ID"
#endif

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct Result {
  int exit_code = -1;
  bool timed_out = false;
  std::string out, err;
};

class Process {
 public:
  Process(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag)
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(TWISTMOCAP_CLI));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, TWISTMOCAP_CLI, &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  /// Waits for the exit (at most `timeout`, then SIGKILL) and returns its output. The wait
  /// is on a pidfd, which becomes readable when the child exits.
  Result wait(std::chrono::milliseconds timeout) {
    Result r;
    if (pid_ <= 0) return r;
    const int pidfd = static_cast<int>(syscall(SYS_pidfd_open, pid_, 0));
    if (pidfd >= 0) {
      const auto end = std::chrono::steady_clock::now() + timeout;
      for (;;) {
        const auto left = std::chrono::ceil<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
        pollfd p{pidfd, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(0, left.count()))) >= 0 || errno != EINTR) break;
      }
      close(pidfd);
    } else {
      ADD_FAILURE() << "pidfd_open: " << std::strerror(errno);
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) != pid_) {  // still running (or no pidfd): time is up
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      r.timed_out = true;
      killed_any = true;
    }
    pid_ = -1;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out_);
    r.err = slurp(err_);
    return r;
  }
  /// Sends `sig` (SIGSTOP/SIGCONT: the process stalls as on an overloaded host, then resumes).
  bool signal(int sig) const { return pid_ > 0 && ::kill(pid_, sig) == 0; }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      killed_any = true;
    }
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static inline bool killed_any = false;

 private:
  pid_t pid_ = -1;
  fs::path out_, err_;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    // A killed Fast DDS process may leave shared-memory segments behind (DDS-NOTES.md).
    if (Process::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    fs::remove_all(dir_);
  }
  Result run(const std::vector<std::string>& args, std::chrono::milliseconds timeout = 20s) {
    return Process(args, dir_, "run").wait(timeout);
  }
  fs::path dir_;
};

const std::string kDomain = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID);
const std::string kEmptyDomain = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID + 1);

TEST_F(Cli, ImuFusionEchoAsSeparateProcessesAcrossVendors) {
  const std::string csv = (dir_ / "skeletons.csv").string();
  Process fusion({"fusion", "--dds", "cyclone", "--domain", kDomain, "--duration", "25"}, dir_, "fusion");
  Process echo({"echo", "--dds", "fastdds", "--domain", kDomain, "--count", "260", "--duration", "25", "--reliable",
                "--record", csv},
               dir_, "echo");
  // --still-start-s 0: the calibration poses first (real time; the 260 frames must cover them).
  Process imu({"imu", "--dds", "fastdds", "--domain", kDomain, "--source", "quaternion", "--motion", "full_body",
               "--still-start-s", "0", "--duration", "20", "--wait-for-readers", "1"},
              dir_, "imu");
  const Result e = echo.wait(30s);
  ASSERT_FALSE(e.timed_out) << e.err;
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("echo summary: 260 skeletons"), std::string::npos) << e.out;
  // The recording: header + 260 rows, and the later rows are calibrated (the automatic
  // calibration at ~4.7 s of the full_body protocol's N-/T-pose phases).
  std::ifstream f(csv);
  std::string header, line, last;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("t_ns,calibration_phase,subject_id", 0), 0u);
  std::size_t rows = 0, tracking = 0;
  while (std::getline(f, line)) {
    ++rows;
    tracking += line.find(",tracking,") != std::string::npos;
    last = line;
  }
  EXPECT_EQ(rows, 260u);
  ASSERT_FALSE(last.empty());
  const auto c1 = last.find(','), c2 = last.find(',', c1 + 1);
  EXPECT_EQ(last.substr(c1 + 1, c2 - c1 - 1), "0") << "last skeleton not calibrated: " << last.substr(0, 200);
  // Calibrated and tracking from ~4.7 s on (frame ~190): one frame of an overloaded host may be
  // degraded (a sensor late past the stale limit), so the rows are counted, not the last one.
  EXPECT_GE(tracking, 40u) << last.substr(0, 200);
}

// Issue 13: the IMU host stalls in the middle of the T-pose hold (SIGSTOP for 0.7 s, as an
// overloaded machine or a paused VM does) and then sends what it owes in one burst. The fusion
// releases the frames of the stall with the sensors flagged stale, but the calibrator takes the
// late samples at their own stamps, so the subject who held the T-pose is calibrated. Before,
// the calibrator saw only the released frames and the still window was lost (the flaky failure
// of ImuFusionEchoAsSeparateProcessesAcrossVendors under load: "last skeleton still calibrating";
// reproduced without processes in test_live_calibration_delivery).
TEST_F(Cli, ImuProcessStalledInTheTPoseIsStillCalibrated) {
  const std::string csv = (dir_ / "stalled.csv").string();
  Process fusion({"fusion", "--dds", "fastdds", "--domain", kDomain, "--duration", "25"}, dir_, "fusion");
  Process echo({"echo", "--dds", "fastdds", "--domain", kDomain, "--count", "260", "--duration", "25", "--reliable",
                "--record", csv},
               dir_, "echo");
  // The motion's time 0 is fixed on the wall clock (--epoch-ns), so the stall can be placed in
  // the T-pose hold (3.2 s to 5.2 s of the full_body protocol without a still start).
  using clock = std::chrono::system_clock;
  const auto epoch = clock::now() + 2s;
  const std::string epoch_ns =
      std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(epoch.time_since_epoch()).count());
  Process imu({"imu", "--dds", "fastdds", "--domain", kDomain, "--source", "quaternion", "--motion", "full_body",
               "--still-start-s", "0", "--epoch-ns", epoch_ns, "--duration", "9"},
              dir_, "imu");
  std::this_thread::sleep_until(epoch + 3700ms);
  ASSERT_TRUE(imu.signal(SIGSTOP));
  std::this_thread::sleep_until(epoch + 4400ms);
  ASSERT_TRUE(imu.signal(SIGCONT));
  const Result e = echo.wait(30s);
  ASSERT_FALSE(e.timed_out) << e.err;
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const Result i = imu.wait(15s);
  // The stall happened: the node counts the ticks it sent late.
  EXPECT_EQ(i.out.find(" 0 late"), std::string::npos) << i.out;
  std::ifstream f(csv);
  std::string line, last;
  std::getline(f, line);
  const auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    return v;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::size_t> stale_cols;  // <segment>_stale
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c].size() > 6 && header[c].compare(header[c].size() - 6, 6, "_stale") == 0) stale_cols.push_back(c);
  ASSERT_EQ(stale_cols.size(), 15u) << line.substr(0, 200);
  std::size_t rows = 0, stale_rows = 0;
  while (std::getline(f, line)) {
    ++rows;
    const std::vector<std::string> row = split(line);
    stale_rows += std::any_of(stale_cols.begin(), stale_cols.end(),
                              [&](std::size_t c) { return c < row.size() && row[c] == "1"; });
    last = line;
  }
  EXPECT_EQ(rows, 260u);
  EXPECT_GT(stale_rows, 0u) << "the stall left no frame with stale sensors: did it happen?";
  ASSERT_FALSE(last.empty());
  const auto c1 = last.find(','), c2 = last.find(',', c1 + 1);
  EXPECT_EQ(last.substr(c1 + 1, c2 - c1 - 1), "0") << "last skeleton not calibrated: " << last.substr(0, 200);
}

TEST_F(Cli, EchoOnAnEmptyBusSaysSoAndExitsOne) {
  const Result r = run({"echo", "--domain", kEmptyDomain, "--duration", "1"});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no skeleton received from"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("in 1 s"), std::string::npos) << r.err;
}

TEST_F(Cli, UnreachablePeerFindsNobodyAndDoesNotHang) {
  const Result r = run({"echo", "--domain", kEmptyDomain, "--discovery", "peers", "--peer", "127.0.0.1", "--peer",
                        "192.0.2.1", "--duration", "1"});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no skeleton received"), std::string::npos) << r.err;
}

TEST_F(Cli, BadUsageGivesOneLineAndExitTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {"imu", "--motion", "no_such_motion", "--domain", kEmptyDomain},
      {"imu", "--noise", "loud", "--domain", kEmptyDomain},
      {"imu", "--raw-rate", "100", "--domain", kEmptyDomain},  // not a multiple of 40 Hz
      {"imu", "--only-sensors", "77", "--domain", kEmptyDomain},
      {"imu", "--motion", "/nonexistent/clip.bvh", "--domain", kEmptyDomain},
      {"fusion", "--sensors", "/nonexistent/map.yaml"},
      {"fusion", "--dds", "opensplice", "--domain", kEmptyDomain},
      {"echo", "--discovery", "subnet", "--domain", kEmptyDomain},  // subnet needs --interface
      {"echo", "--domain", "999"},
      {"echo", "--no-such-option"},
  };
  for (const auto& args : cases) {
    const Result r = run(args, 10s);
    std::string cmd;
    for (const auto& a : args) cmd += a + " ";
    EXPECT_FALSE(r.timed_out) << cmd;
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << cmd;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << cmd << ": not one line:\n" << r.err;
  }
}

TEST_F(Cli, EveryNodeCommandHasHelp) {
  for (const char* c : {"imu", "fusion", "echo"}) {
    const Result r = run({c, "--help"}, 10s);
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_NE(r.out.find("--domain"), std::string::npos) << c;
    EXPECT_NE(r.out.find("--dds"), std::string::npos) << c;
  }
}

}  // namespace
