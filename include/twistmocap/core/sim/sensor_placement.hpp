#pragma once
// Where the simulated IMUs sit: per sensor its segment, mount rotation, mount offset and the
// heading of its own earth frame. Truth for calibration tests: a calibrator should recover
// sensor_R_segment and world_R_earth (calibration.hpp) from the simulated data.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"

namespace twistmocap {

struct SensorMount {
  SensorId sensor = 0;
  SegmentId segment = SegmentId::Pelvis;
  /// Mount rotation (paper eq. 4): v_sensor = sensor_R_segment · v_segment.
  Eigen::Quaterniond sensor_R_segment = Eigen::Quaterniond::Identity();
  /// Sensor origin relative to the segment's proximal joint centre (pelvis: the root), in the
  /// segment frame [m].
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  /// The sensor's earth frame in the world (a rotation about z): its reported orientation is
  /// earth_R_sensor = world_R_earthᵀ · world_R_sensor.
  Eigen::Quaterniond world_R_earth = Eigen::Quaterniond::Identity();
};

enum class Placement : std::uint8_t {
  Tidy,    ///< fixed, documented per-segment placement (docs/simulation.md)
  Random,  ///< random rotation (uniform on SO(3)) and random spot on the segment's skin, seeded
};

struct PlacementParams {
  Placement kind = Placement::Tidy;
  std::uint64_t seed = 1;  ///< Random only (and random headings)
  /// Heading of the common earth frame: world_R_earth = Rz(earth_heading_rad) [rad].
  double earth_heading_rad = 0.0;
  /// Each sensor's earth frame gets its own random heading (as 6D filters, which cannot see
  /// north, report): world_R_earth = Rz(earth_heading_rad + uniform(−π, π)).
  bool random_heading_offsets = false;
  /// Segments that carry a sensor (default: all 15).
  std::vector<SegmentId> segments;
  /// Sensor id of the first listed segment; the next ones count up.
  SensorId first_sensor_id = 0;
};

/// Mounts for the given body model (the tips set how far along a segment a sensor sits).
/// Same params (incl. seed) → identical mounts.
std::vector<SensorMount> make_placement(const BodyModel& model, const PlacementParams& params = {});

/// The sensor → segment map of a set of mounts.
SensorMap sensor_map(const std::vector<SensorMount>& mounts);

/// Mounts for every sensor of `map` on `model`, sensor ids from the map: tidy or random
/// placement (seeded). random_heading_offsets: each sensor's earth frame gets its own heading
/// (what 6D filters report).
std::vector<SensorMount> make_mounts(const BodyModel& model, const SensorMap& map, Placement placement,
                                     std::uint64_t seed = 1, bool random_heading_offsets = false);

}  // namespace twistmocap
