// BROAD's error metrics against an independent construction: q_est = q_head(ψ) ⊗ q_incl(θ) ⊗ q_ref.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "twistmocap/core/filters/orientation_error.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {
namespace {


Eigen::Quaterniond about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

TEST(OrientationError, SplitsKnownHeadingAndInclination) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond ref = Eigen::Quaterniond::UnitRandom();
    const double psi = 170 * kRadPerDeg * u(rng);
    const double theta = 170 * kRadPerDeg * u(rng);
    const Eigen::Vector3d horizontal(u(rng), u(rng), 0.0);
    const Eigen::Quaterniond err = about(Eigen::Vector3d::UnitZ(), psi) * about(horizontal, theta);
    const Eigen::Quaterniond est = err * ref;
    const OrientationError e = orientation_error(est, ref);
    EXPECT_NEAR(e.heading_rad, std::abs(psi), 1e-9);
    EXPECT_NEAR(e.inclination_rad, std::abs(theta), 1e-9);
    EXPECT_NEAR(e.total_rad, Eigen::AngleAxisd(err).angle(), 1e-9);
    // Sign of either quaternion does not matter.
    const Eigen::Quaterniond neg(-est.w(), -est.x(), -est.y(), -est.z());
    EXPECT_NEAR(orientation_error(neg, ref).heading_rad, std::abs(psi), 1e-9);
  }
}

TEST(OrientationError, ErrorIsInTheEarthFrame) {
  // A rotation about the sensor's own axis is heading only if that axis is vertical.
  const Eigen::Quaterniond ref = about({1, 0, 0}, 90 * kRadPerDeg);  // sensor z now horizontal
  const Eigen::Quaterniond est = ref * about(Eigen::Vector3d::UnitZ(), 10 * kRadPerDeg);
  const OrientationError e = orientation_error(est, ref);
  EXPECT_NEAR(e.heading_rad, 0.0, 1e-12);
  EXPECT_NEAR(e.inclination_rad, 10 * kRadPerDeg, 1e-12);
}

TEST(OrientationRmse, RmsOverMaskSkipsNaN) {
  std::vector<Eigen::Quaterniond> est, ref;
  std::vector<bool> use;
  const double nan = std::nan("");
  // Errors 3°, 4° heading on used samples; a NaN reference and a masked-out huge error are skipped.
  for (int i = 0; i < 10; ++i) {
    const Eigen::Quaterniond r = Eigen::Quaterniond::UnitRandom();
    ref.push_back(r);
    est.push_back(about(Eigen::Vector3d::UnitZ(), (i % 2 ? 3 : 4) * kRadPerDeg) * r);
    use.push_back(true);
  }
  ref.push_back(Eigen::Quaterniond(nan, nan, nan, nan));
  est.push_back(Eigen::Quaterniond::Identity());
  use.push_back(true);
  ref.push_back(Eigen::Quaterniond::Identity());
  est.push_back(about({1, 0, 0}, 1.0));
  use.push_back(false);
  const OrientationRmse r = orientation_rmse(est, ref, use);
  EXPECT_EQ(r.samples, 10u);
  EXPECT_NEAR(r.heading_deg, std::sqrt((9.0 + 16.0) / 2.0), 1e-9);
  EXPECT_NEAR(r.total_deg, r.heading_deg, 1e-9);
  EXPECT_NEAR(r.inclination_deg, 0.0, 1e-9);
  EXPECT_THROW(orientation_rmse(est, ref, std::vector<bool>(3, true)), std::invalid_argument);
}

}  // namespace
}  // namespace twistmocap
