#include "twistmocap/bus/options.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus {

namespace {
std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

// A host name as RFC 1123 allows it (letters, digits, '-', '.'), so nothing that could
// break out of the XML fragments the backends build.
bool is_host_name(const std::string& s) {
  if (s.empty() || s.size() > 253) return false;
  return std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '.';
  });
}
}  // namespace

Vendor parse_vendor(std::string_view text) {
  const std::string t = lower(text);
  if (t == "fastdds" || t == "fast-dds" || t == "fastrtps") return Vendor::FastDds;
  if (t == "cyclone" || t == "cyclonedds") return Vendor::Cyclone;
  throw BusError("unknown DDS vendor '" + std::string(text) + "' (expected fastdds or cyclone)");
}

Discovery parse_discovery(std::string_view text) {
  const std::string t = lower(text);
  if (t == "localhost") return Discovery::Localhost;
  if (t == "subnet") return Discovery::Subnet;
  if (t == "peers") return Discovery::Peers;
  if (t == "server") return Discovery::Server;
  throw BusError("unknown discovery '" + std::string(text) +
                 "' (expected localhost, subnet, peers or server)");
}

std::string_view name(Vendor vendor) {
  return vendor == Vendor::FastDds ? "fastdds" : "cyclone";
}

std::string_view name(Discovery discovery) {
  switch (discovery) {
    case Discovery::Localhost: return "localhost";
    case Discovery::Subnet: return "subnet";
    case Discovery::Peers: return "peers";
    case Discovery::Server: return "server";
  }
  return "unknown";
}

HostPort parse_host_port(std::string_view text) {
  const std::string t(text);
  const std::size_t colon = t.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == t.size())
    throw BusError("'" + t + "' is not host:port (e.g. 10.0.0.1:11811)");
  HostPort hp;
  hp.host = t.substr(0, colon);
  if (!is_ipv4(hp.host) && !is_host_name(hp.host)) throw BusError("'" + hp.host + "' is not an address or host name");
  const std::string port = t.substr(colon + 1);
  if (port.size() > 5 || !std::all_of(port.begin(), port.end(), [](unsigned char c) { return std::isdigit(c); }) ||
      std::stoul(port) == 0 || std::stoul(port) > 65535)
    throw BusError("'" + port + "' in '" + t + "' is not a port (1..65535)");
  hp.port = static_cast<std::uint16_t>(std::stoul(port));
  return hp;
}

Vendor default_vendor() {
  const char* env = std::getenv("TWISTMOCAP_DDS");
  if (env == nullptr || *env == '\0') return Vendor::FastDds;
  try {
    return parse_vendor(env);
  } catch (const BusError& e) {
    throw BusError(std::string("TWISTMOCAP_DDS: ") + e.what());
  }
}

SecurityFiles security_files(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::absolute(dir, ec);
  if (ec || !fs::is_directory(root, ec))
    throw BusError("security enclave '" + dir + "' is not a directory (make one with `twistmocap security init`)");
  auto file = [&](const char* name) {
    const fs::path p = root / name;
    if (!fs::is_regular_file(p, ec) || !std::ifstream(p).good())
      throw BusError("security enclave '" + dir + "' lacks " + name + " (" + p.string() + ")");
    return p.lexically_normal().string();
  };
  SecurityFiles f;
  f.identity_ca = file("identity_ca.cert.pem");
  f.certificate = file("cert.pem");
  f.private_key = file("key.pem");
  f.permissions_ca = file("permissions_ca.cert.pem");
  f.governance = file("governance.p7s");
  f.permissions = file("permissions.p7s");
  if (fs::is_regular_file(root / "crl.pem", ec)) f.crl = file("crl.pem");
  // Both vendors take the paths inside URIs and property values: keep to plain characters.
  for (const std::string* p : {&f.identity_ca, &f.certificate, &f.private_key, &f.permissions_ca, &f.governance,
                               &f.permissions, &f.crl})
    if (p->find_first_of(",;<>\"&\'") != std::string::npos)
      throw BusError("security enclave path '" + *p + "' must not contain , ; < > & quotes");
  return f;
}

void validate(const BusOptions& o) {
  // RTPS port = 7400 + 250 * domain + offsets must stay below 65536.
  if (o.domain_id < 0 || o.domain_id > 232)
    throw BusError("domain id " + std::to_string(o.domain_id) + " out of range 0..232");
  if (!o.interface_address.empty() && !is_ipv4(o.interface_address))
    throw BusError("interface address '" + o.interface_address + "' is not an IPv4 address");
  if (o.discovery == Discovery::Subnet && o.interface_address.empty())
    throw BusError("discovery 'subnet' needs the interface address (e.g. --interface 192.168.1.10)");
  if (o.discovery == Discovery::Peers && o.peers.empty())
    throw BusError("discovery 'peers' needs at least one peer address");
  if (o.discovery == Discovery::Server) {
    if (o.vendor.value_or(default_vendor()) == Vendor::Cyclone)
      throw BusError("discovery 'server' is Fast DDS's Discovery Server; Cyclone DDS 0.10 has none: use "
                     "discovery 'peers' (--discovery peers --peer HOST, unicast, no multicast) instead");
    const bool any_server = std::any_of(o.discovery_servers.begin(), o.discovery_servers.end(),
                                        [](const std::string& s) { return !s.empty(); });
    if (!any_server && !o.serve_discovery)
      throw BusError("discovery 'server' needs a server address (e.g. --discovery-server 10.0.0.1:11811)");
  }
  for (const auto& s : o.discovery_servers)
    if (!s.empty()) parse_host_port(s);  // empty: no server with this id (as in ROS_DISCOVERY_SERVER)
  if (o.serve_discovery) {
    if (o.discovery != Discovery::Server) throw BusError("a discovery server must use discovery 'server'");
    if (o.vendor.value_or(default_vendor()) != Vendor::FastDds)
      throw BusError("the discovery server is a Fast DDS participant (Cyclone DDS 0.10 has none)");
    if (!is_ipv4(parse_host_port(o.serve_discovery->listen).host))
      throw BusError("a discovery server listens on an IPv4 address, not '" + o.serve_discovery->listen + "'");
  }
  for (const auto& p : o.peers)
    if (!is_ipv4(p) && !is_host_name(p)) throw BusError("peer '" + p + "' is not an address or host name");
  if (o.name.empty() || o.name.size() > 200 || !std::all_of(o.name.begin(), o.name.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '/';
      }))
    throw BusError("participant name '" + o.name + "' must be 1..200 of [A-Za-z0-9_./-]");
  if (o.security_dir) security_files(*o.security_dir);
}

}  // namespace twistmocap::bus
