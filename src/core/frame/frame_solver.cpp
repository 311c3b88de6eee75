// Calibrated sensor readings → one skeleton frame (frame_solver.hpp has the pipeline).
#include "twistmocap/core/frame/frame_solver.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"

namespace twistmocap {
namespace {

bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

bool usable(const SensorCalibration& c) {
  return finite(c.sensor_R_segment) && finite(c.world_R_earth) && c.sensor_R_segment.norm() > 0.5 &&
         c.world_R_earth.norm() > 0.5;
}

}  // namespace

FrameSolver::FrameSolver(const BodyModel& model, const SensorMap& sensors, const Calibration& calibration,
                         FrameSolverParams params)
    : model_(model), sensors_(sensors), calibration_(calibration), params_(params) {
  if (auto why = validate(model_)) throw std::invalid_argument("FrameSolver: invalid body model: " + *why);
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto sensor = sensors_.sensor_on(static_cast<SegmentId>(s));
    auto& c = calibration_.segments[s];
    calibrated_[s] = sensor && c && c->sensor == *sensor && usable(*c);
    if (calibrated_[s]) {
      c->sensor_R_segment.normalize();
      c->world_R_earth.normalize();
    }
  }
}

SkeletonFrame FrameSolver::solve(std::int64_t stamp_ns, std::span<const SensorReading> readings) const {
  SkeletonFrame f;
  solve(stamp_ns, readings, f);
  return f;
}

void FrameSolver::solve(std::int64_t stamp_ns, std::span<const SensorReading> readings, SkeletonFrame& out) const {
  out.stamp_ns = stamp_ns;
  out.rejected.clear();

  // 1. Per segment, what we know before looking at readings.
  std::array<Reason, kSegmentCount> reason;
  std::array<bool, kSegmentCount> seen{}, measured{};
  std::array<Eigen::Quaterniond, kSegmentCount> world_R;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const bool has_sensor = sensors_.sensor_on(static_cast<SegmentId>(s)).has_value();
    reason[s] = !has_sensor ? Reason::NoSensor : calibrated_[s] ? Reason::NoReading : Reason::NotCalibrated;
  }

  // 2. Validate each reading; world_R_segment = world_R_earth · earth_R_sensor · sensor_R_segment (eq. 4).
  for (const SensorReading& r : readings) {
    const auto seg = sensors_.segment_of(r.sensor);
    if (!seg) {
      out.rejected.push(r.sensor, Reason::UnknownSensor);
      continue;
    }
    const std::size_t s = index(*seg);
    if (seen[s]) {
      out.rejected.push(r.sensor, Reason::DuplicateReading);
      continue;
    }
    seen[s] = true;
    if (const QuaternionCheck c = check_unit_quaternion(r.earth_R_sensor, params_.unit_norm_tolerance);
        c != QuaternionCheck::Unit) {
      reason[s] = c == QuaternionCheck::NonFinite ? Reason::NonFinite : Reason::NonUnit;
      out.rejected.push(r.sensor, reason[s]);
      continue;
    }
    if (!calibrated_[s]) {
      reason[s] = Reason::NotCalibrated;
      out.rejected.push(r.sensor, Reason::NotCalibrated);
      continue;
    }
    const Eigen::Quaterniond earth_R_sensor = r.earth_R_sensor.normalized();
    // A product of unit quaternions: unit to rounding, no need to renormalise (nothing accumulates).
    world_R[s] = Calibration::segment_orientation(*calibration_.segments[s], earth_R_sensor);
    measured[s] = true;
    reason[s] = Reason::Ok;
  }

  // 3. Orientations from the root outwards; unmeasured segments follow their parent.
  auto bad = [&](std::size_t s) { return reason[s] == Reason::NonFinite || reason[s] == Reason::NonUnit; };
  auto& seg = out.segments;
  constexpr std::size_t kRoot = index(SegmentId::Pelvis);
  if (measured[kRoot]) {
    seg[kRoot].validity = Validity::Measured;
  } else {
    world_R[kRoot] = Eigen::Quaterniond::Identity();  // placeholder; flagged Invalid
    seg[kRoot].validity = Validity::Invalid;
  }
  seg[kRoot].reason = reason[kRoot];
  for (JointId j : model_.order) {
    const std::size_t p = index(model_.joint(j).parent), c = index(child(j));
    if (measured[c]) {
      seg[c].validity = Validity::Measured;
      seg[c].reason = Reason::Ok;
    } else {
      world_R[c] = world_R[p];
      if (bad(c)) {
        seg[c].validity = Validity::Invalid;
        seg[c].reason = reason[c];
      } else if (seg[p].validity == Validity::Invalid) {
        seg[c].validity = Validity::Invalid;
        seg[c].reason = Reason::ParentInvalid;
      } else {
        seg[c].validity = Validity::InferredFromParent;
        seg[c].reason = reason[c];
      }
    }
    out.parent_R_child[index(j)] = world_R[p].conjugate() * world_R[c];
  }

  // 4.–5. Root at the origin, oriented by the pelvis sensor; product-of-exponentials FK.
  const Kinematics k = forward_kinematics(model_, out.parent_R_child,
                                          SE3(world_R[kRoot].toRotationMatrix(), Eigen::Vector3d::Zero()));
  seg[kRoot].position_validity = Validity::Measured;  // at the origin by definition
  for (std::size_t s = 0; s < kSegmentCount; ++s) seg[s].world_T_segment = k.world_T_segment[s];
  for (JointId j : model_.order) {
    const std::size_t p = index(model_.joint(j).parent), c = index(child(j));
    const Validity pos = worst(seg[p].position_validity, seg[p].validity);
    out.joint_position_validity[index(j)] = pos;
    seg[c].position_validity = pos;
    out.angle_validity[index(j)] = worst(seg[p].validity, seg[c].validity);
  }
  out.joint_position = k.joint_position;
  out.segment_tip = k.segment_tip;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    out.segment_tip_validity[s] = worst(seg[s].position_validity, seg[s].validity);

  out.isb = isb_angles(out.parent_R_child, params_.isb);
  out.inter_segment = inter_segment_angles(out.parent_R_child);
}

}  // namespace twistmocap
