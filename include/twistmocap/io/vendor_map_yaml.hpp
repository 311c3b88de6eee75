#pragma once
// Which vendor sensor is which segment (docs/file-formats.md, "Vendor recordings in"):
//   version: 1
//   sensors:
//     Pelvis: pelvis          # key: a file name, its stem, a '_'-separated prefix of the stem,
//     LFemur: left_thigh      #      a column / sensor label (APDM, OpenSense) or a device id
//     "00B421AF": femur_r     # value: our segment name or an OpenSense body name
// OpenSense's <body>_imu names (pelvis_imu, femur_r_imu, …) and our segment names are understood
// without a map; an entry in the map wins.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/pipeline/sensor_streams.hpp"
#include "twistmocap/io/vendor_imu.hpp"

namespace twistmocap::io {

/// An OpenSim body name of the Rajagopal / gait2392 models (pelvis, torso, head, humerus_r,
/// radius_r, ulna_r, hand_r, femur_r, tibia_r, talus_r, calcn_r, toes_r, and _l), with or
/// without the "_imu" suffix OpenSense adds, or one of our segment names.
std::optional<SegmentId> segment_from_body_name(std::string_view name);

struct VendorMapEntry {
  std::string key;
  SegmentId segment = SegmentId::Pelvis;
  int line = 0;
};

struct VendorMap {
  std::string source;
  std::vector<VendorMapEntry> entries;
};

/// Throws InputError("source:line", …) for malformed YAML, unknown keys, an unknown segment
/// name (with a suggestion), a duplicate key, a segment given twice, an empty map.
VendorMap parse_vendor_map(const std::string& yaml_text, const std::string& source);
VendorMap load_vendor_map(const std::string& path);

/// The vendor sensors as the offline pipeline's input: sensor ids 1, 2, … in input order.
struct VendorStreams {
  SensorMap map;
  std::vector<QuaternionStream> orientation;  ///< mapped sensors that have orientation
  std::vector<RawStream> raw;                 ///< mapped sensors that have Acc/Gyr
  std::vector<std::string> assignments;       ///< "sensor 1 = Pelvis (file.csv) -> pelvis (map line 3)"
  std::vector<std::string> unmapped;          ///< sensors no key and no built-in name matched (ignored)
  std::int64_t t0_ns = 0;  ///< the files' stamp that became t = 0 (the earliest mapped sample)
};

/// Matches every sensor of every recording against the map (nullptr: built-in names only);
/// stamps are shifted so that the earliest mapped sample is at t = 0.
/// Keys compare case-insensitively. Throws InputError when two sensors land on one segment or a
/// map key matches more than one sensor.
VendorStreams map_vendor_sensors(const std::vector<VendorRecording>& recordings, const VendorMap* map);

}  // namespace twistmocap::io
