// ImuNodeParams::clock_offset_ns / clock_drift_ppm (`twistmocap imu --clock-offset-ms
// --clock-drift-ppm`): the node stamps as a host whose clock is off and drifting, and nothing
// else changes — an independent computation of the expected stamps from a node on the true clock
// with the same motion epoch (the same ticks, the same orientations). On a fake bus: no DDS.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <thread>

#include "support/fake_participant.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/imu_node.hpp"

namespace twistmocap::nodes {
namespace {

constexpr std::int64_t kPeriod = 25'000'000;

struct ImuRun {
  test::FakeParticipant bus;
  ImuNode node;
  ImuRun(std::shared_ptr<const BodyModel> model, std::shared_ptr<const MotionSource> motion,
         std::vector<SensorMount> mounts, ImuNodeParams p)
      : node(bus, std::move(model), std::move(motion), std::move(mounts), p) {}
};

TEST(ImuNodeClock, StampsAreTheSkewedHostsAndNothingElseChanges) {
  auto model = std::make_shared<const BodyModel>(make_body_model(1.75));
  BuiltinMotionParams mp;
  mp.start_position_m.z() = standing_root_height(*model);
  std::shared_ptr<const MotionSource> motion = make_builtin_motion("full_body", mp);
  ASSERT_TRUE(motion);
  const auto mounts = make_mounts(*model, default_sensor_map(), Placement::Tidy, 1);
  ImuNodeParams p;
  p.source = ImuSource::Quaternion;
  p.duration_s = 0.25;
  p.only_sensors = {1, 9};
  p.motion_epoch_ns = next_grid_point(realtime_ns() + 100'000'000, kPeriod);
  ImuNodeParams skewed = p;
  skewed.clock_offset_ns = -1'000'000'000;
  skewed.clock_drift_ppm = 1000.0;  // large, so that 0.25 s shows it (250 µs)
  ImuRun truth(model, motion, mounts, p), host(model, motion, mounts, skewed);
  std::thread t([&] { truth.node.run(); });
  host.node.run();
  t.join();

  std::map<std::pair<SensorId, std::int64_t>, bus::ImuSample> by_tick;  // true clock: (sensor, stamp)
  for (const auto& s : truth.bus.written<bus::ImuSample>()) by_tick[{s.sensor_id, s.sensor_stamp_ns}] = s;
  const auto& written = host.bus.written<bus::ImuSample>();
  ASSERT_EQ(written.size(), 20u);  // 10 ticks × 2 sensors
  const std::int64_t first_tick = *p.motion_epoch_ns;
  std::size_t matched = 0;
  for (std::size_t k = 0; k < written.size(); ++k) {
    const bus::ImuSample& s = written[k];
    const std::int64_t tick = first_tick + static_cast<std::int64_t>(k / 2) * kPeriod;
    const auto expected = [&](std::int64_t t) {
      return t - 1'000'000'000 + static_cast<std::int64_t>(std::llround(static_cast<double>(t - first_tick) * 1e-3));
    };
    EXPECT_EQ(s.sensor_stamp_ns, expected(tick)) << k;
    // The publish stamp on the same skewed clock: just after the sensor stamp, not 1 s off.
    EXPECT_GE(s.publish_stamp_ns, s.sensor_stamp_ns);
    EXPECT_LT(s.publish_stamp_ns - s.sensor_stamp_ns, 100'000'000);
    const auto it = by_tick.find({s.sensor_id, tick});
    ASSERT_NE(it, by_tick.end()) << k;
    EXPECT_EQ(s.sequence_number, it->second.sequence_number);
    EXPECT_EQ(s.earth_R_sensor.w, it->second.earth_R_sensor.w);
    EXPECT_EQ(s.earth_R_sensor.x, it->second.earth_R_sensor.x);
    ++matched;
  }
  EXPECT_EQ(matched, written.size());
  // Control: the node on the true clock stamps the ticks themselves.
  for (const auto& s : truth.bus.written<bus::ImuSample>()) EXPECT_EQ((s.sensor_stamp_ns - first_tick) % kPeriod, 0);
}

}  // namespace
}  // namespace twistmocap::nodes
