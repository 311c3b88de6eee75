#pragma once
// ROS 2 IMU drivers as sensors (issue 9, "In"): subscribes the sensor_msgs/Imu topics of an
// io::Ros2ImuMap (one reader per distinct topic, ROS sensor-data QoS: best effort, keep last 5,
// DDS name via ros2_dds_topic), tells the sensors of a shared topic apart by header.frame_id,
// converts each message (ros2_imu_messages.hpp) and hands the accepted ImuSamples to a sink
// (e.g. FusionNode::offer). Rejected messages are counted per input and reason and never reach
// the sink.
//
// Threading (CONVENTIONS: callbacks convert and enqueue): the reader callbacks only copy the
// message and its receive time into a bounded queue. Conversion — the onboard filter for
// messages without orientation — and the sink run on start()'s worker thread, or on the
// caller's thread in spin_once() (tests, an embedding loop). stop() is thread-safe.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/io/ros2_imu_map.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/ros2_imu_messages.hpp"

namespace twistmocap::nodes {

/// One mapped sensor (an entry of the map's inputs).
struct Ros2ImuInputCounters {
  std::string topic;                    ///< ROS name
  std::optional<std::string> frame_id;  ///< shared topic only
  SensorId sensor = 0;
  std::uint64_t received = 0;  ///< messages for this sensor
  std::uint64_t accepted = 0;  ///< handed to the sink
  Ros2ImuRejectionCounts rejected{};  ///< by Ros2ImuRejection (never UnmappedFrameId here)
  std::uint64_t rejected_total() const;
};

/// One subscribed topic.
struct Ros2ImuTopicCounters {
  std::string topic;      ///< ROS name
  std::string dds_topic;  ///< "rt/…"
  std::uint64_t received = 0;
  std::uint64_t unmapped_frame_id = 0;  ///< shared topic: messages of no mapped frame_id
};

struct Ros2ImuCounters {
  std::vector<Ros2ImuInputCounters> inputs;  ///< in the map's order
  std::vector<Ros2ImuTopicCounters> topics;  ///< in order of first appearance in the map
  std::uint64_t queue_overflow = 0;          ///< messages dropped because the worker fell behind
  std::uint64_t queue_high_water = 0;        ///< most messages waiting at once
};

/// Lines for a log at exit: per input received/accepted and each non-zero rejection reason.
std::string describe(const Ros2ImuCounters& counters);

class Ros2ImuInput {
 public:
  using Sink = std::function<void(const bus::ImuSample&)>;
  /// Messages waiting for the worker before the oldest is dropped (15 IMUs at 400 Hz fill
  /// it in ~0.2 s of a stalled worker).
  static constexpr std::size_t kQueueCapacity = 1024;

  /// Subscribes at once (messages queue until start() or spin_once()). `filter` is the onboard
  /// filter for messages without orientation (made 6D). The sink is called on the worker
  /// thread, one sample at a time, and must stay valid until stop() or destruction. Throws io::InputError naming the map entry ("file:line")
  /// when a topic breaks the ROS name rules; bus::BusError when a reader cannot be made.
  Ros2ImuInput(bus::Participant& participant, const io::Ros2ImuMap& map, FilterParams filter, Sink sink,
               Clock clock = realtime_ns);
  ~Ros2ImuInput();
  Ros2ImuInput(const Ros2ImuInput&) = delete;
  Ros2ImuInput& operator=(const Ros2ImuInput&) = delete;

  /// Starts the worker thread.
  void start();
  /// Stops and joins the worker (messages still queued are not converted). Thread-safe.
  void stop();
  /// Converts what is queued now, on the caller's thread. Not while started.
  void spin_once();

  Ros2ImuCounters counters() const;

 private:
  struct Pending {
    std::size_t topic;  ///< index into topics_
    std::int64_t receive_ns;
    bus::ros2::Imu message;
  };
  struct TopicState {
    std::optional<std::size_t> whole;             ///< the input of a one-sensor topic
    std::map<std::string, std::size_t> by_frame;  ///< frame_id → input, shared topic
  };
  void enqueue(std::size_t topic, const bus::ros2::Imu& message);
  void process(const Pending& p);
  void work();

  Sink sink_;
  Clock clock_;
  std::vector<Ros2ImuConverter> converters_;  ///< per input; the worker's only
  std::vector<TopicState> routes_;            ///< per topic

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Pending> queue_;
  bool stopping_ = false;

  mutable std::mutex counters_mutex_;
  Ros2ImuCounters counters_;

  std::vector<std::unique_ptr<bus::Reader<bus::ros2::Imu>>> readers_;
  std::thread worker_;
};

}  // namespace twistmocap::nodes
