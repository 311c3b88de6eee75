#include "twistmocap/bus/qos.hpp"

#include <array>
#include <utility>

namespace twistmocap::bus {

using namespace std::chrono_literals;

QosSpec qos_spec(QosProfile profile) {
  QosSpec q;
  switch (profile) {
    case QosProfile::ImuStream:
      // 40 Hz stream: a late sample is worthless, so best effort; deadline = 2 periods.
      q.reliability = Reliability::BestEffort;
      q.history_depth = 4;
      q.deadline = 50ms;
      q.liveliness_lease = 1s;
      break;
    case QosProfile::ImuStreamReader:
      q.reliability = Reliability::BestEffort;
      q.history_depth = 4;
      q.liveliness_lease = 1s;
      break;
    case QosProfile::SkeletonWriter:
      // Reliable writer keeps 1 s so reliable readers (recorders) can repair; exclusive
      // ownership lets a hot-standby fusion take over when the strong one leaves. A killed
      // writer leaves no goodbye: readers notice it only when its liveliness lease runs out
      // (else the participant lease: 10–20 s), and only then pass ownership to the standby —
      // so the lease bounds a failover (docs/failover.md: kill → first standby skeleton,
      // measured per vendor pair, must stay ≤ 1 s). Automatic liveliness is asserted by the
      // middleware (Fast DDS every lease/3, the backend sets it), not by writes.
      q.reliability = Reliability::Reliable;
      q.history_depth = 40;
      q.ownership = Ownership::Exclusive;
      q.liveliness_lease = 300ms;
      break;
    case QosProfile::SkeletonBestEffort:
      q.reliability = Reliability::BestEffort;
      q.history_depth = 1;
      q.ownership = Ownership::Exclusive;
      break;
    case QosProfile::SkeletonReliable:
      q.reliability = Reliability::Reliable;
      q.history_depth = 40;
      q.ownership = Ownership::Exclusive;
      break;
    case QosProfile::CalibrationLatched:
    case QosProfile::StatusLatched:
      q.reliability = Reliability::Reliable;
      q.durability = Durability::TransientLocal;
      q.history_depth = 1;
      break;
    case QosProfile::CommandQueue:
      q.reliability = Reliability::Reliable;
      q.history_depth = 8;
      break;
    case QosProfile::Ros2Tf:
      q.reliability = Reliability::Reliable;
      q.history_depth = 100;
      break;
    case QosProfile::Ros2TfStatic:
    case QosProfile::Ros2Latched:
      q.reliability = Reliability::Reliable;
      q.durability = Durability::TransientLocal;
      q.history_depth = 1;
      break;
    case QosProfile::Ros2Reliable:
      q.reliability = Reliability::Reliable;
      q.history_depth = 10;
      break;
    case QosProfile::Ros2SensorData:
      q.reliability = Reliability::BestEffort;
      q.history_depth = 5;
      break;
  }
  return q;
}

namespace {
constexpr std::array<std::pair<QosProfile, std::string_view>, 13> kNames = {{
    {QosProfile::ImuStream, "imu_stream"},
    {QosProfile::ImuStreamReader, "imu_stream_reader"},
    {QosProfile::SkeletonWriter, "skeleton_writer"},
    {QosProfile::SkeletonBestEffort, "skeleton_best_effort"},
    {QosProfile::SkeletonReliable, "skeleton_reliable"},
    {QosProfile::CalibrationLatched, "calibration_latched"},
    {QosProfile::CommandQueue, "command_queue"},
    {QosProfile::StatusLatched, "status_latched"},
    {QosProfile::Ros2Tf, "ros2_tf"},
    {QosProfile::Ros2TfStatic, "ros2_tf_static"},
    {QosProfile::Ros2Reliable, "ros2_reliable"},
    {QosProfile::Ros2Latched, "ros2_latched"},
    {QosProfile::Ros2SensorData, "ros2_sensor_data"},
}};
}  // namespace

std::string_view name(QosProfile profile) {
  for (const auto& [p, n] : kNames)
    if (p == profile) return n;
  return "unknown";
}

std::optional<QosProfile> qos_profile_from_name(std::string_view n) {
  for (const auto& [p, pn] : kNames)
    if (pn == n) return p;
  return std::nullopt;
}

}  // namespace twistmocap::bus
