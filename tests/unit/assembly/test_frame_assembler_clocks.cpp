// FrameAssembler with restarted senders and with senders on other clocks. Ground truth: each
// sensor rotates at a constant rate about a fixed axis (slerp is exact), so every reading can be
// checked against the true orientation at its frame's time.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "twistmocap/core/assembly/frame_assembler.hpp"

using namespace twistmocap;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 25 * kMs;
constexpr std::int64_t kT0 = 1'000'000 * kMs;

Eigen::Quaterniond truth(SensorId s, std::int64_t t_ns) {
  const double rate = 0.7 + 0.3 * s;  // rad/s
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(rate * 1e-9 * static_cast<double>(t_ns - kT0), Eigen::Vector3d(1, 2, 3).normalized()));
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b) * 180.0 / M_PI; }

/// A sender's clock: true·(1 + drift) + offset.
struct SenderClock {
  std::int64_t offset_ns = 0;
  double drift_ppm = 0.0;
  std::int64_t operator()(std::int64_t t) const {
    return t + offset_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(t - kT0) * drift_ppm * 1e-6));
  }
};

struct Arrival {
  std::int64_t at;  // receiver's clock (true time)
  SensorId sensor;
  std::uint64_t seq;
  std::int64_t stamp, publish;  // sender's clock
  std::int64_t true_stamp;
};

/// `seconds` of 40 Hz samples of sensors 1 and 2, stamped on their senders' clocks, arriving
/// after a jittered transport delay (0.2 ms + exponential, mean 1 ms), in arrival order.
std::vector<Arrival> traffic(const SenderClock& c1, const SenderClock& c2, double seconds, std::uint64_t seed = 3) {
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> jitter(1.0 / 1e6);
  std::vector<Arrival> v;
  for (int k = 0; k < static_cast<int>(seconds * 40); ++k) {
    const std::int64_t t = kT0 + k * kPeriod;
    for (SensorId s : {SensorId{1}, SensorId{2}}) {
      const SenderClock& c = s == 1 ? c1 : c2;
      const std::int64_t pub = t + 50'000;  // published 50 µs after the sensor's stamp
      v.push_back({pub + 200'000 + static_cast<std::int64_t>(jitter(rng)), s, static_cast<std::uint64_t>(k), c(t),
                   c(pub), t});
    }
  }
  std::stable_sort(v.begin(), v.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  return v;
}

std::vector<AssembledFrame> assemble(const std::vector<Arrival>& in, FrameAssemblerParams params = {}) {
  FrameAssembler fa({1, 2}, params);
  std::vector<AssembledFrame> out;
  for (const Arrival& a : in) {
    fa.add(a.sensor, a.seq, a.stamp, a.publish, truth(a.sensor, a.true_stamp), a.at);
    while (auto f = fa.poll(a.at)) out.push_back(std::move(*f));
  }
  while (auto f = fa.poll(in.back().at + 10 * kPeriod)) out.push_back(std::move(*f));
  return out;
}

/// The frames checked: after the first second and before the last 100 ms (the end's frames are
/// released incomplete, by timeout).
bool checked(const AssembledFrame& f, const std::vector<AssembledFrame>& all) {
  return f.stamp_ns >= kT0 + 1'000 * kMs && f.stamp_ns < all.back().stamp_ns - 100 * kMs;
}
std::size_t checked_frames(const std::vector<AssembledFrame>& frames) {
  return static_cast<std::size_t>(
      std::count_if(frames.begin(), frames.end(), [&](const AssembledFrame& f) { return checked(f, frames); }));
}

/// Checked frames whose readings are all interpolated and within `deg` of the truth at the
/// frame's time.
std::size_t correct_frames(const std::vector<AssembledFrame>& frames, double deg) {
  std::size_t n = 0;
  for (const auto& f : frames) {
    if (!checked(f, frames)) continue;
    bool ok = f.complete;
    for (const auto& r : f.readings)
      ok = ok && r.quality == ReadingQuality::Interpolated && angle_deg(r.earth_R_sensor, truth(r.sensor, f.stamp_ns)) < deg;
    n += ok;
  }
  return n;
}
}  // namespace

// --- restarts ---------------------------------------------------------------------------

TEST(FrameAssemblerRestart, RestartedSenderIsTakenUpAgainAndItsSegmentRecovers) {
  FrameAssembler fa({1, 2});
  std::vector<AssembledFrame> frames;
  // Sensor 2 runs throughout; sensor 1's sender is killed at 2 s and restarted at 3 s,
  // numbering from 0 again.
  for (int k = 0; k < 40 * 5; ++k) {
    const std::int64_t t = kT0 + k * kPeriod;
    if (k < 80 || k >= 120) {
      const std::uint64_t seq = k < 80 ? static_cast<std::uint64_t>(1000 + k) : static_cast<std::uint64_t>(k - 120);
      EXPECT_EQ(fa.add(1, seq, t, t, truth(1, t), t), SampleVerdict::Accepted) << k;
    }
    EXPECT_EQ(fa.add(2, static_cast<std::uint64_t>(k), t, t, truth(2, t), t), SampleVerdict::Accepted);
    while (auto f = fa.poll(t + fa.period_ns())) frames.push_back(std::move(*f));
  }
  EXPECT_EQ(fa.sensor_clock(1)->restarts, 1u);
  EXPECT_EQ(fa.sensor_clock(2)->restarts, 0u);
  // Every frame released, at 40 Hz, the silent sensor stale during the gap and valid after it.
  ASSERT_EQ(frames.size(), 200u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    EXPECT_EQ(f.stamp_ns, kT0 + static_cast<std::int64_t>(k) * kPeriod);
    const auto q1 = f.readings[0].quality;
    if (k < 80 || k >= 120) {
      EXPECT_EQ(q1, ReadingQuality::Interpolated) << k;
      EXPECT_LT(angle_deg(f.readings[0].earth_R_sensor, truth(1, f.stamp_ns)), 1e-9) << k;
    } else if (k >= 82) {  // stale once its newest sample is older than 50 ms
      EXPECT_EQ(q1, ReadingQuality::Stale) << k;
    }
    EXPECT_EQ(f.readings[1].quality, ReadingQuality::Interpolated) << k;
  }
}

TEST(FrameAssemblerRestart, ControlReDeliveredOrOvertakingSamplesAreStillRejected) {
  FrameAssembler fa({1});
  const std::int64_t t = kT0 + 100 * kPeriod;
  ASSERT_EQ(fa.add(1, 100, t, t, truth(1, t), t), SampleVerdict::Accepted);
  // A re-delivered old sample: older sequence, older or equal stamp.
  EXPECT_EQ(fa.add(1, 99, t - kPeriod, t - kPeriod, truth(1, t), t), SampleVerdict::OutOfOrder);
  EXPECT_EQ(fa.add(1, 50, t, t, truth(1, t), t), SampleVerdict::OutOfOrder);
  EXPECT_EQ(fa.add(1, 100, t, t, truth(1, t), t), SampleVerdict::Duplicate);
  // Older sequence but a stamp only a little later (within stale_after_ns = 50 ms): no restart.
  EXPECT_EQ(fa.add(1, 3, t + 2 * kPeriod, t + 2 * kPeriod, truth(1, t), t + 2 * kPeriod), SampleVerdict::OutOfOrder);
  EXPECT_EQ(fa.sensor_clock(1)->restarts, 0u);
  // Beyond it: a restarted sender.
  EXPECT_EQ(fa.add(1, 0, t + 3 * kPeriod, t + 3 * kPeriod, truth(1, t), t + 3 * kPeriod), SampleVerdict::Accepted);
  EXPECT_EQ(fa.add(1, 1, t + 4 * kPeriod, t + 4 * kPeriod, truth(1, t), t + 4 * kPeriod), SampleVerdict::Accepted);
  EXPECT_EQ(fa.sensor_clock(1)->restarts, 1u);
  // And one of the old sender's samples delivered late is rejected now.
  EXPECT_EQ(fa.add(1, 101, t + kPeriod, t + kPeriod, truth(1, t), t + 4 * kPeriod), SampleVerdict::OutOfOrder);
}

// --- clocks ------------------------------------------------------------------------------

TEST(FrameAssemblerClocks, InSyncSendersGiveTheSameFramesWithAndWithoutTheEstimator) {
  const auto in = traffic({}, {}, 30.0);
  FrameAssemblerParams off;
  off.clock_offset.enabled = false;
  const auto a = assemble(in), b = assemble(in, off);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 1190u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].stamp_ns, b[k].stamp_ns);
    ASSERT_EQ(a[k].complete, b[k].complete);
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_EQ(a[k].readings[i].quality, b[k].readings[i].quality);
      ASSERT_EQ(a[k].readings[i].earth_R_sensor.coeffs(), b[k].readings[i].earth_R_sensor.coeffs()) << k;
    }
  }
  EXPECT_EQ(correct_frames(a, 1e-6), checked_frames(a));  // exactly
}

TEST(FrameAssemblerClocks, SensorsOnClocksOneSecondApartGiveTheInSyncFrames) {
  struct Case {
    SenderClock c1, c2;
  };
  for (const Case& c : {Case{{}, {1000 * kMs, 0.0}}, Case{{}, {-1000 * kMs, 100.0}},
                        Case{{500 * kMs, -100.0}, {-1000 * kMs, 100.0}}}) {
    const auto in = traffic(c.c1, c.c2, 60.0);
    const auto frames = assemble(in);
    // Every frame after the first second: both sensors interpolated and within 0.05° of the
    // truth (the mapped stamps are off by the smallest delay, 0.25 ms: ≤ 0.02° at 1.3 rad/s).
    ASSERT_GE(frames.size(), 60u * 40 - 2);
    EXPECT_GE(checked_frames(frames), 58u * 40);
    EXPECT_EQ(correct_frames(frames, 0.05), checked_frames(frames)) << c.c2.offset_ns;
    // On the receiver's grid: the offset sensor's stamps were mapped.
    EXPECT_EQ(frames.back().stamp_ns % kPeriod, 0);
    EXPECT_LE(std::abs(frames.back().stamp_ns - in.back().true_stamp), 2 * kPeriod);
    // The frames of the in-sync run, frame for frame (its stamps are the truth's).
    const auto synced = assemble(traffic({}, {}, 60.0));
    std::size_t matched = 0;
    for (const auto& f : frames)
      for (const auto& g : synced)
        if (g.stamp_ns == f.stamp_ns && checked(f, frames)) {
          for (std::size_t i = 0; i < 2; ++i)
            EXPECT_LT(angle_deg(f.readings[i].earth_R_sensor, g.readings[i].earth_R_sensor), 0.05);
          ++matched;
          break;
        }
    EXPECT_EQ(matched, checked_frames(frames));
  }
}

TEST(FrameAssemblerClocks, ControlWithoutTheEstimatorTheFramesAreWrongOrEmpty) {
  FrameAssemblerParams off;
  off.clock_offset.enabled = false;
  // +1 s: every sample of sensor 2 is 1 s "in the future" and rejected.
  {
    FrameAssembler fa({1, 2}, off);
    const auto in = traffic({}, {1000 * kMs, 0.0}, 5.0);
    std::size_t future = 0;
    for (const Arrival& a : in)
      future += fa.add(a.sensor, a.seq, a.stamp, a.publish, truth(a.sensor, a.true_stamp), a.at) ==
                SampleVerdict::FutureStamp;
    EXPECT_EQ(future, 200u);
  }
  // −1 s (and 100 ppm): the frames are not correct.
  const auto frames = assemble(traffic({}, {-1000 * kMs, 100.0}, 10.0), off);
  EXPECT_EQ(correct_frames(frames, 0.05), 0u);
}

TEST(FrameAssemblerClocks, OffsetIsReportedPerSensor) {
  FrameAssembler fa({1, 2});
  for (const Arrival& a : traffic({}, {-1000 * kMs, 0.0}, 5.0))
    fa.add(a.sensor, a.seq, a.stamp, a.publish, truth(a.sensor, a.true_stamp), a.at);
  const SensorClock c1 = *fa.sensor_clock(1), c2 = *fa.sensor_clock(2);
  EXPECT_FALSE(c1.correcting);
  EXPECT_EQ(c1.correction_ns, 0);
  EXPECT_LT(*c1.offset_ns, kMs);
  EXPECT_TRUE(c2.correcting);
  EXPECT_NEAR(static_cast<double>(c2.correction_ns), 1000.0 * kMs, 1.0 * kMs);
  EXPECT_EQ(c2.steps, 0u);
  EXPECT_FALSE(fa.sensor_clock(9).has_value());
}
