#pragma once
// A child process started by the demo and the bench (fork + exec), stopped for sure:
// SIGTERM, then SIGKILL after a grace period, also from the destructor. Its exit is waited
// for on a pidfd (poll with a timeout), not by polling waitpid.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace twistmocap::cli {

class ChildProcess {
 public:
  enum class Output { Inherit, Null, File };
  struct Options {
    Output output = Output::Inherit;  ///< stdout and stderr
    std::string output_file;          ///< for Output::File (truncated)
    std::vector<std::string> env;     ///< extra NAME=value entries
  };

  ChildProcess() = default;
  /// Starts argv[0] (a path) with argv; throws std::runtime_error if fork/exec fails.
  ChildProcess(const std::vector<std::string>& argv, const Options& options);
  ChildProcess(ChildProcess&& o) noexcept;
  ChildProcess& operator=(ChildProcess&& o) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  int pid() const { return pid_; }
  const std::string& label() const { return label_; }
  /// Exit status (128+signal when killed) once it ended; nullopt while it runs.
  std::optional<int> poll();
  /// Waits up to `timeout` (returns as soon as it exits; a signal to us does not cut the
  /// wait short); the exit status, or nullopt if it still runs.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// SIGTERM, wait up to `grace`, then SIGKILL; returns the exit status.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  int pid_ = -1;
  int pidfd_ = -1;  ///< readable once the child has exited
  std::optional<int> status_;
  std::string label_;
};

/// Absolute path of the running executable (/proc/self/exe).
std::string self_executable();

}  // namespace twistmocap::cli
