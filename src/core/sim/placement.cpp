#include "twistmocap/core/sim/sensor_placement.hpp"

#include <array>
#include <cmath>
#include <random>

namespace twistmocap {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Tidy placement per segment: outward skin normal n (segment frame, N-pose), fraction f of the
// segment's tip vector from the proximal joint, and skin distance r from the bone axis [m]:
// offset = f · tip + r · n. Sensor axes: z = n (out of the skin), x along the segment towards
// its distal end (trunk, head: up), y = z × x.
struct TidySpot {
  Eigen::Vector3d normal;
  double fraction;
  double radius_m;
  Eigen::Vector3d fallback_direction;  // bone direction when the model's tip is zero
};

TidySpot tidy_spot(SegmentId s) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double lat = side(s) == Side::Right ? -1.0 : 1.0;
  switch (s) {
    case SegmentId::Pelvis: return {-X, 0.3, 0.12, Z};           // sacrum
    case SegmentId::Torso: return {X, 0.6, 0.11, Z};             // sternum
    case SegmentId::Head: return {X, 0.6, 0.09, Z};              // forehead
    case SegmentId::LeftUpperArm: case SegmentId::RightUpperArm:
      return {lat * Y, 0.5, 0.045, -Z};                          // lateral upper arm
    case SegmentId::LeftForearm: case SegmentId::RightForearm:
      return {-X, 0.75, 0.03, -Z};                               // dorsal distal forearm
    case SegmentId::LeftHand: case SegmentId::RightHand:
      return {-X, 0.35, 0.015, -Z};                              // back of the hand
    case SegmentId::LeftThigh: case SegmentId::RightThigh:
      return {lat * Y, 0.5, 0.08, -Z};                           // lateral thigh
    case SegmentId::LeftShank: case SegmentId::RightShank:
      return {X, 0.45, 0.045, -Z};                               // tibia
    case SegmentId::LeftFoot: case SegmentId::RightFoot:
      return {Z, 0.5, 0.03, X};                                  // dorsum of the foot
  }
  return {X, 0.5, 0.05, Z};
}

Eigen::Vector3d bone_direction(const BodyModel& model, SegmentId s, const TidySpot& spot) {
  const Eigen::Vector3d tip = model.segment(s).tip;
  return tip.norm() > 1e-6 ? Eigen::Vector3d(tip.normalized()) : spot.fallback_direction;
}

// Rotation whose columns are the sensor axes in the segment frame: segment_R_sensor.
Eigen::Matrix3d axes_from(const Eigen::Vector3d& normal, const Eigen::Vector3d& along) {
  const Eigen::Vector3d z = normal.normalized();
  Eigen::Vector3d x = along - along.dot(z) * z;
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

}  // namespace

std::vector<SensorMount> make_placement(const BodyModel& model, const PlacementParams& params) {
  std::vector<SegmentId> segments = params.segments;
  if (segments.empty())
    for (std::size_t i = 0; i < kSegmentCount; ++i) segments.push_back(static_cast<SegmentId>(i));
  std::mt19937_64 rng(params.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  std::vector<SensorMount> mounts;
  SensorId id = params.first_sensor_id;
  for (SegmentId s : segments) {
    const TidySpot spot = tidy_spot(s);
    const Eigen::Vector3d d = bone_direction(model, s, spot);
    const Eigen::Vector3d tip = model.segment(s).tip.norm() > 1e-6 ? model.segment(s).tip : Eigen::Vector3d(0.1 * d);
    SensorMount m;
    m.sensor = id++;
    m.segment = s;
    if (params.kind == Placement::Tidy) {
      const Eigen::Matrix3d segment_R_sensor = axes_from(spot.normal, d);
      m.sensor_R_segment = Eigen::Quaterniond(segment_R_sensor.transpose());
      m.offset_m = spot.fraction * tip + spot.radius_m * spot.normal;
    } else {
      Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));  // uniform on SO(3)
      if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
      m.sensor_R_segment = q.normalized();
      const double f = 0.2 + 0.6 * uniform(rng);
      const double a = 2.0 * kPi * uniform(rng);
      const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
      m.offset_m = f * tip + spot.radius_m * (std::cos(a) * e1 + std::sin(a) * e2);
    }
    double heading = params.earth_heading_rad;
    if (params.random_heading_offsets) heading += kPi * (2.0 * uniform(rng) - 1.0);
    m.world_R_earth = Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
    mounts.push_back(m);
  }
  return mounts;
}

SensorMap sensor_map(const std::vector<SensorMount>& mounts) {
  SensorMap map;
  for (const auto& m : mounts) map.assign(m.sensor, m.segment);
  return map;
}

std::vector<SensorMount> make_mounts(const BodyModel& model, const SensorMap& map, Placement placement,
                                     std::uint64_t seed, bool random_heading_offsets) {
  PlacementParams p;
  p.kind = placement;
  p.seed = seed;
  p.random_heading_offsets = random_heading_offsets;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (map.sensor_on(static_cast<SegmentId>(s))) p.segments.push_back(static_cast<SegmentId>(s));
  if (p.segments.empty()) return {};
  auto mounts = make_placement(model, p);
  for (auto& m : mounts) m.sensor = *map.sensor_on(m.segment);
  return mounts;
}

}  // namespace twistmocap
