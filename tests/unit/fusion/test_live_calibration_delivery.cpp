// The automatic calibration of a live subject under real delivery: the full-body protocol's
// 2 s N- and T-pose holds (as the IMU node plays them) reach SubjectFusion (default parameters)
// through a simulated network and scheduler — per-sample delays, the IMU process stalled and
// catching up in a burst, lost samples. A subject who held both poses must be calibrated before
// the T-pose ends, whatever the delivery; the frames must keep their 40 Hz grid.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"

namespace twistmocap {
namespace {

constexpr std::int64_t kPeriod = 25'000'000;  // 40 Hz
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kEpoch = 1'000'000'000'000;  // the sensors' clock at motion time 0

/// How samples travel from the IMU node to the fusion.
struct Delivery {
  std::string name;
  std::int64_t max_delay_ns = 0;      ///< each sample: uniform 0..this after its tick
  double loss = 0.0;                  ///< each sample lost with this probability
  std::int64_t stall_at_ns = -1;      ///< the IMU process stops at this motion time …
  std::int64_t stall_ns = 0;          ///< … for this long, then sends what it owes at once
  std::int64_t fusion_stall_at_ns = -1;  ///< the fusion's loop stops at this motion time …
  std::int64_t fusion_stall_ns = 0;      ///< … for this long (samples queue up meanwhile)
};

struct Arrival {
  std::int64_t at_ns;  // motion time of arrival
  OrientationSample sample;
};

struct Outcome {
  std::optional<std::int64_t> calibrated_at_ns;  // motion time of the first calibrated frame
  std::size_t frames = 0;
  std::int64_t max_stamp_gap_ns = 0;
};

class LiveCalibration : public ::testing::Test {
 protected:
  BodyModel model = make_body_model(1.75);
  SensorMap map = default_sensor_map();
  std::unique_ptr<MotionSource> motion;
  std::vector<ImuReading> ticks_flat;  // per tick, every sensor (mount order)
  std::vector<SensorMount> mounts;
  std::size_t n_ticks = 0;

  void SetUp() override {
    BuiltinMotionParams mp;
    mp.still_start_s = 0.0;  // as nodes_cli_test plays it: the poses first
    mp.facing_rad = 0.4;
    mp.start_position_m.z() = standing_root_height(model);
    motion = make_builtin_motion("full_body", mp);
    mounts = make_mounts(model, map, Placement::Random, 5);
    ImuSimParams sp;
    sp.rate_hz = 40.0;
    sp.end_s = 8.0;
    ImuSimulator sim(model, *motion, mounts, sp);
    while (!sim.done()) {
      for (const ImuReading& r : sim.step()) ticks_flat.push_back(r);
      ++n_ticks;
    }
  }

  Outcome run(const Delivery& d, std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Arrival> arrivals;
    std::int64_t last_at = 0;
    for (std::size_t k = 0; k < n_ticks; ++k) {
      const std::int64_t tick = static_cast<std::int64_t>(k) * kPeriod;
      std::int64_t sent = tick;
      if (d.stall_at_ns >= 0 && tick >= d.stall_at_ns && tick < d.stall_at_ns + d.stall_ns)
        sent = d.stall_at_ns + d.stall_ns;  // published late, in one burst
      for (std::size_t i = 0; i < mounts.size(); ++i) {
        if (d.loss > 0.0 && u01(rng) < d.loss) continue;
        const std::int64_t delay = d.max_delay_ns > 0 ? static_cast<std::int64_t>(u01(rng) * d.max_delay_ns) : 0;
        std::int64_t at = sent + delay;
        if (d.fusion_stall_at_ns >= 0 && at >= d.fusion_stall_at_ns && at < d.fusion_stall_at_ns + d.fusion_stall_ns)
          at = d.fusion_stall_at_ns + d.fusion_stall_ns;
        at = std::max(at, last_at);  // one writer: DDS delivers its samples in the order written
        last_at = at;
        const ImuReading& r = ticks_flat[k * mounts.size() + i];
        arrivals.push_back({at, {mounts[i].sensor, k, kEpoch + tick, kEpoch + sent, r.earth_R_sensor, 0x1}});
      }
    }
    std::stable_sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) { return a.at_ns < b.at_ns; });

    SubjectFusion fusion(model, map);  // default parameters, as the fusion node runs
    Outcome out;
    std::optional<std::int64_t> last_stamp;
    FusedFrame f;
    auto take = [&](std::int64_t now) {
      while (fusion.next_frame(kEpoch + now, f)) {
        ++out.frames;
        if (last_stamp) out.max_stamp_gap_ns = std::max(out.max_stamp_gap_ns, f.stamp_ns - *last_stamp);
        last_stamp = f.stamp_ns;
        if (f.calibrated && !out.calibrated_at_ns) out.calibrated_at_ns = f.stamp_ns - kEpoch;
      }
    };
    std::size_t next = 0;
    const std::int64_t end = static_cast<std::int64_t>(n_ticks) * kPeriod + 100 * kMs;
    for (std::int64_t now = 0; now <= end; now += kMs) {  // the fusion loop, woken every ms
      if (d.fusion_stall_at_ns >= 0 && now >= d.fusion_stall_at_ns && now < d.fusion_stall_at_ns + d.fusion_stall_ns)
        continue;
      for (; next < arrivals.size() && arrivals[next].at_ns <= now; ++next) {
        fusion.add(arrivals[next].sample, kEpoch + now);
        take(now);
      }
      take(now);
    }
    return out;
  }
};

// The T-pose hold of full_body with no still start: 3.2 s to 5.2 s of motion time.
constexpr std::int64_t kTPoseEnd = 5'200'000'000;

TEST_F(LiveCalibration, EveryDeliveryOfTheTwoHoldsCalibratesBeforeTheTPoseEnds) {
  const std::vector<Delivery> deliveries = {
      {"ideal", 0, 0.0, -1, 0, -1, 0},
      {"jitter 0-15 ms", 15 * kMs, 0.0, -1, 0, -1, 0},
      {"jitter 0-40 ms", 40 * kMs, 0.0, -1, 0, -1, 0},
      {"5% lost", 5 * kMs, 0.05, -1, 0, -1, 0},
      {"20% lost", 5 * kMs, 0.20, -1, 0, -1, 0},
      {"60% lost", 5 * kMs, 0.60, -1, 0, -1, 0},  // the soak on a starved machine received 37-55%
      {"IMU stalled 300 ms in the N-pose", 2 * kMs, 0.0, 700 * kMs, 300 * kMs, -1, 0},
      {"IMU stalled 300 ms in the T-pose", 2 * kMs, 0.0, 3900 * kMs, 300 * kMs, -1, 0},
      {"IMU stalled 450 ms in the T-pose", 2 * kMs, 0.0, 3700 * kMs, 450 * kMs, -1, 0},
      {"IMU stalled 600 ms in the T-pose", 2 * kMs, 0.0, 3900 * kMs, 600 * kMs, -1, 0},
      {"IMU stalled 800 ms late in the T-pose", 2 * kMs, 0.0, 4200 * kMs, 800 * kMs, -1, 0},
      {"fusion stalled 300 ms in the T-pose", 2 * kMs, 0.0, -1, 0, 3900 * kMs, 300 * kMs},
      {"fusion stalled 600 ms in the T-pose", 2 * kMs, 0.0, -1, 0, 3900 * kMs, 600 * kMs},
  };
  for (const Delivery& d : deliveries) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Outcome o = run(d, seed);
      std::printf("%-40s seed %llu: calibrated at %.3f s, %zu frames, largest stamp gap %.0f ms\n", d.name.c_str(),
                  static_cast<unsigned long long>(seed),
                  o.calibrated_at_ns ? static_cast<double>(*o.calibrated_at_ns) * 1e-9 : -1.0, o.frames,
                  static_cast<double>(o.max_stamp_gap_ns) * 1e-6);
      ASSERT_TRUE(o.calibrated_at_ns) << d.name << ", seed " << seed;
      EXPECT_LE(*o.calibrated_at_ns, kTPoseEnd) << d.name << ", seed " << seed;
    }
  }
}

}  // namespace
}  // namespace twistmocap
