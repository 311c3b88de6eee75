// Calibration tests: ground truth is generated from the model itself, inverted by hand:
//   earth_R_sensor = world_R_earth⁻¹ · world_R_segment · sensor_R_segment⁻¹
// with uniformly random mount rotations and a random facing; after calibration, segment
// orientations of random later poses must come back.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/lie/units.hpp"

using namespace twistmocap;

namespace {


double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * kDegPerRad;
}

Eigen::Quaterniond yaw(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  // Uniform on SO(3): a normalized 4-D Gaussian (independent of Eigen's UnitRandom).
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

Eigen::Quaterniond small_rotation(std::mt19937& rng, double sigma_rad) {
  std::normal_distribution<double> n(0.0, sigma_rad);
  const Eigen::Vector3d v(n(rng), n(rng), n(rng));
  if (v.norm() == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(v.norm(), v.normalized()));
}

SensorId sensor_of(SegmentId s) { return static_cast<SensorId>(index(s) + 1); }

/// A subject with random mounts, facing `facing` in the (common) earth frame.
struct Truth {
  double facing = 0.0;
  std::array<Eigen::Quaterniond, kSegmentCount> mount;  // sensor_R_segment
  SensorMap map;

  Truth(std::mt19937& rng, double facing_rad) : facing(facing_rad) {
    for (std::size_t i = 0; i < kSegmentCount; ++i) {
      mount[i] = random_rotation(rng);
      map.assign(sensor_of(static_cast<SegmentId>(i)), static_cast<SegmentId>(i));
    }
  }
  Eigen::Quaterniond world_R_earth() const { return yaw(-facing); }
  Eigen::Quaterniond earth_R_sensor(SegmentId s, const Eigen::Quaterniond& world_R_segment) const {
    return world_R_earth().conjugate() * world_R_segment * mount[index(s)].conjugate();
  }
  /// A still window in pose P, optionally with the whole body turned by `turn` about z and
  /// per-sample noise of sigma per axis.
  StaticWindow window(CalibrationPose pose, std::mt19937& rng, double sigma_rad = 0.0, double turn = 0.0,
                      std::size_t n = 40) const {
    StaticWindow w;
    w.pose = pose;
    for (std::size_t i = 0; i < kSegmentCount; ++i) {
      const auto s = static_cast<SegmentId>(i);
      if (!map.sensor_on(s)) continue;
      auto& v = w.earth_R_sensor[*map.sensor_on(s)];
      for (std::size_t k = 0; k < n; ++k) {
        Eigen::Quaterniond q = earth_R_sensor(s, yaw(turn) * reference_orientation(pose, s));
        if (sigma_rad > 0) q = q * small_rotation(rng, sigma_rad);
        if (k % 2) q.coeffs() = -q.coeffs();  // sign flips must not matter
        v.push_back(q);
      }
    }
    return w;
  }
};

/// Worst error over `trials` random later poses of every calibrated segment [deg].
double worst_recovery_deg(const Truth& t, const Calibration& cal, std::mt19937& rng, int trials = 20) {
  double worst = 0.0;
  for (int k = 0; k < trials; ++k) {
    for (std::size_t i = 0; i < kSegmentCount; ++i) {
      if (!cal.segments[i]) continue;
      const auto s = static_cast<SegmentId>(i);
      const Eigen::Quaterniond truth = random_rotation(rng);
      const Eigen::Quaterniond got = Calibration::segment_orientation(*cal.segments[i], t.earth_R_sensor(s, truth));
      worst = std::max(worst, angle_deg(truth, got));
    }
  }
  return worst;
}

std::size_t calibrated_count(const CalibrationReport& r) {
  std::size_t n = 0;
  for (const auto& s : r.calibration.segments) n += s.has_value();
  return n;
}

bool mentions(const CalibrationReport& r, const std::string& a, const std::string& b = "") {
  for (const auto& p : r.problems)
    if (p.find(a) != std::string::npos && p.find(b) != std::string::npos) return true;
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------

TEST(ReferencePose, NPoseIsIdentityTPoseAbductsArmsMirrored) {
  for (std::size_t i = 0; i < kSegmentCount; ++i)
    EXPECT_LT(angle_deg(reference_orientation(CalibrationPose::NPose, static_cast<SegmentId>(i)),
                        Eigen::Quaterniond::Identity()), 1e-12);
  const Eigen::Vector3d down(0, 0, -1);
  for (SegmentId s : {SegmentId::LeftUpperArm, SegmentId::LeftForearm, SegmentId::LeftHand})
    EXPECT_TRUE((reference_orientation(CalibrationPose::TPose, s) * down).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  for (SegmentId s : {SegmentId::RightUpperArm, SegmentId::RightForearm, SegmentId::RightHand})
    EXPECT_TRUE((reference_orientation(CalibrationPose::TPose, s) * down).isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  // Abduction about the anterior axis keeps the anterior axis (palms forward).
  EXPECT_TRUE((reference_orientation(CalibrationPose::TPose, SegmentId::LeftHand) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  for (SegmentId s : {SegmentId::Pelvis, SegmentId::Torso, SegmentId::Head, SegmentId::LeftThigh, SegmentId::RightFoot})
    EXPECT_LT(angle_deg(reference_orientation(CalibrationPose::TPose, s), Eigen::Quaterniond::Identity()), 1e-12);
}

TEST(Heading, YawAndHeadingAgree) {
  for (double a : {-3.0, -1.0, 0.0, 0.5, 2.9}) {
    EXPECT_LT(angle_deg(yaw_rotation(a), yaw(a)), 1e-12);
    ASSERT_TRUE(heading_of(yaw(a)).has_value());
    EXPECT_NEAR(*heading_of(yaw(a) * Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))), a, 1e-12);
  }
  // x pointing straight up: heading undefined.
  EXPECT_FALSE(heading_of(Eigen::Quaterniond(Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()))));
}

TEST(QuaternionAverage, SymmetricPerturbationsAverageToCentreWhateverTheSigns) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond centre = random_rotation(rng);
    std::vector<Eigen::Quaterniond> s;
    double biggest = 0.0;
    for (int k = 0; k < 10; ++k) {
      const Eigen::Quaterniond d = small_rotation(rng, 2 * kRadPerDeg);
      biggest = std::max(biggest, d.angularDistance(Eigen::Quaterniond::Identity()));
      Eigen::Quaterniond a = centre * d, b = centre * d.conjugate();
      if (k % 3 == 0) a.coeffs() = -a.coeffs();
      s.push_back(a);
      s.push_back(b);
    }
    const QuaternionMean m = average_quaternions(s);
    EXPECT_EQ(m.used, 20u);
    EXPECT_EQ(m.rejected, 0u);
    EXPECT_LT(angle_deg(m.mean, centre), 1e-9);  // exact by symmetry of ±d
    EXPECT_GE(m.mean.w(), 0.0);
    EXPECT_NEAR(m.spread_rad, biggest, 1e-9);
  }
}

TEST(QuaternionAverage, InvalidSamplesAreSkippedAndCounted) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Quaterniond> s = {q, Eigen::Quaterniond(nan, 0, 0, 0), q,
                                       Eigen::Quaterniond(1.5 * q.coeffs()),  // not unit
                                       Eigen::Quaterniond(0, 0, 0, 0),
                                       Eigen::Quaterniond(std::numeric_limits<double>::infinity(), 0, 0, 0),
                                       Eigen::Quaterniond(1.001 * q.coeffs())};  // within tolerance: used
  const QuaternionMean m = average_quaternions(s);
  EXPECT_EQ(m.used, 3u);
  EXPECT_EQ(m.rejected, 4u);
  EXPECT_LT(angle_deg(m.mean, q), 1e-9);
  const QuaternionMean none = average_quaternions({});
  EXPECT_EQ(none.used, 0u);
}

// ---------------------------------------------------------------------------------------

class TwoPose : public ::testing::TestWithParam<std::pair<CalibrationPose, CalibrationPose>> {};

TEST_P(TwoPose, RandomMountsAndFacingRecoveredNoiseFree) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> any_yaw(-std::numbers::pi, std::numbers::pi);
  for (int trial = 0; trial < 25; ++trial) {
    const Truth t(rng, any_yaw(rng));
    const auto [a, b] = GetParam();
    const CalibrationReport r = calibrate(t.map, t.window(a, rng), t.window(b, rng));
    ASSERT_TRUE(r.ok) << (r.problems.empty() ? "" : r.problems.front());
    ASSERT_TRUE(r.facing_resolved);
    EXPECT_NEAR(std::remainder(r.facing_rad - t.facing, 2 * std::numbers::pi), 0.0, 1e-9);
    EXPECT_NEAR(r.facing_signal, 1.0, 1e-9);
    EXPECT_EQ(r.facing_sensors, 6u);
    EXPECT_EQ(calibrated_count(r), kSegmentCount);
    for (std::size_t i = 0; i < kSegmentCount; ++i) {
      EXPECT_EQ(r.segments[i].status, SegmentCalibrationStatus::Calibrated);
      EXPECT_LT(r.segments[i].pose_mismatch_rad, 1e-9);
      EXPECT_LT(angle_deg(r.calibration.segments[i]->sensor_R_segment, t.mount[i]), 1e-7);
    }
    EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
  }
}

INSTANTIATE_TEST_SUITE_P(Orders, TwoPose,
                         ::testing::Values(std::pair{CalibrationPose::NPose, CalibrationPose::TPose},
                                           std::pair{CalibrationPose::TPose, CalibrationPose::NPose}));

TEST(Calibrate, NoisyWindowsGiveSmallError) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> any_yaw(-std::numbers::pi, std::numbers::pi);
  double worst = 0.0, worst_facing = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Truth t(rng, any_yaw(rng));
    const double sigma = 0.3 * kRadPerDeg;  // per axis, per sample: a good 9-D filter at rest
    const CalibrationReport r =
        calibrate(t.map, t.window(CalibrationPose::NPose, rng, sigma), t.window(CalibrationPose::TPose, rng, sigma));
    ASSERT_TRUE(r.ok) << (r.problems.empty() ? "" : r.problems.front());
    worst_facing = std::max(worst_facing, std::abs(std::remainder(r.facing_rad - t.facing, 2 * std::numbers::pi)));
    worst = std::max(worst, worst_recovery_deg(t, r.calibration, rng));
  }
  std::printf("noise 0.3 deg/axis, 40 samples/window, 10 subjects: worst facing error %.4f deg, "
              "worst segment orientation error %.4f deg\n", worst_facing * kDegPerRad, worst);
  EXPECT_LT(worst_facing * kDegPerRad, 0.2);
  EXPECT_LT(worst, 0.3);
  EXPECT_GT(worst, 1e-4);  // the noise did reach the estimate (the test is not vacuous)
}

TEST(Calibrate, TrunkTurnBetweenPosesIsCompensated) {
  std::mt19937 rng(11);
  const Truth t(rng, 1.2);
  const double turn = 15 * kRadPerDeg;
  const StaticWindow a = t.window(CalibrationPose::NPose, rng);
  const StaticWindow b = t.window(CalibrationPose::TPose, rng, 0.0, turn);
  const CalibrationReport r = calibrate(t.map, a, b);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.trunk_turn_rad, turn, 1e-9);
  EXPECT_NEAR(r.facing_rad, t.facing, 1e-9);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);

  CalibratorParams no_comp;
  no_comp.compensate_trunk_turn = false;
  const CalibrationReport bad = calibrate(t.map, a, b, no_comp);
  EXPECT_GT(worst_recovery_deg(t, bad.calibration, rng), 1.0);  // the compensation matters
}

TEST(Calibrate, SinglePoseWithGivenFacing) {
  std::mt19937 rng(3);
  const Truth t(rng, -2.5);
  const StaticWindow w = t.window(CalibrationPose::TPose, rng);
  const CalibrationReport r = calibrate_with_facing(t.map, w, t.facing);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);

  // One static pose cannot tell the facing (DESIGN §5): a wrong facing fits the calibration
  // pose itself perfectly, and only later poses reveal it.
  const CalibrationReport wrong = calibrate_with_facing(t.map, w, t.facing + 20 * kRadPerDeg);
  ASSERT_TRUE(wrong.ok);
  for (std::size_t i = 0; i < kSegmentCount; ++i) {
    const auto s = static_cast<SegmentId>(i);
    const auto ref = reference_orientation(CalibrationPose::TPose, s);
    EXPECT_LT(angle_deg(Calibration::segment_orientation(*wrong.calibration.segments[i], t.earth_R_sensor(s, ref)), ref), 1e-7);
  }
  EXPECT_GT(worst_recovery_deg(t, wrong.calibration, rng), 5.0);
}

TEST(Calibrate, FacingFromTrunkSensorAxis) {
  std::mt19937 rng(5);
  const Truth t(rng, 0.8);
  const StaticWindow w = t.window(CalibrationPose::NPose, rng);
  // A chest sensor worn with a known forward axis (here: the truth mount's image of x).
  const Eigen::Vector3d forward_in_sensor = t.mount[index(SegmentId::Torso)] * Eigen::Vector3d::UnitX();
  const auto f = facing_from_sensor_axis(w.earth_R_sensor.at(sensor_of(SegmentId::Torso)).front(), forward_in_sensor);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(*f, t.facing, 1e-9);
  const CalibrationReport r = calibrate_with_facing(t.map, w, *f);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
  EXPECT_FALSE(facing_from_sensor_axis(Eigen::Quaterniond::Identity(), Eigen::Vector3d::UnitZ()));
}

TEST(Calibrate, NotStillSensorIsReportedOthersCalibrated) {
  std::mt19937 rng(9);
  const Truth t(rng, 0.3);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  StaticWindow b = t.window(CalibrationPose::TPose, rng);
  // The left shank sways ±10° in both windows.
  const SensorId shank = sensor_of(SegmentId::LeftShank);
  for (auto* w : {&a, &b}) {
    auto& v = w->earth_R_sensor[shank];
    for (std::size_t k = 0; k < v.size(); ++k)
      v[k] = v[k] * Eigen::Quaterniond(Eigen::AngleAxisd(10 * kRadPerDeg * std::sin(0.3 * k), Eigen::Vector3d::UnitY()));
  }
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.facing_resolved);
  EXPECT_EQ(r.segments[index(SegmentId::LeftShank)].status, SegmentCalibrationStatus::NotStill);
  EXPECT_GT(r.segments[index(SegmentId::LeftShank)].first.spread_rad, 8 * kRadPerDeg);
  EXPECT_FALSE(r.calibration.segments[index(SegmentId::LeftShank)]);
  EXPECT_TRUE(mentions(r, "left_shank", "not still"));
  EXPECT_EQ(calibrated_count(r), kSegmentCount - 1);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
}

TEST(Calibrate, NotStillInOneWindowCalibratesFromTheOther) {
  std::mt19937 rng(19);
  const Truth t(rng, -0.4);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  const StaticWindow b = t.window(CalibrationPose::TPose, rng);
  auto& v = a.earth_R_sensor[sensor_of(SegmentId::RightFoot)];
  for (std::size_t k = 0; k < v.size(); ++k)
    v[k] = v[k] * Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitX()));
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_EQ(r.segments[index(SegmentId::RightFoot)].status, SegmentCalibrationStatus::Calibrated);
  EXPECT_FALSE(r.segments[index(SegmentId::RightFoot)].first.usable);
  EXPECT_TRUE(r.segments[index(SegmentId::RightFoot)].second.usable);
  EXPECT_TRUE(mentions(r, "right_foot", "one window only"));
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
}

TEST(Calibrate, MissingSensorIsReportedOthersCalibrated) {
  std::mt19937 rng(13);
  const Truth t(rng, 2.0);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  StaticWindow b = t.window(CalibrationPose::TPose, rng);
  a.earth_R_sensor.erase(sensor_of(SegmentId::LeftForearm));
  b.earth_R_sensor.erase(sensor_of(SegmentId::LeftForearm));
  b.earth_R_sensor[sensor_of(SegmentId::Head)].clear();  // present but empty in one window only
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.facing_resolved);
  EXPECT_EQ(r.facing_sensors, 5u);
  EXPECT_EQ(r.segments[index(SegmentId::LeftForearm)].status, SegmentCalibrationStatus::Missing);
  EXPECT_TRUE(mentions(r, "sensor 5 (left_forearm)", "missing"));
  EXPECT_EQ(r.segments[index(SegmentId::Head)].status, SegmentCalibrationStatus::Calibrated);
  EXPECT_EQ(calibrated_count(r), kSegmentCount - 1);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
}

TEST(Calibrate, NaNAndNonUnitSamplesAreFlaggedAndNotUsed) {
  std::mt19937 rng(17);
  const Truth t(rng, -1.0);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  StaticWindow b = t.window(CalibrationPose::TPose, rng);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto& v = a.earth_R_sensor[sensor_of(SegmentId::RightUpperArm)];
  v.push_back(Eigen::Quaterniond(nan, nan, nan, nan));
  v.push_back(Eigen::Quaterniond(0.2, 0.1, 0.0, 0.0));  // far from unit
  v.push_back(Eigen::Quaterniond(1.0, nan, 0.0, 0.0));
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_FALSE(r.ok);
  const auto& seg = r.segments[index(SegmentId::RightUpperArm)];
  EXPECT_EQ(seg.status, SegmentCalibrationStatus::Calibrated);
  EXPECT_EQ(seg.first.rejected, 3u);
  EXPECT_EQ(seg.first.used, 40u);
  EXPECT_TRUE(mentions(r, "right_upper_arm", "3 of 43 samples"));
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);  // rejected samples did not leak in
}

TEST(Calibrate, TooFewSamplesReported) {
  std::mt19937 rng(23);
  const Truth t(rng, 0.0);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  StaticWindow b = t.window(CalibrationPose::TPose, rng);
  a.earth_R_sensor[sensor_of(SegmentId::Pelvis)].resize(5);
  b.earth_R_sensor[sensor_of(SegmentId::Pelvis)].resize(5);
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_EQ(r.segments[index(SegmentId::Pelvis)].status, SegmentCalibrationStatus::TooFewSamples);
  EXPECT_TRUE(mentions(r, "pelvis", "too few valid samples"));
  EXPECT_TRUE(mentions(r, "5 < 10"));
  EXPECT_EQ(calibrated_count(r), kSegmentCount - 1);
}

TEST(Calibrate, PosesTooSimilarToResolveFacing) {
  std::mt19937 rng(29);
  const Truth t(rng, 0.5);
  // Declared N then T, but the subject never raised the arms.
  StaticWindow b = t.window(CalibrationPose::NPose, rng);
  b.pose = CalibrationPose::TPose;
  const CalibrationReport r = calibrate(t.map, t.window(CalibrationPose::NPose, rng), b);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.facing_resolved);
  EXPECT_LT(r.facing_signal, 1e-6);
  EXPECT_TRUE(mentions(r, "too similar"));
  EXPECT_EQ(calibrated_count(r), 0u);
  for (const auto& s : r.segments) EXPECT_EQ(s.status, SegmentCalibrationStatus::NoHeading);

  // Arms raised only ~20°: still too little.
  StaticWindow c;
  c.pose = CalibrationPose::TPose;
  for (std::size_t i = 0; i < kSegmentCount; ++i) {
    const auto s = static_cast<SegmentId>(i);
    const Eigen::Quaterniond pose = Eigen::Quaterniond::Identity().slerp(0.22, reference_orientation(CalibrationPose::TPose, s));
    c.earth_R_sensor[sensor_of(s)] = std::vector<Eigen::Quaterniond>(40, t.earth_R_sensor(s, pose));
  }
  const CalibrationReport r2 = calibrate(t.map, t.window(CalibrationPose::NPose, rng), c);
  EXPECT_FALSE(r2.facing_resolved);
  EXPECT_NEAR(r2.facing_signal, std::sin(0.22 * std::numbers::pi / 4) / std::sin(std::numbers::pi / 4), 1e-6);

  const CalibrationReport same = calibrate(t.map, t.window(CalibrationPose::TPose, rng), t.window(CalibrationPose::TPose, rng));
  EXPECT_FALSE(same.facing_resolved);
  EXPECT_TRUE(mentions(same, "same pose"));
}

TEST(Calibrate, LowerBodyOnlyCannotResolveFacingFromTwoPosesButCanWithGivenFacing) {
  std::mt19937 rng(31);
  Truth t(rng, 1.7);
  t.map = SensorMap{};
  for (SegmentId s : {SegmentId::Pelvis, SegmentId::LeftThigh, SegmentId::LeftShank, SegmentId::RightFoot})
    t.map.assign(sensor_of(s), s);
  const StaticWindow a = t.window(CalibrationPose::NPose, rng), b = t.window(CalibrationPose::TPose, rng);
  const CalibrationReport r = calibrate(t.map, a, b);
  EXPECT_FALSE(r.facing_resolved);
  EXPECT_TRUE(mentions(r, "no sensor on an arm segment"));
  const CalibrationReport g = calibrate_with_facing(t.map, a, t.facing);
  EXPECT_TRUE(g.ok);
  EXPECT_EQ(calibrated_count(g), 4u);
  EXPECT_EQ(g.segments[index(SegmentId::Head)].status, SegmentCalibrationStatus::NoSensor);
  EXPECT_LT(worst_recovery_deg(t, g.calibration, rng), 0.01);
}

TEST(Calibrate, SegmentsWithoutSensorsAllowed) {
  std::mt19937 rng(37);
  Truth t(rng, -2.9);
  t.map = SensorMap{};
  for (SegmentId s : {SegmentId::Pelvis, SegmentId::Torso, SegmentId::LeftUpperArm, SegmentId::RightHand})
    t.map.assign(sensor_of(s), s);
  const CalibrationReport r = calibrate(t.map, t.window(CalibrationPose::TPose, rng), t.window(CalibrationPose::NPose, rng));
  ASSERT_TRUE(r.ok) << (r.problems.empty() ? "" : r.problems.front());
  EXPECT_EQ(calibrated_count(r), 4u);
  EXPECT_EQ(r.facing_sensors, 2u);
  EXPECT_EQ(r.segments[index(SegmentId::Head)].status, SegmentCalibrationStatus::NoSensor);
  EXPECT_FALSE(r.segments[index(SegmentId::Head)].sensor);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
}

TEST(Calibrate, UnmappedSensorInWindowReported) {
  std::mt19937 rng(41);
  const Truth t(rng, 0.1);
  StaticWindow a = t.window(CalibrationPose::NPose, rng);
  a.earth_R_sensor[99] = std::vector<Eigen::Quaterniond>(40, Eigen::Quaterniond::Identity());
  const CalibrationReport r = calibrate(t.map, a, t.window(CalibrationPose::TPose, rng));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(mentions(r, "sensor 99", "not in the sensor map"));
  EXPECT_EQ(calibrated_count(r), kSegmentCount);
}

// ---------------------------------------------------------------------------------------

TEST(EarthAlignment, CommonOrientationStepMeasuresPerSensorHeadings) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> any_yaw(-std::numbers::pi, std::numbers::pi);
  const Truth t(rng, 0.9);  // facing in the common (here: sensor 1's) earth frame
  // Each IMU's own earth frame: common_R_earth_i = Rz(a_i), sensor 1 = the reference.
  std::map<SensorId, double> offset;
  for (std::size_t i = 0; i < kSegmentCount; ++i) offset[static_cast<SensorId>(i + 1)] = i == 0 ? 0.0 : any_yaw(rng);
  auto own_earth = [&](SensorId id, const Eigen::Quaterniond& common_R_sensor) {
    return yaw(offset[id]).conjugate() * common_R_sensor;
  };
  // q_I: all held in one orientation Q.
  const Eigen::Quaterniond Q = random_rotation(rng);
  std::map<SensorId, std::vector<Eigen::Quaterniond>> held;
  for (const auto& [id, a] : offset) held[id] = std::vector<Eigen::Quaterniond>(30, own_earth(id, Q));
  const EarthAlignmentReport al = align_earth_frames(held, 1);
  ASSERT_TRUE(al.ok) << (al.problems.empty() ? "" : al.problems.front());
  for (const auto& [id, a] : offset) {
    EXPECT_LT(angle_deg(al.common_R_earth.at(id), yaw(a)), 1e-7);
    EXPECT_LT(al.tilt_residual_rad.at(id), 1e-9);
  }
  // Mounted; each IMU reports in its own earth frame.
  auto to_own = [&](StaticWindow w) {
    for (auto& [id, v] : w.earth_R_sensor)
      for (auto& q : v) q = own_earth(id, q);
    return w;
  };
  const StaticWindow n = to_own(t.window(CalibrationPose::NPose, rng));
  const StaticWindow tp = to_own(t.window(CalibrationPose::TPose, rng));
  auto check = [&](const CalibrationReport& r) {
    ASSERT_TRUE(r.ok) << (r.problems.empty() ? "" : r.problems.front());
    double worst = 0.0;
    for (int k = 0; k < 10; ++k)
      for (std::size_t i = 0; i < kSegmentCount; ++i) {
        const auto s = static_cast<SegmentId>(i);
        const Eigen::Quaterniond truth = random_rotation(rng);
        const Eigen::Quaterniond got = Calibration::segment_orientation(
            *r.calibration.segments[i], own_earth(sensor_of(s), t.earth_R_sensor(s, truth)));
        worst = std::max(worst, angle_deg(got, truth));
      }
    EXPECT_LT(worst, 0.01);
  };
  check(calibrate_with_facing(t.map, n, t.facing, {}, al.common_R_earth));
  check(calibrate(t.map, n, tp, {}, al.common_R_earth));
  // Without the alignment, the same data is wrong.
  const CalibrationReport unaligned = calibrate_with_facing(t.map, n, t.facing);
  EXPECT_GT(worst_recovery_deg(t, unaligned.calibration, rng), 1.0);
}

TEST(EarthAlignment, TiltResidualAndMissingReferenceReported) {
  std::map<SensorId, std::vector<Eigen::Quaterniond>> held;
  held[1] = std::vector<Eigen::Quaterniond>(30, Eigen::Quaterniond::Identity());
  held[2] = std::vector<Eigen::Quaterniond>(30, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())));
  const EarthAlignmentReport r = align_earth_frames(held, 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NEAR(r.tilt_residual_rad.at(2), 0.3, 1e-9);
  const EarthAlignmentReport m = align_earth_frames(held, 7);
  EXPECT_FALSE(m.ok);
  EXPECT_TRUE(m.common_R_earth.empty());
}

TEST(RezeroHeading, TrunkHeadingBecomesPlusX) {
  std::mt19937 rng(47);
  const Truth t(rng, 0.4);
  const CalibrationReport r = calibrate(t.map, t.window(CalibrationPose::NPose, rng), t.window(CalibrationPose::TPose, rng));
  ASSERT_TRUE(r.ok);
  // The subject turns 70° left and leans a little; re-zero from the torso sensor.
  const Eigen::Quaterniond turned = yaw(70 * kRadPerDeg);
  const Eigen::Quaterniond torso_now = turned * Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  const auto z = rezero_heading(r.calibration, SegmentId::Torso, t.earth_R_sensor(SegmentId::Torso, torso_now));
  ASSERT_TRUE(z.has_value());
  // Any later pose X (in the old world) now reads Rz(−70°)·X; the torso faces +x.
  for (std::size_t i = 0; i < kSegmentCount; ++i) {
    const auto s = static_cast<SegmentId>(i);
    const Eigen::Quaterniond X = random_rotation(rng);
    const Eigen::Quaterniond got = Calibration::segment_orientation(*z->segments[i], t.earth_R_sensor(s, X));
    EXPECT_LT(angle_deg(got, turned.conjugate() * X), 1e-7);
    EXPECT_LT(angle_deg(z->segments[i]->sensor_R_segment, r.calibration.segments[i]->sensor_R_segment), 1e-12);
  }
  const auto torso = Calibration::segment_orientation(*z->segments[index(SegmentId::Torso)],
                                                      t.earth_R_sensor(SegmentId::Torso, torso_now));
  EXPECT_NEAR(*heading_of(torso), 0.0, 1e-9);

  Calibration empty;
  EXPECT_FALSE(rezero_heading(empty, SegmentId::Torso, Eigen::Quaterniond::Identity()));
  EXPECT_FALSE(rezero_heading(r.calibration, SegmentId::Torso,
                              Eigen::Quaterniond(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0)));
}

// ---------------------------------------------------------------------------------------
// Live calibrator: a 40 Hz stream, poses joined by smooth motion.

namespace {

struct Stream {
  const Truth& t;
  std::mt19937& rng;
  double sigma = 0.0;
  std::int64_t t_ns = 0;
  static constexpr std::int64_t kPeriod = 25'000'000;  // 40 Hz

  /// Feed `seconds` of samples; pose(s, u) gives world_R_segment at fraction u ∈ [0, 1].
  template <class F>
  void run(Calibrator& c, double seconds, F pose) {
    const int n = static_cast<int>(seconds * 40);
    for (int k = 0; k < n; ++k, t_ns += kPeriod) {
      for (std::size_t i = 0; i < kSegmentCount; ++i) {
        const auto s = static_cast<SegmentId>(i);
        if (!t.map.sensor_on(s)) continue;
        Eigen::Quaterniond q = t.earth_R_sensor(s, pose(s, double(k) / n));
        if (sigma > 0) q = q * small_rotation(rng, sigma);
        c.add(*t.map.sensor_on(s), t_ns + static_cast<std::int64_t>(i) * 1000, q);
      }
    }
  }
};

Eigen::Quaterniond ref(CalibrationPose p, SegmentId s) { return reference_orientation(p, s); }
/// Eased motion (smoothstep): like a real arm, it slows down into the pose, so the last
/// samples of the motion are already within the stillness limit.
Eigen::Quaterniond between(CalibrationPose a, CalibrationPose b, SegmentId s, double u) {
  return ref(a, s).slerp(u * u * (3.0 - 2.0 * u), ref(b, s));
}

}  // namespace

TEST(Calibrator, FindsNThenTWindowsInAStream) {
  std::mt19937 rng(53);
  const Truth t(rng, -1.9);
  Calibrator c(t.map, CalibrationProcedure{});
  Stream st{t, rng, 0.2 * kRadPerDeg};
  using P = CalibrationPose;
  st.run(c, 0.5, [&](SegmentId s, double u) { return between(P::TPose, P::NPose, s, u); });  // getting into pose
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingFirst);
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(P::NPose, s); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingSecond);
  st.run(c, 1.0, [&](SegmentId s, double u) { return between(P::NPose, P::TPose, s, u); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingSecond);
  const CalibratorState mid = c.state();
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(P::TPose, s); });
  ASSERT_EQ(c.phase(), CalibratorState::Phase::Done);
  ASSERT_TRUE(c.result().has_value());
  const CalibrationReport& r = *c.result();
  ASSERT_TRUE(r.ok) << (r.problems.empty() ? "" : r.problems.front());
  EXPECT_NEAR(r.facing_rad, t.facing, 0.3 * kRadPerDeg);
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.3);
  EXPECT_GE(r.segments[0].first.used, 39u);

  // set_state: replaying from the saved state with noise-free data gives the exact answer.
  Calibrator replay(t.map, CalibrationProcedure{});
  replay.set_state(mid);
  Stream st2{t, rng, 0.0, st.t_ns - 80 * Stream::kPeriod};
  st2.run(replay, 2.0, [&](SegmentId s, double) { return ref(P::TPose, s); });
  ASSERT_TRUE(replay.result().has_value());
  EXPECT_EQ(replay.phase(), CalibratorState::Phase::Done);

  c.reset();
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingFirst);
  EXPECT_FALSE(c.result().has_value());
}

TEST(Calibrator, NoiseFreeStreamRecoversExactly) {
  std::mt19937 rng(59);
  const Truth t(rng, 2.4);
  CalibrationProcedure proc;
  proc.first = CalibrationPose::TPose;
  proc.second = CalibrationPose::NPose;
  Calibrator c(t.map, proc);
  Stream st{t, rng};
  using P = CalibrationPose;
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(P::TPose, s); });
  st.run(c, 1.0, [&](SegmentId s, double u) { return between(P::TPose, P::NPose, s, u); });
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(P::NPose, s); });
  ASSERT_TRUE(c.result().has_value());
  EXPECT_TRUE(c.result()->ok);
  EXPECT_LT(worst_recovery_deg(t, c.result()->calibration, rng), 0.01);

  // Without settling, the first window within the spread limit still holds the slow end of the
  // motion into the pose, and the estimate is visibly biased.
  CalibratorParams eager;
  eager.settle_ns = 0;
  Calibrator e(t.map, proc, eager);
  Stream se{t, rng};
  se.run(e, 2.0, [&](SegmentId s, double) { return ref(P::TPose, s); });
  se.run(e, 1.0, [&](SegmentId s, double u) { return between(P::TPose, P::NPose, s, u); });
  se.run(e, 2.0, [&](SegmentId s, double) { return ref(P::NPose, s); });
  ASSERT_TRUE(e.result().has_value());
  const double eager_err = worst_recovery_deg(t, e.result()->calibration, rng);
  std::printf("live noise-free: settle 0.5 s -> exact; settle 0 -> worst error %.4f deg\n", eager_err);
  EXPECT_GT(eager_err, 0.01);
}

TEST(Calibrator, StreamStartingLateInTheFirstHoldStillTakesThatPose) {
  // The sensors' stream reaches the calibrator 0.8 s into a 2 s N-pose: 1.2 s of it is left,
  // less than window + settle (1.5 s). The N-pose must still be the first window; taking the
  // T-pose for it would calibrate a subject facing backwards.
  std::mt19937 rng(67);
  const Truth t(rng, 0.8);
  Calibrator c(t.map, CalibrationProcedure{});
  Stream st{t, rng, 0.1 * kRadPerDeg};
  using P = CalibrationPose;
  st.run(c, 1.2, [&](SegmentId s, double) { return ref(P::NPose, s); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingFirst);  // not settled yet
  st.run(c, 1.2, [&](SegmentId s, double u) { return between(P::NPose, P::TPose, s, u); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingSecond);  // taken when the hold ended
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(P::TPose, s); });
  ASSERT_TRUE(c.result());
  EXPECT_TRUE(c.result()->ok);
  EXPECT_NEAR(c.result()->facing_rad, t.facing, 0.3 * kRadPerDeg);
  EXPECT_LT(worst_recovery_deg(t, c.result()->calibration, rng), 0.3);
}

TEST(Calibrator, ShortPauseAfterObservedMotionIsNoWindow) {
  // The same 1.2 s hold, but entered while observed: settling applies, the pause is no window.
  std::mt19937 rng(71);
  const Truth t(rng, 0.0);
  Calibrator c(t.map, CalibrationProcedure{});
  Stream st{t, rng, 0.1 * kRadPerDeg};
  using P = CalibrationPose;
  st.run(c, 1.5, [&](SegmentId s, double u) { return between(P::TPose, P::NPose, s, u); });
  st.run(c, 1.2, [&](SegmentId s, double) { return ref(P::NPose, s); });
  st.run(c, 1.2, [&](SegmentId s, double u) { return between(P::NPose, P::TPose, s, u); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingFirst);
}

TEST(Calibrator, KeepsWaitingWhileTheSubjectMovesOrStaysInTheFirstPose) {
  std::mt19937 rng(61);
  const Truth t(rng, 0.0);
  Calibrator c(t.map, CalibrationProcedure{});
  Stream st{t, rng};
  // Continuous sway of the whole body ±8° at 0.5 Hz: never still.
  st.run(c, 4.0, [&](SegmentId, double u) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(8 * kRadPerDeg * std::sin(2 * std::numbers::pi * 2 * u), Eigen::Vector3d::UnitY()));
  });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingFirst);
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingSecond);
  st.run(c, 3.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });  // still N: not a T window
  EXPECT_EQ(c.phase(), CalibratorState::Phase::WaitingSecond);
  EXPECT_FALSE(c.result().has_value());
}

TEST(Calibrator, SinglePoseModeAndBadInputCounted) {
  std::mt19937 rng(67);
  const Truth t(rng, 1.1);
  CalibrationProcedure proc;
  proc.first = CalibrationPose::NPose;
  proc.second.reset();
  proc.facing_in_earth_rad = t.facing;
  Calibrator c(t.map, proc);
  c.add(99, 0, Eigen::Quaterniond::Identity());  // unmapped
  c.add(1, 10, Eigen::Quaterniond::Identity());
  c.add(1, 5, Eigen::Quaterniond::Identity());   // out of order
  EXPECT_EQ(c.state().unmapped_samples, 1u);
  EXPECT_EQ(c.state().out_of_order_samples, 1u);
  c.reset();
  Stream st{t, rng};
  st.t_ns = 1'000'000'000'000;  // any clock origin
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });
  ASSERT_TRUE(c.result().has_value());
  EXPECT_TRUE(c.result()->ok);
  EXPECT_LT(worst_recovery_deg(t, c.result()->calibration, rng), 0.01);
}

TEST(Calibrator, LowerBodyTwoPoseReportsInsteadOfWaitingForever) {
  std::mt19937 rng(71);
  Truth t(rng, 0.2);
  t.map = SensorMap{};
  for (SegmentId s : {SegmentId::Pelvis, SegmentId::LeftThigh, SegmentId::RightThigh}) t.map.assign(sensor_of(s), s);
  Calibrator c(t.map, CalibrationProcedure{});
  Stream st{t, rng};
  st.run(c, 2.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });
  ASSERT_TRUE(c.result().has_value());
  EXPECT_FALSE(c.result()->ok);
  EXPECT_FALSE(c.result()->facing_resolved);
}

TEST(Calibrator, NaNSamplesInTheStreamAreFlaggedNotUsed) {
  std::mt19937 rng(73);
  const Truth t(rng, -0.7);
  CalibrationProcedure proc;
  proc.second.reset();
  proc.facing_in_earth_rad = t.facing;
  Calibrator c(t.map, proc);
  Stream st{t, rng};
  st.run(c, 1.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.add(sensor_of(SegmentId::Head), st.t_ns, Eigen::Quaterniond(nan, 0, 0, 0));
  c.add(sensor_of(SegmentId::Head), st.t_ns + 1, Eigen::Quaterniond(3, 0, 0, 0));
  st.t_ns += Stream::kPeriod;
  st.run(c, 1.0, [&](SegmentId s, double) { return ref(CalibrationPose::NPose, s); });
  ASSERT_TRUE(c.result().has_value());
  const CalibrationReport& r = *c.result();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.segments[index(SegmentId::Head)].first.rejected, 2u);
  EXPECT_EQ(r.segments[index(SegmentId::Head)].status, SegmentCalibrationStatus::Calibrated);
  EXPECT_TRUE(mentions(r, "head", "rejected"));
  EXPECT_LT(worst_recovery_deg(t, r.calibration, rng), 0.01);
}
