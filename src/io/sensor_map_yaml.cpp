// Sensor-map YAML reader (format: docs/body-model.md, "Sensor map"; config/sensors/).

#include "twistmocap/io/sensor_map_yaml.hpp"

#include <array>
#include <map>
#include <string_view>

#include "yaml_support.hpp"

namespace twistmocap::io {

namespace {
using namespace yaml_support;
// ros2_imu: read by parse_ros2_imu_map (ros2_imu_map_yaml.cpp).
constexpr std::array<std::string_view, 3> kTopKeys = {"version", "sensors", "ros2_imu"};
constexpr std::uint32_t kFormatVersion = 1;
}  // namespace

SensorMap parse_sensor_map(const std::string& yaml_text, const std::string& src) {
  const YAML::Node root = load(yaml_text, src);
  if (!root.IsDefined() || root.IsNull())
    throw InputError(src, "the file is empty; expected 'sensors:' with lines '<sensor id>: <segment>'");
  expect_map(src, root, "the sensor-map file");
  check_keys(src, root, kTopKeys, "the sensor-map file");
  if (const Entry v = lookup(root, "version")) {
    if (uint32(src, v.value, "version", &v.key) != kFormatVersion)
      fail(src, v.value, "unsupported version " + v.value.Scalar() + " (this program reads version " +
                             std::to_string(kFormatVersion) + ")");
  }
  const Entry e = lookup(root, "sensors");
  if (!e) throw InputError(where(src, root), "missing required key 'sensors' (lines '<sensor id>: <segment>')");
  const YAML::Node sensors = e.value;
  if (sensors.IsNull()) fail(src, e.key, "'sensors' is empty: map at least one sensor id to a segment");
  expect_map(src, sensors, "sensors");

  SensorMap map;
  std::map<SensorId, int> id_line;
  std::array<std::optional<std::pair<SensorId, int>>, kSegmentCount> seg_line{};
  for (auto it = sensors.begin(); it != sensors.end(); ++it) {
    const SensorId id = uint32(src, it->first, "a sensor id");
    const int line = it->first.Mark().line + 1;
    if (const auto d = id_line.find(id); d != id_line.end())
      fail(src, it->first, "duplicate sensor id " + std::to_string(id) + " (first given on line " +
                               std::to_string(d->second) + ")");
    const std::string s = text(src, it->second, "the segment of sensor " + std::to_string(id), &it->first);
    const auto seg = segment_from_name(s);
    if (!seg)
      fail(src, it->second, "unknown segment '" + s + "' for sensor " + std::to_string(id) +
                                suggestion(s, kSegmentNames) + "; segments: " + join(kSegmentNames));
    if (const auto& prev = seg_line[index(*seg)])
      fail(src, it->second, "segment " + s + " already has sensor " + std::to_string(prev->first) + " (line " +
                                std::to_string(prev->second) + "); a segment carries at most one sensor");
    map.assign(id, *seg);
    id_line[id] = line;
    seg_line[index(*seg)] = std::pair{id, line};
  }
  if (map.size() == 0) fail(src, e.key, "'sensors' is empty: map at least one sensor id to a segment");
  return map;
}

SensorMap load_sensor_map(const std::string& path) { return parse_sensor_map(read_file(path), path); }

}  // namespace twistmocap::io
