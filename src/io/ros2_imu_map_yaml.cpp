// The `ros2_imu:` section of the sensor-map YAML (format: docs/body-model.md, "ROS 2 IMU inputs").

#include <array>
#include <map>
#include <string_view>
#include <utility>

#include "twistmocap/io/ros2_imu_map.hpp"
#include "twistmocap/io/sensor_map_yaml.hpp"
#include "yaml_support.hpp"

namespace twistmocap::io {

namespace {
using namespace yaml_support;
constexpr std::array<std::string_view, 3> kSectionKeys = {"subject", "earth_frame", "inputs"};
constexpr std::array<std::string_view, 4> kInputKeys = {"topic", "frame_id", "sensor", "earth_frame"};
constexpr std::array<std::string_view, 2> kEarthFrames = {"enu", "ned"};

Ros2EarthFrame earth_frame(const std::string& src, const Entry& e) {
  const std::string s = text(src, e.value, "earth_frame", &e.key);
  if (s == "enu") return Ros2EarthFrame::Enu;
  if (s == "ned") return Ros2EarthFrame::Ned;
  fail(src, e.value, "unknown earth_frame '" + s + "'" + suggestion(s, kEarthFrames) + "; allowed: enu (REP 145), ned");
}

int line_of(const YAML::Node& n) { return n.Mark().line + 1; }
}  // namespace

const char* to_string(Ros2EarthFrame frame) { return frame == Ros2EarthFrame::Ned ? "ned" : "enu"; }

std::optional<Ros2ImuMap> parse_ros2_imu_map(const std::string& yaml_text, const std::string& src) {
  const SensorMap sensors = parse_sensor_map(yaml_text, src);  // also checks the file's top keys
  const YAML::Node root = load(yaml_text, src);
  const Entry section = lookup(root, "ros2_imu");
  if (!section) return std::nullopt;
  expect_map(src, section.value, "ros2_imu", &section.key);
  check_keys(src, section.value, kSectionKeys, "ros2_imu");

  Ros2ImuMap map;
  if (const Entry s = lookup(section.value, "subject")) map.subject_id = uint32(src, s.value, "subject", &s.key);
  Ros2EarthFrame default_frame = Ros2EarthFrame::Enu;
  if (const Entry f = lookup(section.value, "earth_frame")) default_frame = earth_frame(src, f);
  const Entry inputs = lookup(section.value, "inputs");
  if (!inputs) throw InputError(where(src, section.key), "'ros2_imu' needs 'inputs': a list of '- topic: …, sensor: …'");
  if (!inputs.value.IsSequence() || inputs.value.size() == 0)
    fail(src, inputs.at(), "'inputs' must be a non-empty list of '- topic: …, sensor: …', got " + describe(inputs.value));

  std::map<SensorId, int> sensor_line;
  // Per topic: the line of its entry without frame_id, and the lines of its frame_ids.
  std::map<std::string, std::pair<std::optional<int>, std::map<std::string, int>>> topics;
  for (const YAML::Node& item : inputs.value) {
    expect_map(src, item, "an entry of 'inputs'");
    check_keys(src, item, kInputKeys, "an entry of 'inputs'");
    Ros2ImuInputSpec in;
    in.where = where(src, item);
    const int line = line_of(item);

    const Entry t = lookup(item, "topic");
    if (!t) fail(src, item, "an entry of 'inputs' needs 'topic' (the ROS topic name, e.g. /imu/data)");
    in.topic = text(src, t.value, "topic", &t.key);
    if (in.topic.empty() || in.topic.front() != '/')
      fail(src, t.at(), "topic '" + in.topic + "' must be an absolute ROS name starting with '/' (e.g. /imu/data)");

    const Entry s = lookup(item, "sensor");
    if (!s) fail(src, item, "an entry of 'inputs' needs 'sensor' (a sensor id of 'sensors')");
    in.sensor = uint32(src, s.value, "sensor", &s.key);
    if (!sensors.segment_of(in.sensor))
      fail(src, s.value, "sensor " + std::to_string(in.sensor) + " is not in 'sensors'");
    if (const auto d = sensor_line.find(in.sensor); d != sensor_line.end())
      fail(src, s.value, "sensor " + std::to_string(in.sensor) + " already has an input (line " +
                             std::to_string(d->second) + "); a sensor has one source");
    sensor_line[in.sensor] = line;

    in.earth_frame = default_frame;
    if (const Entry f = lookup(item, "earth_frame")) in.earth_frame = earth_frame(src, f);

    auto& [whole_line, frame_lines] = topics[in.topic];
    if (const Entry f = lookup(item, "frame_id")) {
      in.frame_id = text(src, f.value, "frame_id", &f.key);
      if (in.frame_id->empty()) fail(src, f.at(), "frame_id must not be empty");
      if (whole_line)
        fail(src, f.key, "topic " + in.topic + " is already one sensor without frame_id (line " +
                             std::to_string(*whole_line) + "); on a shared topic give every entry a frame_id");
      if (const auto d = frame_lines.find(*in.frame_id); d != frame_lines.end())
        fail(src, f.value, "topic " + in.topic + " with frame_id " + *in.frame_id + " is already mapped (line " +
                               std::to_string(d->second) + ")");
      frame_lines[*in.frame_id] = line;
    } else {
      if (whole_line)
        fail(src, t.value, "topic " + in.topic + " is already mapped (line " + std::to_string(*whole_line) +
                               "); several sensors on one topic are told apart by frame_id");
      if (!frame_lines.empty())
        fail(src, t.value, "topic " + in.topic + " is shared by frame_id (line " +
                               std::to_string(frame_lines.begin()->second) + "); give this entry a frame_id too");
      whole_line = line;
    }
    map.inputs.push_back(std::move(in));
  }
  return map;
}

std::optional<Ros2ImuMap> load_ros2_imu_map(const std::string& path) {
  return parse_ros2_imu_map(read_file(path), path);
}

}  // namespace twistmocap::io
