#pragma once
// SO(3): rotations, their Lie algebra so(3) and the exponential / logarithm maps.
// Stored as a rotation matrix: forward kinematics multiplies matrices (paper §III-B).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace twistmocap {

/// Below this angle (rad) the closed forms of exp/log switch to their Taylor series;
/// with terms up to θ⁴ the truncation error is < 1e-20 there.
inline constexpr double kSmallAngle = 1e-4;

class SO3 {
 public:
  SO3() : R_(Eigen::Matrix3d::Identity()) {}
  /// Precondition: R is orthonormal with det +1 (not checked; use from_quaternion for raw input).
  explicit SO3(const Eigen::Matrix3d& R) : R_(R) {}
  /// q need not be exactly unit: it is normalized. Precondition: |q| > 0 and finite.
  static SO3 from_quaternion(const Eigen::Quaterniond& q) { return SO3(q.normalized().toRotationMatrix()); }

  /// hat(ω) = [ω]×, the skew matrix with hat(ω)·x = ω × x.
  static Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
    Eigen::Matrix3d W;
    W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
    return W;
  }
  /// vee(hat(ω)) = ω. Uses the antisymmetric part, so a slightly non-skew input is tolerated.
  static Eigen::Vector3d vee(const Eigen::Matrix3d& W) {
    return 0.5 * Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
  }
  /// exp(φ) = I + sinθ/θ [φ]× + (1−cosθ)/θ² [φ]×², θ = |φ| (Rodrigues).
  static SO3 exp(const Eigen::Vector3d& phi);
  /// Left Jacobian J(φ) = I + (1−cosθ)/θ² [φ]× + (θ−sinθ)/θ³ [φ]×², θ = |φ|, defined by
  /// exp(φ + δ) = exp(J(φ) δ) exp(φ) + O(|δ|²). It is also the V of SE3::exp. Series below kSmallAngle.
  static Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi);

  /// log(R) = φ with exp(φ) = R and |φ| ∈ [0, π]. Computed through the unit quaternion
  /// (atan2 form), which stays accurate near 0 and near π where the trace form does not.
  Eigen::Vector3d log() const;

  SO3 inverse() const { return SO3(R_.transpose()); }
  /// Ad_R = R: R exp(φ) Rᵀ = exp(R φ).
  const Eigen::Matrix3d& adjoint() const { return R_; }
  const Eigen::Matrix3d& matrix() const { return R_; }
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(R_); }
  SO3 operator*(const SO3& other) const { return SO3(R_ * other.R_); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R_ * p; }

 private:
  Eigen::Matrix3d R_;
};

/// A rotation as angle θ ∈ [0, π] about a unit axis ω.
struct AxisAngle {
  double theta = 0.0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit; arbitrary (x) when θ = 0
};

/// (θ, ω) of a unit quaternion; q and −q give the same result (θ ≤ π).
/// θ → 0: axis from the vector part while it is non-zero, else x. θ → π: exact (atan2).
AxisAngle axis_angle(const Eigen::Quaterniond& q);
/// The unit quaternion (cos θ/2, sin θ/2 ω).
Eigen::Quaterniond quaternion(const AxisAngle& aa);
/// log of a unit quaternion as a rotation vector θω (|θω| ≤ π).
Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q);
/// exp of a rotation vector φ = θω as the unit quaternion (cos θ/2, sin θ/2 ω): the inverse of
/// rotation_vector, and SO3::exp(φ).quaternion() without the matrix. Series below kSmallAngle.
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& phi);

using SO3d = SO3;

}  // namespace twistmocap
