#pragma once
// Writers and readers of one topic. Interfaces only; each backend implements them.
//
// Threading: a reader's on_sample / on_event callbacks run on the middleware's own thread.
// They must only convert and enqueue (push into the node's queue, notify) — never compute,
// block or publish there. Without callbacks, samples and events are queued inside the
// reader and fetched with take() / take_events() after wait().

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "twistmocap/bus/qos.hpp"

namespace twistmocap::bus {

/// Instance identity on every topic: sensor_id is 0 on the subject-keyed topics, and the hub_id
/// on twistmocap/imu_hub (its instances are (subject, hub)).
struct InstanceKey {
  std::uint32_t subject_id = 0;
  std::uint32_t sensor_id = 0;
  friend bool operator==(const InstanceKey&, const InstanceKey&) = default;
};

enum class ReaderEventKind : std::uint8_t {
  DeadlineMissed,      ///< key: the instance that missed; total_count: cumulative
  LivelinessChanged,   ///< alive_count / not_alive_count: writers now alive / not alive
  InstanceDisposed,    ///< key: the writer disposed this instance
  InstanceNoWriters,   ///< key: no live writer left for this instance (left or lost liveliness)
  SubscriptionMatched, ///< matched_count: writers now matched
  IncompatibleQos,     ///< a writer was found whose QoS cannot match; total_count: cumulative
  SampleLost,          ///< total_count: cumulative samples lost (reliable gaps, Fast DDS)
};

struct ReaderEvent {
  ReaderEventKind kind = ReaderEventKind::SubscriptionMatched;
  InstanceKey key;  ///< valid for DeadlineMissed, InstanceDisposed, InstanceNoWriters
  std::int32_t alive_count = 0;
  std::int32_t not_alive_count = 0;
  std::int32_t matched_count = 0;
  std::int32_t total_count = 0;
};

struct WriterOptions {
  std::optional<QosProfile> qos;      ///< nullopt: TopicTraits<T>::writer_qos
  std::int32_t ownership_strength = 0;  ///< used when the profile has exclusive ownership
  std::string topic_name;             ///< empty: the standard name (topic_name(Topic))
  /// DDS partition of the writer's publisher (empty: the default partition, as before). Only
  /// readers of the same partition match — decided at discovery, so nothing is sent to the
  /// others (docs/scale-out.md). 1..200 of [A-Za-z0-9_.:/-]; no wildcards: BusError.
  std::string partition{};  // {}: designated initializers elsewhere may omit it (-Wmissing-field-initializers)
};

template <class T>
struct ReaderOptions {
  std::optional<QosProfile> qos;  ///< nullopt: TopicTraits<T>::reader_qos
  std::string topic_name;         ///< empty: the standard name
  /// DDS partition of the reader's subscriber (empty: the default partition, as before). As a
  /// writer's, plus the wildcards * ? [...] (fnmatch, both vendors; a wildcard never matches
  /// the default partition). Bad name: BusError.
  std::string partition{};  // {}: designated initializers elsewhere may omit it (-Wmissing-field-initializers)
  /// Called on the middleware thread for each valid sample (then it is not queued).
  std::function<void(const T&)> on_sample;
  /// Called on the middleware thread for each event (then it is not queued).
  std::function<void(const ReaderEvent&)> on_event;
  /// Samples queued (when on_sample is empty) before the oldest are dropped.
  std::size_t queue_capacity = 4096;
};

template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  /// False when the middleware refused the sample (e.g. reliable history full past the
  /// blocking time); best-effort samples that are lost on the way still return true.
  virtual bool write(const T& sample) = 0;
  /// Marks the instance disposed for every reader (InstanceDisposed there).
  virtual bool dispose(const InstanceKey& key) = 0;
  /// Stops serving the instance (readers see InstanceNoWriters if no other writer has it).
  virtual bool unregister(const InstanceKey& key) = 0;
  /// Readers currently matched. A match does not prove data flows (DDS-NOTES.md).
  virtual std::size_t matched_count() const = 0;
  /// Waits until at least `count` readers are matched; false on timeout.
  virtual bool wait_for_matched(std::size_t count, std::chrono::milliseconds timeout) = 0;
  /// Waits until every matched reliable reader has acknowledged every sample written so far
  /// (best-effort readers never acknowledge and are not waited for); false on timeout.
  /// Use it before leaving a process that has just written (a command, a last sample).
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
  virtual const std::string& topic_name() const = 0;
};

template <class T>
class Reader {
 public:
  virtual ~Reader() = default;
  /// Moves queued samples to the end of `out`; returns how many.
  virtual std::size_t take(std::vector<T>& out) = 0;
  /// Moves queued events to the end of `out`; returns how many.
  virtual std::size_t take_events(std::vector<ReaderEvent>& out) = 0;
  /// Waits until a sample or event is queued (true) or the timeout passes (false).
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
  /// Samples dropped because the queue was full.
  virtual std::uint64_t dropped() const = 0;
  /// Writers currently matched.
  virtual std::size_t matched_count() const = 0;
  /// Waits until at least `count` writers are matched; false on timeout.
  virtual bool wait_for_matched(std::size_t count, std::chrono::milliseconds timeout) = 0;
  virtual const std::string& topic_name() const = 0;
};

}  // namespace twistmocap::bus
