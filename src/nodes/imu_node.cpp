// The IMU node's loop: one tick per 25 ms on the wire clock; raw mode steps the simulator
// raw_rate/publish_rate times per tick through each sensor's onboard filter.

#include "twistmocap/nodes/imu_node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/filters/complementary_filter.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/filters/madgwick_filter.hpp"

namespace twistmocap::nodes {

namespace {

std::uint32_t flags_of(const FilterHealth& h) {
  using namespace bus::filter_flag;
  return (h.initialized ? initialized : 0u) | (h.input_rejected ? input_rejected : 0u) | (h.still ? still : 0u) |
         (h.bias_converged ? bias_converged : 0u) | (h.acc_rejected ? acc_rejected : 0u) |
         (h.mag_rejected ? mag_rejected : 0u) | (h.mag_used ? mag_used : 0u);
}

}  // namespace

struct ImuNode::Impl {
  std::shared_ptr<const BodyModel> model;
  std::shared_ptr<const MotionSource> motion;
  std::unique_ptr<bus::Writer<bus::ImuSample>> writer;
  std::unique_ptr<ImuSimulator> sim;
  std::vector<std::variant<MadgwickFilter, ComplementaryFilter>> filters;
  std::vector<bool> active;               // per mount: published by this node
  std::vector<std::uint64_t> seq;         // per mount
  std::vector<bus::ImuSample> last;       // per mount: quaternion, flags and raw of this tick
  mutable std::mutex counters_mutex;
  ImuNodeCounters counters;
  // Replay of recorded streams (one of the two is non-empty).
  std::vector<QuaternionStream> rec_q;
  std::vector<RawStream> rec_raw;
  std::vector<std::size_t> cursor;  // per stream: next sample not yet consumed (raw) / left bracket (q)
  std::int64_t rec_start = 0, rec_end = 0;
  bool replay = false;
};

std::vector<SensorMount> make_mounts(const BodyModel& model, const SensorMap& map, Placement placement,
                                     std::uint64_t seed, bool random_heading_offsets) {
  PlacementParams p;
  p.kind = placement;
  p.seed = seed;
  p.random_heading_offsets = random_heading_offsets;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (map.sensor_on(static_cast<SegmentId>(s))) p.segments.push_back(static_cast<SegmentId>(s));
  if (p.segments.empty()) return {};
  auto mounts = make_placement(model, p);
  for (auto& m : mounts) m.sensor = *map.sensor_on(m.segment);
  return mounts;
}

SensorMap default_sensor_map() {
  SensorMap map;
  for (std::size_t s = 0; s < kSegmentCount; ++s) map.assign(static_cast<SensorId>(s + 1), static_cast<SegmentId>(s));
  return map;
}

ImuNode::ImuNode(bus::Participant& participant, std::shared_ptr<const BodyModel> model,
                 std::shared_ptr<const MotionSource> motion, std::vector<SensorMount> mounts, ImuNodeParams params,
                 Clock clock)
    : impl_(std::make_unique<Impl>()),
      mounts_(std::move(mounts)),
      params_(std::move(params)),
      clock_(std::move(clock)),
      period_ns_(0) {
  if (!model || !motion) throw std::invalid_argument("imu node: no body model or motion");
  if (!(params_.publish_rate_hz > 0.0) || !std::isfinite(params_.publish_rate_hz))
    throw std::invalid_argument("imu node: publish rate must be > 0 Hz");
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / params_.publish_rate_hz));
  if (params_.source == ImuSource::Raw) {
    const double ratio = params_.raw_rate_hz / params_.publish_rate_hz;
    if (!(ratio >= 1.0) || std::abs(ratio - std::round(ratio)) > 1e-9)
      throw std::invalid_argument("imu node: raw rate " + std::to_string(params_.raw_rate_hz) +
                                  " Hz is not a whole multiple of the publish rate " +
                                  std::to_string(params_.publish_rate_hz) + " Hz");
  }
  if (params_.duration_s && !(*params_.duration_s > 0.0)) throw std::invalid_argument("imu node: duration must be > 0 s");
  for (SensorId id : params_.only_sensors)
    if (std::none_of(mounts_.begin(), mounts_.end(), [id](const SensorMount& m) { return m.sensor == id; }))
      throw std::invalid_argument("imu node: --only-sensors names sensor " + std::to_string(id) +
                                  ", which is not in the sensor map");
  if (params_.stop_sensor &&
      std::none_of(mounts_.begin(), mounts_.end(), [&](const SensorMount& m) { return m.sensor == *params_.stop_sensor; }))
    throw std::invalid_argument("imu node: stop sensor " + std::to_string(*params_.stop_sensor) +
                                " is not in the sensor map");
  if (mounts_.empty()) throw std::invalid_argument("imu node: no sensors to publish");

  impl_->model = std::move(model);
  impl_->motion = std::move(motion);
  for (const auto& m : mounts_) {
    const bool on = params_.only_sensors.empty() ||
                    std::find(params_.only_sensors.begin(), params_.only_sensors.end(), m.sensor) !=
                        params_.only_sensors.end();
    impl_->active.push_back(on);
    if (params_.filter == OnboardFilter::Madgwick) {
      MadgwickParams mp;
      mp.use_magnetometer = params_.use_magnetometer;
      impl_->filters.emplace_back(MadgwickFilter(mp));
    } else {
      ComplementaryParams cp;
      cp.use_magnetometer = params_.use_magnetometer;
      impl_->filters.emplace_back(ComplementaryFilter(cp));
    }
  }
  impl_->seq.assign(mounts_.size(), 0);
  impl_->last.resize(mounts_.size());
  bus::WriterOptions wo;
  wo.topic_name = params_.topic_name;
  impl_->writer = participant.make_writer<bus::ImuSample>(wo);
}

ImuNode::ImuNode(bus::Participant& participant, std::vector<QuaternionStream> quaternions, std::vector<RawStream> raw,
                 ImuNodeParams params, Clock clock)
    : impl_(std::make_unique<Impl>()), params_(std::move(params)), clock_(std::move(clock)), period_ns_(0) {
  if ((quaternions.empty() == raw.empty()))
    throw std::invalid_argument("imu node: replay needs either quaternion or raw streams");
  if (!(params_.publish_rate_hz > 0.0)) throw std::invalid_argument("imu node: publish rate must be > 0 Hz");
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / params_.publish_rate_hz));
  Impl& I = *impl_;
  I.replay = true;
  I.rec_q = std::move(quaternions);
  I.rec_raw = std::move(raw);
  params_.source = I.rec_q.empty() ? ImuSource::Raw : ImuSource::Quaternion;
  bool first = true;
  auto span = [&](SensorId id, const std::vector<std::int64_t>& t) {
    if (t.empty()) throw std::invalid_argument("imu node: sensor " + std::to_string(id) + " has no samples");
    I.rec_start = first ? t.front() : std::min(I.rec_start, t.front());
    I.rec_end = first ? t.back() : std::max(I.rec_end, t.back());
    first = false;
    SensorMount m;
    m.sensor = id;
    mounts_.push_back(m);
  };
  for (const auto& q : I.rec_q) span(q.sensor, q.t_ns);
  for (const auto& r : I.rec_raw) span(r.sensor, r.t_ns);
  I.cursor.assign(mounts_.size(), 0);
  for (SensorId id : params_.only_sensors)
    if (std::none_of(mounts_.begin(), mounts_.end(), [id](const SensorMount& m) { return m.sensor == id; }))
      throw std::invalid_argument("imu node: --only-sensors names sensor " + std::to_string(id) +
                                  ", which is not in the recording");
  for (const auto& m : mounts_) {
    I.active.push_back(params_.only_sensors.empty() ||
                       std::find(params_.only_sensors.begin(), params_.only_sensors.end(), m.sensor) !=
                           params_.only_sensors.end());
    MadgwickParams mp;
    mp.use_magnetometer = params_.use_magnetometer;
    ComplementaryParams cp;
    cp.use_magnetometer = params_.use_magnetometer;
    if (params_.filter == OnboardFilter::Madgwick) I.filters.emplace_back(MadgwickFilter(mp));
    else I.filters.emplace_back(ComplementaryFilter(cp));
  }
  I.seq.assign(mounts_.size(), 0);
  I.last.resize(mounts_.size());
  bus::WriterOptions wo;
  wo.topic_name = params_.topic_name;
  I.writer = participant.make_writer<bus::ImuSample>(wo);
}

bool ImuNode::advance_replay(std::int64_t offset_ns) {
  Impl& I = *impl_;
  const std::int64_t t = I.rec_start + offset_ns;
  if (t > I.rec_end) return false;
  for (std::size_t i = 0; i < I.rec_q.size(); ++i) {
    const auto& st = I.rec_q[i];
    std::size_t& c = I.cursor[i];
    while (c + 1 < st.t_ns.size() && st.t_ns[c + 1] <= t) ++c;
    Eigen::Quaterniond q = st.earth_R_sensor[c];
    if (c + 1 < st.t_ns.size() && st.t_ns[c] < t) {
      const double u = static_cast<double>(t - st.t_ns[c]) / static_cast<double>(st.t_ns[c + 1] - st.t_ns[c]);
      q = st.earth_R_sensor[c].slerp(u, st.earth_R_sensor[c + 1]);
    }
    I.last[i].earth_R_sensor = bus::to_wire(q.normalized());
    I.last[i].filter_flags = bus::filter_flag::initialized;
  }
  for (std::size_t i = 0; i < I.rec_raw.size(); ++i) {
    const auto& st = I.rec_raw[i];
    std::size_t& c = I.cursor[i];
    bus::ImuSample& s = I.last[i];
    for (; c < st.t_ns.size() && st.t_ns[c] <= t; ++c) {
      // dt from the recording's own stamps (the first sample: its successor's spacing).
      const std::int64_t dt_ns = c > 0 ? st.t_ns[c] - st.t_ns[c - 1]
                                       : (st.t_ns.size() > 1 ? st.t_ns[1] - st.t_ns[0] : period_ns_);
      MargSample m = st.samples[c];
      if (!params_.use_magnetometer) m.mag_uT.reset();
      std::visit(
          [&](auto& f) {
            const auto out = f.update(m, static_cast<double>(dt_ns) * 1e-9);
            s.earth_R_sensor = bus::to_wire(out.earth_R_sensor);
            s.filter_flags = flags_of(out.health);
          },
          I.filters[i]);
      s.has_gyro = s.has_acc = params_.publish_raw;
      s.has_mag = params_.publish_raw && m.mag_uT.has_value();
      if (params_.publish_raw) {
        s.gyro_rad_s = bus::to_wire(m.gyr_rad_s);
        s.acc_m_s2 = bus::to_wire(m.acc_m_s2);
        s.mag_uT = m.mag_uT ? bus::to_wire(*m.mag_uT) : bus::Vector3{};
      }
    }
  }
  return true;
}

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
  const bool raw = params_.source == ImuSource::Raw;
  const double sim_rate = raw ? params_.raw_rate_hz : params_.publish_rate_hz;
  const int steps_per_tick = raw ? static_cast<int>(std::llround(params_.raw_rate_hz / params_.publish_rate_hz)) : 1;
  const double motion_duration = I.motion ? I.motion->duration_s() : 0.0;

  auto make_sim = [&](double start_s) {
    ImuSimParams sp;
    sp.rate_hz = sim_rate;
    sp.start_s = start_s;
    if (raw) {
      sp.noise = params_.noise;
      sp.seed = params_.seed;
    }
    I.sim = std::make_unique<ImuSimulator>(*I.model, *I.motion, mounts_, sp);
  };

  if (params_.wait_for_readers > 0) {
    // In slices, so that stop() is honoured while waiting.
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(params_.wait_for_readers_timeout_s));
    while (!stop_ && std::chrono::steady_clock::now() < until &&
           !I.writer->wait_for_matched(params_.wait_for_readers, std::chrono::milliseconds(100))) {
    }
  }
  // First tick on the 25 ms grid, ≥ 1 ms ahead so that its wait is a real wait.
  std::int64_t tick = next_grid_point(clock_() + 1'000'000, period_ns_);
  std::int64_t epoch = params_.motion_epoch_ns.value_or(tick);
  if (tick < epoch) tick = next_grid_point(epoch, period_ns_);
  const std::int64_t first_tick = tick;
  epoch_ns_ = epoch;
  double start_s = static_cast<double>(tick - epoch) * 1e-9;
  if (params_.loop && motion_duration > 0.0 && start_s > motion_duration) start_s = std::fmod(start_s, motion_duration);
  if (!I.replay) make_sim(start_s);
  bool first_of_sim = true;
  std::int64_t replay_origin = first_tick;  // tick at which the recording (re)started
  const double dt_raw = 1.0 / sim_rate;

  std::vector<ImuReading> readings;
  while (true) {
    {
      std::unique_lock lock(mutex_);
      const std::int64_t wait_ns = tick - clock_();
      if (wait_ns > 0) cv_.wait_for(lock, std::chrono::nanoseconds(wait_ns), [this] { return stop_.load(); });
      if (stop_) break;
    }
    const double elapsed_s = static_cast<double>(tick - first_tick) * 1e-9;
    if (params_.duration_s && elapsed_s >= *params_.duration_s - 1e-9) break;
    if (I.replay) {
      if (!advance_replay(tick - replay_origin)) {
        if (!params_.loop) break;
        replay_origin = tick;
        std::fill(I.cursor.begin(), I.cursor.end(), 0);
        advance_replay(0);
      }
    } else if (I.sim->done()) {
      if (!params_.loop) break;
      make_sim(0.0);
      first_of_sim = true;
    }
    // Raw: the tick's samples (the first tick of a simulator: just its first sample).
    const int n = first_of_sim ? 1 : steps_per_tick;
    first_of_sim = false;
    for (int k = 0; k < n && !I.replay && !I.sim->done(); ++k) {
      readings = I.sim->step();
      for (std::size_t i = 0; i < mounts_.size(); ++i) {
        const ImuReading& r = readings[i];
        bus::ImuSample& s = I.last[i];
        if (!raw) {
          s.earth_R_sensor = bus::to_wire(r.earth_R_sensor);
          s.filter_flags = bus::filter_flag::initialized;
          continue;
        }
        MargSample m{r.gyro_rad_s, r.acc_m_s2, std::nullopt};
        if (params_.use_magnetometer) m.mag_uT = r.mag_uT;
        std::visit(
            [&](auto& f) {
              const auto out = f.update(m, dt_raw);
              s.earth_R_sensor = bus::to_wire(out.earth_R_sensor);
              s.filter_flags = flags_of(out.health);
            },
            I.filters[i]);
        s.has_gyro = s.has_acc = params_.publish_raw;
        s.has_mag = params_.publish_raw && params_.use_magnetometer;
        if (params_.publish_raw) {
          s.gyro_rad_s = bus::to_wire(r.gyro_rad_s);
          s.acc_m_s2 = bus::to_wire(r.acc_m_s2);
          s.mag_uT = s.has_mag ? bus::to_wire(r.mag_uT) : bus::Vector3{};
        }
      }
    }
    const bool late = clock_() > tick + period_ns_;
    std::uint64_t published = 0, failures = 0;
    for (std::size_t i = 0; i < mounts_.size(); ++i) {
      if (!I.active[i]) continue;
      if (params_.stop_sensor && mounts_[i].sensor == *params_.stop_sensor && elapsed_s >= params_.stop_at_s - 1e-9)
        continue;
      bus::ImuSample& s = I.last[i];
      s.subject_id = params_.subject_id;
      s.sensor_id = mounts_[i].sensor;
      s.sequence_number = I.seq[i]++;
      s.sensor_stamp_ns = tick;
      s.publish_stamp_ns = clock_();
      if (I.writer->write(s)) ++published;
      else ++failures;
    }
    {
      std::lock_guard lock(I.counters_mutex);
      I.counters.ticks++;
      I.counters.samples_published += published;
      I.counters.write_failures += failures;
      I.counters.late_ticks += late;
    }
    tick += period_ns_;
  }
  if (params_.unregister_at_end)
    for (std::size_t i = 0; i < mounts_.size(); ++i)
      if (I.active[i]) I.writer->unregister({params_.subject_id, mounts_[i].sensor});
  finished_ = true;
}

}  // namespace twistmocap::nodes
