// BusOptions for the discovery-server mode (docs/scale-out.md): parsing, host:port, and the
// combinations validate() refuses with a reason — Cyclone (no discovery server in 0.10) named
// with its alternative, a missing server address, a server that does not listen on IPv4.

#include <gtest/gtest.h>

#include <string>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/options.hpp"

namespace twistmocap::bus {
namespace {

std::string reason(const BusOptions& o) {
  try {
    validate(o);
  } catch (const BusError& e) {
    return e.what();
  }
  return {};
}

BusOptions server_client(Vendor vendor) {
  BusOptions o;
  o.vendor = vendor;
  o.discovery = Discovery::Server;
  o.discovery_servers = {"10.0.0.1:11811"};
  return o;
}

TEST(DiscoveryServerOptions, ServerIsADiscoveryName) {
  EXPECT_EQ(parse_discovery("server"), Discovery::Server);
  EXPECT_EQ(parse_discovery("Server"), Discovery::Server);
  EXPECT_EQ(name(Discovery::Server), "server");
  try {
    parse_discovery("dds-router");
    ADD_FAILURE() << "no BusError";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("peers or server"), std::string::npos) << e.what();
  }
}

TEST(DiscoveryServerOptions, HostPortIsParsedAndChecked) {
  const HostPort a = parse_host_port("10.0.0.1:11811");
  EXPECT_EQ(a.host, "10.0.0.1");
  EXPECT_EQ(a.port, 11811);
  const HostPort b = parse_host_port("ds.ward-a.local:65535");
  EXPECT_EQ(b.host, "ds.ward-a.local");
  EXPECT_EQ(b.port, 65535);
  for (const char* bad : {"10.0.0.1", "10.0.0.1:", ":11811", "10.0.0.1:0", "10.0.0.1:65536", "10.0.0.1:11811x",
                          "a b:1", "10.0.0.1:-5", "host:123456"})
    EXPECT_THROW(parse_host_port(bad), BusError) << bad;
}

TEST(DiscoveryServerOptions, AFastDdsClientNeedsAServer) {
  EXPECT_EQ(reason(server_client(Vendor::FastDds)), "");
  BusOptions none = server_client(Vendor::FastDds);
  none.discovery_servers.clear();
  EXPECT_NE(reason(none).find("needs a server address"), std::string::npos) << reason(none);
  BusOptions only_id1 = server_client(Vendor::FastDds);
  only_id1.discovery_servers = {"", "10.0.0.2:11811"};  // an empty entry skips id 0
  EXPECT_EQ(reason(only_id1), "");
  only_id1.discovery_servers = {"", ""};
  EXPECT_NE(reason(only_id1).find("needs a server address"), std::string::npos) << reason(only_id1);
  BusOptions bad = server_client(Vendor::FastDds);
  bad.discovery_servers = {"10.0.0.1"};
  EXPECT_NE(reason(bad).find("host:port"), std::string::npos) << reason(bad);
}

TEST(DiscoveryServerOptions, CycloneHasNoDiscoveryServerAndIsToldToUsePeers) {
  const std::string r = reason(server_client(Vendor::Cyclone));
  EXPECT_NE(r.find("Cyclone"), std::string::npos) << r;
  EXPECT_NE(r.find("discovery 'peers'"), std::string::npos) << r;
}

TEST(DiscoveryServerOptions, AServerListensOnIpv4WithServerDiscovery) {
  BusOptions s;
  s.vendor = Vendor::FastDds;
  s.discovery = Discovery::Server;
  s.serve_discovery = DiscoveryServerRole{"10.0.0.1:11811", 0};
  EXPECT_EQ(reason(s), "");  // no fellow servers needed
  s.serve_discovery->listen = "0.0.0.0:11811";
  EXPECT_EQ(reason(s), "");
  s.serve_discovery->listen = "ds.local:11811";
  EXPECT_NE(reason(s).find("IPv4"), std::string::npos) << reason(s);
  s.serve_discovery->listen = "10.0.0.1:11811";
  s.discovery = Discovery::Peers;
  s.peers = {"10.0.0.2"};
  EXPECT_NE(reason(s).find("must use discovery 'server'"), std::string::npos) << reason(s);
  s.discovery = Discovery::Server;
  s.vendor = Vendor::Cyclone;
  EXPECT_NE(reason(s), "");
}

}  // namespace
}  // namespace twistmocap::bus
