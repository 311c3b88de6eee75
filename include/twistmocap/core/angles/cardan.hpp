#pragma once
// Rotation sequences used by the ISB joint coordinate systems (Wu et al. 2002, 2005):
// intrinsic (moving-axis) sequences R = R_1(a) · R_2(b) · R_3(c), about the axes of the
// proximal frame, then the once-rotated, then the twice-rotated frame. Angles in radians.
// The axis letters are the ISB segment axes (X anterior, Y up, Z right), see isb.hpp.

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
double cardan_atan2_arguments(CardanSequence seq, const Eigen::Matrix3d& R, std::span<double, 3> y,
                              std::span<double, 3> x);
CardanAngles cardan_angles(CardanSequence seq, const Eigen::Matrix3d& R, double numeric,
                           std::span<const double, 3> atan2_values, double lock_margin_rad = 0.0,
                           LockConvention convention = LockConvention::ThirdZero);

}  // namespace twistmocap
