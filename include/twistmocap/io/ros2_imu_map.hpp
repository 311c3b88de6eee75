#pragma once
// Which ROS 2 `sensor_msgs/Imu` topic (and, on a topic shared by several IMUs, which
// `header.frame_id`) is which sensor of the sensor map: the optional `ros2_imu:` section of
// the sensor-map YAML (docs/body-model.md, "ROS 2 IMU inputs"; config/sensors/ros2_imu_example.yaml).
// Plain values: the nodes layer (nodes/ros2_imu_input.hpp) subscribes accordingly.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap::io {

/// The earth frame of a driver's orientation. REP 145: ENU (x east, y north, z up), the
/// default; some drivers (e.g. many aerospace IMUs) publish NED (x north, y east, z down).
enum class Ros2EarthFrame : std::uint8_t { Enu, Ned };

/// One sensor fed by a ROS 2 IMU topic.
struct Ros2ImuInputSpec {
  std::string topic;                    ///< ROS topic name, absolute ("/pelvis_imu/imu/data")
  std::optional<std::string> frame_id;  ///< shared topic: the header.frame_id of this sensor
  SensorId sensor = 0;                  ///< a sensor id of the map's `sensors`
  Ros2EarthFrame earth_frame = Ros2EarthFrame::Enu;
  std::string where;                    ///< "file:line" of the entry, for later errors (bad name)
};

struct Ros2ImuMap {
  std::uint32_t subject_id = 1;
  /// In file order. Per topic: one entry without frame_id, or entries all with distinct
  /// frame_ids; every sensor at most once.
  std::vector<Ros2ImuInputSpec> inputs;
};

/// The `ros2_imu:` section of sensor-map YAML text (nullopt when the file has none); the
/// file's `sensors:` are parsed too, to check the sensor ids. Throws InputError
/// ("source:line: what") for: unknown keys, a missing or empty `inputs`, a topic that is not
/// an absolute ROS name (the full ROS name rules are applied by the subscriber, which names
/// `where`), an empty frame_id, an unknown sensor, a sensor given twice, the same topic and
/// frame_id twice, a topic both with and without frame_ids, an earth frame other than enu/ned,
/// a subject id that is not a 32-bit unsigned integer — and everything parse_sensor_map rejects.
std::optional<Ros2ImuMap> parse_ros2_imu_map(const std::string& yaml_text, const std::string& source_name);

/// Reads the file and parses it (parse_ros2_imu_map).
std::optional<Ros2ImuMap> load_ros2_imu_map(const std::string& path);

/// "enu" / "ned".
const char* to_string(Ros2EarthFrame frame);

}  // namespace twistmocap::io
