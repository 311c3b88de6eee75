#include "twistmocap/core/angles/cardan.hpp"

#include "twistmocap/core/angles/fast_atan2.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace twistmocap {
namespace {

/// Wraps an angle to (−π, π].
double wrap(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (a > std::numbers::pi) a -= kTwoPi;  // inputs here are sums of two angles in (−π, π]
  if (a <= -std::numbers::pi) a += kTwoPi;
  return a;
}

Eigen::Matrix3d rot(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

constexpr int kX = 0, kY = 1, kZ = 2;

}  // namespace

Eigen::Matrix3d compose(CardanSequence seq, const CardanAngles& g) {
  const int first = seq == CardanSequence::ZXY ? kZ : kY;
  return rot(first, g.first) * rot(kX, g.second) * rot(kY, g.third);
}

CardanAngles cardan_angles_near_lock(CardanSequence seq, const Eigen::Matrix3d& R, double numeric,
                                     std::span<const double, 3> atan2_values, LockConvention convention) {
  CardanAngles out;
  out.second = atan2_values[0];
  // a and c are defined only away from the exact singularity (then only their sum is).
  if (numeric >= kCardanSingularEps) {
    out.first = atan2_values[1];
    out.third = atan2_values[2];
  }
  // Exact-lock "total" angle, and the sign with which the third angle enters it:
  // ZXY: R = Rz(a)Rx(±90°)Ry(c) = Rz(a ± c)Rx(±90°); YXY: R = Ry(a)Rx(0 | 180°)Ry(c) = Ry(a ± c)Rx(b).
  const bool near_zero = seq == CardanSequence::YXY && out.second < std::numbers::pi / 2;  // YXY: b near 0, not π
  double third_sign = 1.0;
  if (seq == CardanSequence::ZXY) {
    third_sign = out.second >= 0.0 ? 1.0 : -1.0;
  } else {
    third_sign = near_zero ? 1.0 : -1.0;
  }

  // The first and third angles rotate about (nearly) the same axis: only a ± c is defined.
  out.gimbal_lock = true;
  double total = 0.0;
  if (numeric >= kCardanSingularEps) {
    total = wrap(out.first + third_sign * out.third);
  } else if (seq == CardanSequence::ZXY) {
    total = fast_atan2(R(1, 0), R(0, 0));  // Rz(total) Rx(±90°): first column [cos, sin, 0]
  } else {
    total = near_zero ? fast_atan2(R(0, 2), R(0, 0))    // Ry(total)
                      : fast_atan2(-R(2, 0), R(0, 0));  // Ry(total) Rx(180°)
  }
  if (convention == LockConvention::ThirdZero) {
    out.first = total;
    out.third = 0.0;
  } else {
    out.first = 0.0;
    out.third = third_sign * total;
  }
  return out;
}

CardanAngles decompose(CardanSequence seq, const Eigen::Matrix3d& R, double lock_margin_rad,
                       LockConvention convention) {
  std::array<double, 3> y, x, a;
  const double numeric = cardan_atan2_arguments(seq, R, y, x);
  for (std::size_t k = 0; k < 3; ++k) a[k] = fast_atan2(y[k], x[k]);
  return cardan_angles(seq, R, numeric, a, lock_margin_rad, convention);
}

}  // namespace twistmocap
