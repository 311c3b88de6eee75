#pragma once
// The one QoS table of the project (DESIGN §3), chosen by name. Backends translate a
// QosSpec into vendor QoS; nobody else sets QoS. Vendor XML files tune transports only.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

namespace twistmocap::bus {

enum class QosProfile : std::uint8_t {
  ImuStream,           ///< writer: best effort, keep last 4, deadline 50 ms, liveliness automatic 1 s
  /// reader: ImuStream without the deadline. Fast DDS 2.9 finds a reader's next deadline by
  /// scanning all its instances on every sample (O(instances): a third of the fusion's CPU at
  /// 100 subjects × 15 sensors); the fusion counts missed deadlines itself (SubjectFusion).
  /// Compatible with the writers' offered 50 ms (offered ≤ requested).
  ImuStreamReader,
  /// reliable, keep last 40 (1 s at 40 Hz), exclusive ownership, liveliness automatic 300 ms
  /// (bounds a hot-standby failover after a SIGKILL at Cyclone readers: docs/failover.md)
  SkeletonWriter,
  SkeletonBestEffort,  ///< reader: best effort, keep last 1, exclusive ownership (dashboards)
  SkeletonReliable,    ///< reader: reliable, keep last 40, exclusive ownership (recorders)
  CalibrationLatched,  ///< reliable, keep last 1, transient local (late joiners get it)
  CommandQueue,        ///< reliable, keep last 8, volatile
  StatusLatched,       ///< reliable, keep last 1, transient local
  // ROS 2 (ROS2-NOTES.md "QoS ROS 2 uses")
  Ros2Tf,              ///< rt/tf: reliable, volatile, keep last 100
  Ros2TfStatic,        ///< rt/tf_static: reliable, transient local, keep last 1
  Ros2Reliable,        ///< rclcpp QoS(10): reliable, volatile, keep last 10 (joint_states)
  Ros2Latched,         ///< reliable, transient local, keep last 1 (robot_description)
  Ros2SensorData,      ///< SensorDataQoS: best effort, volatile, keep last 5 (imu/data)
};

enum class Reliability : std::uint8_t { BestEffort, Reliable };
enum class Durability : std::uint8_t { Volatile, TransientLocal };
enum class Ownership : std::uint8_t { Shared, Exclusive };

struct QosSpec {
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  std::int32_t history_depth = 1;  ///< KEEP_LAST depth (also Cyclone's durability_service)
  std::optional<std::chrono::nanoseconds> deadline;          ///< none = infinite
  std::optional<std::chrono::nanoseconds> liveliness_lease;  ///< AUTOMATIC; none = infinite
  Ownership ownership = Ownership::Shared;
  friend bool operator==(const QosSpec&, const QosSpec&) = default;
};

/// The table: every profile's settings.
QosSpec qos_spec(QosProfile profile);

/// "imu_stream", "skeleton_writer", … (snake_case of the enumerator).
std::string_view name(QosProfile profile);
/// Inverse of name(); nullopt for an unknown name.
std::optional<QosProfile> qos_profile_from_name(std::string_view name);

}  // namespace twistmocap::bus
