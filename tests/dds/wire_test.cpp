// What the wire shows, seen by third-party tools while our participants of both vendors run:
// - tshark's RTPS dissector (Wireshark; Debian 12's cyclonedds-tools has no `ddsls`) lists our
//   topic names and type names from discovery on the loopback interface;
// - tcpdump on every non-loopback interface captures no packet to or from our domain's RTPS
//   ports (multicast discovery off the real interface is a defect), while
//   the same capture on `lo` does see our traffic (so the capture itself works).
// Both need capture rights (root, as in CI); without them the tests are skipped.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "dds_test_support.hpp"

extern char** environ;

namespace twistmocap::bus::test {
namespace {

/// A child process whose stdout+stderr we read line by line (poll with timeout).
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv) {
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    fd_ = fds[0];
  }
  ~Child() {
    stop();
    if (fd_ >= 0) close(fd_);
  }
  bool running() const { return pid_ > 0; }

  /// Reads until a line matching `re` arrives (true) or the timeout passes / EOF (false).
  bool wait_line(const std::regex& re, std::chrono::milliseconds timeout, std::string* line_out = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      for (auto pos = buffer_.find('\n'); pos != std::string::npos; pos = buffer_.find('\n')) {
        std::string line = buffer_.substr(0, pos);
        buffer_.erase(0, pos + 1);
        lines_.push_back(line);
        if (std::regex_search(line, re)) {
          if (line_out) *line_out = line;
          return true;
        }
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
      char buf[4096];
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) return false;
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
  }
  /// SIGINT (tcpdump/tshark then print their summary), wait for exit.
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGINT);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  /// Everything printed (after stop(): including the summary).
  std::string drain() {
    char buf[4096];
    for (ssize_t n; (n = read(fd_, buf, sizeof buf)) > 0;) buffer_.append(buf, static_cast<std::size_t>(n));
    std::string all;
    for (const auto& l : lines_) all += l + "\n";
    return all + buffer_;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_;
  std::vector<std::string> lines_;
};

bool have(const char* tool) {
  const std::string cmd = std::string("command -v ") + tool + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// RTPS ports of our domain (PB 7400, DG 250: both vendors), source or destination; this
// includes the SPDP/user multicast ports 7400/7401 + 250·d. Not all of 239.255.0.0/16: other
// programs on the host (other domains) are not ours to judge. And only RTPS messages (the
// "RTPS" magic opens every one): any other program's UDP from an ephemeral port that falls in
// the range (a browser's DNS query, seen once in CI) is not DDS traffic.
std::string domain_filter() {
  const int base = 7400 + 250 * kDomain;
  return "udp portrange " + std::to_string(base) + "-" + std::to_string(base + 249) + " and udp[8:4] = 0x52545053";
}

std::vector<std::string> non_loopback_interfaces_up() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/sys/class/net")) {
    const std::string name = e.path().filename();
    if (name == "lo") continue;
    std::ifstream f(e.path() / "operstate");
    std::string state;
    f >> state;
    if (state == "up" || state == "unknown") out.push_back(name);
  }
  return out;
}

/// Participants of both vendors with every topic, exchanging samples both ways.
struct Session {
  std::unique_ptr<Participant> fast = make_participant(loopback(Vendor::FastDds, "wire_fast"));
  std::unique_ptr<Participant> cyclone = make_participant(loopback(Vendor::Cyclone, "wire_cyclone"));

  void exchange_for(std::chrono::milliseconds dwell) {
    Collector<ImuSample> at_cyclone, at_fast;
    auto r1 = cyclone->make_reader<ImuSample>(at_cyclone.options(""));
    auto r2 = fast->make_reader<ImuSample>(at_fast.options(""));
    auto w1 = fast->make_writer<ImuSample>();
    auto w2 = cyclone->make_writer<ImuSample>();
    auto others = std::make_tuple(fast->make_writer<Skeleton>(), cyclone->make_reader<Skeleton>(),
                                  cyclone->make_writer<Calibration>(), fast->make_reader<Calibration>(),
                                  fast->make_writer<Command>(), cyclone->make_reader<Command>(),
                                  cyclone->make_writer<Status>(), fast->make_reader<Status>());
    auto sample = [](std::uint32_t sensor) {
      return [sensor](int i) {
        ImuSample s;
        s.subject_id = 1;
        s.sensor_id = sensor;
        s.sequence_number = static_cast<std::uint64_t>(i);
        return s;
      };
    };
    EXPECT_TRUE(publish_until<ImuSample>(*w1, at_cyclone, sample(1), [](const auto& s, const auto&) { return !s.empty(); }));
    EXPECT_TRUE(publish_until<ImuSample>(*w2, at_fast, sample(2), [](const auto& s, const auto&) { return !s.empty(); }));
    // Keep running (periodic discovery announcements included) for the dwell time.
    publish_until<ImuSample>(*w1, at_cyclone, sample(1), [](const auto&, const auto&) { return false; }, dwell);
  }
};

std::uint64_t captured(Child& c) {
  c.stop();
  const std::string out = c.drain();
  std::smatch m;
  if (std::regex_search(out, m, std::regex(R"((\d+) packets? captured)"))) return std::stoull(m[1]);
  ADD_FAILURE() << "no tcpdump summary in:\n" << out;
  return 0;
}

void check_no_traffic_off_loopback() {
  if (!have("tcpdump")) GTEST_SKIP() << "tcpdump not installed";
  const auto filter = domain_filter();
  std::vector<std::unique_ptr<Child>> off;
  std::vector<std::string> names;
  for (const auto& ifname : non_loopback_interfaces_up()) {
    off.push_back(std::make_unique<Child>(std::vector<std::string>{
        "tcpdump", "-i", ifname, "-n", "-l", "--immediate-mode", "-w", "/dev/null", filter}));
    names.push_back(ifname);
  }
  auto on_lo = std::make_unique<Child>(std::vector<std::string>{
      "tcpdump", "-i", "lo", "-n", "-l", "--immediate-mode", "-w", "/dev/null", filter});
  const std::regex listening("listening on");
  if (!on_lo->wait_line(listening, 10s)) GTEST_SKIP() << "tcpdump cannot capture here (not root?)";
  for (auto& c : off) ASSERT_TRUE(c->wait_line(listening, 10s));
  {
    Session s;
    s.exchange_for(1500ms);
  }
  EXPECT_GT(captured(*on_lo), 0u) << "capture on lo saw nothing: the check itself is broken";
  for (std::size_t i = 0; i < off.size(); ++i)
    EXPECT_EQ(captured(*off[i]), 0u) << "RTPS traffic of domain " << kDomain << " left on " << names[i];
}

TEST(Wire, NoTrafficLeavesLoopbackWithBuiltInLocalhostConfig) { check_no_traffic_off_loopback(); }

// The example vendor files in config/dds, as a user would set them, stacked on our defaults.
TEST(Wire, NoTrafficLeavesLoopbackWithExampleConfigFiles) {
  const std::string dir = std::string(TWISTMOCAP_SOURCE_DIR) + "/config/dds/";
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (dir + "fastdds-loopback.xml").c_str(), 1);
  ::setenv("CYCLONEDDS_URI", ("file://" + dir + "cyclone-loopback.xml").c_str(), 1);
  check_no_traffic_off_loopback();
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  ::unsetenv("CYCLONEDDS_URI");
}

TEST(Wire, ThirdPartyDissectorListsTopicsAndTypes) {
  if (!have("tshark")) GTEST_SKIP() << "tshark not installed";
  Child tshark({"tshark", "-i", "lo", "-l", "-n", "-f", domain_filter(), "-Y", "rtps.param.topicName",
                "-T", "fields", "-e", "rtps.param.topicName", "-e", "rtps.param.typeName"});
  if (!tshark.wait_line(std::regex("Capturing on"), 20s)) GTEST_SKIP() << "tshark cannot capture here (not root?)";
  Session s;
  // tshark reports "Capturing on" a little before packets are really captured: create probe
  // endpoints until one shows up, then the real ones (whose discovery is not repeated).
  std::vector<std::unique_ptr<Writer<Command>>> probes;
  std::vector<std::unique_ptr<Reader<Command>>> probe_readers;
  bool capturing = false;
  for (int i = 0; i < 20 && !capturing; ++i) {
    const std::string probe = "probe/" + std::to_string(i);
    probes.push_back(s.fast->make_writer<Command>(writer_options(probe)));
    probe_readers.push_back(s.cyclone->make_reader<Command>(reader_options<Command>(probe)));
    capturing = tshark.wait_line(std::regex("probe/"), 1s);
  }
  ASSERT_TRUE(capturing) << "tshark never showed the probe topics";
  Collector<ImuSample> dummy;
  auto imu_w = s.fast->make_writer<ImuSample>();
  auto imu_r = s.cyclone->make_reader<ImuSample>(dummy.options(""));
  auto sk_w = s.cyclone->make_writer<Skeleton>();
  auto sk_r = s.fast->make_reader<Skeleton>();
  auto cal_w = s.fast->make_writer<Calibration>();
  auto cmd_r = s.cyclone->make_reader<Command>();
  auto st_w = s.cyclone->make_writer<Status>();
  std::set<std::string> wanted;
  for (auto t : {Topic::Imu, Topic::Skeleton, Topic::Calibration, Topic::Command, Topic::Status})
    wanted.insert(std::string(topic_name(t)) + "\t" + std::string(type_name(t)));
  std::string line;
  // One line per packet; a packet with several endpoints lists values comma-separated.
  while (!wanted.empty() && tshark.wait_line(std::regex("twistmocap"), 20s, &line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    std::vector<std::string> topics, types;
    std::stringstream a(line.substr(0, tab)), b(line.substr(tab + 1));
    for (std::string x; std::getline(a, x, ',');) topics.push_back(x);
    for (std::string x; std::getline(b, x, ',');) types.push_back(x);
    for (std::size_t i = 0; i < topics.size() && i < types.size(); ++i) wanted.erase(topics[i] + "\t" + types[i]);
  }
  for (const auto& w : wanted) ADD_FAILURE() << "tshark never showed topic/type: " << w;
}

}  // namespace
}  // namespace twistmocap::bus::test
