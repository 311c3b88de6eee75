#pragma once
// Helpers for DDS tests: loopback participants on this executable's own domain, unique
// topic names, and collectors that wait on a condition variable for real samples.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "twistmocap/bus/participant.hpp"

#ifndef TWISTMOCAP_TEST_DOMAIN_ID
#error "each DDS test executable defines its own TWISTMOCAP_TEST_DOMAIN_ID"
#endif

namespace twistmocap::bus::test {

using namespace std::chrono_literals;

inline constexpr int kDomain = TWISTMOCAP_TEST_DOMAIN_ID;
inline constexpr auto kTimeout = 10s;  // generous: first cross-vendor sample can take ~1 s

inline std::string unique_topic(const std::string& base) {
  static std::atomic<int> counter{0};
  return "test/" + base + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
}

inline BusOptions loopback(Vendor vendor, const std::string& name) {
  BusOptions o;
  o.vendor = vendor;
  o.domain_id = kDomain;
  o.discovery = Discovery::Localhost;
  o.name = name;
  return o;
}

inline WriterOptions writer_options(const std::string& topic, std::int32_t strength = 0) {
  WriterOptions o;
  o.topic_name = topic;
  o.ownership_strength = strength;
  return o;
}
template <class T>
ReaderOptions<T> reader_options(const std::string& topic) {
  ReaderOptions<T> o;
  o.topic_name = topic;
  return o;
}

/// Collects what a reader's callbacks deliver (on the middleware thread: push + notify only).
template <class T>
class Collector {
 public:
  ReaderOptions<T> options(const std::string& topic, std::optional<QosProfile> qos = std::nullopt) {
    ReaderOptions<T> o;
    o.topic_name = topic;
    o.qos = qos;
    o.on_sample = [this](const T& s) {
      {
        std::lock_guard lock(mutex_);
        samples_.push_back(s);
      }
      cv_.notify_all();
    };
    o.on_event = [this](const ReaderEvent& e) {
      {
        std::lock_guard lock(mutex_);
        events_.push_back(e);
      }
      cv_.notify_all();
    };
    return o;
  }

  /// Waits until pred(samples, events) holds; false on timeout.
  bool wait_until(const std::function<bool(const std::vector<T>&, const std::vector<ReaderEvent>&)>& pred,
                  std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return pred(samples_, events_); });
  }
  bool wait_samples(std::size_t n, std::chrono::milliseconds timeout) {
    return wait_until([n](const auto& s, const auto&) { return s.size() >= n; }, timeout);
  }
  bool wait_event(ReaderEventKind kind, std::chrono::milliseconds timeout,
                  const std::function<bool(const ReaderEvent&)>& match = nullptr) {
    return wait_until(
        [&](const auto&, const auto& events) {
          for (const auto& e : events)
            if (e.kind == kind && (!match || match(e))) return true;
          return false;
        },
        timeout);
  }
  std::vector<T> samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }
  std::vector<ReaderEvent> events() const {
    std::lock_guard lock(mutex_);
    return events_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> samples_;
  std::vector<ReaderEvent> events_;
};

/// Writes make(i) for i = 0, 1, … every `period` until `done()` holds (checked by waiting on
/// the collector's condition variable between writes) or the timeout passes.
template <class T, class C>
bool publish_until(Writer<T>& writer, Collector<C>& collector,
                   const std::type_identity_t<std::function<T(int)>>& make,
                   const std::type_identity_t<std::function<bool(const std::vector<C>&, const std::vector<ReaderEvent>&)>>& done,
                   std::chrono::milliseconds timeout = kTimeout, std::chrono::milliseconds period = 20ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (int i = 0; std::chrono::steady_clock::now() < end; ++i) {
    writer.write(make(i));
    if (collector.wait_until(done, period)) return true;
  }
  return false;
}

/// publish_until's condition: at least n samples arrived.
inline auto at_least(std::size_t n) {
  return [n](const auto& samples, const auto&) { return samples.size() >= n; };
}

/// A writer vendor and a reader vendor: the parameter of tests run per vendor pair.
struct VendorPair {
  Vendor writer;
  Vendor reader;
};

inline std::string vendor_pair_name(const testing::TestParamInfo<VendorPair>& info) {
  return std::string(name(info.param.writer)) + "_to_" + std::string(name(info.param.reader));
}

}  // namespace twistmocap::bus::test
