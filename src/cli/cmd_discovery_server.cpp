// twistmocap discovery-server: a Fast DDS Discovery Server for networks without multicast
// (docs/scale-out.md). Participants started with `--discovery server --discovery-server
// HOST:PORT` announce themselves to it only, and it tells each of them about the others; their
// data then flows directly between them, unicast. It carries no data itself.

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "twistmocap/bus/participant.hpp"

namespace twistmocap::cli {
namespace {

struct DiscoveryServerOptions {
  std::string listen;
  int id = 0;
  std::optional<int> domain;
  std::vector<std::string> fellow_servers;
  double duration_s = 0.0;
  bool quiet = false;
};

int run_discovery_server(const DiscoveryServerOptions& o) {
  std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;
  StopOnSignal signals(nullptr);
  BusCliOptions cli;
  cli.vendor = bus::Vendor::FastDds;
  cli.domain = o.domain;
  cli.discovery = bus::Discovery::Server;
  bus::BusOptions bo = to_bus_options_for_server(cli, o.listen, static_cast<std::uint8_t>(o.id), o.fellow_servers,
                                                 "twistmocap_discovery_server_" + std::to_string(o.id));
  auto participant = bus::make_participant(bo);
  signals.set([&] {
    std::lock_guard lock(mutex);
    stop = true;
    cv.notify_all();
  });
  if (!o.quiet)
    fmt::print("twistmocap discovery-server: server id {} listening on {} (clients: --discovery server "
               "--discovery-server {}{})\n",
               o.id, o.listen, o.listen, o.id == 0 ? "" : fmt::format(" as the entry of index {}", o.id));
  std::fflush(stdout);
  std::unique_lock lock(mutex);
  if (o.duration_s > 0)
    cv.wait_for(lock, std::chrono::duration<double>(o.duration_s), [&] { return stop; });
  else
    cv.wait(lock, [&] { return stop; });
  return 0;
}

}  // namespace

void register_discovery_server(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "discovery-server",
      "Run a Fast DDS Discovery Server until Ctrl-C, for networks without multicast: start the other "
      "processes with --discovery server --discovery-server HOST:PORT (Fast DDS only; with Cyclone use "
      "--discovery peers). It relays discovery only; the data goes directly between the participants.");
  auto o = std::make_shared<DiscoveryServerOptions>();
  sub->add_option("--listen", o->listen, "IPv4:port to listen on, e.g. 10.0.0.1:11811 (0.0.0.0:PORT: every interface)")
      ->required();
  sub->add_option("--id", o->id,
                  "Server id 0..255: its GUID prefix; clients list this server at this index of their "
                  "--discovery-server list")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
  sub->add_option("--domain", o->domain, "DDS domain id (0..232; default: $ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  sub->add_option("--discovery-server", o->fellow_servers,
                  "host:port of every server, this one included, by id (repeatable; servers then share what "
                  "they know: redundancy)");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds")->check(CLI::PositiveNumber);
  sub->add_flag("--quiet", o->quiet, "No start line");
  sub->callback(
      [o, &exit_code] { exit_code = guarded("discovery-server", [&] { return run_discovery_server(*o); }); });
}

}  // namespace twistmocap::cli
