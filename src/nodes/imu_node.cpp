// The IMU node's loop: one tick per period on the wire clock; the source fills each sensor's
// sample, the node stamps, numbers and writes it — or, in hub mode, gathers them into one
// ImuHubSample and writes that.

#include "twistmocap/nodes/imu_node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace twistmocap::nodes {

namespace {

SimulatedImuParams simulated_params(const ImuNodeParams& p) {
  SimulatedImuParams s;
  s.raw = p.source == ImuSource::Raw;
  s.publish_rate_hz = p.publish_rate_hz;
  s.raw_rate_hz = p.raw_rate_hz;
  s.filter = {p.filter, p.use_magnetometer, p.publish_raw};
  s.noise = p.noise;
  s.seed = p.seed;
  return s;
}

bool contains(const std::vector<SensorMount>& mounts, SensorId id) {
  return std::any_of(mounts.begin(), mounts.end(), [id](const SensorMount& m) { return m.sensor == id; });
}

}  // namespace

struct ImuNode::Impl {
  std::unique_ptr<bus::Writer<bus::ImuSample>> writer;         // per-sensor mode
  std::unique_ptr<bus::Writer<bus::ImuHubSample>> hub_writer;  // hub mode
  bus::ImuHubSample hub;                                       // hub mode: reused per tick
  std::vector<bool> active;          // per sensor: published by this node
  std::vector<std::uint64_t> seq;    // per sensor
  std::vector<bus::ImuSample> last;  // per sensor: what the source reported for this tick
  mutable std::mutex counters_mutex;
  ImuNodeCounters counters;
};

ImuNode::ImuNode(bus::Participant& participant, std::unique_ptr<ImuSampleSource> source, ImuNodeParams params,
                 Clock clock)
    : impl_(std::make_unique<Impl>()),
      source_(std::move(source)),
      params_(std::move(params)),
      clock_(std::move(clock)),
      period_ns_(0) {
  if (!source_) throw std::invalid_argument("imu node: no sample source");
  if (!(params_.publish_rate_hz > 0.0) || !std::isfinite(params_.publish_rate_hz))
    throw std::invalid_argument("imu node: publish rate must be > 0 Hz");
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / params_.publish_rate_hz));
  if (params_.duration_s && !(*params_.duration_s > 0.0)) throw std::invalid_argument("imu node: duration must be > 0 s");
  const auto& mounts = source_->mounts();
  if (mounts.empty()) throw std::invalid_argument("imu node: no sensors to publish");
  for (SensorId id : params_.only_sensors)
    if (!contains(mounts, id))
      throw std::invalid_argument("imu node: --only-sensors names sensor " + std::to_string(id) +
                                  ", which is not among the source's sensors");
  if (params_.stop_sensor && !contains(mounts, *params_.stop_sensor))
    throw std::invalid_argument("imu node: stop sensor " + std::to_string(*params_.stop_sensor) +
                                " is not among the source's sensors");
  for (const auto& m : mounts)
    impl_->active.push_back(params_.only_sensors.empty() ||
                            std::find(params_.only_sensors.begin(), params_.only_sensors.end(), m.sensor) !=
                                params_.only_sensors.end());
  impl_->seq.assign(mounts.size(), 0);
  impl_->last.resize(mounts.size());
  bus::WriterOptions wo;
  wo.partition = params_.partition;
  if (params_.hub) {
    const auto n = static_cast<std::size_t>(std::count(impl_->active.begin(), impl_->active.end(), true));
    if (n > bus::kMaxHubSamples)
      throw std::invalid_argument("imu node: a hub carries at most " + std::to_string(bus::kMaxHubSamples) +
                                  " sensors, not " + std::to_string(n));
    impl_->hub.subject_id = params_.subject_id;
    impl_->hub.hub_id = params_.hub_id;
    impl_->hub.samples.reserve(n);
    wo.topic_name = params_.hub_topic;
    impl_->hub_writer = participant.make_writer<bus::ImuHubSample>(wo);
  } else {
    wo.topic_name = params_.topic_name;
    impl_->writer = participant.make_writer<bus::ImuSample>(wo);
  }
}

ImuNode::ImuNode(bus::Participant& participant, std::shared_ptr<const BodyModel> model,
                 std::shared_ptr<const MotionSource> motion, std::vector<SensorMount> mounts, ImuNodeParams params,
                 Clock clock)
    : ImuNode(participant,
              std::make_unique<SimulatedImuSource>(std::move(model), std::move(motion), std::move(mounts),
                                                   simulated_params(params)),
              params, std::move(clock)) {}

ImuNode::ImuNode(bus::Participant& participant, std::vector<QuaternionStream> quaternions, std::vector<RawStream> raw,
                 ImuNodeParams params, Clock clock)
    : ImuNode(participant,
              std::make_unique<ReplayImuSource>(std::move(quaternions), std::move(raw), params.publish_rate_hz,
                                                OnboardFilterParams{params.filter, params.use_magnetometer,
                                                                    params.publish_raw}),
              params, std::move(clock)) {}

ImuNode::~ImuNode() {
  stop();
  join();
}

void ImuNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void ImuNode::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

void ImuNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

ImuNodeCounters ImuNode::counters() const {
  std::lock_guard lock(impl_->counters_mutex);
  return impl_->counters;
}

void ImuNode::run() {
  Impl& I = *impl_;
  const auto& mounts = source_->mounts();
  const double duration = source_->duration_s();

  if (params_.wait_for_readers > 0) {
    // In slices, so that stop() is honoured while waiting.
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(params_.wait_for_readers_timeout_s));
    while (!stop_ && std::chrono::steady_clock::now() < until &&
           !(I.hub_writer ? I.hub_writer->wait_for_matched(params_.wait_for_readers, std::chrono::milliseconds(100))
                          : I.writer->wait_for_matched(params_.wait_for_readers, std::chrono::milliseconds(100)))) {
    }
  }
  // First tick on the grid, ≥ 1 ms ahead so that its wait is a real wait.
  std::int64_t tick = next_grid_point(clock_() + 1'000'000, period_ns_);
  const std::int64_t epoch = params_.motion_epoch_ns.value_or(tick);
  if (tick < epoch) tick = next_grid_point(epoch, period_ns_);
  const std::int64_t first_tick = tick;
  // The stamps of a host whose clock is off and drifting (clock_offset_ns, clock_drift_ppm).
  const auto host = [&](std::int64_t t) {
    if (params_.clock_offset_ns == 0 && params_.clock_drift_ppm == 0.0) return t;
    return t + params_.clock_offset_ns +
           static_cast<std::int64_t>(std::llround(static_cast<double>(t - first_tick) * params_.clock_drift_ppm * 1e-6));
  };
  epoch_ns_ = epoch;
  double start_s = static_cast<double>(tick - epoch) * 1e-9;
  if (params_.loop && duration > 0.0 && start_s > duration) start_s = std::fmod(start_s, duration);
  source_->start(start_s);

  while (true) {
    {
      std::unique_lock lock(mutex_);
      const std::int64_t wait_ns = tick - clock_();
      if (wait_ns > 0) cv_.wait_for(lock, std::chrono::nanoseconds(wait_ns), [this] { return stop_.load(); });
      if (stop_) break;
    }
    const double elapsed_s = static_cast<double>(tick - first_tick) * 1e-9;
    if (params_.duration_s && elapsed_s >= *params_.duration_s - 1e-9) break;
    if (!source_->next_tick(I.last)) {
      if (!params_.loop) break;
      source_->start(0.0);
      if (!source_->next_tick(I.last)) break;
    }
    const bool late = clock_() > tick + period_ns_;
    std::uint64_t published = 0, failures = 0, hubs = 0;
    if (I.hub_writer) I.hub.samples.clear();
    const std::int64_t hub_stamp = host(clock_());
    for (std::size_t i = 0; i < mounts.size(); ++i) {
      if (!I.active[i]) continue;
      if (params_.stop_sensor && mounts[i].sensor == *params_.stop_sensor && elapsed_s >= params_.stop_at_s - 1e-9)
        continue;
      bus::ImuSample& s = I.last[i];
      s.subject_id = params_.subject_id;
      s.sensor_id = mounts[i].sensor;
      s.sequence_number = I.seq[i]++;
      s.sensor_stamp_ns = host(tick);
      if (I.hub_writer) {
        s.publish_stamp_ns = hub_stamp;
        I.hub.samples.push_back(s);
        continue;
      }
      s.publish_stamp_ns = host(clock_());
      if (I.writer->write(s)) ++published;
      else ++failures;
    }
    if (I.hub_writer && !I.hub.samples.empty()) {
      I.hub.publish_stamp_ns = hub_stamp;
      if (I.hub_writer->write(I.hub)) {
        ++hubs;
        published += I.hub.samples.size();
      } else {
        ++failures;
      }
      ++I.hub.sequence_number;
    }
    {
      std::lock_guard lock(I.counters_mutex);
      I.counters.ticks++;
      I.counters.samples_published += published;
      I.counters.hub_samples_published += hubs;
      I.counters.write_failures += failures;
      I.counters.late_ticks += late;
    }
    tick += period_ns_;
  }
  if (params_.unregister_at_end) {
    if (I.hub_writer) I.hub_writer->unregister({params_.subject_id, params_.hub_id});
    else
      for (std::size_t i = 0; i < mounts.size(); ++i)
        if (I.active[i]) I.writer->unregister({params_.subject_id, mounts[i].sensor});
  }
  finished_ = true;
}

}  // namespace twistmocap::nodes
