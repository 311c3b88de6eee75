// The built CLI as separate processes on loopback, hub topic: `twistmocap imu --hub` → `twistmocap
// fusion` → `twistmocap echo` (recording CSV), in both vendor arrangements (hub Fast DDS → fusion
// Cyclone → echo Fast DDS, and the mirror). Calibrated, tracking skeletons must arrive, and the
// IMU process must have published hub samples only. `imu --help` documents --hub.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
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

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// One CLI process, stdout / stderr to files; killed if still running when destroyed.
class Process {
 public:
  Process(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag)
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv{const_cast<char*>(TWISTMOCAP_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, TWISTMOCAP_CLI, &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  /// Waits for the exit, at most `timeout` (then SIGKILL).
  Result wait(std::chrono::milliseconds timeout) {
    Result r;
    if (pid_ <= 0) return r;
    int status = 0;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (waitpid(pid_, &status, WNOHANG) != pid_) {
      if (std::chrono::steady_clock::now() > end) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        r.timed_out = killed_any = true;
        break;
      }
      std::this_thread::sleep_for(20ms);
    }
    pid_ = -1;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out_);
    r.err = slurp(err_);
    return r;
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      killed_any = true;
    }
  }
  static inline bool killed_any = false;

 private:
  pid_t pid_ = -1;
  fs::path out_, err_;
};

struct Vendors {
  const char* imu;
  const char* fusion;
  const char* echo;
};

class HubCli : public ::testing::TestWithParam<Vendors> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_hub_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (Process::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    fs::remove_all(dir_);
  }
  fs::path dir_;
};

const std::string kDomain = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID);

TEST_P(HubCli, HubImuToFusionGivesCalibratedSkeletons) {
  const Vendors v = GetParam();
  const std::string csv = (dir_ / "skeletons.csv").string();
  Process fusion({"fusion", "--dds", v.fusion, "--domain", kDomain, "--duration", "20"}, dir_, "fusion");
  Process echo({"echo", "--dds", v.echo, "--domain", kDomain, "--count", "300", "--duration", "20", "--reliable",
                "--record", csv},
               dir_, "echo");
  // --still-start-s 0: the calibration poses first (~4.7 s in); 300 frames (7.5 s) cover them.
  Process imu({"imu", "--hub", "--hub-id", "3", "--dds", v.imu, "--domain", kDomain, "--source", "quaternion",
               "--motion", "full_body", "--still-start-s", "0", "--duration", "15", "--wait-for-readers", "1"},
              dir_, "imu");
  const Result e = echo.wait(25s);
  ASSERT_FALSE(e.timed_out) << e.err;
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("echo summary: 300 skeletons"), std::string::npos) << e.out;
  std::ifstream f(csv);
  std::string header, line, last;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("t_ns,calibration_phase,subject_id", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(f, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 300u);
  ASSERT_FALSE(last.empty());
  const auto c1 = last.find(','), c2 = last.find(',', c1 + 1);
  EXPECT_EQ(last.substr(c1 + 1, c2 - c1 - 1), "0") << "last skeleton not calibrated: " << last.substr(0, 200);
  EXPECT_NE(last.find(",tracking,"), std::string::npos) << last.substr(0, 200);

  const Result i = imu.wait(20s);
  EXPECT_FALSE(i.timed_out);
  EXPECT_EQ(i.exit_code, 0) << i.err;
  EXPECT_NE(i.out.find("15 sensor(s) as hub 3 on twistmocap/imu_hub"), std::string::npos) << i.out;
  // One hub sample of all 15 sensors per tick, every write accepted.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(i.out, m, std::regex(R"((\d+) samples published in (\d+) hub samples in (\d+) ticks \(\d+ late, (\d+) write failures)")))
      << i.out;
  const long samples = std::stol(m[1]), hubs = std::stol(m[2]), ticks = std::stol(m[3]), failures = std::stol(m[4]);
  EXPECT_EQ(hubs, ticks);
  EXPECT_EQ(samples, 15 * hubs);
  EXPECT_GE(hubs, 300);
  EXPECT_EQ(failures, 0);
}

INSTANTIATE_TEST_SUITE_P(Vendors, HubCli,
                         testing::Values(Vendors{"fastdds", "cyclone", "fastdds"},
                                         Vendors{"cyclone", "fastdds", "cyclone"}),
                         [](const testing::TestParamInfo<Vendors>& i) {
                           return std::string(i.param.imu) + "_hub_to_" + i.param.fusion + "_fusion";
                         });

TEST(HubCliHelp, ImuHelpSaysWhatTheHubIsFor) {
  const fs::path dir = fs::temp_directory_path() / ("twistmocap_hub_help_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Result r = Process({"imu", "--help"}, dir, "help").wait(10s);
  fs::remove_all(dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--hub"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("twistmocap/imu_hub"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--hub-id"), std::string::npos) << r.out;
}

}  // namespace
