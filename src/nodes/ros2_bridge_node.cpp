// The ROS 2 bridge node: callbacks enqueue in arrival order, one thread feeds the bridge.

#include "twistmocap/nodes/ros2_bridge_node.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <variant>
#include <vector>

namespace twistmocap::nodes {

struct Ros2BridgeNode::Impl {
  using Input = std::variant<bus::Skeleton, bus::Calibration>;

  Ros2BridgeNodeParams params;
  Ros2Bridge bridge;
  std::unique_ptr<bus::Reader<bus::Skeleton>> skeleton_reader;
  std::unique_ptr<bus::Reader<bus::Calibration>> calibration_reader;

  mutable std::mutex mutex;
  mutable std::condition_variable input_cv, handled_cv;
  std::deque<Input> queue;  ///< one queue for both: a calibration is applied between the frames it arrived among
  bool stop = false;
  std::uint64_t handled = 0;
  Ros2BridgeNodeCounters counters;

  Impl(bus::Participant& p, BodyModel model, Ros2BridgeNodeParams prm)
      : params(std::move(prm)), bridge(p, std::move(model), params.bridge) {}

  void push(Input in) {
    {
      std::lock_guard lock(mutex);
      if (queue.size() >= params.queue_capacity) {  // the ROS side cannot keep up: drop the oldest frame
        const auto oldest = std::find_if(queue.begin(), queue.end(),
                                         [](const Input& i) { return std::holds_alternative<bus::Skeleton>(i); });
        if (oldest != queue.end()) {
          queue.erase(oldest);
          ++counters.skeletons_dropped;
        }
      }
      queue.push_back(std::move(in));
      counters.queue_high_water = std::max<std::uint64_t>(counters.queue_high_water, queue.size());
    }
    input_cv.notify_one();
  }

  void handle(std::deque<Input>& batch) {
    for (const Input& in : batch) {
      if (const auto* s = std::get_if<bus::Skeleton>(&in)) bridge.on_skeleton(*s);
      else bridge.on_calibration(std::get<bus::Calibration>(in));
    }
    {
      std::lock_guard lock(mutex);
      handled += batch.size();
      counters.bridge = bridge.counters();
    }
    handled_cv.notify_all();
    batch.clear();
  }
};

Ros2BridgeNode::Ros2BridgeNode(bus::Participant& participant, BodyModel model, Ros2BridgeNodeParams params)
    : Ros2BridgeNode(participant, participant, std::move(model), std::move(params)) {}

Ros2BridgeNode::Ros2BridgeNode(bus::Participant& participant, bus::Participant& ros, BodyModel model,
                               Ros2BridgeNodeParams params)
    : impl_(std::make_unique<Impl>(ros, std::move(model), std::move(params))) {
  Impl& I = *impl_;
  bus::ReaderOptions<bus::Calibration> cal;
  cal.qos = bus::QosProfile::CalibrationLatched;
  cal.topic_name = I.params.calibration_topic;
  cal.on_sample = [&I](const bus::Calibration& c) { I.push(c); };
  bus::ReaderOptions<bus::Skeleton> sk;
  sk.qos = bus::QosProfile::SkeletonReliable;
  sk.topic_name = I.params.skeleton_topic;
  sk.on_sample = [&I](const bus::Skeleton& s) { I.push(s); };
  I.calibration_reader = participant.make_reader<bus::Calibration>(cal);  // first: tf_static before the first tf
  I.skeleton_reader = participant.make_reader<bus::Skeleton>(sk);
}

Ros2BridgeNode::~Ros2BridgeNode() {
  stop();
  join();
  impl_->skeleton_reader.reset();  // no callback after this: the queue may go
  impl_->calibration_reader.reset();
}

void Ros2BridgeNode::spin_once() {
  std::deque<Impl::Input> batch;
  {
    std::lock_guard lock(impl_->mutex);
    batch.swap(impl_->queue);
  }
  impl_->handle(batch);
}

void Ros2BridgeNode::run() {
  Impl& I = *impl_;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point end =
      I.params.duration_s ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(*I.params.duration_s))
                          : Clock::time_point::max();
  std::deque<Impl::Input> batch;
  for (;;) {
    {
      std::unique_lock lock(I.mutex);
      const auto ready = [&] { return I.stop || !I.queue.empty(); };
      if (end == Clock::time_point::max()) I.input_cv.wait(lock, ready);
      else I.input_cv.wait_until(lock, end, ready);
      batch.swap(I.queue);
    }
    I.handle(batch);
    std::lock_guard lock(I.mutex);
    if (I.stop || Clock::now() >= end) return;
  }
}

void Ros2BridgeNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void Ros2BridgeNode::stop() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->input_cv.notify_all();
}

void Ros2BridgeNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

bool Ros2BridgeNode::wait_handled(std::uint64_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->handled_cv.wait_for(lock, timeout, [&] { return impl_->handled >= count; });
}

Ros2BridgeNodeCounters Ros2BridgeNode::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace twistmocap::nodes
