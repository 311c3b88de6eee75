#pragma once
// SE(3): rigid motions, twists in se(3) and the exponential / logarithm maps (paper eq. 1–3).
// Twist coordinates are ordered ξ = [v; ω] as in the paper, Murray–Li–Sastry, Sophus and manif.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "twistmocap/core/lie/so3.hpp"

namespace twistmocap {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
/// Twist coordinates ξ = [v; ω] ∈ R⁶.
using Twist = Vector6d;

class SE3 {
 public:
  SE3() : R_(Eigen::Matrix3d::Identity()), t_(Eigen::Vector3d::Zero()) {}
  SE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : R_(R), t_(t) {}
  SE3(const SO3& R, const Eigen::Vector3d& t) : R_(R.matrix()), t_(t) {}

  /// hat(ξ) = [[ω]×, v; 0, 0] ∈ se(3) (paper eq. 2).
  static Eigen::Matrix4d hat(const Twist& xi);
  /// vee(hat(ξ)) = ξ.
  static Twist vee(const Eigen::Matrix4d& X);
  /// exp(ξ) for any ξ (ω need not be unit): R = exp(ω), t = V v with
  /// V = I + (1−cosθ)/θ² [ω]× + (θ−sinθ)/θ³ [ω]×², θ = |ω|; series below kSmallAngle.
  static SE3 exp(const Twist& xi);
  /// log(g) = ξ with exp(ξ) = g, |ω| ≤ π.
  Twist log() const;

  SE3 inverse() const { return SE3(R_.transpose(), -(R_.transpose() * t_)); }
  /// Ad_g for [v; ω] ordering: g exp(ξ) g⁻¹ = exp(Ad_g ξ), Ad_g = [R, [t]×R; 0, R].
  Matrix6d adjoint() const;
  Eigen::Matrix4d matrix() const;
  const Eigen::Matrix3d& rotation() const { return R_; }
  const Eigen::Vector3d& translation() const { return t_; }
  SE3 operator*(const SE3& o) const { return SE3(R_ * o.R_, R_ * o.t_ + t_); }
  /// Acts on a point: g · p = R p + t.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R_ * p + t_; }

 private:
  Eigen::Matrix3d R_;
  Eigen::Vector3d t_;
};

using SE3d = SE3;

/// The twist of a revolute joint with unit axis ω through the point r: ξ = [−ω × r; ω] (paper eq. 2).
inline Twist joint_twist(const Eigen::Vector3d& omega, const Eigen::Vector3d& r) {
  Twist xi;
  xi << -omega.cross(r), omega;
  return xi;
}

/// exp(θ ξ̂) for a unit-rotation twist (|ω| = 1) or a pure translation (ω = 0), paper eq. 3:
///   ω ≠ 0: R = exp(θ[ω]×), t = (I − R)(ω × v) + ω ωᵀ v θ
///   ω = 0: R = I,           t = v θ
/// The paper prints ω ωᵀ v θ inside the factor (I − R), where it vanishes because Rω = ω;
/// Murray–Li–Sastry (eq. 2.36) has it outside, as here. Both agree for joint twists
/// (ωᵀv = 0) and differ for screws with pitch. Precondition: |ω| is 1 or 0.
SE3 exp_unit_twist(const Twist& xi, double theta);

/// The same exp(θ ξ̂) for a revolute-joint twist (|ω| = 1, ωᵀv = 0, so the pitch term of
/// eq. 3 vanishes), with θ given by its sine and cosine: R = I + sinθ [ω]× + (1−cosθ) [ω]×²
/// (Rodrigues), t = (I − R)(ω × v). For callers that have sinθ and cosθ already, e.g. from a unit
/// quaternion (w, u): sinθ = 2w|u|, cosθ = w² − |u|² (no trigonometry).
SE3 exp_joint_twist(const Twist& xi, double sin_theta, double cos_theta);

/// exp(θ ξ̂) for the joint twist ξ = [−ω × r; ω] at centre r, with (θ, ω) the log map of the joint
/// quaternion q = (cos θ/2, sin θ/2 · ω). This is eq. 3 simplified for a joint twist: ω̂v = r − ωωᵀr
/// and (I − R)ω = 0 make the translation (I − R) r, and Rodrigues' R = I + sinθ ω̂ + (1 − cosθ) ω̂²
/// with sinθ = 2w|u|, 1 − cosθ = 2|u|² is q's rotation matrix. So forward kinematics needs no
/// trigonometry and no division by |u| (exact as θ → 0). q need not be unit: the matrix is built
/// with 2/|q|² in place of 2, which is the rotation of q/|q| without a square root; q and −q agree.
/// Precondition: q finite and non-zero.
/// This form writes R and t into the caller's storage element by element: building an SE3 on
/// the stack and copying it with 16-byte moves stalls store forwarding in a per-frame loop.
inline void exp_joint_twist(const Eigen::Quaterniond& q, const Eigen::Vector3d& r, Eigen::Matrix3d& R,
                            Eigen::Vector3d& t) {
  const double k = 2.0 / q.squaredNorm();
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  const double kx = k * x, ky = k * y, kz = k * z;
  const double wx = w * kx, wy = w * ky, wz = w * kz, xx = x * kx, xy = x * ky, xz = x * kz;
  const double yy = y * ky, yz = y * kz, zz = z * kz;
  const double r00 = 1.0 - (yy + zz), r01 = xy - wz, r02 = xz + wy;
  const double r10 = xy + wz, r11 = 1.0 - (xx + zz), r12 = yz - wx;
  const double r20 = xz - wy, r21 = yz + wx, r22 = 1.0 - (xx + yy);
  R(0, 0) = r00, R(0, 1) = r01, R(0, 2) = r02;
  R(1, 0) = r10, R(1, 1) = r11, R(1, 2) = r12;
  R(2, 0) = r20, R(2, 1) = r21, R(2, 2) = r22;
  // (I − R) r from the scalars, not as R * r: Eigen would reload R's just-stored entries as
  // 16-byte packets, which stalls store forwarding as well.
  const double px = r.x(), py = r.y(), pz = r.z();
  t(0) = px - (r00 * px + r01 * py + r02 * pz);
  t(1) = py - (r10 * px + r11 * py + r12 * pz);
  t(2) = pz - (r20 * px + r21 * py + r22 * pz);
}

/// The same, as an SE3.
inline SE3 exp_joint_twist(const Eigen::Quaterniond& q, const Eigen::Vector3d& r) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  exp_joint_twist(q, r, R, t);
  return SE3(R, t);
}

}  // namespace twistmocap
