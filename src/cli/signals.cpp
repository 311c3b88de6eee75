#include "signals.hpp"

#include <pthread.h>
#include <signal.h>

namespace twistmocap::cli {
namespace {

sigset_t signal_set(bool child_exit) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  if (child_exit) sigaddset(&set, SIGCHLD);
  return set;
}

}  // namespace

StopOnSignal::StopOnSignal(std::function<void()> on_signal, std::function<void()> on_child_exit)
    : on_signal_(std::move(on_signal)), on_child_exit_(std::move(on_child_exit)) {
  const sigset_t set = signal_set(static_cast<bool>(on_child_exit_));
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this, set] {
    while (true) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (quit_) return;  // the destructor's wake-up
      if (sig == SIGCHLD) {
        on_child_exit_();
        continue;
      }
      std::lock_guard lock(mutex_);  // with set(): the callback runs once, before or after it is set
      received_ = true;
      if (on_signal_) on_signal_();
    }
  });
}

void StopOnSignal::set(std::function<void()> on_signal) {
  std::lock_guard lock(mutex_);
  on_signal_ = std::move(on_signal);
  if (received_ && on_signal_) on_signal_();
}

StopOnSignal::~StopOnSignal() {
  quit_ = true;
  // SIGINT is blocked in that thread, so this only ends its sigwait.
  pthread_kill(thread_.native_handle(), SIGINT);
  thread_.join();
  const sigset_t set = signal_set(static_cast<bool>(on_child_exit_));
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

}  // namespace twistmocap::cli
