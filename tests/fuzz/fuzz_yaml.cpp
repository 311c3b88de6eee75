// The YAML readers: body model, sensor map, vendor map, ROS 2 IMU map, BVH mapping and the
// recording's meta file. The first byte picks the reader, the rest is the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "twistmocap/io/body_model_yaml.hpp"
#include "twistmocap/io/bvh.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/recording_meta.hpp"
#include "twistmocap/io/ros2_imu_map.hpp"
#include "twistmocap/io/sensor_map_yaml.hpp"
#include "twistmocap/io/vendor_map_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace twistmocap;
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % 6;
  const std::string text(fuzz::text(data + 1, size - 1));
  try {
    switch (which) {
      case 0: (void)io::parse_body_model(text, "fuzz.yaml"); break;
      case 1: (void)io::parse_sensor_map(text, "fuzz.yaml"); break;
      case 2: (void)io::parse_vendor_map(text, "fuzz.yaml"); break;
      case 3: (void)io::parse_ros2_imu_map(text, "fuzz.yaml"); break;
      case 4: (void)io::parse_bvh_mapping(text, "fuzz.yaml"); break;
      default: (void)io::parse_recording_meta(text, "fuzz.yaml"); break;
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
