// twistmocap echo: live terminal view of the skeletons on the bus, and a summary at exit.

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/nodes/echo_node.hpp"

namespace twistmocap::cli {
namespace {

struct EchoOptions {
  BusCliOptions bus;
  bool reliable = false, plain = false, no_live = false, quiet = false;
  double duration_s = 0.0;
  std::uint64_t count = 0;
  std::vector<std::string> subjects;
  std::string record;
};

int run_echo(const EchoOptions& o) {
  StopOnSignal signals(nullptr);
  nodes::EchoNodeParams p;
  p.reliable = o.reliable;
  if (o.duration_s > 0) p.duration_s = o.duration_s;
  if (o.count > 0) p.count = o.count;
  p.subjects = parse_id_list(o.subjects);
  p.record_csv = o.record;
  p.ansi = !o.plain && ::isatty(STDOUT_FILENO);
  p.live_view = !o.no_live;
  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_echo");
  auto participant = bus::make_participant(bo);
  nodes::EchoNode node(*participant, p, std::cout);
  signals.set([&node] { node.stop(); });
  if (!o.quiet && !p.ansi) fmt::print("twistmocap echo: {}\n", describe(bo));
  std::fflush(stdout);
  const nodes::EchoSummary s = node.run();
  if (!o.quiet) nodes::print_summary(std::cout, s);
  std::cout.flush();
  if (s.skeletons == 0 && !signals.received()) {
    fmt::print(stderr, "twistmocap echo: no skeleton received from {} in {:.3g} s\n", describe(bo),
               o.duration_s > 0 ? o.duration_s : s.elapsed_s);
    return 1;
  }
  return 0;
}

}  // namespace

void register_echo(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "echo",
      "Live terminal view of the skeletons on the bus: per subject rate, end-to-end latency (p50/p99), fusion "
      "state, key joint angles and sensor health; a summary at exit. Exit 1 if nothing was received.");
  auto o = std::make_shared<EchoOptions>();
  sub->add_flag("--reliable", o->reliable, "Reliable skeleton reader (default best effort: newest frame only)");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds")->check(CLI::PositiveNumber);
  sub->add_option("--count", o->count, "Stop after this many skeletons")->check(CLI::PositiveNumber);
  sub->add_option("--subject", o->subjects, "Only these subject ids, e.g. 1-3 (repeatable; default all)");
  sub->add_option("--record", o->record, "Write every received skeleton to this CSV file (docs/nodes.md)");
  sub->add_flag("--plain", o->plain, "Plain lines once a second even on a terminal (no ANSI redraw)");
  sub->add_flag("--no-live", o->no_live, "No live view, only the summary");
  sub->add_flag("--quiet", o->quiet, "No start line and no summary");
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("echo", [&] { return run_echo(*o); }); });
}

}  // namespace twistmocap::cli
