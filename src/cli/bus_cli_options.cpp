#include "bus_cli_options.hpp"

#include <iostream>
#include <stdexcept>

#include "cli_enums.hpp"
#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::cli {

CLI::Option* add_vendor_option(CLI::App& sub, const std::string& flag, std::optional<bus::Vendor>& vendor,
                               const std::string& help) {
  return enum_names(sub.add_option(flag, vendor, help), kVendorNames);
}

void add_bus_options(CLI::App& sub, BusCliOptions& o) {
  const std::string g = "DDS";
  add_vendor_option(sub, "--dds", o.vendor, "DDS vendor (default: $TWISTMOCAP_DDS, else fastdds)")->group(g);
  sub.add_option("--domain", o.domain,
                 "DDS domain id (0..232); processes must use the same one (default: $ROS_DOMAIN_ID, as ROS 2 "
                 "nodes use, else 0)")
      ->check(CLI::Range(0, 232))
      ->group(g);
  enum_names(sub.add_option("--discovery", o.discovery,
                            "localhost: loopback only, nothing leaves the host | subnet: multicast on --interface | "
                            "peers: unicast to each --peer | server: Fast DDS Discovery Server at each "
                            "--discovery-server, no multicast (Cyclone: use peers)"),
             kDiscoveryNames, bus::name(o.discovery))
      ->group(g);
  sub.add_option("--interface", o.interface_address, "IPv4 address of the network interface to use (subnet, peers)")
      ->group(g);
  sub.add_option("--peer", o.peers, "IPv4 address or host name of a peer (repeatable; discovery peers)")->group(g);
  sub.add_option("--discovery-server", o.discovery_servers,
                 "host:port of a discovery server (`twistmocap discovery-server`; repeatable, the i-th is server "
                 "id i, \"\" skips an id; discovery server)")
      ->group(g);
  sub.add_option("--security", o.security_dir,
                 "DDS-Security enclave directory (identity_ca.cert.pem, cert.pem, key.pem, permissions_ca.cert.pem, "
                 "governance.p7s, permissions.p7s; `twistmocap security init` makes them; docs/security.md)")
      ->group(g);
}

bus::BusOptions to_bus_options(const BusCliOptions& o, const std::string& participant_name) try {
  bus::BusOptions b;
  b.vendor = o.vendor ? *o.vendor : bus::default_vendor();
  b.domain_id = o.domain ? *o.domain : bus::ros_domain_id_from_environment().value_or(0);
  b.discovery = o.discovery;
  b.interface_address = o.interface_address;
  b.peers = o.peers;
  b.discovery_servers = o.discovery_servers;
  b.security_dir = o.security_dir;
  b.name = participant_name;
  // --peer (--discovery-server) without --discovery: the user clearly meant peers (server).
  if (!o.peers.empty() && o.discovery == bus::Discovery::Localhost) b.discovery = bus::Discovery::Peers;
  if (!o.discovery_servers.empty() && o.discovery == bus::Discovery::Localhost) b.discovery = bus::Discovery::Server;
  bus::validate(b);
  return b;
} catch (const bus::BusError& e) {
  throw std::invalid_argument(e.what());  // a usage error: exit 2
}

bus::BusOptions to_bus_options_for_server(const BusCliOptions& o, const std::string& listen, std::uint8_t id,
                                          const std::vector<std::string>& fellow_servers,
                                          const std::string& participant_name) try {
  bus::BusOptions b;
  b.vendor = bus::Vendor::FastDds;  // the only vendor with a discovery server
  b.domain_id = o.domain ? *o.domain : bus::ros_domain_id_from_environment().value_or(0);
  b.name = participant_name;
  b.discovery = bus::Discovery::Server;
  b.discovery_servers = fellow_servers;
  b.serve_discovery = bus::DiscoveryServerRole{listen, id};
  b.security_dir = o.security_dir;
  // Only the listening interface (all of them for 0.0.0.0).
  const std::string host = bus::parse_host_port(listen).host;
  if (host != "0.0.0.0") b.interface_address = host;
  bus::validate(b);
  return b;
} catch (const bus::BusError& e) {
  throw std::invalid_argument(e.what());
}

std::string describe(const bus::BusOptions& o) {
  std::string s(bus::name(o.vendor.value_or(bus::default_vendor())));
  s += ", domain " + std::to_string(o.domain_id) + ", " + std::string(bus::name(o.discovery)) + " discovery";
  if (!o.interface_address.empty()) s += " on " + o.interface_address;
  for (const auto& p : o.peers) s += ", peer " + p;
  for (std::size_t i = 0; i < o.discovery_servers.size(); ++i)
    if (!o.discovery_servers[i].empty()) s += ", server " + std::to_string(i) + " at " + o.discovery_servers[i];
  if (o.security_dir) s += ", security " + *o.security_dir;
  return s;
}

int guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const bus::BusError& e) {
    std::cerr << "twistmocap " << command << ": " << e.what() << "\n";
    return 1;
  } catch (const io::InputError& e) {
    std::cerr << "twistmocap " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "twistmocap " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "twistmocap " << command << ": " << e.what() << "\n";
    return 1;
  }
}

std::vector<std::uint32_t> parse_id_list(const std::vector<std::string>& items) {
  std::vector<std::uint32_t> ids;
  auto number = [](const std::string& t) -> std::uint32_t {
    std::size_t used = 0;
    unsigned long long v = 0;
    try {
      v = std::stoull(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty() || t[0] == '-' || v > 0xFFFFFFFFull)
      throw std::invalid_argument("'" + t + "' is not a sensor/subject id (an integer 0…4294967295)");
    return static_cast<std::uint32_t>(v);
  };
  for (const auto& item : items) {
    std::size_t start = 0;
    while (start <= item.size()) {
      const std::size_t comma = item.find(',', start);
      const std::string part = item.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const std::size_t dash = part.find('-', 1);
      if (dash != std::string::npos) {
        const auto a = number(part.substr(0, dash)), b = number(part.substr(dash + 1));
        if (b < a || b - a > 100000) throw std::invalid_argument("bad id range '" + part + "'");
        for (auto v = a; v <= b; ++v) ids.push_back(v);
      } else {
        ids.push_back(number(part));
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return ids;
}

}  // namespace twistmocap::cli
