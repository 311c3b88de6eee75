// twistmocap dashboard: the clinical dashboard — a participant on the bus and a web server
// (HTTP + Foxglove WebSocket on one port, loopback by default) serving the page built into this
// binary (docs/dashboard.md). Thin main around web::FoxgloveServer and nodes::DashboardNode.

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "subject_options.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/nodes/dashboard_node.hpp"
#include "twistmocap/nodes/session.hpp"
#include "twistmocap/web/foxglove_server.hpp"
#include "twistmocap/web/static_assets.hpp"

namespace twistmocap::cli {
namespace {

struct DashboardOptions {
  BusCliOptions bus;
  SubjectOptions subject;
  std::string bind = "127.0.0.1";
  int port = 8765;
  std::string token;
  bool read_only = false;
  std::string record_dir = "twistmocap-sessions";
  bool ros2 = false;
  double duration_s = 0.0;
  std::string url_file;
  std::vector<std::string> allowed_origins;
  bool quiet = false;
};

/// 128 random bits as hex, from the kernel.
std::string random_token() {
  std::ifstream in("/dev/urandom", std::ios::binary);
  unsigned char b[16] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) throw std::runtime_error("cannot read /dev/urandom for a token");
  std::string s;
  for (unsigned char c : b) s += fmt::format("{:02x}", c);
  return s;
}

bool is_loopback(const std::string& a) { return a.rfind("127.", 0) == 0 || a == "::1" || a == "localhost"; }

std::string url_host(const std::string& a) {
  if (a == "0.0.0.0") return "127.0.0.1";  // all interfaces: this machine's own link works
  if (a == "::") return "[::1]";
  return a.find(':') != std::string::npos ? "[" + a + "]" : a;
}

int run_dashboard(const DashboardOptions& o) {
  StopOnSignal signals(nullptr);
  if (!o.read_only && !o.token.empty() && o.token.size() < 16)
    throw std::invalid_argument("--token must have at least 16 characters (or leave it out: one is generated)");
  const std::string token = o.read_only ? std::string() : (o.token.empty() ? random_token() : o.token);
  const bus::BusOptions bo = to_bus_options(o.bus, "twistmocap_dashboard");

  web::FoxgloveServerOptions so;
  so.ws.bind_address = o.bind == "localhost" ? "127.0.0.1" : o.bind;
  so.ws.port = static_cast<std::uint16_t>(o.port);
  so.ws.allowed_origins = o.allowed_origins;
  so.name = "twistmocap dashboard " + std::string(nodes::twistmocap_version());
  so.operator_token = token;
  so.metadata = {{"version", std::string(nodes::twistmocap_version())},
                 {"vendor", std::string(bus::name(bo.vendor.value_or(bus::default_vendor())))},
                 {"domain", std::to_string(bo.domain_id)},
                 {"record_dir", o.record_dir}};
  const auto assets = web::embedded_assets();
  so.http = [assets](const web::HttpRequest& r) { return web::serve_asset(r, assets); };
  std::unique_ptr<web::FoxgloveServer> server;
  try {
    server = std::make_unique<web::FoxgloveServer>(so);
  } catch (const std::runtime_error& e) {
    fmt::print(stderr, "twistmocap dashboard: {}\n", e.what());
    return 1;
  }

  nodes::DashboardNodeParams p;
  const Subject subject = load_subject(o.subject);
  p.body = subject.model;
  p.sensors = subject.sensors;
  p.record_dir = o.record_dir;
  p.recorder.ros2 = o.ros2;
  if (o.duration_s > 0) p.duration_s = o.duration_s;
  auto participant = bus::make_participant(bo);
  nodes::DashboardNode node(*participant, *server, p);
  signals.set([&node] { node.stop(); });
  server->start();

  const std::string base = fmt::format("http://{}:{}/", url_host(so.ws.bind_address), server->port());
  const std::string operator_url = token.empty() ? base : base + "#token=" + token;
  if (!o.url_file.empty()) {
    std::ofstream f(o.url_file);
    f << operator_url << "\n";
    if (!f) throw std::runtime_error("cannot write " + o.url_file);
  }
  if (!o.quiet) {
    fmt::print("twistmocap dashboard: {}\n", describe(bo));
    if (!token.empty()) fmt::print("  operator (may calibrate and record): {}\n", operator_url);
    fmt::print("  read-only view: {}\n", base);
    fmt::print("  Foxglove / Lichtblick: open a Foxglove WebSocket connection to ws://{}:{}/\n",
               url_host(so.ws.bind_address), server->port());
    if (assets.empty()) fmt::print("  (built without the page: TWISTMOCAP_DASHBOARD_APP=OFF)\n");
    if (!is_loopback(so.ws.bind_address))
      fmt::print("  warning: serving on {} — anyone who can reach this address sees the patients' data; "
                 "commands need the operator token\n", so.ws.bind_address);
    fmt::print("  recordings go to {}/\n", o.record_dir);
    std::fflush(stdout);
  }
  node.run();
  server->stop();
  const auto c = node.counters();
  const auto s = server->counters();
  if (!o.quiet) {
    fmt::print("twistmocap dashboard: {} skeletons, {} IMU samples, {} commands sent ({} refused), {} recordings; "
               "{} connections, {} messages to browsers ({} dropped: client behind), {} client messages refused\n",
               c.skeletons, c.imu_samples, c.commands_sent, c.commands_rejected, c.recordings, s.connections_opened,
               s.messages_sent, s.messages_dropped, s.client_refused);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

void register_dashboard(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "dashboard",
      "The clinical dashboard: serves a web page (live 3D avatar, joint-angle curves, range of motion, sensor\n"
      "health, guided calibration, recording, gait cycles) and a Foxglove WebSocket (Foxglove and Lichtblick\n"
      "connect to it too) on one port, loopback by default. Commands need the operator link (token).\n"
      "docs/dashboard.md");
  auto o = std::make_shared<DashboardOptions>();
  sub->add_option("--bind", o->bind, "Address to serve on (0.0.0.0: every interface, e.g. a ward's network)")
      ->capture_default_str();
  sub->add_option("--port", o->port, "TCP port (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  sub->add_option("--token", o->token, "Operator token (default: 128 random bits, printed in the operator link)");
  sub->add_flag("--read-only", o->read_only, "No operator token: nobody may command or record from the page");
  sub->add_option("--record-dir", o->record_dir, "Where recordings started from the page are written")->capture_default_str();
  sub->add_flag("--ros2", o->ros2, "Recordings include the ROS 2 topics (tf, joint_states, …)");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--url-file", o->url_file, "Write the operator link (or the read-only one) to this file");
  sub->add_option("--allow-origin", o->allowed_origins,
                  "Also accept WebSocket connections from pages of this origin, e.g. https://app.foxglove.dev "
                  "(repeatable; default: the dashboard's own page and native clients only)");
  sub->add_flag("--quiet", o->quiet, "No start and end lines");
  add_subject_options(*sub, o->subject);
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("dashboard", [&] { return run_dashboard(*o); }); });
}

}  // namespace twistmocap::cli
