// The ros2_imu section of the sensor-map YAML: values as written, defaults, every error with
// its file:line; the shipped example loads.

#include <gtest/gtest.h>

#include <string>

#include "support/input_error.hpp"
#include "twistmocap/io/ros2_imu_map.hpp"
#include "twistmocap/io/sensor_map_yaml.hpp"

using namespace twistmocap;

namespace {

const std::string kSensors =
    "version: 1\n"           // 1
    "sensors:\n"             // 2
    "  1: pelvis\n"          // 3
    "  10: left_thigh\n"     // 4
    "  11: left_shank\n";    // 5

std::string error_of(const std::string& section) {
  return test::input_error_of([&] { io::parse_ros2_imu_map(kSensors + section, "map.yaml"); });
}

#define EXPECT_ERROR(section, where, what) EXPECT_INPUT_ERROR(error_of(section), where, what)

const std::string kConfig = std::string(TWISTMOCAP_TEST_DATA) + "/../../config/sensors/";

}  // namespace

TEST(Ros2ImuMapYaml, SectionParsesWithDefaultsAndOverrides) {
  const auto m = io::parse_ros2_imu_map(kSensors +
                                            "ros2_imu:\n"                          // 6
                                            "  subject: 3\n"                       // 7
                                            "  earth_frame: ned\n"                 // 8
                                            "  inputs:\n"                          // 9
                                            "    - topic: /pelvis_imu/imu/data\n"  // 10
                                            "      sensor: 1\n"
                                            "      earth_frame: enu\n"
                                            "    - topic: /imu/data\n"             // 13
                                            "      frame_id: left_thigh_imu\n"
                                            "      sensor: 10\n"
                                            "    - {topic: /imu/data, frame_id: left_shank_imu, sensor: 11}\n",  // 16
                                        "map.yaml");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->subject_id, 3u);
  ASSERT_EQ(m->inputs.size(), 3u);
  EXPECT_EQ(m->inputs[0].topic, "/pelvis_imu/imu/data");
  EXPECT_FALSE(m->inputs[0].frame_id);
  EXPECT_EQ(m->inputs[0].sensor, 1u);
  EXPECT_EQ(m->inputs[0].earth_frame, io::Ros2EarthFrame::Enu);
  EXPECT_EQ(m->inputs[0].where, "map.yaml:10");
  EXPECT_EQ(m->inputs[1].topic, "/imu/data");
  EXPECT_EQ(m->inputs[1].frame_id, "left_thigh_imu");
  EXPECT_EQ(m->inputs[1].sensor, 10u);
  EXPECT_EQ(m->inputs[1].earth_frame, io::Ros2EarthFrame::Ned);  // the section's default
  EXPECT_EQ(m->inputs[1].where, "map.yaml:13");
  EXPECT_EQ(m->inputs[2].frame_id, "left_shank_imu");
  EXPECT_EQ(m->inputs[2].sensor, 11u);
  EXPECT_EQ(m->inputs[2].where, "map.yaml:16");
}

TEST(Ros2ImuMapYaml, DefaultsAreSubjectOneAndEnu) {
  const auto m = io::parse_ros2_imu_map(kSensors + "ros2_imu:\n  inputs:\n    - {topic: /a/imu, sensor: 11}\n", "m");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->subject_id, 1u);
  ASSERT_EQ(m->inputs.size(), 1u);
  EXPECT_EQ(m->inputs[0].earth_frame, io::Ros2EarthFrame::Enu);
}

TEST(Ros2ImuMapYaml, NoSectionIsNulloptAndTheSensorMapStillReadsAFileWithOne) {
  EXPECT_FALSE(io::parse_ros2_imu_map(kSensors, "m"));
  const SensorMap m = io::parse_sensor_map(kSensors + "ros2_imu:\n  inputs:\n    - {topic: /a, sensor: 1}\n", "m");
  EXPECT_EQ(m.size(), 3u);
}

TEST(Ros2ImuMapYaml, ErrorsNameTheLine) {
  EXPECT_ERROR("ros2_imu:\n  input:\n    - {topic: /a, sensor: 1}\n", "map.yaml:7", "unknown key 'input'");
  EXPECT_ERROR("ros2_imu:\n  subject: 1\n", "map.yaml:6", "needs 'inputs'");
  EXPECT_ERROR("ros2_imu:\n  inputs: []\n", "map.yaml:7", "non-empty list");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n", "map.yaml:7", "non-empty list");
  EXPECT_ERROR("ros2_imu: 3\n", "map.yaml:6", "must be a mapping");
  EXPECT_ERROR("ros2_imu:\n  subject: -1\n  inputs:\n    - {topic: /a, sensor: 1}\n", "map.yaml:7", "subject");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, sensor: 1, frame: x}\n", "map.yaml:8", "unknown key 'frame'");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {sensor: 1}\n", "map.yaml:8", "needs 'topic'");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a}\n", "map.yaml:8", "needs 'sensor'");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: imu/data, sensor: 1}\n", "map.yaml:8", "absolute ROS name");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - topic: /a\n      sensor: 2\n", "map.yaml:9", "sensor 2 is not in 'sensors'");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, sensor: x}\n", "map.yaml:8", "sensor must be");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, sensor: 1}\n    - {topic: /b, sensor: 1}\n", "map.yaml:9",
               "sensor 1 already has an input (line 8)");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, sensor: 1}\n    - {topic: /a, sensor: 10}\n", "map.yaml:9",
               "topic /a is already mapped (line 8)");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, frame_id: f, sensor: 1}\n    - {topic: /a, frame_id: f, sensor: 10}\n",
               "map.yaml:9", "topic /a with frame_id f is already mapped (line 8)");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, frame_id: f, sensor: 1}\n    - {topic: /a, sensor: 10}\n",
               "map.yaml:9", "give this entry a frame_id too");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, sensor: 1}\n    - {topic: /a, frame_id: g, sensor: 10}\n",
               "map.yaml:9", "is already one sensor without frame_id (line 8)");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - {topic: /a, frame_id: '', sensor: 1}\n", "map.yaml:8", "frame_id must not be empty");
  EXPECT_ERROR("ros2_imu:\n  earth_frame: nde\n  inputs:\n    - {topic: /a, sensor: 1}\n", "map.yaml:7",
               "unknown earth_frame 'nde' (did you mean 'ned'?)");
  EXPECT_ERROR("ros2_imu:\n  inputs:\n    - topic: /a\n      sensor: 1\n      earth_frame: nwu\n", "map.yaml:10",
               "unknown earth_frame 'nwu'");
  // The sensor map's own errors still come first.
  EXPECT_INPUT_ERROR(test::input_error_of([] { io::parse_ros2_imu_map("sensors:\n  1: pelvis\nros2:\n", "m.yaml"); }),
                     "m.yaml:3", "unknown key 'ros2'");
}

TEST(Ros2ImuMapYaml, ShippedExampleLoads) {
  const auto m = io::load_ros2_imu_map(kConfig + "ros2_imu_example.yaml");
  ASSERT_TRUE(m);
  EXPECT_FALSE(m->inputs.empty());
  const SensorMap s = io::load_sensor_map(kConfig + "ros2_imu_example.yaml");
  for (const auto& in : m->inputs) EXPECT_TRUE(s.segment_of(in.sensor));
}
