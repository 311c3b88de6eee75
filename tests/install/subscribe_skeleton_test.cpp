// examples/subscribe_skeleton against a real publisher: this test writes Skeleton samples with
// known contents (Cyclone) while the example (a separate process, Fast DDS) subscribes on the
// same loopback domain; what the example prints must be exactly those samples, for the subject
// asked for, and it must stop after --count. Without a publisher it must time out with exit 1.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <regex>
#include <sstream>
#include <string>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/segment.hpp"  // JointId, index()

#ifndef TWISTMOCAP_TEST_DOMAIN_ID
#error "TWISTMOCAP_TEST_DOMAIN_ID"
#endif

namespace twistmocap {
namespace {

using namespace std::chrono_literals;

struct ExampleRun {
  int exit_code = -1;
  std::string out;
};

/// Runs the example with `args` and collects its standard output until it exits.
ExampleRun run_example(const std::string& args) {
  ExampleRun r;
  const std::string cmd = std::string(TWISTMOCAP_EXAMPLE) + " " + args;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

/// The sample of frame n: angles that depend on n, so each printed line can be checked.
bus::Skeleton sample(std::uint32_t subject, std::uint64_t n) {
  bus::Skeleton k;
  k.subject_id = subject;
  k.frame_sequence = n;
  k.frame_stamp_ns = static_cast<std::int64_t>(n) * 10'000'000;
  k.fusion_state = bus::FusionState::Tracking;
  k.calibrated = true;
  auto set = [&](JointId j, double deg) {
    k.joints[index(j)].isb_first_deg = deg;
    k.joints[index(j)].isb_valid = true;
  };
  set(JointId::LeftKnee, 0.5 * static_cast<double>(n));
  set(JointId::RightKnee, 30.0);
  set(JointId::LeftHip, -static_cast<double>(n));
  set(JointId::RightHip, 12.3);
  set(JointId::LeftElbow, 90.0);  // right elbow stays invalid: printed as "--"
  return k;
}

std::string expected_line(std::uint64_t n) {
  char b[256];
  std::snprintf(b, sizeof b,
                "subject 7 frame %llu state tracking  knee flexion L %.1f R 30.0  hip flexion L %.1f R 12.3"
                "  elbow flexion L 90.0 R --",
                static_cast<unsigned long long>(n), 0.5 * static_cast<double>(n), -static_cast<double>(n));
  return b;
}

TEST(SubscribeSkeletonExample, PrintsTheSamplesOfItsSubjectAndStopsAfterCount) {
  bus::BusOptions o;
  o.vendor = bus::Vendor::Cyclone;
  o.domain_id = TWISTMOCAP_TEST_DOMAIN_ID;
  const auto participant = bus::make_participant(o);
  bus::WriterOptions wo;
  wo.qos = bus::QosProfile::SkeletonReliable;
  const auto writer = participant->make_writer<bus::Skeleton>(wo);

  auto example = std::async(std::launch::async, [] {
    return run_example("--dds fastdds --domain " + std::to_string(TWISTMOCAP_TEST_DOMAIN_ID) +
                       " --count 5 --subject 7 --reliable --timeout 30");
  });
  // Publish frames of subjects 7 and 8 (which the example must skip) until it has seen enough.
  std::uint64_t n = 0;
  while (example.wait_for(20ms) != std::future_status::ready && n < 3000) {
    if (writer->matched_count() == 0) continue;
    ++n;
    ASSERT_TRUE(writer->write(sample(8, n)));
    ASSERT_TRUE(writer->write(sample(7, n)));
  }
  const ExampleRun r = example.get();
  EXPECT_EQ(r.exit_code, 0) << r.out;

  std::istringstream lines(r.out);
  std::string line;
  std::uint64_t frames = 0, last = 0;
  bool summary = false;
  while (std::getline(lines, line)) {
    if (line.rfind("subject ", 0) == 0) {
      std::smatch m;
      ASSERT_TRUE(std::regex_search(line, m, std::regex("^subject 7 frame ([0-9]+) "))) << line;
      const std::uint64_t seq = std::stoull(m[1]);
      EXPECT_GT(seq, last) << "frames out of order:\n" << r.out;
      EXPECT_EQ(line, expected_line(seq));
      last = seq;
      ++frames;
    }
    summary |= line == "received 5 skeletons";
  }
  EXPECT_EQ(frames, 5u) << r.out;
  EXPECT_TRUE(summary) << r.out;
}

TEST(SubscribeSkeletonExample, WithoutAPublisherTimesOutWithExitOne) {
  const auto start = std::chrono::steady_clock::now();
  const ExampleRun r = run_example("--dds cyclone --domain " + std::to_string(TWISTMOCAP_TEST_DOMAIN_ID + 1) +
                            " --count 1 --timeout 0.5");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("timeout after 0.5 s: 0 of 1 skeletons"), std::string::npos) << r.out;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 20s);
  EXPECT_EQ(run_example("--domain 999 2>/dev/null").exit_code, 2);  // out of range: a usage error
}

}  // namespace
}  // namespace twistmocap
