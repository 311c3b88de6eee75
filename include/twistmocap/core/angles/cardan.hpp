#pragma once
// Rotation sequences used by the ISB joint coordinate systems (Wu et al. 2002, 2005):
// intrinsic (moving-axis) sequences R = R_1(a) · R_2(b) · R_3(c), about the axes of the
// proximal frame, then the once-rotated, then the twice-rotated frame. Angles in radians.
// The axis letters are the ISB segment axes (X anterior, Y up, Z right), see isb.hpp.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include <Eigen/Core>

namespace twistmocap {

enum class CardanSequence : unsigned char {
  ZXY,  ///< Cardan: flexion (Z), ab/adduction (X, floating), axial rotation (Y). Singular at b = ±90°.
  YXY,  ///< Euler: plane of elevation (Y), elevation (X), axial rotation (Y). Singular at b = 0°, 180°.
};

/// How the first and third angles share the rotation about their common axis at gimbal lock.
enum class LockConvention : unsigned char {
  ThirdZero,  ///< the first angle takes it all (Cardan joints: keep flexion)
  FirstZero,  ///< the third angle takes it all (shoulder: keep axial rotation, plane := 0)
};

struct CardanAngles {
  double first = 0.0;   ///< a [rad], in (−π, π]
  double second = 0.0;  ///< b [rad]: ZXY in [−π/2, π/2], YXY in [0, π]
  double third = 0.0;   ///< c [rad], in (−π, π]
  bool gimbal_lock = false;  ///< middle angle within the given margin of a singularity: split by convention
};

/// Below this |cos b| (ZXY) or |sin b| (YXY) the first and third angles are numerically
/// indistinguishable and the lock convention is always applied.
inline constexpr double kCardanSingularEps = 1e-12;

/// R = R_1(a) R_2(b) R_3(c).
Eigen::Matrix3d compose(CardanSequence seq, const CardanAngles& angles);

/// Inverse of compose() for a rotation matrix R (orthonormal, det +1). When the middle angle
/// is within `lock_margin_rad` of a singularity, the sum (or difference) of the first and
/// third angles — the well-conditioned part — is kept and split by `convention`; then
/// compose() reproduces R only to within that margin. Otherwise compose(decompose(R)) == R.
CardanAngles decompose(CardanSequence seq, const Eigen::Matrix3d& R, double lock_margin_rad = 0.0,
                       LockConvention convention = LockConvention::ThirdZero);

/// decompose() in two halves, so that the atan2 of many rotations can be evaluated together
/// (fast_atan2_batch): decompose(R) is cardan_angles(R, numeric, {atan2(y[k], x[k])}) with
/// numeric = cardan_atan2_arguments(R, y, x). The arguments are in the order b, a, c (middle
/// angle first); `numeric` is |cos b| (ZXY) or |sin b| (YXY), which decides gimbal lock.
/// Inline: a frame calls each 14 times.
inline double cardan_atan2_arguments(CardanSequence seq, const Eigen::Matrix3d& R, std::span<double, 3> y,
                                     std::span<double, 3> x) {
  if (seq == CardanSequence::ZXY) {
    // R = [.. −sa cb ..; .. ca cb ..; −cb sc, sb, cb cc]
    const double numeric = std::sqrt(R(0, 1) * R(0, 1) + R(1, 1) * R(1, 1));
    y[0] = R(2, 1), x[0] = numeric;   // b
    y[1] = -R(0, 1), x[1] = R(1, 1);  // a
    y[2] = -R(2, 0), x[2] = R(2, 2);  // c
    return numeric;
  }
  // R = [.., sa sb, ..; sb sc, cb, −sb cc; .., ca sb, ..]
  const double numeric = std::sqrt(R(0, 1) * R(0, 1) + R(2, 1) * R(2, 1));
  y[0] = numeric, x[0] = R(1, 1);   // b
  y[1] = R(0, 1), x[1] = R(2, 1);   // a
  y[2] = R(1, 0), x[2] = -R(1, 2);  // c
  return numeric;
}

/// cardan_angles() when the middle angle is within the margin of a singularity (or exactly at it).
CardanAngles cardan_angles_near_lock(CardanSequence seq, const Eigen::Matrix3d& R, double numeric,
                                     std::span<const double, 3> atan2_values, LockConvention convention);

inline CardanAngles cardan_angles(CardanSequence seq, const Eigen::Matrix3d& R, double numeric,
                                  std::span<const double, 3> atan2_values, double lock_margin_rad = 0.0,
                                  LockConvention convention = LockConvention::ThirdZero) {
  const double b = atan2_values[0];
  // Distance of the middle angle from the nearest singularity: ZXY ±π/2, YXY 0 and π.
  const double singular_distance =
      seq == CardanSequence::ZXY ? std::numbers::pi / 2 - std::abs(b) : std::min(b, std::numbers::pi - b);
  if (numeric >= kCardanSingularEps && singular_distance >= lock_margin_rad)
    return {atan2_values[1], b, atan2_values[2], false};
  return cardan_angles_near_lock(seq, R, numeric, atan2_values, convention);
}

}  // namespace twistmocap
