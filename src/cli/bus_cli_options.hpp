#pragma once
// What every bus-using command shares: the DDS options (--dds, --domain, --discovery,
// --interface, --peer) turned into bus::BusOptions, and SIGINT/SIGTERM wired to a stop function.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "twistmocap/bus/options.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap::cli {

struct BusCliOptions {
  std::string dds;  ///< empty: TWISTMOCAP_DDS, else fastdds
  int domain = 0;
  std::string discovery = "localhost";
  std::string interface_address;
  std::vector<std::string> peers;
};

/// Adds the options to a subcommand (group "DDS").
void add_bus_options(CLI::App& sub, BusCliOptions& o);

/// Checked BusOptions; throws std::invalid_argument with a one-line reason (bad vendor, discovery,
/// domain, missing or malformed address).
bus::BusOptions to_bus_options(const BusCliOptions& o, const std::string& participant_name);

/// "fastdds, domain 0, localhost discovery" — for start lines and error messages.
std::string describe(const bus::BusOptions& o);

/// SIGINT/SIGTERM → on_signal(), on a thread of its own (never in a signal handler). Construct it
/// before any other thread exists (before the participant): it blocks the two signals in the
/// calling thread, and threads created later inherit the mask. The destructor restores it.
class StopOnSignal {
 public:
  explicit StopOnSignal(std::function<void()> on_signal);
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  /// Late binding: the node exists only after the participant.
  void set(std::function<void()> on_signal);
  bool received() const { return received_.load(); }

 private:
  std::function<void()> on_signal_;
  std::mutex mutex_;
  std::atomic<bool> received_{false}, quit_{false};
  std::thread thread_;
};

/// Runs `body` mapping bus::BusError (the middleware refused: exit 1),
/// io::InputError (exit 2), std::invalid_argument (exit 2) and other exceptions (exit 1) to one
/// line on stderr prefixed with the command name. Returns the exit status.
int guarded(const std::string& command, const std::function<int()>& body);

/// The body model: the YAML file if given (io::InputError when unreadable or invalid), else
/// scaled from height_m.
BodyModel load_body(const std::string& body_file, double height_m);
/// The sensor map: the YAML file if given, else sensor ids 1–15 in segment order
/// (= config/sensors/full_body.yaml).
SensorMap load_sensors(const std::string& sensors_file);

/// Parses "1,2,5-8" (and repeated options) into ids; throws std::invalid_argument.
std::vector<std::uint32_t> parse_id_list(const std::vector<std::string>& items);

}  // namespace twistmocap::cli
