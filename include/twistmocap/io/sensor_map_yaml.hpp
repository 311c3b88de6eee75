#pragma once
// Reading a sensor map (sensor id → segment) from YAML. Format: docs/body-model.md
// ("Sensor map"); examples in config/sensors/.

#include <string>

#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap::io {

/// Reads and parses a sensor-map file. Throws InputError ("file:line: what").
SensorMap load_sensor_map(const std::string& path);

/// Parses sensor-map YAML text; source_name is used in error positions ("source:line").
/// Throws InputError for: malformed YAML, unknown keys, a sensor id that is not an integer in
/// [0, 2³²−1], an unknown segment name, a duplicate sensor id, a segment given two sensors,
/// and an empty map.
SensorMap parse_sensor_map(const std::string& yaml_text, const std::string& source_name);

}  // namespace twistmocap::io
