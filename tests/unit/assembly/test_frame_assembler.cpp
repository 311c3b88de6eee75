#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "twistmocap/core/assembly/frame_assembler.hpp"

using namespace twistmocap;

namespace {
constexpr std::int64_t kMs = 1'000'000;

// Truth: a rotation about a fixed axis at constant rate, for which slerp is exact.
Eigen::Quaterniond truth(SensorId s, std::int64_t t_ns) {
  const double rate = 0.7 + 0.3 * s;  // rad/s, different per sensor
  return Eigen::Quaterniond(Eigen::AngleAxisd(rate * 1e-9 * static_cast<double>(t_ns),
                                              Eigen::Vector3d(1, 2, 3).normalized()));
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * 180.0 / M_PI;
}
}  // namespace

TEST(FrameAssembler, AlignedSamplesReleaseEachFrameAsSoonAsComplete) {
  FrameAssembler fa({1, 2});
  const std::int64_t p = fa.period_ns();
  ASSERT_EQ(p, 25 * kMs);
  std::uint64_t seq = 0;
  for (int k = 0; k < 10; ++k) {
    const std::int64_t t = 1000 * kMs + k * p;
    EXPECT_EQ(fa.add(1, seq, t, t, truth(1, t), t), SampleVerdict::Accepted);
    EXPECT_FALSE(fa.poll(t).has_value()) << "frame must wait for sensor 2";
    EXPECT_EQ(fa.add(2, seq, t, t, truth(2, t), t), SampleVerdict::Accepted);
    ++seq;
    auto f = fa.poll(t);
    ASSERT_TRUE(f.has_value()) << k;
    EXPECT_TRUE(f->complete);
    EXPECT_EQ(f->stamp_ns, t);
    EXPECT_EQ(f->sequence, static_cast<std::uint64_t>(k));
    for (const auto& r : f->readings) {
      EXPECT_EQ(r.quality, ReadingQuality::Interpolated);
      EXPECT_LT(angle_deg(r.earth_R_sensor, truth(r.sensor, t)), 1e-9);
    }
    EXPECT_FALSE(fa.poll(t).has_value());
  }
}

TEST(FrameAssembler, InterpolatesUnalignedSensorsToFrameTime) {
  FrameAssembler fa({1, 2, 3});
  // 100 Hz sensors with different phase offsets.
  const std::int64_t dt = 10 * kMs;
  int frames = 0;
  for (int k = 0; k < 200; ++k) {
    for (SensorId s = 1; s <= 3; ++s) {
      const std::int64_t t = 500 * kMs + k * dt + s * 3 * kMs;
      ASSERT_EQ(fa.add(s, k, t, t, truth(s, t), t), SampleVerdict::Accepted);
      while (auto f = fa.poll(t)) {
        ++frames;
        EXPECT_TRUE(f->complete);
        EXPECT_EQ(f->stamp_ns % fa.period_ns(), 0);
        for (const auto& r : f->readings) {
          ASSERT_EQ(r.quality, ReadingQuality::Interpolated);
          EXPECT_LT(angle_deg(r.earth_R_sensor, truth(r.sensor, f->stamp_ns)), 1e-7);
        }
      }
    }
  }
  EXPECT_GE(frames, 78);  // 2 s of data at 40 Hz
}

TEST(FrameAssembler, BadSamplesAreCountedAndNeverFused) {
  FrameAssembler fa({7});
  const std::int64_t t0 = 100 * kMs;
  ASSERT_EQ(fa.add(7, 10, t0, t0, truth(7, t0), t0), SampleVerdict::Accepted);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fa.add(7, 11, t0 + 1, t0, Eigen::Quaterniond(nan, 0, 0, 0), t0), SampleVerdict::NonFinite);
  EXPECT_EQ(fa.add(7, 12, t0 + 2, t0, Eigen::Quaterniond(1.5, 0, 0, 0), t0), SampleVerdict::NonUnit);
  EXPECT_EQ(fa.add(99, 1, t0, t0, truth(7, t0), t0), SampleVerdict::UnknownSensor);
  EXPECT_EQ(fa.add(7, 10, t0 + 3, t0, truth(7, t0), t0), SampleVerdict::Duplicate);
  EXPECT_EQ(fa.add(7, 9, t0 + 4, t0, truth(7, t0), t0), SampleVerdict::OutOfOrder);  // not a restart: within stale_after_ns
  EXPECT_EQ(fa.add(7, 13, t0 - 5, t0, truth(7, t0), t0), SampleVerdict::OutOfOrder);
  EXPECT_EQ(fa.add(7, 14, t0 + 10'000 * kMs, t0, truth(7, t0), t0), SampleVerdict::FutureStamp);
  // A slightly non-unit quaternion (within tolerance) is accepted and normalized.
  const std::int64_t t1 = t0 + 25 * kMs;
  Eigen::Quaterniond q1 = truth(7, t1);
  q1.coeffs() *= 1.001;
  EXPECT_EQ(fa.add(7, 15, t1, t1, q1, t1), SampleVerdict::Accepted);

  // The frames hold only the good samples.
  int n = 0;
  while (auto f = fa.poll(t1)) {
    ++n;
    EXPECT_LT(angle_deg(f->readings[0].earth_R_sensor, truth(7, f->stamp_ns)), 1e-9);
    EXPECT_NEAR(f->readings[0].earth_R_sensor.norm(), 1.0, 1e-12);
  }
  EXPECT_EQ(n, 2);
}

TEST(FrameAssembler, StoppedSensorIsHeldThenStaleWhileFramesKeepTheirRate) {
  FrameAssemblerParams params;
  FrameAssembler fa({1, 2}, params);
  const std::int64_t p = fa.period_ns();
  const std::int64_t t0 = 0;
  std::vector<AssembledFrame> frames;
  for (int k = 0; k < 40; ++k) {
    const std::int64_t t = t0 + k * p;
    fa.add(1, k, t, t, truth(1, t), t);
    if (k < 10) fa.add(2, k, t, t, truth(2, t), t);  // sensor 2 stops after 9·25 ms
    // The receiver polls a little after each tick; the timeout releases incomplete frames.
    while (auto f = fa.poll(t + params.max_wait_ns)) frames.push_back(*f);
  }
  ASSERT_GE(frames.size(), 39u);
  for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_EQ(frames[k].stamp_ns - frames[k - 1].stamp_ns, p);
  const std::int64_t last2 = 9 * p;
  for (const auto& f : frames) {
    const auto& r2 = f.readings[1];
    if (f.stamp_ns <= last2) {
      EXPECT_EQ(r2.quality, ReadingQuality::Interpolated);
    } else if (f.stamp_ns - last2 <= params.stale_after_ns) {
      EXPECT_EQ(r2.quality, ReadingQuality::Held) << f.stamp_ns;
      EXPECT_FALSE(f.complete);
    } else {
      EXPECT_EQ(r2.quality, ReadingQuality::Stale) << f.stamp_ns;
      EXPECT_TRUE(f.complete) << "a stale sensor must not hold frames back";
    }
    EXPECT_EQ(f.readings[0].quality, ReadingQuality::Interpolated);
  }
}

TEST(FrameAssembler, GapInAllSensorsResumesWithoutInterpolatingAcrossIt) {
  FrameAssembler fa({1});
  const std::int64_t p = fa.period_ns();
  std::vector<AssembledFrame> frames;
  auto feed = [&](int k) {
    const std::int64_t t = k * p;
    fa.add(1, k, t, t, truth(1, t), t);
    while (auto f = fa.poll(t)) frames.push_back(*f);
  };
  for (int k = 0; k < 5; ++k) feed(k);
  for (int k = 400; k < 405; ++k) feed(k);  // 10 s silence
  // 5 frames, the last sample held for the two frames of the stale window, then 5 frames.
  ASSERT_EQ(frames.size(), 12u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& r = frames[k].readings[0];
    if (k == 5 || k == 6) {
      EXPECT_EQ(r.quality, ReadingQuality::Held);
      EXPECT_LT(angle_deg(r.earth_R_sensor, truth(1, 4 * p)), 1e-9) << "held, not interpolated across the gap";
    } else {
      EXPECT_EQ(r.quality, ReadingQuality::Interpolated);
      EXPECT_LT(angle_deg(r.earth_R_sensor, truth(1, frames[k].stamp_ns)), 1e-9);
    }
  }
  EXPECT_EQ(frames[7].stamp_ns, 400 * p);
}

TEST(FrameAssembler, NeverSeenSensorIsMissingAndDoesNotBlock) {
  FrameAssemblerParams params;
  FrameAssembler fa({1, 2}, params);
  const std::int64_t p = fa.period_ns();
  const std::int64_t t = 2 * p;
  fa.add(1, 0, t, t, truth(1, t), t);
  EXPECT_FALSE(fa.poll(t).has_value()) << "the first frame waits for every sensor";
  auto f = fa.poll(t + params.max_wait_ns);
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->complete);
  EXPECT_EQ(f->readings[1].quality, ReadingQuality::Missing);
  // Later frames are released at once: the absent sensor no longer holds them back.
  fa.add(1, 1, t + p, t + p, truth(1, t + p), t + p);
  f = fa.poll(t + p);
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(f->complete);
  EXPECT_EQ(f->readings[1].quality, ReadingQuality::Missing);
}

// Found by fuzzing the sample path (docs/fuzzing.md): sensor stamps come off the wire, any int64.
// A sample at −9.2e18 ns then one at +1000 ns made `after − before` overflow (undefined
// behaviour; it wrapped negative, "within the stale limit", and the frame was interpolated
// across 292 years), and the calibrator's `t − still_duration` overflowed on the first frame.
// Stamps ≤ −2^62 ns are now refused (OutOfOrder); from −2^62 + 1 on they are fine. Control:
// without the check the first sample is Accepted.
TEST(FrameAssembler, StampsBeforeMinus2To62AreRefusedSoThatDifferencesFitInInt64) {
  FrameAssembler fa({1, 2});
  const Eigen::Quaterniond q = truth(1, 0);
  EXPECT_EQ(fa.add(1, 0, std::numeric_limits<std::int64_t>::min() + 1, 0, q, 0), SampleVerdict::OutOfOrder);
  EXPECT_EQ(fa.add(1, 1, -(std::int64_t{1} << 62), 0, q, 0), SampleVerdict::OutOfOrder);
  EXPECT_FALSE(fa.next_frame_time());  // nothing was taken
  const std::int64_t oldest = -(std::int64_t{1} << 62) + 1;
  ASSERT_EQ(fa.add(1, 2, oldest, 0, q, 0), SampleVerdict::Accepted);
  ASSERT_EQ(fa.add(1, 3, 1000, 0, q, 0), SampleVerdict::Accepted);
  const auto f = fa.poll(0);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->readings[0].quality, ReadingQuality::Held);  // 4.6e18 ns apart: not interpolated
  EXPECT_EQ(f->readings[0].sample_stamp_ns, oldest);
}
