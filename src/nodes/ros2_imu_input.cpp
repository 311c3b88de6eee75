#include "twistmocap/nodes/ros2_imu_input.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::nodes {

std::uint64_t Ros2ImuInputCounters::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

std::string describe(const Ros2ImuCounters& c) {
  std::string out;
  for (const auto& t : c.topics) {
    out += "ros2 imu " + t.topic + ": " + std::to_string(t.received) + " received";
    if (t.unmapped_frame_id) out += ", " + std::to_string(t.unmapped_frame_id) + " with an unmapped frame_id";
    out += "\n";
    for (const auto& in : c.inputs) {
      if (in.topic != t.topic) continue;
      out += "  sensor " + std::to_string(in.sensor) + (in.frame_id ? " (frame_id " + *in.frame_id + ")" : "") + ": " +
             std::to_string(in.received) + " received, " + std::to_string(in.accepted) + " accepted";
      for (std::size_t r = 0; r < kRos2ImuRejectionCount; ++r)
        if (in.rejected[r])
          out += ", " + std::to_string(in.rejected[r]) + " " + to_string(static_cast<Ros2ImuRejection>(r));
      out += "\n";
    }
  }
  if (c.queue_overflow) out += "ros2 imu: " + std::to_string(c.queue_overflow) + " messages dropped (queue full)\n";
  return out;
}

Ros2ImuInput::Ros2ImuInput(bus::Participant& participant, const io::Ros2ImuMap& map, FilterParams filter, Sink sink,
                           Clock clock)
    : sink_(std::move(sink)), clock_(std::move(clock)) {
  if (!sink_) throw std::invalid_argument("ros2 imu input: no sink");
  for (const io::Ros2ImuInputSpec& in : map.inputs) {
    auto t = std::find_if(counters_.topics.begin(), counters_.topics.end(),
                          [&](const Ros2ImuTopicCounters& c) { return c.topic == in.topic; });
    if (t == counters_.topics.end()) {
      Ros2ImuTopicCounters c;
      c.topic = in.topic;
      try {
        c.dds_topic = bus::ros2_dds_topic(in.topic);
      } catch (const bus::BusError& e) {
        throw io::InputError(in.where, std::string("topic ") + in.topic + ": " + e.what());
      }
      counters_.topics.push_back(std::move(c));
      routes_.emplace_back();
      t = counters_.topics.end() - 1;
    }
    const std::size_t input = converters_.size();
    TopicState& route = routes_[static_cast<std::size_t>(t - counters_.topics.begin())];
    if (in.frame_id) route.by_frame[*in.frame_id] = input;
    else route.whole = input;
    converters_.emplace_back(map.subject_id, in.sensor, in.earth_frame, filter);
    Ros2ImuInputCounters c;
    c.topic = in.topic;
    c.frame_id = in.frame_id;
    c.sensor = in.sensor;
    counters_.inputs.push_back(std::move(c));
  }
  for (std::size_t i = 0; i < counters_.topics.size(); ++i) {
    bus::ReaderOptions<bus::ros2::Imu> o;
    o.qos = bus::QosProfile::Ros2SensorData;
    o.topic_name = counters_.topics[i].dds_topic;
    o.on_sample = [this, i](const bus::ros2::Imu& m) { enqueue(i, m); };
    readers_.push_back(participant.make_reader<bus::ros2::Imu>(o));
  }
}

Ros2ImuInput::~Ros2ImuInput() {
  readers_.clear();  // no callback after this
  stop();
}

void Ros2ImuInput::enqueue(std::size_t topic, const bus::ros2::Imu& message) {
  const std::int64_t now = clock_();
  {
    std::lock_guard lock(queue_mutex_);
    if (queue_.size() >= kQueueCapacity) {
      queue_.pop_front();
      std::lock_guard c(counters_mutex_);
      ++counters_.queue_overflow;
    }
    queue_.push_back({topic, now, message});
    std::lock_guard c(counters_mutex_);
    counters_.queue_high_water = std::max<std::uint64_t>(counters_.queue_high_water, queue_.size());
  }
  queue_cv_.notify_one();
}

void Ros2ImuInput::process(const Pending& p) {
  const TopicState& route = routes_[p.topic];
  std::optional<std::size_t> input = route.whole;
  if (!input) {
    const auto it = route.by_frame.find(p.message.header.frame_id);
    if (it != route.by_frame.end()) input = it->second;
  }
  std::variant<bus::ImuSample, Ros2ImuRejection> r = Ros2ImuRejection::UnmappedFrameId;
  if (input) r = converters_[*input].convert(p.message, p.receive_ns);
  {
    std::lock_guard lock(counters_mutex_);
    ++counters_.topics[p.topic].received;
    if (!input) {
      ++counters_.topics[p.topic].unmapped_frame_id;
      return;
    }
    Ros2ImuInputCounters& c = counters_.inputs[*input];
    ++c.received;
    if (const auto* why = std::get_if<Ros2ImuRejection>(&r)) {
      ++c.rejected[static_cast<std::size_t>(*why)];
      return;
    }
    ++c.accepted;
  }
  sink_(std::get<bus::ImuSample>(r));
}

void Ros2ImuInput::spin_once() {
  std::deque<Pending> batch;
  {
    std::lock_guard lock(queue_mutex_);
    batch.swap(queue_);
  }
  for (const Pending& p : batch) process(p);
}

void Ros2ImuInput::work() {
  for (;;) {
    std::deque<Pending> batch;
    {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      batch.swap(queue_);
    }
    for (const Pending& p : batch) process(p);
  }
}

void Ros2ImuInput::start() {
  if (worker_.joinable()) return;
  {
    std::lock_guard lock(queue_mutex_);
    stopping_ = false;
  }
  worker_ = std::thread([this] { work(); });
}

void Ros2ImuInput::stop() {
  {
    std::lock_guard lock(queue_mutex_);
    stopping_ = true;
  }
  queue_cv_.notify_all();
  if (worker_.joinable() && worker_.get_id() != std::this_thread::get_id()) worker_.join();
}

Ros2ImuCounters Ros2ImuInput::counters() const {
  std::lock_guard lock(counters_mutex_);
  return counters_;
}

}  // namespace twistmocap::nodes
