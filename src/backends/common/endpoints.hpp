#pragma once
// Private to the backends: bus::Writer and bus::Reader once for both vendors. The neutral
// part (topic name, QoS from the table, keys, matched counts, the reader's queue and events,
// the forwarding of the interface) lives here; a vendor supplies only the class that owns its
// middleware entity:
//
//   VendorWriter(std::shared_ptr<Core>, const WriterSetup&, MatchState&)  — sets the match
//     bool write(const Bus&), dispose(const Bus& keyed), unregister(const Bus& keyed)
//     bool wait_for_acknowledgments(std::chrono::milliseconds)
//   VendorReader(std::shared_ptr<Core>, const ReaderSetup&, ReaderState<Bus>&) — its
//     listener converts and calls the ReaderState
//
// The vendor object is the last member: it is destroyed first, which stops its listener
// before the state it calls into goes away.

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "backends/common/endpoint_state.hpp"
#include "backends/common/instance_key.hpp"
#include "twistmocap/bus/endpoint.hpp"
#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/topics.hpp"

namespace twistmocap::backends::common {

/// What the neutral writer options resolve to.
struct WriterSetup {
  std::string topic_name;
  bus::QosSpec qos;
  std::int32_t ownership_strength = 0;
  /// ROS-facing (bus::is_ros2): USER_DATA below, and Fast DDS data sharing off (as rmw).
  bool ros2 = false;
  /// USER_DATA of the endpoint: "typehash=<RIHS01_…>;" on ROS topics (as rmw does), else empty.
  std::string user_data;
  /// The publisher's partition, checked (empty: the default partition).
  std::string partition;
};

/// What the neutral reader options resolve to.
struct ReaderSetup {
  std::string topic_name;
  bus::QosSpec qos;
  bool ros2 = false;
  std::string user_data;
  /// The subscriber's partition, checked (empty: the default partition).
  std::string partition;
};

/// The partition name as given, or BusError: 1..200 of [A-Za-z0-9_.:/-], and for a reader
/// also the fnmatch wildcards * ? [ ] — a writer's name is one partition, never a pattern
/// (DDS allows patterns on both sides, but two patterns never match each other: a pattern
/// writer would be a silent no-match). Empty: the default partition.
inline std::string checked_partition(const std::string& name, bool reader) {
  if (name.empty()) return name;
  const bool wildcard = name.find_first_of("*?[]") != std::string::npos;
  if (wildcard && !reader)
    throw bus::BusError("partition '" + name + "': a writer's partition is one name, not a pattern (no * ? [ ])");
  const bool allowed = name.size() <= 200 && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '.' || c == ':' || c == '/' || c == '-' || c == '*' ||
           c == '?' || c == '[' || c == ']';
  });
  if (!allowed) throw bus::BusError("partition '" + name + "' must be 1..200 of [A-Za-z0-9_.:/-]");
  return name;
}

inline std::string resolve_topic(const std::string& requested, bus::Topic topic) {
  return requested.empty() ? std::string(bus::topic_name(topic)) : requested;
}

/// The USER_DATA rmw (Iron, Jazzy) puts on an endpoint of a ROS topic: its type's hash, the
/// same whatever the topic's name (rt/tf_static carries the TFMessage hash).
inline std::string ros2_user_data(bus::Topic topic) {
  return bus::is_ros2(topic) ? "typehash=" + std::string(bus::ros2_type_hash(topic)) + ";" : std::string();
}

template <class Bus>
WriterSetup writer_setup(const bus::WriterOptions& o) {
  constexpr bus::Topic topic = bus::TopicTraits<Bus>::topic;
  return {resolve_topic(o.topic_name, topic), bus::qos_spec(o.qos.value_or(bus::TopicTraits<Bus>::writer_qos)),
          o.ownership_strength, bus::is_ros2(topic), ros2_user_data(topic), checked_partition(o.partition, false)};
}

template <class Bus>
ReaderSetup reader_setup(const bus::ReaderOptions<Bus>& o) {
  constexpr bus::Topic topic = bus::TopicTraits<Bus>::topic;
  return {resolve_topic(o.topic_name, topic), bus::qos_spec(o.qos.value_or(bus::TopicTraits<Bus>::reader_qos)),
          bus::is_ros2(topic), ros2_user_data(topic), checked_partition(o.partition, true)};
}

template <class Bus, class VendorWriter>
class Writer final : public bus::Writer<Bus> {
 public:
  template <class Core>
  Writer(std::shared_ptr<Core> core, const bus::WriterOptions& o)
      : setup_(writer_setup<Bus>(o)), vendor_(std::move(core), setup_, match_) {}

  bool write(const Bus& sample) override {
    // The wire bound, refused here alike for both vendors (Fast DDS would throw inside its
    // serializer, a Cyclone C struct would be built past its scratch).
    if constexpr (std::is_same_v<Bus, bus::ImuHubSample>)
      if (sample.samples.size() > bus::kMaxHubSamples) return false;
    return vendor_.write(sample);
  }
  // A keyless (ROS 2) topic has no instance to dispose or unregister.
  bool dispose(const bus::InstanceKey& key) override {
    if constexpr (kHasKey<Bus>) return vendor_.dispose(keyed<Bus>(key));
    return false;
  }
  bool unregister(const bus::InstanceKey& key) override {
    if constexpr (kHasKey<Bus>) return vendor_.unregister(keyed<Bus>(key));
    return false;
  }
  std::size_t matched_count() const override { return match_.get(); }
  bool wait_for_matched(std::size_t count, std::chrono::milliseconds timeout) override {
    return match_.wait_for(count, timeout);
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return vendor_.wait_for_acknowledgments(timeout);
  }
  const std::string& topic_name() const override { return setup_.topic_name; }

 private:
  WriterSetup setup_;
  MatchState match_;
  VendorWriter vendor_;
};

template <class Bus, class VendorReader>
class Reader final : public bus::Reader<Bus> {
 public:
  template <class Core>
  Reader(std::shared_ptr<Core> core, const bus::ReaderOptions<Bus>& o)
      : setup_(reader_setup<Bus>(o)), state_(o), vendor_(std::move(core), setup_, state_) {}

  std::size_t take(std::vector<Bus>& out) override { return state_.take(out); }
  std::size_t take_events(std::vector<bus::ReaderEvent>& out) override { return state_.take_events(out); }
  bool wait(std::chrono::milliseconds timeout) override { return state_.wait(timeout); }
  std::uint64_t dropped() const override { return state_.dropped(); }
  std::size_t matched_count() const override { return state_.match.get(); }
  bool wait_for_matched(std::size_t count, std::chrono::milliseconds timeout) override {
    return state_.match.wait_for(count, timeout);
  }
  const std::string& topic_name() const override { return setup_.topic_name; }

 private:
  ReaderSetup setup_;
  ReaderState<Bus> state_;
  VendorReader vendor_;
};

}  // namespace twistmocap::backends::common
