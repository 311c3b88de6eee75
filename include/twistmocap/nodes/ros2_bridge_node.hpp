#pragma once
// The standalone ROS 2 bridge participant (`twistmocap ros2-bridge`): subscribes our Skeleton
// (reliable: ROS users expect every tf) and Calibration (latched: a bridge started after the
// fusion still gets the calibration in force) topics of every subject and feeds a Ros2Bridge,
// which writes tf, tf_static, joint_states and robot_description on the same participant.
//
// Threading: the reader callbacks only enqueue; run() (the caller's thread, or start()'s
// thread) or spin_once() does the conversion and writing. stop() is thread-safe.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/nodes/ros2_bridge.hpp"

namespace twistmocap::nodes {

struct Ros2BridgeNodeParams {
  Ros2BridgeParams bridge;
  std::optional<double> duration_s;                 ///< run() stops after this long
  std::string skeleton_topic, calibration_topic;    ///< empty: the standard names
  /// Messages waiting at most (10 s of one subject at 40 Hz); beyond, the oldest skeleton is
  /// dropped (counted), never a calibration.
  std::size_t queue_capacity = 400;
};

struct Ros2BridgeNodeCounters {
  Ros2BridgeCounters bridge;
  std::uint64_t queue_high_water = 0;  ///< most messages waiting at once
  std::uint64_t skeletons_dropped = 0; ///< dropped from a full queue
};

class Ros2BridgeNode {
 public:
  /// Reads and writes on one participant. Throws what Ros2Bridge throws (std::invalid_argument,
  /// BusError).
  Ros2BridgeNode(bus::Participant& participant, BodyModel model, Ros2BridgeNodeParams params = {});
  /// Reads our topics on `ours`, writes the ROS ones on `ros`: e.g. our bus on one domain, the
  /// ROS 2 graph on ROS_DOMAIN_ID.
  Ros2BridgeNode(bus::Participant& ours, bus::Participant& ros, BodyModel model, Ros2BridgeNodeParams params = {});
  ~Ros2BridgeNode();
  Ros2BridgeNode(const Ros2BridgeNode&) = delete;
  Ros2BridgeNode& operator=(const Ros2BridgeNode&) = delete;

  /// Until stop() or the duration: waits for input, then handles it.
  void run();
  /// Handles what is queued, on the caller's thread, then returns. Not while run() runs.
  void spin_once();
  void start();
  void stop();
  void join();

  /// Waits until at least `count` messages (skeletons + calibrations) have been handled; false
  /// on timeout (thread-safe; tests and shutdown use it).
  bool wait_handled(std::uint64_t count, std::chrono::milliseconds timeout) const;
  /// A snapshot (thread-safe).
  Ros2BridgeNodeCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
};

}  // namespace twistmocap::nodes
