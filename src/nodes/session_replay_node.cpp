// Session replay: sorted samples, one wait per distinct stamp, new stamps per pass.

#include "twistmocap/nodes/session_replay_node.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace twistmocap::nodes {

namespace {
constexpr std::int64_t kSecondNs = 1'000'000'000;
std::int64_t ceil_seconds(std::int64_t ns) { return (ns + kSecondNs - 1) / kSecondNs * kSecondNs; }
}  // namespace

struct SessionReplayNode::Impl {
  SessionReplayParams params;
  Clock clock;
  std::vector<bus::ImuSample> samples;
  bool by_publish = true;  ///< every sample has a publish stamp: play at those
  std::map<std::uint64_t, std::uint64_t> sequence_span;  ///< per (subject, sensor): max − min + 1
  std::unique_ptr<bus::Writer<bus::ImuSample>> writer;
  mutable std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;
  SessionReplayCounters counters;

  static std::uint64_t key(const bus::ImuSample& s) { return (static_cast<std::uint64_t>(s.subject_id) << 32) | s.sensor_id; }

  /// Waits until `t` on the wall clock; false when stopped.
  bool wait_until_ns(std::int64_t t) {
    std::unique_lock lock(mutex);
    for (;;) {
      if (stop) return false;
      const std::int64_t now = clock();
      if (now >= t) return true;
      cv.wait_for(lock, std::chrono::nanoseconds(t - now));
    }
  }
};

SessionReplayNode::SessionReplayNode(bus::Participant& participant, std::vector<bus::ImuSample> samples,
                                     SessionReplayParams params, Clock clock)
    : impl_(std::make_unique<Impl>()) {
  if (samples.empty()) throw std::invalid_argument("replay: no IMU samples to play");
  if (!(params.speed > 0.0) || !std::isfinite(params.speed)) throw std::invalid_argument("replay: speed must be > 0");
  Impl& I = *impl_;
  I.params = std::move(params);
  I.clock = std::move(clock);
  I.by_publish = std::all_of(samples.begin(), samples.end(), [](const bus::ImuSample& s) { return s.publish_stamp_ns > 0; });
  std::stable_sort(samples.begin(), samples.end(), [&I](const bus::ImuSample& a, const bus::ImuSample& b) {
    const auto ta = I.by_publish ? a.publish_stamp_ns : a.sensor_stamp_ns;
    const auto tb = I.by_publish ? b.publish_stamp_ns : b.sensor_stamp_ns;
    return std::tie(ta, a.sensor_stamp_ns, a.subject_id, a.sensor_id) < std::tie(tb, b.sensor_stamp_ns, b.subject_id, b.sensor_id);
  });
  std::map<std::uint64_t, std::pair<std::uint64_t, std::uint64_t>> range;
  for (const auto& s : samples) {
    auto [it, fresh] = range.try_emplace(Impl::key(s), s.sequence_number, s.sequence_number);
    it->second.first = std::min(it->second.first, s.sequence_number);
    it->second.second = std::max(it->second.second, s.sequence_number);
  }
  for (const auto& [k, r] : range) I.sequence_span[k] = r.second - r.first + 1;
  I.samples = std::move(samples);
  bus::WriterOptions wo;
  wo.topic_name = I.params.topic_name;
  I.writer = participant.make_writer<bus::ImuSample>(wo);
}

SessionReplayNode::~SessionReplayNode() {
  stop();
  join();
}

double SessionReplayNode::duration_s() const {
  const auto& v = impl_->samples;
  return static_cast<double>(impl_->by_publish ? v.back().publish_stamp_ns - v.front().publish_stamp_ns
                                               : v.back().sensor_stamp_ns - v.front().sensor_stamp_ns) * 1e-9;
}

void SessionReplayNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void SessionReplayNode::stop() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
}

void SessionReplayNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

SessionReplayCounters SessionReplayNode::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

void SessionReplayNode::run() {
  Impl& I = *impl_;
  const auto& p = I.params;
  if (p.wait_for_readers > 0) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(p.wait_for_readers_timeout_s));
    while (std::chrono::steady_clock::now() < until &&
           !I.writer->wait_for_matched(p.wait_for_readers, std::chrono::milliseconds(100))) {
      std::lock_guard lock(I.mutex);
      if (I.stop) return;
    }
  }
  // The schedule: each sample's recorded publish stamp (its original timing, jitter included);
  // its sensor stamp when the recording has none.
  const auto when = [&I](const bus::ImuSample& s) { return I.by_publish ? s.publish_stamp_ns : s.sensor_stamp_ns; };
  const std::int64_t first = when(I.samples.front());
  const std::int64_t span = when(I.samples.back()) - first;
  const std::int64_t pass_ns = ceil_seconds(span) + kSecondNs;  // stamp advance per pass (recording time)
  // Start after the lead time, a whole number of seconds after the recording's start: at speed 1
  // every stamp then moves by that number of seconds and keeps its phase on the frame grid.
  const std::int64_t shift = ceil_seconds(I.clock() + static_cast<std::int64_t>(p.lead_s * 1e9) - first);
  const std::int64_t start_wall = first + shift;
  std::int64_t pass_start_wall = start_wall;
  for (std::uint64_t pass = 0;; ++pass) {
    std::uint64_t published = 0, failures = 0;
    const auto add_counts = [&](bool pass_done) {
      std::lock_guard lock(I.mutex);
      I.counters.published += published;
      I.counters.write_failures += failures;
      I.counters.passes += pass_done;
      published = failures = 0;
    };
    const auto passes = static_cast<std::int64_t>(pass);
    for (const bus::ImuSample& rec : I.samples) {
      const std::int64_t due =
          pass_start_wall + static_cast<std::int64_t>(std::llround(static_cast<double>(when(rec) - first) / p.speed));
      if (!I.wait_until_ns(due)) {
        add_counts(false);
        return;
      }
      bus::ImuSample s = rec;
      if (p.stamps == StampMode::Recorded) s.sensor_stamp_ns = rec.sensor_stamp_ns + passes * pass_ns;
      else if (p.speed == 1.0) s.sensor_stamp_ns = rec.sensor_stamp_ns + shift + passes * pass_ns;
      else
        s.sensor_stamp_ns = start_wall + static_cast<std::int64_t>(std::llround(
                                             static_cast<double>(rec.sensor_stamp_ns - first + passes * pass_ns) / p.speed));
      s.sequence_number = rec.sequence_number + pass * I.sequence_span[Impl::key(rec)];
      s.publish_stamp_ns = I.clock();
      if (I.writer->write(s)) ++published;
      else ++failures;
      if ((published + failures) % 64 == 0) add_counts(false);
    }
    add_counts(true);
    if (!p.loop) return;
    pass_start_wall += static_cast<std::int64_t>(std::llround(static_cast<double>(pass_ns) / p.speed));
  }
}

}  // namespace twistmocap::nodes
