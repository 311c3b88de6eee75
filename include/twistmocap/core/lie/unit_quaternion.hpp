#pragma once
// Is this a rotation? One check and one tolerance for every quaternion that comes from outside
// (a sensor, a file, the bus): the frame assembler, the frame solver and the calibrator all
// judge input by this function, so a sample one of them accepts is never rejected by the next.

#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

namespace twistmocap {

/// |‖q‖ − 1| above this is not a rotation. 1e-2: a float-transported unit quaternion is off by
/// ~1e-7, a filter's un-renormalised output by ~1e-4; a corrupted one by far more.
inline constexpr double kUnitNormTolerance = 1e-2;

enum class QuaternionCheck : std::uint8_t { Unit, NonFinite, NonUnit };

/// Unit when every coefficient is finite and |‖q‖ − 1| ≤ tolerance (then normalising is safe).
inline QuaternionCheck check_unit_quaternion(const Eigen::Quaterniond& q,
                                             double tolerance = kUnitNormTolerance) {
  if (!q.coeffs().allFinite()) return QuaternionCheck::NonFinite;
  if (!(std::abs(q.norm() - 1.0) <= tolerance)) return QuaternionCheck::NonUnit;
  return QuaternionCheck::Unit;
}

}  // namespace twistmocap
