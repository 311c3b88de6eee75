// twistmocap command: asks a running fusion participant to calibrate (T- or N-pose first),
// re-zero the heading, forget the calibration or publish its status — what a clinician's
// "calibrate now" button sends. With --wait, waits for the resulting Calibration and prints it.

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/nodes/clock.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;

// How long a matched fusion may take to replay its latched calibration (loopback: a few ms).
constexpr auto kLatchedReplay = 1s;

const std::map<std::string, bus::CommandKind>& actions() {
  static const std::map<std::string, bus::CommandKind> a = {
      {"calibrate-tpose", bus::CommandKind::StartTPoseCalibration},
      {"calibrate-npose", bus::CommandKind::StartNPoseCalibration},
      {"rezero-heading", bus::CommandKind::ReZeroHeading},
      {"reset-calibration", bus::CommandKind::ResetCalibration},
      {"status", bus::CommandKind::RequestStatus},
  };
  return a;
}

struct CommandOptions {
  BusCliOptions bus;
  std::string action;
  std::uint32_t subject = 1;
  double hold_s = 0.0;
  double timeout_s = 5.0;
  double wait_s = 0.0;
};

const char* status_name(bus::SegmentCalibrationStatus s) {
  switch (s) {
    case bus::SegmentCalibrationStatus::NoSensor: return "no sensor";
    case bus::SegmentCalibrationStatus::Pending: return "pending";
    case bus::SegmentCalibrationStatus::Calibrated: return "calibrated";
    case bus::SegmentCalibrationStatus::Failed: return "FAILED";
  }
  return "?";
}

int run_command(const CommandOptions& o) {
  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_command");
  auto participant = bus::make_participant(bo);
  std::mutex m;
  std::condition_variable cv;
  std::optional<bus::Calibration> latest;  // transient local: the one in use arrives first
  bus::ReaderOptions<bus::Calibration> ro;
  ro.on_sample = [&](const bus::Calibration& c) {
    if (c.subject_id != o.subject) return;
    std::lock_guard lk(m);
    latest = c;
    cv.notify_all();
  };
  auto cal_reader = participant->make_reader<bus::Calibration>(ro);
  auto writer = participant->make_writer<bus::Command>();
  const auto timeout = std::chrono::milliseconds(static_cast<int>(o.timeout_s * 1000));
  if (!writer->wait_for_matched(1, timeout)) {
    std::fprintf(stderr, "twistmocap command: no fusion participant listens for commands (%s) after %.3g s\n",
                 describe(bo).c_str(), o.timeout_s);
    return 1;
  }
  std::uint64_t before = 0;
  if (o.wait_s > 0 && cal_reader->wait_for_matched(1, timeout)) {
    // The fusion replays the calibration in use (transient local) once our reader matches its
    // writer; it must not be taken for the new one. A fusion that has never calibrated this
    // subject replays nothing, hence the bound.
    std::unique_lock lk(m);
    cv.wait_for(lk, kLatchedReplay, [&] { return latest.has_value(); });
    if (latest) before = latest->sequence_number;
  }
  bus::Command c;
  c.subject_id = o.subject;
  c.source_id = static_cast<std::uint32_t>(::getpid());
  c.sequence_number = static_cast<std::uint64_t>(nodes::realtime_ns());  // unique per invocation
  c.stamp_ns = nodes::realtime_ns();
  c.kind = actions().at(o.action);
  c.hold_s = o.hold_s;
  if (!writer->write(c)) {
    std::fprintf(stderr, "twistmocap command: the middleware refused the command\n");
    return 1;
  }
  // Reliable: once acknowledged the fusion holds it, and this process may leave.
  if (!writer->wait_for_acknowledgments(timeout)) {
    std::fprintf(stderr, "twistmocap command: the fusion participant did not acknowledge %s within %.3g s\n",
                 o.action.c_str(), o.timeout_s);
    return 1;
  }
  std::printf("twistmocap command: sent %s to subject %u (%s)\n", o.action.c_str(), o.subject, describe(bo).c_str());
  std::fflush(stdout);
  if (o.wait_s <= 0) return 0;
  std::unique_lock lk(m);
  const bool got = cv.wait_for(lk, std::chrono::duration<double>(o.wait_s),
                               [&] { return latest && latest->sequence_number > before; });
  if (!got) {
    std::fprintf(stderr, "twistmocap command: no new calibration of subject %u within %.3g s\n", o.subject, o.wait_s);
    return 1;
  }
  std::printf("calibration %llu of subject %u:\n", static_cast<unsigned long long>(latest->sequence_number), o.subject);
  int failed = 0;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& seg = latest->segments[s];
    if (seg.status == bus::SegmentCalibrationStatus::NoSensor) continue;
    failed += seg.status != bus::SegmentCalibrationStatus::Calibrated;
    std::printf("  %-16s sensor %3u  %s\n", std::string(name(static_cast<SegmentId>(s))).c_str(), seg.sensor_id,
                status_name(seg.status));
  }
  return failed ? 1 : 0;
}

}  // namespace

void register_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CommandOptions>();
  auto* sub = app.add_subcommand(
      "command",
      "Send a command to the fusion participant: calibrate-tpose | calibrate-npose (start a two-pose\n"
      "calibration with that pose first: the subject holds it, then the other), rezero-heading (the\n"
      "subject's current facing becomes +x), reset-calibration, status (publish Status now).");
  std::string names;
  for (const auto& [n, k] : actions()) names += (names.empty() ? "" : ", ") + n;
  sub->add_option("action", o->action, "One of: " + names)->required()->check(CLI::IsMember([] {
    std::vector<std::string> v;
    for (const auto& [n, k] : actions()) v.push_back(n);
    return v;
  }()));
  sub->add_option("--subject", o->subject, "Subject id")->capture_default_str();
  sub->add_option("--hold", o->hold_s, "Calibration pose hold time [s] (0: the fusion's default)")
      ->check(CLI::Range(0.0, 60.0));
  sub->add_option("--timeout", o->timeout_s, "How long to look for a fusion participant [s]")
      ->check(CLI::Range(0.1, 300.0))
      ->capture_default_str();
  sub->add_option("--wait", o->wait_s, "Wait this long for the new calibration and print it [s] (calibrate/rezero)")
      ->check(CLI::Range(0.0, 600.0));
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("command", [&] { return run_command(*o); }); });
}

}  // namespace twistmocap::cli
