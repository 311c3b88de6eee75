// The CLI's shared option helpers: enum options (names → values, aliases, bad values rejected
// at parse time, --help listing), and the signal/child-exit wake-ups demo and bench wait on.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "child_process.hpp"
#include "cli_enums.hpp"
#include "signals.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;

// Parses `args` (after the program name) into a fresh app; rethrows CLI11's errors.
void parse(CLI::App& app, std::vector<std::string> args) {
  std::vector<const char*> argv{"test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

TEST(EnumOption, NamesAndAliasesMapToTheirValuesCaseInsensitively) {
  for (const auto& [text, expected] : std::vector<std::pair<std::string, bus::Vendor>>{
           {"fastdds", bus::Vendor::FastDds},
           {"cyclone", bus::Vendor::Cyclone},
           {"CycloneDDS", bus::Vendor::Cyclone},
           {"fastrtps", bus::Vendor::FastDds}}) {
    CLI::App app;
    std::optional<bus::Vendor> v;
    enum_names(app.add_option("--dds", v), kVendorNames);
    parse(app, {"--dds", text});
    ASSERT_TRUE(v) << text;
    EXPECT_EQ(*v, expected) << text;
  }
}

TEST(EnumOption, AbsentOptionalStaysEmptyAndDefaultStays) {
  CLI::App app;
  std::optional<bus::Vendor> v;
  Placement p = Placement::Random;
  enum_names(app.add_option("--dds", v), kVendorNames);
  enum_names(app.add_option("--placement", p), kPlacementNames, name_in(kPlacementNames, p));
  parse(app, {});
  EXPECT_FALSE(v);
  EXPECT_EQ(p, Placement::Random);
}

TEST(EnumOption, UnknownNamesAndRawNumbersAreRejectedNamingTheChoices) {
  for (const std::string bad : {"opensplice", "1", ""}) {
    CLI::App app;
    std::optional<bus::Vendor> v;
    enum_names(app.add_option("--dds", v), kVendorNames);
    try {
      parse(app, {"--dds", bad});
      ADD_FAILURE() << "'" << bad << "' accepted";
    } catch (const CLI::ValidationError& e) {
      EXPECT_NE(std::string(e.what()).find("not in {fastdds,cyclone"), std::string::npos) << e.what();
    }
  }
}

TEST(EnumOption, HelpListsTheNamesWithoutAliasesAndTheDefault) {
  CLI::App app;
  FilterKind f = FilterKind::Madgwick;
  enum_names(app.add_option("--filter", f, "the filter"), kFilterNames, name(f));
  const std::string help = app.help();
  EXPECT_NE(help.find("{vqf,tian,madgwick}=madgwick"), std::string::npos) << help;
  EXPECT_EQ(help.find("complementary"), std::string::npos) << help;
  parse(app, {"--filter", "complementary"});  // the alias still works
  EXPECT_EQ(f, FilterKind::Tian);
}

TEST(EnumOption, CommaSeparatedListsMapEachElement) {
  CLI::App app;
  std::vector<Placement> ps;
  enum_names(app.add_option("--p", ps)->delimiter(','), kPlacementNames);
  parse(app, {"--p", "random,tidy,random"});
  EXPECT_EQ(ps, (std::vector<Placement>{Placement::Random, Placement::Tidy, Placement::Random}));
}

TEST(EnumOption, FilterNamesCoverEveryFilterKind) {
  for (const auto& [n, kind] : kFilterKindNames) EXPECT_EQ(name_in(kFilterNames, kind), n);
}

TEST(Signals, TerminationSignalRunsTheCallbackOnItsOwnThread) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); });
  EXPECT_FALSE(signals.received());
  ASSERT_EQ(::kill(::getpid(), SIGTERM), 0);  // process-directed: the signal thread takes it
  EXPECT_TRUE(wake.wait_for(5s, [&] { return wake.stop_requested(); }));
  EXPECT_TRUE(signals.received());
}

TEST(Signals, LateBoundCallbackRunsOnceWhetherTheSignalCameBeforeOrAfter) {
  Wakeup wake;
  StopOnSignal signals(nullptr);
  ASSERT_EQ(::kill(::getpid(), SIGINT), 0);
  int calls = 0;
  signals.set([&] { wake.update([&] { ++calls; }); });  // the node exists only now
  EXPECT_TRUE(wake.wait_for(5s, [&] { return calls > 0; }));
  EXPECT_TRUE(signals.received());
  EXPECT_FALSE(wake.wait_for(50ms, [&] { return calls > 1; }));
}

TEST(Signals, ChildExitWakesTheWaiter) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); }, [&wake] { wake.notify(); });
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) _exit(3);
  int status = -1;
  const bool ended = wake.wait_for(5s, [&] { return ::waitpid(pid, &status, WNOHANG) == pid; });
  ASSERT_TRUE(ended);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_FALSE(wake.stop_requested());
}

TEST(Wakeup, UpdateFromAnotherThreadWakesAndATimeoutReturnsFalse) {
  Wakeup wake;
  int value = 0;
  std::thread writer([&] { wake.update([&] { value = 42; }); });
  EXPECT_TRUE(wake.wait_for(5s, [&] { return value == 42; }));
  writer.join();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(wake.wait_for(30ms, [] { return false; }));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 30ms);
}

// A descriptor of ours without close-on-exec (as the DDS vendors open their sockets) must not
// reach a child: the demo's children held its recorder participant's discovery ports.
TEST(ChildProcess, OnlyTheStandardStreamsAreInherited) {
  const int opened = ::open("/dev/null", O_RDONLY);  // deliberately without O_CLOEXEC
  ASSERT_GE(opened, 0);
  constexpr int kOurs = 77;
  ASSERT_EQ(::dup2(opened, kOurs), kOurs);
  ::close(opened);
  char path[] = "/tmp/twistmocap_child_fds_XXXXXX";
  const int tmp = ::mkstemp(path);
  ASSERT_GE(tmp, 0);
  ::close(tmp);
  ChildProcess child({"/bin/sh", "-c", "ls /proc/self/fd"}, {ChildProcess::Output::File, path, {}});
  EXPECT_EQ(child.wait_for(10s), 0);
  std::ifstream in(path);
  std::stringstream listing;
  listing << in.rdbuf();
  std::vector<int> fds;
  for (int fd; listing >> fd;) fds.push_back(fd);
  ::close(kOurs);
  std::remove(path);
  ASSERT_FALSE(fds.empty()) << "no listing";
  EXPECT_EQ(std::count(fds.begin(), fds.end(), kOurs), 0) << "descriptor " << kOurs << " reached the child";
  // 0, 1, 2 and the directory ls reads: nothing else.
  EXPECT_LE(fds.size(), 4u);
}

}  // namespace
}  // namespace twistmocap::cli
