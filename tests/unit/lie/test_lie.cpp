// Lie-group properties of SO(3) and SE(3), one typed suite over both groups, plus checks
// against independent computations: Eigen's matrix exponential of the hat matrix
// (unsupported/Eigen/MatrixFunctions) and Eigen::AngleAxisd.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "twistmocap/core/lie/se3.hpp"
#include "twistmocap/core/lie/so3.hpp"

using namespace twistmocap;

namespace {

const double kPi = std::acos(-1.0);
const double kSqrtEps = std::sqrt(std::numeric_limits<double>::epsilon());

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// ---- traits: what the typed suite needs to know about each group ------------------------

struct SO3Traits {
  using Group = SO3;
  using Tangent = Eigen::Vector3d;
  using Algebra = Eigen::Matrix3d;  // hat(x) and the matrix representation of the group
  using Adjoint = Eigen::Matrix3d;
  static constexpr const char* kName = "SO3";
  static Group exp(const Tangent& x) { return SO3::exp(x); }
  static Tangent log(const Group& g) { return g.log(); }
  static Algebra hat(const Tangent& x) { return SO3::hat(x); }
  static Tangent vee(const Algebra& X) { return SO3::vee(X); }
  static Algebra matrix(const Group& g) { return g.matrix(); }
  static Adjoint adjoint(const Group& g) { return g.adjoint(); }
  static Eigen::Vector3d omega(const Tangent& x) { return x; }
  /// A tangent vector whose rotation part has angle `angle` about a random axis.
  static Tangent make(std::mt19937& rng, double angle, double /*translation*/) {
    return angle * random_unit(rng);
  }
};

struct SE3Traits {
  using Group = SE3;
  using Tangent = Twist;
  using Algebra = Eigen::Matrix4d;
  using Adjoint = Matrix6d;
  static constexpr const char* kName = "SE3";
  static Group exp(const Tangent& x) { return SE3::exp(x); }
  static Tangent log(const Group& g) { return g.log(); }
  static Algebra hat(const Tangent& x) { return SE3::hat(x); }
  static Tangent vee(const Algebra& X) { return SE3::vee(X); }
  static Algebra matrix(const Group& g) { return g.matrix(); }
  static Adjoint adjoint(const Group& g) { return g.adjoint(); }
  static Eigen::Vector3d omega(const Tangent& x) { return x.tail<3>(); }
  static Tangent make(std::mt19937& rng, double angle, double translation) {
    Tangent x;
    x << translation * random_unit(rng), angle * random_unit(rng);
    return x;
  }
};

/// The four regimes every property is checked in.
struct Regime {
  std::string name;
  double angle_min, angle_max;  // |ω| range
  double translation;           // |v|
};

const std::vector<Regime>& regimes() {
  static const std::vector<Regime> r = {
      {"identity", 0.0, 0.0, 0.0},
      {"near_identity", 1e-8, 1e-8, 1e-8},
      {"random", 1e-3, kPi - 1e-3, 1.5},
      {"near_pi", kPi - 1e-6, kPi - 1e-6, 1.5},
  };
  return r;
}

template <typename T>
std::vector<typename T::Tangent> samples(const Regime& reg, unsigned seed, int n = 40) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(reg.angle_min, reg.angle_max);
  std::vector<typename T::Tangent> out;
  for (int i = 0; i < n; ++i) out.push_back(T::make(rng, u(rng), reg.translation));
  return out;
}

template <typename T>
class LieGroup : public ::testing::Test {};
using Groups = ::testing::Types<SO3Traits, SE3Traits>;
struct GroupNames {
  template <typename T>
  static std::string GetName(int) { return T::kName; }
};
TYPED_TEST_SUITE(LieGroup, Groups, GroupNames);

}  // namespace

TYPED_TEST(LieGroup, ExpOfLogIsIdentityMap) {
  using T = TypeParam;
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 1)) {
      const auto g = T::exp(x);
      EXPECT_TRUE(T::matrix(T::exp(T::log(g))).isApprox(T::matrix(g), 1e-12)) << reg.name;
      EXPECT_LT((T::matrix(T::exp(T::log(g))) - T::matrix(g)).norm(), 1e-12) << reg.name;
    }
  }
}

TYPED_TEST(LieGroup, LogOfExpIsIdentityBelowPi) {
  using T = TypeParam;
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 2)) {
      const typename T::Tangent back = T::log(T::exp(x));
      // Relative accuracy where the tangent is tiny, absolute elsewhere.
      EXPECT_LE((back - x).norm(), 1e-9 * std::max(x.norm(), 1e-7)) << reg.name << " x=" << x.transpose();
    }
  }
}

TYPED_TEST(LieGroup, VeeOfHatIsIdentity) {
  using T = TypeParam;
  for (const auto& reg : regimes())
    for (const auto& x : samples<T>(reg, 3)) EXPECT_EQ(T::vee(T::hat(x)), x) << reg.name;
}

TYPED_TEST(LieGroup, AdjointIdentity) {
  // g · exp(ξ) · g⁻¹ == exp(Ad_g ξ)
  using T = TypeParam;
  std::mt19937 rng(4);
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 5)) {
      const auto g = T::exp(T::make(rng, 2.0, 0.8));
      // Keep |Ad_g ξ| below π so both sides stay in the principal branch (Ad preserves |ω|).
      const auto lhs = g * T::exp(x) * g.inverse();
      const auto rhs = T::exp(T::adjoint(g) * x);
      EXPECT_LT((T::matrix(lhs) - T::matrix(rhs)).norm(), 1e-12) << reg.name;
    }
  }
}

TYPED_TEST(LieGroup, ExpMatchesMatrixExponentialOfHat) {
  // Independent computation: Eigen's Padé/scaling-and-squaring matrix exponential.
  using T = TypeParam;
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 6)) {
      const typename T::Algebra expected = T::hat(x).exp();
      EXPECT_LT((T::matrix(T::exp(x)) - expected).norm(), 1e-12) << reg.name;
    }
  }
}

TYPED_TEST(LieGroup, DerivativeOfExpAlongOneParameterSubgroup) {
  // d/dt exp(t x) = hat(x) · exp(t x), checked at t = 1 by central differences.
  using T = TypeParam;
  const double h = 1e-5;
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 7)) {
      const typename T::Algebra numeric =
          (T::matrix(T::exp((1.0 + h) * x)) - T::matrix(T::exp((1.0 - h) * x))) / (2.0 * h);
      const typename T::Algebra analytic = T::hat(x) * T::matrix(T::exp(x));
      EXPECT_LT((numeric - analytic).norm(), kSqrtEps * std::max(1.0, x.squaredNorm())) << reg.name;
    }
  }
}

TYPED_TEST(LieGroup, HatIsDerivativeOfExpAtIdentity) {
  using T = TypeParam;
  const double h = 1e-6;
  for (const auto& x : samples<T>(regimes()[2], 8)) {
    const typename T::Algebra numeric = (T::matrix(T::exp(h * x)) - T::matrix(T::exp(-h * x))) / (2.0 * h);
    EXPECT_LT((numeric - T::hat(x)).norm(), kSqrtEps * std::max(1.0, x.norm()));
  }
}

TYPED_TEST(LieGroup, InverseAndComposition) {
  using T = TypeParam;
  for (const auto& reg : regimes()) {
    for (const auto& x : samples<T>(reg, 9)) {
      const auto g = T::exp(x);
      const auto I = T::matrix(g * g.inverse());
      EXPECT_LT((I - T::Algebra::Identity()).norm(), 1e-12);
      EXPECT_LT((T::matrix(g.inverse()) - T::matrix(T::exp(-x))).norm(), 1e-12) << reg.name;
    }
  }
}

// ---- SO(3) specifics -----------------------------------------------------------------------

TEST(SO3, MatchesAngleAxis) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d axis = random_unit(rng);
    const double theta = u(rng);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
    EXPECT_LT((SO3::exp(theta * axis).matrix() - expected).norm(), 1e-14);
    const Eigen::AngleAxisd back(SO3(expected).matrix());
    EXPECT_LT((SO3(expected).log() - back.angle() * back.axis()).norm(), 1e-10);
    // The same exp as a unit quaternion, in the w ≥ 0 hemisphere (θ ≤ π) that rotation_vector inverts.
    const Eigen::Quaterniond q = quaternion_exp(theta * axis);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-14) << theta;
    EXPECT_GE(q.w(), -1e-15);
    EXPECT_LT((rotation_vector(q) - theta * axis).norm(), 1e-13) << theta;
  }
}

TEST(SO3, HatIsCrossProduct) {
  const Eigen::Vector3d w(0.3, -1.2, 2.0), p(-0.7, 0.1, 0.4);
  EXPECT_LT((SO3::hat(w) * p - w.cross(p)).norm(), 1e-15);
  EXPECT_LT((SO3::hat(w) + SO3::hat(w).transpose()).norm(), 0.0 + 1e-300);
}

TEST(SO3, LogAtExactlyPiAndBeyond) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0.6, 0.8),
                                     Eigen::Vector3d(-0.48, 0.6, 0.64)}) {
    const SO3 R(Eigen::AngleAxisd(kPi, axis).toRotationMatrix());
    const Eigen::Vector3d phi = R.log();
    EXPECT_NEAR(phi.norm(), kPi, 1e-12);
    EXPECT_LT((SO3::exp(phi).matrix() - R.matrix()).norm(), 1e-12);
    // Slightly beyond π the log wraps to the opposite axis with angle < π.
    const SO3 R2(Eigen::AngleAxisd(kPi + 1e-6, axis).toRotationMatrix());
    const Eigen::Vector3d phi2 = R2.log();
    EXPECT_NEAR(phi2.norm(), kPi - 1e-6, 1e-10);
    EXPECT_LT((phi2.normalized() + axis).norm(), 1e-9);
  }
}

TEST(SO3, LeftJacobianMatchesNumericalDerivative) {
  // exp(φ + δ) = exp(J(φ) δ) exp(φ) + O(δ²): column k of J is d/dh log(exp(φ + h e_k) exp(φ)⁻¹).
  // Checked away from π only, where log is smooth along the perturbation.
  std::mt19937 rng(11);
  const double h = 1e-6;
  std::vector<Eigen::Vector3d> phis = {Eigen::Vector3d::Zero(), 1e-8 * random_unit(rng)};
  std::uniform_real_distribution<double> u(1e-3, kPi - 0.1);
  for (int i = 0; i < 30; ++i) phis.push_back(u(rng) * random_unit(rng));
  for (const auto& phi : phis) {
    const SO3 R_inv = SO3::exp(phi).inverse();
    Eigen::Matrix3d numeric;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
      numeric.col(k) = ((SO3::exp(phi + h * e) * R_inv).log() - (SO3::exp(phi - h * e) * R_inv).log()) / (2 * h);
    }
    EXPECT_LT((numeric - SO3::left_jacobian(phi)).norm(), kSqrtEps) << phi.transpose();
  }
}

TEST(SO3, SmallAngleSeriesIsContinuousAtThreshold) {
  // Either side of kSmallAngle the series and the closed form must agree to rounding.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  for (const double t : {kSmallAngle * (1 - 1e-9), kSmallAngle * (1 + 1e-9)}) {
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(t, axis).toRotationMatrix();
    EXPECT_LT((SO3::exp(t * axis).matrix() - expected).norm(), 1e-16 + 1e-15);
    const Eigen::Matrix3d J = SO3::left_jacobian(t * axis);
    const Eigen::Matrix3d K = SO3::hat(t * axis);
    const Eigen::Matrix3d J_closed = Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / (t * t) * K +
                                     (t - std::sin(t)) / (t * t * t) * K * K;
    // The closed form itself loses ~eps/t² in its coefficients here; 1e-7 is its own noise level.
    EXPECT_LT((J - J_closed).norm(), 1e-7);
  }
}

// ---- quaternion ↔ (θ, ω) ---------------------------------------------------------------------

namespace {
Eigen::Quaterniond q_from(double theta, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d v = std::sin(theta / 2) * axis;
  return Eigen::Quaterniond(std::cos(theta / 2), v.x(), v.y(), v.z());
}
bool same_rotation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double tol) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm()) < tol;
}
}  // namespace

TEST(QuaternionAxisAngle, RandomMatchesEigenAngleAxis) {
  std::mt19937 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const AxisAngle aa = axis_angle(q);
    const Eigen::AngleAxisd ref(q);  // Eigen picks θ ∈ [0, π]
    EXPECT_NEAR(aa.theta, ref.angle(), 1e-12);
    EXPECT_LT((aa.axis - ref.axis()).norm(), 1e-10);
    EXPECT_NEAR(aa.axis.norm(), 1.0, 1e-15);
    EXPECT_LT((rotation_vector(q) - ref.angle() * ref.axis()).norm(), 1e-12);
    EXPECT_TRUE(same_rotation(quaternion(aa), q, 1e-14));
    EXPECT_LT((SO3::exp(rotation_vector(q)).matrix() - q.toRotationMatrix()).norm(), 1e-14);
    EXPECT_LT((SO3::from_quaternion(q).log() - rotation_vector(q)).norm(), 1e-12);
  }
}

TEST(QuaternionAxisAngle, QAndMinusQGiveTheSameResult) {
  std::mt19937 rng(13);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d axis = random_unit(rng);
    for (const double theta : {0.3, 2.0, kPi - 1e-6, kPi}) {
      const Eigen::Quaterniond q = q_from(theta, axis);
      const Eigen::Quaterniond mq(-q.w(), -q.x(), -q.y(), -q.z());
      const AxisAngle a = axis_angle(q), b = axis_angle(mq);
      EXPECT_NEAR(a.theta, b.theta, 1e-15);
      EXPECT_LT((a.axis - b.axis).norm(), 1e-15);
      EXPECT_LT((rotation_vector(q) - rotation_vector(mq)).norm(), 1e-15);
      EXPECT_NEAR(a.theta, theta, 1e-12);
    }
  }
}

TEST(QuaternionAxisAngle, ThetaToZero) {
  const Eigen::Vector3d axis = Eigen::Vector3d(2, -1, 0.5).normalized();
  for (const double theta : {1e-4, 1e-6, 1e-8, 1e-12, 1e-200}) {
    const Eigen::Quaterniond q = q_from(theta, axis);
    const AxisAngle aa = axis_angle(q);
    EXPECT_NEAR(aa.theta, theta, 1e-15 * theta) << theta;
    EXPECT_LT((aa.axis - axis).norm(), 1e-14) << theta;
    EXPECT_LT((rotation_vector(q) - theta * axis).norm(), 1e-15 * theta) << theta;
    EXPECT_TRUE(same_rotation(quaternion(aa), q, 1e-15));
  }
  const AxisAngle zero = axis_angle(Eigen::Quaterniond::Identity());
  EXPECT_EQ(zero.theta, 0.0);
  EXPECT_NEAR(zero.axis.norm(), 1.0, 1e-15);  // arbitrary but unit
  EXPECT_EQ(rotation_vector(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
  EXPECT_TRUE(same_rotation(quaternion(zero), Eigen::Quaterniond::Identity(), 1e-15));
}

TEST(QuaternionAxisAngle, ThetaToPi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(-0.3, 0.4, 1.2).normalized();
  for (const double theta : {kPi - 1e-3, kPi - 1e-6, kPi - 1e-10, kPi}) {
    const Eigen::Quaterniond q = q_from(theta, axis);
    const AxisAngle aa = axis_angle(q);
    EXPECT_NEAR(aa.theta, theta, 1e-14) << theta;
    EXPECT_LT((aa.axis - axis).norm(), 1e-14);
    EXPECT_LT((rotation_vector(q) - theta * axis).norm(), 1e-14);
  }
  // Past π (w < 0): the same rotation is reported as 2π − θ about −ω.
  const Eigen::Quaterniond past = q_from(kPi + 1e-6, axis);
  ASSERT_LT(past.w(), 0.0);
  const AxisAngle aa = axis_angle(past);
  EXPECT_NEAR(aa.theta, kPi - 1e-6, 1e-14);
  EXPECT_LT((aa.axis + axis).norm(), 1e-14);
  EXPECT_TRUE(same_rotation(quaternion(aa), past, 1e-15));
}

TEST(QuaternionAxisAngle, NonUnitInputIsNormalized) {
  const Eigen::Quaterniond q = q_from(1.1, Eigen::Vector3d(0, 1, 0));
  Eigen::Quaterniond scaled = q;
  scaled.coeffs() *= 3.7;
  EXPECT_NEAR(axis_angle(scaled).theta, 1.1, 1e-14);
  EXPECT_LT((rotation_vector(scaled) - rotation_vector(q)).norm(), 1e-14);
  EXPECT_LT((SO3::from_quaternion(scaled).matrix() - q.toRotationMatrix()).norm(), 1e-14);
}

TEST(QuaternionExp, SmallAngleSeriesIsContinuousAndExact) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.7, 0.4).normalized();
  // Across the series threshold: both branches agree with AngleAxis (computed independently).
  for (const double theta : {kSmallAngle * (1 - 1e-9), kSmallAngle * (1 + 1e-9), 1e-6, 1e-9, 1e-200}) {
    const Eigen::Quaterniond q = quaternion_exp(theta * axis);
    EXPECT_NEAR(q.w(), std::cos(theta / 2), 2e-16) << theta;
    EXPECT_LE((q.vec() - std::sin(theta / 2) * axis).norm(), 1e-15 * theta) << theta;
  }
  EXPECT_EQ(quaternion_exp(Eigen::Vector3d::Zero()).coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

// ---- SE(3) specifics ---------------------------------------------------------------------------

TEST(SE3, TwistOrderingIsVThenOmega) {
  // Pin [v; ω]: a pure-translation twist moves and never rotates; a pure-rotation twist
  // (axis through the origin) rotates and never moves the origin.
  Twist translation;
  translation << 0.1, -0.2, 0.3, 0.0, 0.0, 0.0;
  const SE3 g = SE3::exp(translation);
  EXPECT_EQ(g.rotation(), Eigen::Matrix3d::Identity());
  EXPECT_LT((g.translation() - Eigen::Vector3d(0.1, -0.2, 0.3)).norm(), 1e-16);
  EXPECT_EQ(exp_unit_twist(translation, 2.0).rotation(), Eigen::Matrix3d::Identity());

  Twist rotation;
  rotation << 0.0, 0.0, 0.0, 0.0, 0.0, kPi / 2;
  const SE3 r = SE3::exp(rotation);
  EXPECT_LT(r.translation().norm(), 1e-16);
  EXPECT_LT((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((SE3::hat(rotation).topLeftCorner<3, 3>() - SO3::hat(Eigen::Vector3d(0, 0, kPi / 2))).norm(), 0.0 + 1e-300);
}

TEST(SE3, JointTwistRotatesAboutItsLine) {
  // ξ = [−ω × r; ω]: exp(θ ξ̂) fixes every point of the line through r along ω and turns others about it.
  std::mt19937 rng(14);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d w = random_unit(rng), r = 0.5 * random_unit(rng), p = random_unit(rng);
    const double theta = 2.5 * (i + 1) / 50.0;
    const Twist xi = joint_twist(w, r);
    const SE3 g = SE3::exp(theta * xi);
    EXPECT_LT((g * r - r).norm(), 1e-14);
    EXPECT_LT((g * (r + 0.7 * w) - (r + 0.7 * w)).norm(), 1e-14);
    const Eigen::Vector3d expected = r + Eigen::AngleAxisd(theta, w).toRotationMatrix() * (p - r);
    EXPECT_LT((g * p - expected).norm(), 1e-14);
  }
}

TEST(SE3, ExpUnitTwistMatchesExpOfScaledTwist) {
  // Paper eq. 3 (both branches) against SE3::exp(θ ξ) and Eigen's expm.
  std::mt19937 rng(15);
  for (int i = 0; i < 100; ++i) {
    const double theta = -3.0 + 6.0 * i / 99.0;
    Twist joint = joint_twist(random_unit(rng), random_unit(rng));
    Twist screw;  // ω unit, with pitch (ωᵀv ≠ 0)
    screw << random_unit(rng) * 0.8, random_unit(rng);
    Twist slide;  // ω = 0 branch
    slide << random_unit(rng) * 1.3, Eigen::Vector3d::Zero();
    for (const Twist& xi : {joint, screw, slide}) {
      const SE3 a = exp_unit_twist(xi, theta);
      EXPECT_LT((a.matrix() - SE3::exp(theta * xi).matrix()).norm(), 1e-13);
      EXPECT_LT((a.matrix() - (theta * SE3::hat(xi)).exp()).norm(), 1e-12);
    }
    // Trig-free variant for joint twists.
    const SE3 b = exp_joint_twist(joint, std::sin(theta), std::cos(theta));
    EXPECT_LT((b.matrix() - exp_unit_twist(joint, theta).matrix()).norm(), 1e-14);
  }
}

TEST(SE3, PaperPrintedEq3DiffersForScrewsWithPitch) {
  // The paper prints t = (I − R)(ω̂ v + ω ωᵀ v θ); since Rω = ω the ωωᵀvθ term is annihilated
  // there, and the result is wrong by exactly the screw's advance ω ωᵀ v θ along its axis.
  // For a joint twist (ωᵀv = 0) both forms agree; se3.hpp puts the term outside (MLS eq. 2.36).
  auto paper_translation = [](const Twist& xi, double theta) {
    const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
    const Eigen::Matrix3d R = SO3::exp(theta * w).matrix();
    return Eigen::Vector3d((Eigen::Matrix3d::Identity() - R) * (w.cross(v) + w * w.dot(v) * theta));
  };
  std::mt19937 rng(16);
  for (int i = 0; i < 50; ++i) {
    const double theta = 0.2 + 2.5 * i / 49.0;
    const Eigen::Vector3d w = random_unit(rng), r = random_unit(rng);
    const Twist joint = joint_twist(w, r);
    EXPECT_LT((paper_translation(joint, theta) - exp_unit_twist(joint, theta).translation()).norm(), 1e-14);
    const double pitch = 0.25;  // m/rad
    Twist screw = joint;
    screw.head<3>() += pitch * w;
    const Eigen::Vector3d diff = exp_unit_twist(screw, theta).translation() - paper_translation(screw, theta);
    EXPECT_LT((diff - pitch * theta * w).norm(), 1e-13);
    EXPECT_GT(diff.norm(), 0.04);
    EXPECT_LT((exp_unit_twist(screw, theta).matrix() - (theta * SE3::hat(screw)).exp()).norm(), 1e-12);
  }
}

TEST(SE3, LogAtPi) {
  Twist xi;
  xi << 0.4, -0.1, 0.9, 0.0, kPi, 0.0;
  const SE3 g = SE3::exp(xi);
  EXPECT_LT((SE3::exp(g.log()).matrix() - g.matrix()).norm(), 1e-12);
  EXPECT_NEAR(g.log().tail<3>().norm(), kPi, 1e-12);
}

TEST(SE3, AdjointMatchesConjugationOfHat) {
  // Ad_g ξ = vee(g hat(ξ) g⁻¹), the defining identity, on random elements.
  std::mt19937 rng(17);
  for (int i = 0; i < 50; ++i) {
    Twist a, x;
    a << random_unit(rng), 2.0 * random_unit(rng);
    x << random_unit(rng), random_unit(rng);
    const SE3 g = SE3::exp(a);
    const Twist expected = SE3::vee(g.matrix() * SE3::hat(x) * g.inverse().matrix());
    EXPECT_LT((g.adjoint() * x - expected).norm(), 1e-14);
  }
}

TEST(SE3, ExpJointTwistFromQuaternionMatchesLogMapThenEq3) {
  // exp_joint_twist(q, r) against the textbook route: (θ, ω) = log map of q, ξ = [−ω × r; ω],
  // exp_unit_twist(ξ, θ); including θ → 0, θ = π, −q and a non-unit q.
  std::mt19937 rng(18);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Quaterniond> qs;
  for (int i = 0; i < 100; ++i) qs.push_back(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
  for (const double theta : {1e-10, 1e-5, kPi - 1e-6, kPi}) qs.push_back(q_from(theta, random_unit(rng)));
  qs.push_back(Eigen::Quaterniond::Identity());
  for (const auto& q : qs) {
    const Eigen::Vector3d r = random_unit(rng);
    const AxisAngle aa = axis_angle(q);
    const SE3 expected = exp_unit_twist(joint_twist(aa.axis, r), aa.theta);
    EXPECT_LT((exp_joint_twist(q, r).matrix() - expected.matrix()).norm(), 1e-14);
    Eigen::Quaterniond other = q;
    other.coeffs() *= -1.7;
    EXPECT_LT((exp_joint_twist(other, r).matrix() - expected.matrix()).norm(), 1e-14);
    EXPECT_LT((exp_joint_twist(q, r) * r - r).norm(), 1e-15);  // the centre stays put
  }
}
