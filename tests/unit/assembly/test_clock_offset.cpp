// ClockOffsetEstimator against a simulated sender clock with a known offset, drift, transport
// jitter and steps: the estimate must be the true offset plus the smallest delay, follow drift
// in both directions, leave in-sync senders alone, adopt a step only once it is consistent, and
// not be moved by a single corrupt stamp or a transport stall.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "twistmocap/core/assembly/clock_offset.hpp"

using namespace twistmocap;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 25 * kMs;  // 40 Hz
constexpr std::int64_t kDelayMin = 300'000;  // 0.3 ms: the smallest one-way delay

/// A sender whose clock reads true·(1 + drift) + offset, and a transport with jitter.
struct Link {
  std::int64_t offset_ns = 0;
  double drift_ppm = 0.0;
  std::mt19937_64 rng{42};
  std::exponential_distribution<double> jitter{1.0 / 2e6};  // mean 2 ms above the minimum
  std::int64_t sender(std::int64_t t) const {
    return t + offset_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(t) * drift_ppm * 1e-6));
  }
  std::int64_t delay() { return kDelayMin + static_cast<std::int64_t>(jitter(rng)); }
  /// The offset the estimate should find at true time t: arrival − publish at the smallest delay.
  std::int64_t expected(std::int64_t t) const { return t + kDelayMin - sender(t); }
};

constexpr std::int64_t kT0 = 1'000'000 * kMs;  // an arbitrary epoch (1000 s)

/// Feeds `seconds` of 40 Hz samples from k0 on; returns the largest |estimate − expected| after
/// the first second (the envelope needs a few low-delay samples to settle). Between two samples
/// near the smallest delay the envelope rises (500 ppm: 12.5 µs a sample), so with this jitter
/// the estimate is within ~0.6 ms of offset + delay_min; the tests allow 1 ms.
std::int64_t run(ClockOffsetEstimator& e, Link& link, double seconds, int k0 = 0) {
  std::int64_t worst = 0;
  const int n = static_cast<int>(seconds * 40);
  for (int k = k0; k < k0 + n; ++k) {
    const std::int64_t t = kT0 + k * kPeriod;
    e.observe(link.sender(t), t + link.delay());
    if (k - k0 >= 40) worst = std::max(worst, std::abs(*e.offset_ns() - link.expected(t)));
  }
  return worst;
}
}  // namespace

TEST(ClockOffset, FindsOffsetsOfPlusAndMinusOneSecond) {
  for (std::int64_t off : {1000 * kMs, -1000 * kMs}) {
    ClockOffsetEstimator e;
    Link link;
    link.offset_ns = off;
    EXPECT_LT(run(e, link, 20.0), kMs) << off;
    EXPECT_TRUE(e.correcting());
    EXPECT_EQ(e.steps(), 0u);
    // A sender stamp maps onto the receiver's clock, within the smallest delay + 0.5 ms.
    const std::int64_t t = kT0 + 20 * 40 * kPeriod;
    EXPECT_NEAR(static_cast<double>(e.to_receiver(link.sender(t))), static_cast<double>(t + kDelayMin), 0.5e6);
  }
}

TEST(ClockOffset, FollowsDriftOfOneHundredPpmBothWays) {
  for (double ppm : {100.0, -100.0}) {
    ClockOffsetEstimator e;
    Link link;
    link.offset_ns = -1000 * kMs;
    link.drift_ppm = ppm;
    // 120 s: 12 ms of drift; the estimate must stay within 0.5 ms of it throughout.
    EXPECT_LT(run(e, link, 120.0), kMs) << ppm;
    EXPECT_EQ(e.steps(), 0u);
  }
}

TEST(ClockOffset, ControlAPlainMinimumDoesNotFollowASlowClock) {
  // The rise is what follows a clock that runs slow (arrival − publish grows): without it the
  // estimate stays at its first minimum.
  ClockOffsetParams p;
  p.rise_ppm = 0.0;
  ClockOffsetEstimator e(p);
  Link link;
  link.drift_ppm = -100.0;
  EXPECT_GT(run(e, link, 120.0), 10 * kMs);
}

TEST(ClockOffset, InSyncSenderIsNeverCorrectedDespiteJitterAndSpikes) {
  ClockOffsetEstimator e;
  Link link;
  std::mt19937_64 spikes(7);
  for (int k = 0; k < 40 * 120; ++k) {
    const std::int64_t t = kT0 + k * kPeriod;
    std::int64_t d = link.delay();
    if (spikes() % 50 == 0) d += 80 * kMs;  // a late delivery now and then
    e.observe(link.sender(t), t + d);
    ASSERT_FALSE(e.correcting()) << k;
    ASSERT_EQ(e.to_receiver(t), t);
  }
  EXPECT_EQ(e.steps(), 0u);
  EXPECT_LT(std::abs(*e.offset_ns() - kDelayMin), kMs);
}

TEST(ClockOffset, ToleranceHasHysteresis) {
  ClockOffsetEstimator e;
  int k = 0;
  // No delay: arrival − publish = the offset exactly.
  auto feed = [&](std::int64_t offset, double seconds) {
    for (const int end = k + static_cast<int>(seconds * 40); k < end; ++k) {
      const std::int64_t t = kT0 + k * kPeriod;
      e.observe(t - offset, t);
    }
  };
  feed(-8 * kMs, 5.0);
  EXPECT_FALSE(e.correcting()) << "8 ms is within the 10 ms tolerance";
  feed(-12 * kMs, 5.0);  // lower arrival − publish: taken at once
  EXPECT_TRUE(e.correcting());
  EXPECT_EQ(e.correction_ns(), -12 * kMs);
  feed(-7 * kMs, 30.0);  // the envelope rises to it (500 ppm: 5 ms in 10 s)
  EXPECT_EQ(*e.offset_ns(), -7 * kMs);
  EXPECT_TRUE(e.correcting()) << "between release (5 ms) and tolerance (10 ms): still correcting";
  EXPECT_EQ(e.correction_ns(), -7 * kMs);
  feed(4 * kMs, 30.0);
  EXPECT_EQ(*e.offset_ns(), 4 * kMs);
  EXPECT_FALSE(e.correcting());
  EXPECT_EQ(e.correction_ns(), 0);
  EXPECT_EQ(e.steps(), 0u);
}

TEST(ClockOffset, StepIsAdoptedOnceConsistentBothWays) {
  for (std::int64_t jump : {300 * kMs, -300 * kMs}) {
    ClockOffsetEstimator e;
    Link link;
    link.offset_ns = 1000 * kMs;
    run(e, link, 10.0);
    const std::int64_t before = *e.offset_ns();
    link.offset_ns += jump;  // the sender's clock is stepped (NTP step, manual set)
    int candidates = 0, steps = 0, k = 400;
    for (; k < 400 + 40 * 2; ++k) {
      const std::int64_t t = kT0 + k * kPeriod;
      const auto o = e.observe(link.sender(t), t + link.delay());
      if (o == ClockObservation::Step) {
        ++steps;
        break;
      }
      ASSERT_EQ(o, ClockObservation::Candidate) << k;
      ++candidates;
      EXPECT_LT(std::abs(*e.offset_ns() - before), kMs) << "held back";
    }
    EXPECT_EQ(steps, 1) << jump;
    EXPECT_EQ(e.steps(), 1u);
    // Held back for step_confirm_ns (200 ms = 8 samples at 40 Hz) and no longer.
    EXPECT_GE(candidates, 8);
    EXPECT_LE(candidates, 9);
    // The new offset is tracked from there on (within the jitter of the run it was taken from).
    EXPECT_LT(run(e, link, 10.0, k + 1), kMs);
    EXPECT_LT(std::abs(*e.offset_ns() - link.expected(kT0 + (k + 400) * kPeriod)), kMs);
  }
}

TEST(ClockOffset, ACorruptStampOrATransportStallIsNoStep) {
  ClockOffsetEstimator e;
  Link link;
  link.offset_ns = -1000 * kMs;
  run(e, link, 10.0);
  const std::int64_t t = kT0 + 400 * kPeriod;
  EXPECT_EQ(e.observe(link.sender(t) + 3'600'000 * kMs, t), ClockObservation::Candidate);  // an hour ahead
  EXPECT_EQ(e.observe(link.sender(t) - 3'600'000 * kMs, t + kMs), ClockObservation::Candidate);
  // A 400 ms stall, then the backlog at once: delays 400, 375, … ms — shrinking, not one offset.
  const std::int64_t resume = kT0 + 417 * kPeriod;
  for (int k = 401; k <= 417; ++k) e.observe(link.sender(kT0 + k * kPeriod), resume + (k - 401) * 10'000);
  EXPECT_EQ(e.steps(), 0u);
  EXPECT_LT(run(e, link, 5.0, 418), kMs);
  EXPECT_EQ(e.steps(), 0u);
}

TEST(ClockOffset, DisabledNeverCorrects) {
  ClockOffsetParams p;
  p.enabled = false;
  ClockOffsetEstimator e(p);
  Link link;
  link.offset_ns = 1000 * kMs;
  run(e, link, 5.0);
  EXPECT_FALSE(e.correcting());
  EXPECT_EQ(e.to_receiver(123), 123);
  ASSERT_TRUE(e.offset_ns().has_value());  // still estimated: it can be reported
}
