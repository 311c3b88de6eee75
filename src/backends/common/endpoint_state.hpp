#pragma once
// Private to the backends: the vendor-neutral half of a reader / writer. The backend's
// middleware callback hands converted samples and status values here; this turns them into
// bus::ReaderEvent (the one place for that mapping), routes them to the user's callback or
// the bounded queue, and tracks the matched count for the waits. No vendor header.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <vector>

#include "twistmocap/bus/endpoint.hpp"

namespace twistmocap::backends::common {

/// Matched-count with a wait; used by writers and readers.
class MatchState {
 public:
  void set(std::size_t count) {
    {
      std::lock_guard lock(mutex_);
      count_ = count;
    }
    cv_.notify_all();
  }
  std::size_t get() const {
    std::lock_guard lock(mutex_);
    return count_;
  }
  bool wait_for(std::size_t count, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= count; });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::size_t count_ = 0;
};

/// What a vendor's reader listener calls, on the middleware thread. The counts are the
/// vendor status fields (int32 in Fast DDS, uint32 in Cyclone), narrowed here once.
template <class T>
class ReaderState {
 public:
  explicit ReaderState(const bus::ReaderOptions<T>& options)
      : on_sample_(options.on_sample), on_event_(options.on_event),
        capacity_(options.queue_capacity == 0 ? 1 : options.queue_capacity) {}

  void deliver(const T& sample) {
    if (on_sample_) {
      on_sample_(sample);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      if (samples_.size() >= capacity_) {
        samples_.pop_front();
        ++dropped_;
      }
      samples_.push_back(sample);
    }
    cv_.notify_all();
  }

  /// An invalid sample: `kind` is InstanceDisposed or InstanceNoWriters.
  void instance_changed(bus::ReaderEventKind kind, const bus::InstanceKey& key) {
    bus::ReaderEvent e;
    e.kind = kind;
    e.key = key;
    push_event(e);
  }
  void subscription_matched(std::int64_t current, std::int64_t total) {
    match.set(current < 0 ? 0 : static_cast<std::size_t>(current));
    bus::ReaderEvent e;
    e.kind = bus::ReaderEventKind::SubscriptionMatched;
    e.matched_count = narrow(current);
    e.total_count = narrow(total);
    push_event(e);
  }
  void deadline_missed(const bus::InstanceKey& key, std::int64_t total) {
    bus::ReaderEvent e;
    e.kind = bus::ReaderEventKind::DeadlineMissed;
    e.key = key;
    e.total_count = narrow(total);
    push_event(e);
  }
  void liveliness_changed(std::int64_t alive, std::int64_t not_alive) {
    bus::ReaderEvent e;
    e.kind = bus::ReaderEventKind::LivelinessChanged;
    e.alive_count = narrow(alive);
    e.not_alive_count = narrow(not_alive);
    push_event(e);
  }
  void incompatible_qos(std::int64_t total) { counted(bus::ReaderEventKind::IncompatibleQos, total); }
  void sample_lost(std::int64_t total) { counted(bus::ReaderEventKind::SampleLost, total); }

  // The bus::Reader side, called by the user's thread.
  std::size_t take(std::vector<T>& out) {
    std::lock_guard lock(mutex_);
    const std::size_t n = samples_.size();
    out.insert(out.end(), samples_.begin(), samples_.end());
    samples_.clear();
    return n;
  }
  std::size_t take_events(std::vector<bus::ReaderEvent>& out) {
    std::lock_guard lock(mutex_);
    const std::size_t n = events_.size();
    out.insert(out.end(), events_.begin(), events_.end());
    events_.clear();
    return n;
  }
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return !samples_.empty() || !events_.empty(); });
  }
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

  MatchState match;

 private:
  static std::int32_t narrow(std::int64_t v) { return static_cast<std::int32_t>(v); }

  void counted(bus::ReaderEventKind kind, std::int64_t total) {
    bus::ReaderEvent e;
    e.kind = kind;
    e.total_count = narrow(total);
    push_event(e);
  }

  void push_event(const bus::ReaderEvent& event) {
    if (on_event_) {
      on_event_(event);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      if (events_.size() >= capacity_) events_.pop_front();
      events_.push_back(event);
    }
    cv_.notify_all();
  }

  std::function<void(const T&)> on_sample_;
  std::function<void(const bus::ReaderEvent&)> on_event_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> samples_;
  std::deque<bus::ReaderEvent> events_;
  std::uint64_t dropped_ = 0;
};

}  // namespace twistmocap::backends::common
