// twistmocap replay: a session's IMU samples back on the bus at their original timing (fresh
// publish stamps, recorded sequence numbers and readings), so a live fusion re-runs on them.
// Thin main around nodes::SessionReplayNode (stamps: docs/recording.md "Replay").

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/nodes/session.hpp"
#include "twistmocap/nodes/session_replay_node.hpp"

namespace twistmocap::cli {
namespace {

struct ReplayOptions {
  BusCliOptions bus;
  std::string session;
  double speed = 1.0;
  bool loop = false;
  std::vector<std::string> subject_ids;
  bool recorded_stamps = false;
  std::size_t wait_readers = 0;
  double wait_timeout_s = 10.0;
  bool quiet = false;
};

int run_replay(const ReplayOptions& o) {
  StopOnSignal signals(nullptr);
  const nodes::SessionContents session = nodes::read_session(o.session);
  const std::vector<std::uint32_t> only = parse_id_list(o.subject_ids);
  std::vector<bus::ImuSample> samples;
  samples.reserve(session.imu.size());
  for (const auto& r : session.imu)
    if (only.empty() || std::find(only.begin(), only.end(), r.message.subject_id) != only.end())
      samples.push_back(r.message);
  if (samples.empty())
    throw io::InputError(o.session, only.empty() ? "no IMU samples in the session"
                                                 : "no IMU samples of the chosen subject(s) in the session");
  nodes::SessionReplayParams p;
  p.speed = o.speed;
  p.loop = o.loop;
  p.stamps = o.recorded_stamps ? nodes::StampMode::Recorded : nodes::StampMode::Shifted;
  p.wait_for_readers = o.wait_readers;
  p.wait_for_readers_timeout_s = o.wait_timeout_s;
  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_replay");
  auto participant = bus::make_participant(bo);
  nodes::SessionReplayNode node(*participant, std::move(samples), p);
  signals.set([&node] { node.stop(); });
  if (!o.quiet) {
    fmt::print("twistmocap replay: {} ({:.1f} s{}{}) -> {}\n", o.session, node.duration_s(),
               session.truncated ? ", cut short: " + session.truncation_reason : std::string(),
               o.speed != 1.0 ? fmt::format(", speed {:g}", o.speed) : std::string(), describe(bo));
    std::fflush(stdout);
  }
  node.run();
  const auto c = node.counters();
  if (!o.quiet) fmt::print("twistmocap replay: {} samples published, {} passes, {} write failures\n", c.published,
                           c.passes, c.write_failures);
  return c.write_failures == 0 ? 0 : 1;
}

}  // namespace

void register_replay(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "replay",
      "Publish a recorded session's IMU samples on the bus at their original timing, so a live fusion\n"
      "re-runs on them: fresh publish stamps, recorded sequence numbers and readings, sensor stamps moved\n"
      "to now by whole seconds (docs/recording.md).");
  auto o = std::make_shared<ReplayOptions>();
  sub->add_option("session", o->session, "Session file (.mcap) written by `twistmocap record`")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--speed", o->speed, "Playback speed factor")->check(CLI::Range(0.01, 100.0))->capture_default_str();
  sub->add_flag("--loop", o->loop, "Start over at the end (stamps and sequence numbers go on)");
  sub->add_option("--subject-id", o->subject_ids, "Only these subjects, e.g. 1 or 1-3 (default: all)");
  sub->add_flag("--recorded-stamps", o->recorded_stamps,
                "Publish the recorded sensor stamps unchanged (a live fusion would release every frame "
                "incomplete: its bounded wait runs on its own clock)");
  sub->add_option("--wait-for-readers", o->wait_readers, "Wait until this many readers (a fusion) are matched")
      ->capture_default_str();
  sub->add_option("--wait-timeout", o->wait_timeout_s, "Give up waiting for readers after this long [s]")
      ->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "No start line and no summary");
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("replay", [&] { return run_replay(*o); }); });
}

}  // namespace twistmocap::cli
