#pragma once
// SIGINT/SIGTERM for every command that runs until stopped (imu, fusion, echo, demo, bench and
// the bench helpers), and SIGCHLD for the commands that start processes, handled on a thread of
// their own — never inside a signal handler — so that the callbacks may lock and notify.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace twistmocap::cli {

/// SIGINT/SIGTERM → on_signal(); with on_child_exit, also SIGCHLD → on_child_exit(). Construct it
/// before any other thread exists (before the participant, before the first child process): it
/// blocks the signals in the calling thread, and threads created later inherit the mask (ChildProcess
/// clears it in the child before exec). The destructor restores it.
class StopOnSignal {
 public:
  explicit StopOnSignal(std::function<void()> on_signal, std::function<void()> on_child_exit = {});
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  /// Late binding: the node exists only after the participant. Runs it at once if a signal came.
  void set(std::function<void()> on_signal);
  bool received() const { return received_.load(); }

 private:
  std::function<void()> on_signal_, on_child_exit_;
  std::mutex mutex_;
  std::atomic<bool> received_{false}, quit_{false};
  std::thread thread_;
};

/// One condition for a command that waits on several things at once — a stop signal, a child
/// process's exit, its own reader callbacks — so that it waits instead of polling. Whoever changes
/// what a wait's predicate reads does so inside update() (the lock), which wakes the waiter.
class Wakeup {
 public:
  template <class F>
  void update(F&& change) {
    {
      std::lock_guard lock(mutex_);
      change();
    }
    cv_.notify_all();
  }
  void notify() {
    update([] {});
  }
  void request_stop() {
    update([this] { stop_ = true; });
  }
  bool stop_requested() const { return stop_.load(); }

  /// Waits until pred() holds (evaluated under the lock, once per wake-up), a stop was requested
  /// or `deadline`; returns pred()'s last value.
  template <class Clock, class Duration, class Pred>
  bool wait_until(std::chrono::time_point<Clock, Duration> deadline, Pred pred) {
    std::unique_lock lock(mutex_);
    bool holds = false;
    cv_.wait_until(lock, deadline, [&] { return (holds = pred()) || stop_.load(); });
    return holds;
  }
  template <class Rep, class Period, class Pred>
  bool wait_for(std::chrono::duration<Rep, Period> timeout, Pred pred) {
    return wait_until(std::chrono::steady_clock::now() + timeout, std::move(pred));
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> stop_{false};
};

}  // namespace twistmocap::cli
