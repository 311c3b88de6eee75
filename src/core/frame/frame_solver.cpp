// Calibrated sensor readings → one skeleton frame (frame_solver.hpp has the pipeline).
#include "twistmocap/core/frame/frame_solver.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"

namespace twistmocap {
namespace {

bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

bool usable(const SensorCalibration& c) {
  return finite(c.sensor_R_segment) && finite(c.world_R_earth) && c.sensor_R_segment.norm() > 0.5 &&
         c.world_R_earth.norm() > 0.5;
}

/// The 4×4 matrix M with (a · q · b).coeffs() = M · q.coeffs() (Eigen order x, y, z, w): the
/// product is linear in q, so column k is a · e_k · b for the k-th unit quaternion e_k.
Eigen::Matrix4d sandwich_matrix(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  Eigen::Matrix4d M;
  for (int k = 0; k < 4; ++k) {
    Eigen::Quaterniond e(Eigen::Vector4d::Unit(k));
    M.col(k) = (a * e * b).coeffs();
  }
  return M;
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
      mount_[s] = sandwich_matrix(c->world_R_earth, c->sensor_R_segment);
    }
    mapped_[s] = sensor.has_value();
    sensor_on_[s] = sensor.value_or(0);
    unread_reason_[s] = !sensor ? Reason::NoSensor : calibrated_[s] ? Reason::NoReading : Reason::NotCalibrated;
  }
}

std::size_t FrameSolver::segment_index(SensorId sensor, std::size_t hint) const {
  if (hint < kSegmentCount && mapped_[hint] && sensor_on_[hint] == sensor) return hint;
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (mapped_[s] && sensor_on_[s] == sensor) return s;
  return kSegmentCount;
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
  std::array<Reason, kSegmentCount> reason = unread_reason_;
  std::array<bool, kSegmentCount> seen{}, measured{};
  std::array<Eigen::Quaterniond, kSegmentCount> world_R;

  // 2. Validate each reading; world_R_segment = world_R_earth · earth_R_sensor · sensor_R_segment (eq. 4).
  for (std::size_t i = 0; i < readings.size(); ++i) {
    const SensorReading& r = readings[i];
    const std::size_t s = segment_index(r.sensor, i);
    if (s == kSegmentCount) {
      out.rejected.push(r.sensor, Reason::UnknownSensor);
      continue;
    }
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
    // The normalised reading through the folded eq. 4 (mount_): an orthogonal map of a unit
    // quaternion, unit to rounding; nothing accumulates, so no renormalisation.
    world_R[s].coeffs().noalias() = mount_[s] * (r.earth_R_sensor.coeffs() * (1.0 / r.earth_R_sensor.norm()));
    measured[s] = true;
    reason[s] = Reason::Ok;
  }

  // 3. Orientations from the root outwards; unmeasured segments follow their parent.
  JointRotationMatrices joint_R;  // with joint_t: exp(θ_j ξ̂_j) of every joint
  std::array<Eigen::Vector3d, kJointCount> joint_t;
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
    // exp(θ_j ξ̂_j) (eq. 3 in closed form, se3.hpp), the factor of the product below; its
    // rotation is parent_R_child as a matrix, which the angles use too.
    exp_joint_twist(out.parent_R_child[index(j)], model_.joint(j).centre, joint_R[index(j)], joint_t[index(j)]);
  }

  // 4.–5. Root at the origin, oriented by the pelvis sensor; product-of-exponentials FK (eq. 8),
  // written straight into the frame.
  std::array<PoePrefix, kSegmentCount> prefix;
  std::array<Eigen::Vector3d, kSegmentCount> origin;
  prefix[kRoot] = {world_R[kRoot].toRotationMatrix(), Eigen::Vector3d::Zero()};
  origin[kRoot].setZero();
  for (const JointId j : model_.order) {
    const JointModel& jm = model_.joints[index(j)];
    const std::size_t c = index(child(j));
    poe_factor(prefix[index(jm.parent)], joint_R[index(j)], joint_t[index(j)], jm.centre, prefix[c], origin[c]);
    out.joint_position[index(j)] = origin[c];
  }
  // The segment frames once the loop's stores have settled (see poe_factor).
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    seg[s].world_T_segment = SE3(prefix[s].R, origin[s]);
    out.segment_tip[s] = prefix[s].R * model_.segments[s].tip + origin[s];
  }

  seg[kRoot].position_validity = Validity::Measured;  // at the origin by definition
  for (JointId j : model_.order) {
    const std::size_t p = index(model_.joint(j).parent), c = index(child(j));
    const Validity pos = worst(seg[p].position_validity, seg[p].validity);
    out.joint_position_validity[index(j)] = pos;
    seg[c].position_validity = pos;
    out.angle_validity[index(j)] = worst(seg[p].validity, seg[c].validity);
  }
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    out.segment_tip_validity[s] = worst(seg[s].position_validity, seg[s].validity);

  frame_angles(joint_R, params_.isb, out.isb, out.inter_segment);
}

}  // namespace twistmocap
