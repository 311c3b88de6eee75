// Sensor health through real participants:
//  - an IMU sensor stopped mid-stream: its segment is flagged stale in the Skeleton within
//    ~100 ms of its last sample, the skeleton keeps its 40 Hz frame sequence, and Status shows
//    the sensor stale with missed deadlines;
//  - bad samples from a raw bus writer (NaN, non-unit, duplicate and out-of-order sequence,
//    unknown sensor, future stamp) are counted in Status, once each, and never fused: every
//    skeleton keeps the exact pose the good samples describe.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "nodes_test_support.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/imu_node.hpp"

namespace twistmocap::nodes::test {
namespace {

FusionNodeParams params_for(const Topics& t) {
  FusionNodeParams p;
  p.calibrator.still_duration_ns = 500'000'000;
  p.calibrator.settle_ns = 200'000'000;
  p.calibrator.min_samples = 15;
  p.imu_topic = t.imu;
  p.skeleton_topic = t.skeleton;
  p.calibration_topic = t.calibration;
  p.command_topic = t.command;
  p.status_topic = t.status;
  p.status_period_s = 0.2;
  return p;
}

class Health : public ::testing::TestWithParam<bus::Vendor> {};

TEST_P(Health, StoppedSensorIsFlaggedStaleWithinTheDeadlineWhileTheSkeletonKeepsItsRate) {
  const bus::Vendor v = GetParam();
  const Topics topics = Topics::unique();
  auto model = std::make_shared<const BodyModel>(make_body_model(1.75));
  std::shared_ptr<const MotionSource> motion = make_builtin_motion("upper_limb");
  auto imu_p = bus::make_participant(loopback(v, "stale_imu"));
  auto fusion_p = bus::make_participant(loopback(v, "stale_fusion"));
  Collector<bus::Skeleton> skeletons;
  Collector<bus::Status> statuses;
  auto sk_reader = fusion_p->make_reader<bus::Skeleton>(skeletons.options(topics.skeleton, bus::QosProfile::SkeletonReliable));
  auto st_reader = fusion_p->make_reader<bus::Status>(statuses.options(topics.status));
  FusionNode fusion(*fusion_p, *model, default_sensor_map(), params_for(topics));
  constexpr SensorId kStopped = 5;  // left forearm
  constexpr std::size_t kSeg = index(SegmentId::LeftForearm);
  ImuNodeParams ip;
  ip.source = ImuSource::Quaternion;
  ip.topic_name = topics.imu;
  ip.wait_for_readers = 1;
  ip.stop_sensor = kStopped;
  ip.stop_at_s = 1.0;
  ip.duration_s = 10.0;
  ImuNode imu(*imu_p, model, motion, make_mounts(*model, default_sensor_map(), Placement::Tidy), ip);
  fusion.start();
  imu.start();

  // A second of skeletons after the first stale one.
  ASSERT_TRUE(skeletons.wait_until(
      [](const auto& v) {
        std::size_t after = 0;
        bool seen = false;
        for (const auto& s : v) {
          seen |= s.segments[kSeg].stale;
          after += seen;
        }
        return after >= 40;
      },
      15s));
  ASSERT_TRUE(statuses.wait_until(
      [](const auto& v) {
        return !v.empty() && v.back().sensors[kSeg].stale && v.back().sensors[kSeg].deadline_missed >= 1;
      },
      10s))
      << "Status never showed the stopped sensor stale with a missed deadline";
  imu.stop();
  fusion.stop();

  const std::int64_t period = imu.period_ns();
  const std::int64_t last_sample = imu.motion_epoch_ns() + 40 * period - period;  // stamps k·25 ms, k < 40
  // From the first frame in which every sensor had reported: before that (a loaded start, some
  // first samples later than the frame's bounded wait) the not-yet-seen sensors are flagged too.
  auto all = skeletons.samples();
  const auto started = std::find_if(all.begin(), all.end(), [](const bus::Skeleton& s) {
    return s.fusion_state != bus::FusionState::WaitingForSensors;
  });
  all.erase(all.begin(), started);
  const bus::Skeleton* first_stale = nullptr;
  for (const auto& s : all)
    if (s.segments[kSeg].stale) {
      first_stale = &s;
      break;
    }
  ASSERT_NE(first_stale, nullptr);
  EXPECT_GT(first_stale->frame_stamp_ns, last_sample);
  EXPECT_LE(first_stale->frame_stamp_ns - last_sample, 100'000'000) << "stale flag later than the deadline";
  // The frame sequence has no holes and frame stamps advance by one period: 40 Hz throughout.
  for (std::size_t i = 1; i < all.size(); ++i) {
    EXPECT_EQ(all[i].frame_sequence, all[i - 1].frame_sequence + 1);
    EXPECT_EQ(all[i].frame_stamp_ns - all[i - 1].frame_stamp_ns, period);
  }
  // Only the stopped sensor's segment is stale, from then on.
  bool stale_seen = false;
  for (const auto& s : all) {
    stale_seen |= s.segments[kSeg].stale;
    EXPECT_EQ(s.segments[kSeg].stale, stale_seen);
    for (std::size_t k = 0; k < bus::kSegments; ++k) {
      if (k != kSeg) {
        EXPECT_FALSE(s.segments[k].stale) << "segment " << k;
      }
    }
  }
  const bus::Status st = statuses.samples().back();
  EXPECT_EQ(st.sensors[kSeg].sensor_id, kStopped);
  EXPECT_EQ(st.sensors[kSeg].last_sensor_stamp_ns, last_sample);
  EXPECT_TRUE(st.sensors[kSeg].alive) << "the writer lives on: a dead sensor, not a lost node";
  for (std::size_t k = 0; k < bus::kSegments; ++k) {
    if (k != kSeg) {
      EXPECT_FALSE(st.sensors[k].stale);
    }
  }
}

TEST_P(Health, BadSamplesAreCountedInStatusAndNeverFused) {
  const bus::Vendor v = GetParam();
  const Topics topics = Topics::unique();
  const BodyModel model = make_body_model(1.75);
  auto writer_p = bus::make_participant(loopback(v, "bad_writer"));
  auto fusion_p = bus::make_participant(loopback(v, "bad_fusion"));
  Collector<bus::Skeleton> skeletons;
  Collector<bus::Status> statuses;
  auto sk_reader = fusion_p->make_reader<bus::Skeleton>(skeletons.options(topics.skeleton, bus::QosProfile::SkeletonReliable));
  auto st_reader = fusion_p->make_reader<bus::Status>(statuses.options(topics.status));
  FusionNode fusion(*fusion_p, model, default_sensor_map(), params_for(topics));
  fusion.start();
  bus::WriterOptions wo;
  wo.topic_name = topics.imu;
  auto writer = writer_p->make_writer<bus::ImuSample>(wo);
  ASSERT_TRUE(writer->wait_for_matched(1, 10s));

  // The subject stands in the N-pose for 1 s, then in the T-pose; mounts are the identity, so
  // every sensor reports its segment's reference orientation.
  constexpr std::uint32_t kSubject = 3;
  const std::int64_t period = 25'000'000;
  const Eigen::Quaterniond wrong(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()));
  std::array<std::uint64_t, 16> seq{};
  std::int64_t tick = next_grid_point(realtime_ns() + 5'000'000, period);
  const std::int64_t start = tick;
  auto sample = [&](SensorId id, std::uint64_t n, std::int64_t stamp, const Eigen::Quaterniond& q) {
    bus::ImuSample s;
    s.subject_id = kSubject;
    s.sensor_id = id;
    s.sequence_number = n;
    s.sensor_stamp_ns = stamp;
    s.publish_stamp_ns = realtime_ns();
    s.earth_R_sensor = bus::to_wire(q);
    s.filter_flags = bus::filter_flag::initialized;
    return s;
  };
  auto calibrated = [](const std::vector<bus::Skeleton>& v) {
    return !v.empty() && v.back().calibrated;
  };
  bool injected = false;
  std::optional<std::int64_t> inject_after;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(tick - realtime_ns(), 0)));
    const CalibrationPose pose = tick - start < 1'000'000'000 ? CalibrationPose::NPose : CalibrationPose::TPose;
    for (SensorId id = 1; id <= 15; ++id)
      writer->write(sample(id, seq[id]++, tick, reference_orientation(pose, static_cast<SegmentId>(id - 1))));
    if (!injected && skeletons.wait_until(calibrated, 0ms)) {
      const std::int64_t now = realtime_ns();
      Eigen::Quaterniond nan = wrong;
      nan.x() = std::numeric_limits<double>::quiet_NaN();
      writer->write(sample(3, seq[3]++, tick + 1, nan));                        // NaN
      Eigen::Quaterniond twice = wrong;
      twice.coeffs() *= 2.0;
      writer->write(sample(4, seq[4]++, tick + 1, twice));                      // non-unit
      writer->write(sample(5, seq[5] - 1, tick + 1, wrong));                    // duplicate sequence number
      writer->write(sample(6, seq[6] - 2, tick - period, wrong));               // out of order
      writer->write(sample(7, seq[7] + 1000, now + 10'000'000'000, wrong));     // stamped 10 s ahead
      writer->write(sample(99, 0, tick, wrong));                                // unknown sensor
      injected = true;
      inject_after = tick;
    }
    if (inject_after && tick - *inject_after >= 500'000'000) break;
    tick += period;
  }
  ASSERT_TRUE(injected) << "never calibrated";
  ASSERT_TRUE(statuses.wait_until(
      [](const auto& v) { return !v.empty() && v.back().rejected_unknown_sensor >= 1 && v.back().sensors[6].rejected_future_stamp >= 1; },
      10s));
  fusion.stop();
  const bus::Status st = statuses.samples().back();
  EXPECT_EQ(st.subject_id, kSubject);
  EXPECT_EQ(st.sensors[2].rejected_nan, 1u);
  EXPECT_EQ(st.sensors[3].rejected_non_unit, 1u);
  EXPECT_EQ(st.sensors[4].rejected_sequence, 1u);
  EXPECT_EQ(st.sensors[5].rejected_sequence, 1u);
  EXPECT_EQ(st.sensors[6].rejected_future_stamp, 1u);
  EXPECT_EQ(st.rejected_unknown_sensor, 1u);
  for (std::size_t k = 0; k < bus::kSegments; ++k) {
    const auto& h = st.sensors[k];
    EXPECT_EQ(h.received, h.accepted + h.rejected_nan + h.rejected_non_unit + h.rejected_sequence +
                              h.rejected_future_stamp);
    if (k < 2 || k > 6) {
      EXPECT_EQ(h.received, h.accepted) << "segment " << k;
    }
  }

  // Every calibrated skeleton shows exactly the T-pose: the bad samples never entered.
  const IsbAngles truth = isb_angles(t_pose_rotations());
  std::size_t checked = 0, after_injection = 0;
  for (const auto& s : skeletons.samples()) {
    if (!s.calibrated) continue;
    ++checked;
    after_injection += s.frame_stamp_ns > *inject_after;
    for (std::size_t j = 0; j < bus::kJoints; ++j) {
      const IsbJointView t = isb_joint(truth, static_cast<JointId>(j));
      EXPECT_TRUE(s.joints[j].isb_valid);
      EXPECT_NEAR(s.joints[j].isb_first_deg, t.deg[0], 1e-6) << "joint " << j;
      EXPECT_NEAR(s.joints[j].isb_second_deg, t.deg[1], 1e-6) << "joint " << j;
      EXPECT_NEAR(s.joints[j].isb_third_deg, t.deg[2], 1e-6) << "joint " << j;
    }
    for (const auto& seg : s.segments) EXPECT_TRUE(seg.valid && !seg.stale);
  }
  EXPECT_GT(after_injection, 10u);
  EXPECT_GT(checked, after_injection);
}

INSTANTIATE_TEST_SUITE_P(Vendors, Health, ::testing::Values(bus::Vendor::FastDds, bus::Vendor::Cyclone),
                         [](const auto& info) { return std::string(bus::name(info.param)); });

}  // namespace
}  // namespace twistmocap::nodes::test
