// The recorder node: callbacks stamp and enqueue in arrival order; one thread encodes, writes,
// counts sequence gaps and flushes on a period.

#include "twistmocap/nodes/recorder_node.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <set>
#include <type_traits>
#include <variant>

#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/bus/topics.hpp"
#include "twistmocap/nodes/ros2_bridge.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"

namespace twistmocap::nodes {

namespace {

using Message = std::variant<bus::ImuSample, bus::ImuHubSample, bus::Skeleton, bus::Calibration, bus::Command, bus::Status,
                             bus::ros2::TFMessage, bus::ros2::JointState, bus::ros2::String>;

/// The source's own stamp of a message (MCAP publish_time); 0 when it has none.
std::int64_t source_stamp(const Message& m) {
  struct V {
    std::int64_t operator()(const bus::ImuSample& s) const { return s.publish_stamp_ns; }
    std::int64_t operator()(const bus::ImuHubSample& s) const { return s.publish_stamp_ns; }
    std::int64_t operator()(const bus::Skeleton& s) const { return s.fusion_publish_stamp_ns; }
    std::int64_t operator()(const bus::Calibration& s) const { return s.stamp_ns; }
    std::int64_t operator()(const bus::Command& s) const { return s.stamp_ns; }
    std::int64_t operator()(const bus::Status& s) const { return s.stamp_ns; }
    std::int64_t operator()(const bus::ros2::TFMessage& s) const {
      return s.transforms.empty() ? 0 : stamp_ns(s.transforms.front().header.stamp);
    }
    std::int64_t operator()(const bus::ros2::JointState& s) const {
      return stamp_ns(s.header.stamp);
    }
    std::int64_t operator()(const bus::ros2::String&) const { return 0; }
  };
  return std::visit(V{}, m);
}

/// The key and sequence number a message carries, for the topics that number their samples.
struct Numbered {
  std::uint64_t key = 0;
  std::uint64_t sequence = 0;
};
std::optional<Numbered> numbered(const Message& m) {
  const auto key = [](std::uint32_t a, std::uint32_t b) { return (static_cast<std::uint64_t>(a) << 32) | b; };
  if (const auto* s = std::get_if<bus::ImuSample>(&m)) return Numbered{key(s->subject_id, s->sensor_id), s->sequence_number};
  if (const auto* s = std::get_if<bus::ImuHubSample>(&m)) return Numbered{key(s->subject_id, s->hub_id), s->sequence_number};
  if (const auto* s = std::get_if<bus::Skeleton>(&m)) return Numbered{key(s->subject_id, s->source_id), s->frame_sequence};
  if (const auto* s = std::get_if<bus::Command>(&m)) return Numbered{key(s->subject_id, s->source_id), s->sequence_number};
  return std::nullopt;  // Calibration: keep-last-1 latched, a superseded one may be skipped by design
}

}  // namespace

struct RecorderNode::Impl {
  struct Topic {
    std::string dds;
    bus::QosSpec qos;
  };
  struct Entry {
    Message message;
    std::size_t topic = 0;
    std::int64_t log_ns = 0;
  };

  RecorderNodeParams params;
  Clock clock;
  bus::Participant& participant;
  SessionWriter writer;

  // --- readers (the loop adds the per-subject ROS ones)
  std::vector<std::shared_ptr<void>> readers;
  std::set<std::uint32_t> ros_subjects;

  // --- queue, filled on the middleware threads
  mutable std::mutex mutex;
  mutable std::condition_variable cv, written_cv;
  std::vector<Topic> topics;  ///< grows under the mutex (callbacks hold an index)
  std::vector<std::uint64_t> received;  ///< per topic index
  std::vector<Entry> queue;
  std::vector<std::uint32_t> new_subjects;  ///< seen on our topics, ROS readers not made yet
  bool stop = false, closed = false;
  std::string error;
  RecorderCounters counters;
  std::uint64_t lost_events = 0;

  // --- loop only
  std::vector<Topic> topic_snapshot;
  std::map<std::size_t, std::map<std::uint64_t, std::uint64_t>> last_sequence;  ///< topic → key → last

  Impl(bus::Participant& p, RecorderNodeParams prm, Clock c)
      : params(std::move(prm)), clock(std::move(c)), participant(p), writer(params.path, params.mcap, params.metadata) {}

  std::size_t add_topic(const std::string& dds, bus::QosProfile profile) {
    std::lock_guard lock(mutex);
    topics.push_back({dds, bus::qos_spec(profile)});
    received.push_back(0);
    counters.topics[dds];
    return topics.size() - 1;
  }

  void push(Message m, std::size_t topic) {
    {
      std::lock_guard lock(mutex);
      // The receive stamp under the lock: log times increase in file order.
      queue.push_back({std::move(m), topic, clock()});
      ++received[topic];
      counters.queue_high_water = std::max<std::uint64_t>(counters.queue_high_water, queue.size());
    }
    cv.notify_one();
  }

  void note_subject(std::uint32_t subject) {
    if (!params.ros2) return;
    std::lock_guard lock(mutex);
    if (!ros_subjects.contains(subject) &&
        std::find(new_subjects.begin(), new_subjects.end(), subject) == new_subjects.end())
      new_subjects.push_back(subject);
  }

  template <class T>
  /// `offered`: the writers' profile, for the channel's offered_qos_profiles (default: `profile`).
  void subscribe(const std::string& requested_topic, bus::QosProfile profile,
                 std::optional<bus::QosProfile> offered = std::nullopt) {
    bus::ReaderOptions<T> o;
    o.qos = profile;
    o.topic_name = requested_topic;
    const std::string dds = requested_topic.empty() ? std::string(bus::topic_name(bus::TopicTraits<T>::topic)) : requested_topic;
    const std::size_t index = add_topic(dds, offered.value_or(profile));
    o.on_sample = [this, index](const T& s) {
      if constexpr (std::is_same_v<T, bus::Skeleton> || std::is_same_v<T, bus::Calibration>) note_subject(s.subject_id);
      push(Message(s), index);
    };
    o.on_event = [this](const bus::ReaderEvent& e) {
      if (e.kind != bus::ReaderEventKind::SampleLost) return;
      std::lock_guard lock(mutex);
      ++lost_events;
    };
    std::shared_ptr<bus::Reader<T>> r = participant.make_reader<T>(o);
    readers.push_back(std::move(r));
  }

  void subscribe_ros_subject(std::uint32_t subject) {
    {
      std::lock_guard lock(mutex);
      if (!ros_subjects.insert(subject).second) return;  // one pair of readers per subject
    }
    std::string ns = params.ros2_namespace_pattern;
    try {
      ns = ros2_subject_namespace(params.ros2_namespace_pattern, subject);
      subscribe<bus::ros2::JointState>(bus::ros2_dds_topic(bus::ros2_join(ns, "joint_states")),
                                       bus::QosProfile::Ros2Reliable);
      subscribe<bus::ros2::String>(bus::ros2_dds_topic(bus::ros2_join(ns, "robot_description")),
                                   bus::QosProfile::Ros2Latched);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "recorder: no ROS 2 readers for subject %u (%s): %s\n", subject, ns.c_str(), e.what());
    }
  }

  /// Writes a batch; false on a write error (kept in `error`).
  bool write(std::vector<Entry>& batch) {
    std::map<std::string, RecorderTopicCounters> delta;
    bool ok = true;
    {
      // The topics the batch may name, copied once: the lock is never held while writing, so a
      // callback (on the middleware's receive thread, for Fast DDS) never waits for the file.
      std::lock_guard lock(mutex);
      if (topic_snapshot.size() != topics.size()) topic_snapshot.assign(topics.begin(), topics.end());
    }
    for (const Entry& e : batch) {
      const Topic& t = topic_snapshot[e.topic];
      auto& d = delta[t.dds];
      if (const auto n = numbered(e.message)) {
        auto& last = last_sequence[e.topic];
        const auto it = last.find(n->key);
        if (it != last.end()) {
          if (n->sequence > it->second + 1) {
            ++d.sequence_gaps;
            d.missing += n->sequence - it->second - 1;
          } else if (n->sequence <= it->second) {
            ++d.out_of_order;
          }
        }
        last[n->key] = n->sequence;
      }
      const std::int64_t src = source_stamp(e.message);
      try {
        std::visit(
            [&](const auto& m) {
              writer.write(m, t.dds, t.qos, static_cast<std::uint64_t>(e.log_ns),
                           static_cast<std::uint64_t>(src > 0 ? src : e.log_ns));
            },
            e.message);
        ++d.written;
      } catch (const std::exception& ex) {
        set_error(ex.what());
        ok = false;
        break;
      }
    }
    {
      std::lock_guard lock(mutex);
      for (const auto& [name, d] : delta) {
        auto& c = counters.topics[name];
        c.written += d.written;
        c.sequence_gaps += d.sequence_gaps;
        c.missing += d.missing;
        c.out_of_order += d.out_of_order;
      }
      counters.messages_written = writer.file().messages_written();
      counters.bytes_written = writer.file().bytes_written();
      counters.lost_reported = lost_events;
    }
    written_cv.notify_all();
    batch.clear();
    return ok;
  }

  void set_error(const std::string& what) {
    std::lock_guard lock(mutex);
    if (error.empty()) error = what;
  }

  bool flush() {
    try {
      writer.file().flush();
    } catch (const std::exception& ex) {
      set_error(ex.what());
      return false;
    }
    std::lock_guard lock(mutex);
    ++counters.flushes;
    counters.bytes_written = writer.file().bytes_written();
    return true;
  }
};

RecorderNode::RecorderNode(bus::Participant& participant, RecorderNodeParams params, Clock clock) {
  if (!(params.flush_period_s > 0.0) || params.flush_period_s > 0.25)
    throw std::invalid_argument("recorder: flush period must be in (0, 0.25] s");
  if (params.metadata.start_time_ns == 0) params.metadata.start_time_ns = clock();
  if (params.metadata.vendor.empty()) params.metadata.vendor = std::string(bus::name(participant.vendor()));
  if (params.metadata.domain == 0) params.metadata.domain = participant.domain_id();
  params.metadata.ros2 = params.ros2;
  impl_ = std::make_unique<Impl>(participant, std::move(params), std::move(clock));
  Impl& I = *impl_;
  I.writer.file().flush();        // the metadata on disk now: a full disk throws here, before any reader
  const RecorderNodeParams& p = I.params;
  // Latched topics first: what is in force is recorded before the streams that depend on it.
  I.subscribe<bus::Calibration>(p.calibration_topic, bus::QosProfile::CalibrationLatched);
  I.subscribe<bus::Status>(p.status_topic, bus::QosProfile::StatusLatched);
  I.subscribe<bus::Command>(p.command_topic, bus::QosProfile::CommandQueue);
  I.subscribe<bus::Skeleton>(p.skeleton_topic, bus::QosProfile::SkeletonReliable);
  I.subscribe<bus::ImuSample>(p.imu_topic, bus::QosProfile::ImuStreamReader, bus::QosProfile::ImuStream);
  I.subscribe<bus::ImuHubSample>(p.imu_hub_topic, bus::QosProfile::ImuStreamReader, bus::QosProfile::ImuStream);
  if (p.ros2) {
    I.subscribe<bus::ros2::TFMessage>(p.tf_static_topic.empty() ? "rt/tf_static" : p.tf_static_topic,
                                      bus::QosProfile::Ros2TfStatic);
    I.subscribe<bus::ros2::TFMessage>(p.tf_topic.empty() ? "rt/tf" : p.tf_topic, bus::QosProfile::Ros2Tf);
    for (auto s : p.metadata.subject_ids) I.subscribe_ros_subject(s);
  }
}

RecorderNode::~RecorderNode() {
  stop();
  join();
  impl_->readers.clear();  // no callback after this
}

void RecorderNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void RecorderNode::stop() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
}

void RecorderNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

void RecorderNode::run() {
  Impl& I = *impl_;
  using SteadyClock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(I.params.flush_period_s));
  const SteadyClock::time_point end =
      I.params.duration_s ? SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                     std::chrono::duration<double>(*I.params.duration_s))
                          : SteadyClock::time_point::max();
  SteadyClock::time_point next_flush = SteadyClock::now() + period;
  std::vector<Impl::Entry> batch;
  std::vector<std::uint32_t> subjects;
  bool ok = true;
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock lock(I.mutex);
      I.cv.wait_until(lock, std::min(next_flush, end), [&] { return I.stop || !I.queue.empty(); });
      batch.swap(I.queue);
      subjects.swap(I.new_subjects);
      stopping = I.stop || SteadyClock::now() >= end;
    }
    for (auto s : subjects) I.subscribe_ros_subject(s);
    subjects.clear();
    ok = I.write(batch);
    if (ok && SteadyClock::now() >= next_flush) {
      ok = I.flush();
      next_flush = SteadyClock::now() + period;
    }
    if (!ok || stopping) break;
  }
  // Readers off first, then what they queued meanwhile, then the summary.
  I.readers.clear();
  if (ok) {
    std::unique_lock lock(I.mutex);
    batch.swap(I.queue);
  }
  if (ok) ok = I.write(batch);
  try {
    I.writer.file().close();
  } catch (const std::exception& ex) {
    I.set_error(ex.what());
  }
  {
    std::lock_guard lock(I.mutex);
    I.closed = true;
    I.counters.bytes_written = I.writer.file().bytes_written();
  }
  I.written_cv.notify_all();
}

bool RecorderNode::wait_written(std::uint64_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->written_cv.wait_for(lock, timeout, [&] { return impl_->counters.messages_written >= count; });
}

RecorderCounters RecorderNode::counters() const {
  std::lock_guard lock(impl_->mutex);
  RecorderCounters c = impl_->counters;
  for (std::size_t i = 0; i < impl_->topics.size(); ++i) c.topics[impl_->topics[i].dds].received += impl_->received[i];
  return c;
}

std::string RecorderNode::error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

bool RecorderNode::closed() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->closed;
}

std::string format_counters(const RecorderCounters& c) {
  std::string out;
  char b[256];
  for (const auto& [topic, t] : c.topics) {
    if (t.received == 0 && t.written == 0) continue;
    std::snprintf(b, sizeof b, "  %-40s received %8llu  written %8llu  sequence gaps %llu (%llu missing)%s\n",
                  topic.c_str(), static_cast<unsigned long long>(t.received), static_cast<unsigned long long>(t.written),
                  static_cast<unsigned long long>(t.sequence_gaps), static_cast<unsigned long long>(t.missing),
                  t.out_of_order ? (", " + std::to_string(t.out_of_order) + " out of order").c_str() : "");
    out += b;
  }
  std::snprintf(b, sizeof b, "  %llu messages, %.1f MB, %llu flushes, queue high water %llu%s\n",
                static_cast<unsigned long long>(c.messages_written), static_cast<double>(c.bytes_written) / 1e6,
                static_cast<unsigned long long>(c.flushes), static_cast<unsigned long long>(c.queue_high_water),
                c.lost_reported ? (", middleware reported " + std::to_string(c.lost_reported) + " samples lost").c_str()
                                : "");
  out += b;
  return out;
}

}  // namespace twistmocap::nodes
