#pragma once
// How to join the DDS bus, vendor-neutral. make_participant() turns these into vendor
// configuration in one function per backend (docs/dds.md: "Discovery options").

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace twistmocap::bus {

enum class Vendor : std::uint8_t { FastDds, Cyclone };

enum class Discovery : std::uint8_t {
  /// Loopback only: UDP unicast on 127.0.0.1, no multicast, no shared memory, nothing leaves
  /// the host. Processes on this machine find each other. The default.
  Localhost,
  /// Multicast discovery on one interface (BusOptions::interface_address); Fast DDS's
  /// shared-memory transport off, so namespaces/containers on one host also work.
  Subnet,
  /// Unicast discovery to BusOptions::peers on BusOptions::interface_address (or every
  /// interface if empty), no multicast.
  Peers,
  /// Fast DDS Discovery Server: a client of the servers in BusOptions::discovery_servers
  /// (`twistmocap discovery-server`, or `fastdds discovery -i ID`), unicast only, no multicast;
  /// on BusOptions::interface_address (or every interface if empty). Fast DDS only: Cyclone
  /// 0.10 has no discovery server (use Peers there; docs/scale-out.md).
  Server,
};

/// The participant is itself a Fast DDS discovery server (`twistmocap discovery-server`).
struct DiscoveryServerRole {
  std::string listen;   ///< "IPv4:port" to listen on (unicast; "0.0.0.0:port": every interface)
  std::uint8_t id = 0;  ///< server id: its GUID prefix is Fast DDS's well-known one for this id
};

struct BusOptions {
  /// nullopt: default_vendor() (environment TWISTMOCAP_DDS, else Fast DDS).
  std::optional<Vendor> vendor;
  int domain_id = 0;  ///< 0..232 (RTPS port mapping limit)
  Discovery discovery = Discovery::Localhost;
  std::string interface_address;   ///< IPv4 address of the interface (Subnet: required)
  std::vector<std::string> peers;  ///< IPv4 addresses or host names (Peers: required)
  /// "host:port" of each discovery server (Server: at least one). The i-th is server id i — the
  /// ROS_DISCOVERY_SERVER convention — so its GUID prefix is known without asking it; an empty
  /// entry skips an id.
  std::vector<std::string> discovery_servers{};
  /// Set: this participant is a discovery server (discovery must be Server; the other entries
  /// of discovery_servers, if any, are its fellow servers). Fast DDS only.
  std::optional<DiscoveryServerRole> serve_discovery{};
  std::string name = "twistmocap"; ///< participant name, shown by discovery tools
  /// DDS-Security (docs/security.md): an SROS2-style enclave directory (`twistmocap security
  /// init` makes them), see SecurityFiles. nullopt: no security (the default).
  std::optional<std::string> security_dir{};
};

/// The files of an enclave, as absolute paths. DDS-Security's builtin plugins of both vendors
/// (PKI-DH, Access-Permissions, AES-GCM-GMAC) read them when the participant is created.
struct SecurityFiles {
  std::string identity_ca;     ///< identity_ca.cert.pem: the CA that signed every identity
  std::string certificate;     ///< cert.pem: this participant's identity
  std::string private_key;     ///< key.pem: its private key (unencrypted PEM)
  std::string permissions_ca;  ///< permissions_ca.cert.pem: the CA that signed the two documents
  std::string governance;      ///< governance.p7s: the domain's protection rules (S/MIME signed)
  std::string permissions;     ///< permissions.p7s: what this identity may publish/subscribe
  std::string crl;             ///< crl.pem if present (revoked identities), else empty
};
/// The enclave `dir`'s files; throws BusError naming the first one missing or unreadable.
SecurityFiles security_files(const std::string& dir);

/// "fastdds" | "cyclone" (also "fast-dds", "fastrtps", "cyclonedds"; case-insensitive).
/// Throws BusError naming the valid choices.
Vendor parse_vendor(std::string_view text);
/// "localhost" | "subnet" | "peers" | "server". Throws BusError naming the valid choices.
Discovery parse_discovery(std::string_view text);

std::string_view name(Vendor vendor);        ///< "fastdds" | "cyclone"
std::string_view name(Discovery discovery);  ///< "localhost" | "subnet" | "peers" | "server"

/// "host:port" split; throws BusError unless host is an IPv4 address or host name and port
/// 1..65535.
struct HostPort {
  std::string host;
  std::uint16_t port = 0;
};
HostPort parse_host_port(std::string_view text);

/// TWISTMOCAP_DDS if set (parsed with parse_vendor, so a bad value throws), else FastDds.
Vendor default_vendor();

/// Checks the combination (domain range, subnet needs an interface address, peers needs a
/// peer, server needs a server and Fast DDS, addresses well-formed, the security enclave
/// complete); throws BusError with a one-line reason.
void validate(const BusOptions& options);

}  // namespace twistmocap::bus
