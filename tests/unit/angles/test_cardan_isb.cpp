// Cardan/Euler sequences and the fixed ISB ↔ our-axes rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/cardan.hpp"
#include "twistmocap/core/angles/isb.hpp"

using namespace twistmocap;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kRad = kPi / 180.0;

Eigen::Matrix3d aa(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
}  // namespace

TEST(IsbAxes, ColumnsAreTheIsbAxesInOurs) {
  const Eigen::Matrix3d A = ours_R_isb();
  // ISB X anterior = our x (forward); ISB Y superior = our z (up); ISB Z right = our −y.
  EXPECT_TRUE(A.col(0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(A.col(1).isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(A.col(2).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_NEAR(A.determinant(), 1.0, 1e-15);
  EXPECT_TRUE((A.transpose() * A).isIdentity(1e-15));
}

TEST(IsbAxes, RotationAboutOurAxesBecomesRotationAboutIsbAxes) {
  const double t = 0.7;
  // our z (up) = ISB Y; our x = ISB X; our y (left) = ISB −Z.
  EXPECT_TRUE(to_isb_axes(aa(t, Eigen::Vector3d::UnitZ())).isApprox(aa(t, Eigen::Vector3d::UnitY()), 1e-14));
  EXPECT_TRUE(to_isb_axes(aa(t, Eigen::Vector3d::UnitX())).isApprox(aa(t, Eigen::Vector3d::UnitX()), 1e-14));
  EXPECT_TRUE(to_isb_axes(aa(t, Eigen::Vector3d::UnitY())).isApprox(aa(-t, Eigen::Vector3d::UnitZ()), 1e-14));
  const Eigen::Matrix3d R = aa(1.1, Eigen::Vector3d(0.3, -0.5, 0.8));
  EXPECT_TRUE(from_isb_axes(to_isb_axes(R)).isApprox(R, 1e-14));
}

TEST(IsbAxes, SagittalMirrorKeepsFlexionAndFlipsTheOthers) {
  const double t = 0.4;
  EXPECT_TRUE(mirror_sagittal(aa(t, Eigen::Vector3d::UnitY())).isApprox(aa(t, Eigen::Vector3d::UnitY()), 1e-14));
  EXPECT_TRUE(mirror_sagittal(aa(t, Eigen::Vector3d::UnitX())).isApprox(aa(-t, Eigen::Vector3d::UnitX()), 1e-14));
  EXPECT_TRUE(mirror_sagittal(aa(t, Eigen::Vector3d::UnitZ())).isApprox(aa(-t, Eigen::Vector3d::UnitZ()), 1e-14));
  const Eigen::Matrix3d R = aa(2.0, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(mirror_sagittal(R).determinant(), 1.0, 1e-14);
  EXPECT_TRUE(mirror_sagittal(mirror_sagittal(R)).isApprox(R, 1e-14));
}

TEST(Cardan, ComposeIsTheIntrinsicProduct) {
  const CardanAngles g{0.3, -0.4, 1.2, false};
  const Eigen::Matrix3d zxy = aa(0.3, Eigen::Vector3d::UnitZ()) * aa(-0.4, Eigen::Vector3d::UnitX()) *
                              aa(1.2, Eigen::Vector3d::UnitY());
  const Eigen::Matrix3d yxy = aa(0.3, Eigen::Vector3d::UnitY()) * aa(-0.4, Eigen::Vector3d::UnitX()) *
                              aa(1.2, Eigen::Vector3d::UnitY());
  EXPECT_TRUE(compose(CardanSequence::ZXY, g).isApprox(zxy, 1e-14));
  EXPECT_TRUE(compose(CardanSequence::YXY, g).isApprox(yxy, 1e-14));
}

TEST(Cardan, RoundTripAwayFromLock) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> any(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> mid_zxy(-kPi / 2 + 0.05, kPi / 2 - 0.05);
  std::uniform_real_distribution<double> mid_yxy(0.05, kPi - 0.05);
  for (int i = 0; i < 2000; ++i) {
    for (auto seq : {CardanSequence::ZXY, CardanSequence::YXY}) {
      const CardanAngles g{any(rng), seq == CardanSequence::ZXY ? mid_zxy(rng) : mid_yxy(rng), any(rng), false};
      const CardanAngles h = decompose(seq, compose(seq, g), 1.0 * kRad);
      EXPECT_FALSE(h.gimbal_lock);
      EXPECT_NEAR(h.first, g.first, 1e-9);
      EXPECT_NEAR(h.second, g.second, 1e-9);
      EXPECT_NEAR(h.third, g.third, 1e-9);
    }
  }
}

TEST(Cardan, ExactLockIsFlaggedAndReproducesTheRotation) {
  for (double b : {kPi / 2, -kPi / 2}) {
    const Eigen::Matrix3d R = compose(CardanSequence::ZXY, {0.5, b, 0.2, false});
    const CardanAngles h = decompose(CardanSequence::ZXY, R, 0.0, LockConvention::ThirdZero);
    EXPECT_TRUE(h.gimbal_lock);
    EXPECT_EQ(h.third, 0.0);
    EXPECT_NEAR(h.first, b > 0 ? 0.7 : 0.3, 1e-7);
    EXPECT_TRUE(compose(CardanSequence::ZXY, h).isApprox(R, 1e-7));
  }
  for (double b : {0.0, kPi}) {
    const Eigen::Matrix3d R = compose(CardanSequence::YXY, {0.5, b, 0.2, false});
    const CardanAngles h = decompose(CardanSequence::YXY, R, 0.0, LockConvention::FirstZero);
    EXPECT_TRUE(h.gimbal_lock);
    EXPECT_EQ(h.first, 0.0);
    EXPECT_NEAR(h.third, b == 0.0 ? 0.7 : -0.3, 1e-9);
    EXPECT_TRUE(compose(CardanSequence::YXY, h).isApprox(R, 1e-9));
  }
}

TEST(Cardan, WithinMarginKeepsTheWellDefinedSum) {
  const double b = 0.5 * kRad;  // half a degree of elevation: inside a 1° margin
  const Eigen::Matrix3d R = compose(CardanSequence::YXY, {1.0, b, -0.4, false});
  const CardanAngles h = decompose(CardanSequence::YXY, R, 1.0 * kRad, LockConvention::FirstZero);
  EXPECT_TRUE(h.gimbal_lock);
  EXPECT_EQ(h.first, 0.0);
  EXPECT_NEAR(h.second, b, 1e-12);
  EXPECT_NEAR(h.third, 0.6, 1e-9);
  // The convention moves the rotation by at most about the middle angle.
  const Eigen::AngleAxisd err(compose(CardanSequence::YXY, h).transpose() * R);
  EXPECT_LT(err.angle(), 2.0 * b);
}
