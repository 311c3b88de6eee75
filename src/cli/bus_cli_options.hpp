#pragma once
// What every bus-using command shares: the DDS options (--dds, --domain, --discovery,
// --interface, --peer, --discovery-server, --security) turned into bus::BusOptions, and one error-to-exit-code mapping.
// (SIGINT/SIGTERM: signals.hpp; --body/--height/--sensors: subject_options.hpp.)

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twistmocap/bus/options.hpp"

namespace twistmocap::cli {

struct BusCliOptions {
  std::optional<bus::Vendor> vendor;  ///< nullopt: TWISTMOCAP_DDS, else fastdds
  std::optional<int> domain;  ///< nullopt: $ROS_DOMAIN_ID (as ROS 2 does), else 0
  bus::Discovery discovery = bus::Discovery::Localhost;
  std::string interface_address;
  std::vector<std::string> peers;
  std::vector<std::string> discovery_servers;  ///< host:port, for --discovery server
  std::optional<std::string> security_dir;     ///< --security: DDS-Security enclave (docs/security.md)
};

/// Adds the options to a subcommand (group "DDS").
void add_bus_options(CLI::App& sub, BusCliOptions& o);
/// Adds a --dds-like option for one vendor (fastdds | cyclone; parse_vendor's aliases accepted).
CLI::Option* add_vendor_option(CLI::App& sub, const std::string& flag, std::optional<bus::Vendor>& vendor,
                               const std::string& help);

/// Checked BusOptions; throws std::invalid_argument with a one-line reason (bad vendor, discovery,
/// domain, missing or malformed address).
bus::BusOptions to_bus_options(const BusCliOptions& o, const std::string& participant_name);

/// The options of a discovery server (`twistmocap discovery-server`): listening on `listen`
/// (IPv4:port) as server `id`; `fellow_servers` by id (this one's entry is skipped). Throws
/// std::invalid_argument as to_bus_options.
bus::BusOptions to_bus_options_for_server(const BusCliOptions& o, const std::string& listen, std::uint8_t id,
                                          const std::vector<std::string>& fellow_servers,
                                          const std::string& participant_name);

/// "fastdds, domain 0, localhost discovery" — for start lines and error messages.
std::string describe(const bus::BusOptions& o);

/// Runs `body` mapping bus::BusError (the middleware refused: exit 1),
/// io::InputError (exit 2), std::invalid_argument (exit 2) and other exceptions (exit 1) to one
/// line on stderr prefixed with the command name. Returns the exit status.
int guarded(const std::string& command, const std::function<int()>& body);

/// Parses "1,2,5-8" (and repeated options) into ids; throws std::invalid_argument.
std::vector<std::uint32_t> parse_id_list(const std::vector<std::string>& items);

}  // namespace twistmocap::cli
