// ROS 2 sensor_msgs/Imu from a real DDS writer (each vendor) into Ros2ImuInput (each vendor), on
// loopback: a topic of its own (ENU orientations, bit for bit), a shared topic split by frame_id
// (raw rates through the onboard filter; NED orientations turned into ENU), and bad messages
// counted and never handed on. The ROS-facing writer uses the ROS sensor-data QoS a ROS 2 IMU
// driver would (best effort, keep last 5), so samples may be lost: the test writes until enough
// have arrived, waiting on a condition between writes.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>

#include "nodes_test_support.hpp"
#include "support/fake_participant.hpp"
#include "support/posed_sensors.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/ros2_imu_input.hpp"

namespace twistmocap::nodes::test {
namespace {

struct Combo {
  bus::Vendor writer;
  bus::Vendor input;
};

std::string combo_name(const ::testing::TestParamInfo<Combo>& info) {
  return std::string(bus::name(info.param.writer)) + "_to_" + std::string(bus::name(info.param.input));
}

constexpr std::int64_t kBaseNs = 1'700'000'000'000'000'000;
constexpr std::int64_t kStepNs = 10'000'000;

bus::ros2::Time ros_time(std::int64_t ns) {
  return {static_cast<std::int32_t>(ns / 1'000'000'000), static_cast<std::uint32_t>(ns % 1'000'000'000)};
}

/// Message i of a sensor: orientation turning about a tilted axis; `raw`: no orientation.
bus::ros2::Imu message(int i, const std::string& frame_id, bool raw) {
  bus::ros2::Imu m;
  m.header.stamp = ros_time(kBaseNs + i * kStepNs);
  m.header.frame_id = frame_id;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.01 * i + 0.3, Eigen::Vector3d(0.2, -0.4, 1.0).normalized()));
  m.orientation = raw ? bus::Quaternion{0, 0, 0, 0} : bus::to_wire(q);
  if (raw) m.orientation_covariance[0] = -1.0;
  m.angular_velocity = {0.0, 0.0, 1.0};
  m.linear_acceleration = {0.0, 0.0, 9.81};
  return m;
}

Eigen::Quaterniond ned_of(const Eigen::Quaterniond& enu_R_sensor) {
  const Eigen::Matrix3d e = enu_R_sensor.toRotationMatrix();
  Eigen::Matrix3d n;
  n << e.row(1), e.row(0), -e.row(2);
  return Eigen::Quaterniond(n);
}

int index_of(std::int64_t stamp_ns) { return static_cast<int>((stamp_ns - kBaseNs) / kStepNs); }

class Ros2ImuOverDds : public ::testing::TestWithParam<Combo> {};

TEST_P(Ros2ImuOverDds, DriverMessagesBecomeSamplesAndBadOnesAreCounted) {
  static std::atomic<int> counter{0};
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string own = "/test_" + tag + "/pelvis/imu/data", shared = "/test_" + tag + "/legs/imu/data";
  io::Ros2ImuMap map;
  map.subject_id = 2;
  map.inputs.push_back({own, std::nullopt, 1, io::Ros2EarthFrame::Enu, "test:1"});
  map.inputs.push_back({shared, "thigh", 10, io::Ros2EarthFrame::Enu, "test:2"});
  map.inputs.push_back({shared, "shank", 11, io::Ros2EarthFrame::Ned, "test:3"});

  std::mutex mutex;
  std::condition_variable cv;
  std::map<SensorId, std::vector<bus::ImuSample>> got;
  auto p_in = bus::make_participant(loopback(GetParam().input, "ros2_imu_input"));
  auto p_out = bus::make_participant(loopback(GetParam().writer, "ros2_imu_driver"));
  Ros2ImuInput input(*p_in, map, FilterParams{}, [&](const bus::ImuSample& s) {
    {
      std::lock_guard lock(mutex);
      got[s.sensor_id].push_back(s);
    }
    cv.notify_all();
  });
  input.start();
  bus::WriterOptions wo;
  wo.qos = bus::QosProfile::Ros2SensorData;
  wo.topic_name = bus::ros2_dds_topic(own);
  auto w_own = p_out->make_writer<bus::ros2::Imu>(wo);
  wo.topic_name = bus::ros2_dds_topic(shared);
  auto w_shared = p_out->make_writer<bus::ros2::Imu>(wo);
  ASSERT_TRUE(w_own->wait_for_matched(1, 20s));
  ASSERT_TRUE(w_shared->wait_for_matched(1, 20s));

  auto enough = [&] {
    const Ros2ImuCounters c = input.counters();
    return got[1].size() >= 20 && got[10].size() >= 20 && got[11].size() >= 20 &&
           c.inputs[0].rejected[static_cast<std::size_t>(Ros2ImuRejection::NonFinite)] >= 1 &&
           c.topics[1].unmapped_frame_id >= 1;
  };
  const auto end = std::chrono::steady_clock::now() + 30s;
  bool done = false;
  for (int i = 1; !done && std::chrono::steady_clock::now() < end; ++i) {
    w_own->write(message(i, "pelvis_link", false));
    bus::ros2::Imu bad = message(i, "pelvis_link", false);
    bad.header.stamp = ros_time(kBaseNs + i * kStepNs + 1);
    bad.orientation.y = std::numeric_limits<double>::quiet_NaN();
    w_own->write(bad);
    w_shared->write(message(i, "thigh", true));
    bus::ros2::Imu shank = message(i, "shank", false);
    shank.orientation = bus::to_wire(ned_of(bus::to_eigen(shank.orientation)));
    w_shared->write(shank);
    w_shared->write(message(i, "foot", false));  // not mapped
    std::unique_lock lock(mutex);
    done = cv.wait_for(lock, 20ms, enough);
  }
  input.stop();
  ASSERT_TRUE(done) << describe(input.counters());

  std::lock_guard lock(mutex);
  for (const auto& [sensor, samples] : got) {
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const bus::ImuSample& s = samples[k];
      EXPECT_EQ(s.subject_id, 2u);
      EXPECT_EQ(s.sequence_number, k) << "sensor " << sensor;  // +1 per accepted message
      EXPECT_EQ((s.sensor_stamp_ns - kBaseNs) % kStepNs, 0) << "a bad message (stamp +1 ns) got through";
      if (k > 0) {
        EXPECT_GT(s.sensor_stamp_ns, samples[k - 1].sensor_stamp_ns);
      }
      const bus::ros2::Imu sent = message(index_of(s.sensor_stamp_ns), "", sensor == 10);
      if (sensor == 1) {
        EXPECT_EQ(s.earth_R_sensor, sent.orientation);  // bit for bit
      }
      if (sensor == 11) {
        EXPECT_LT(bus::to_eigen(s.earth_R_sensor).angularDistance(bus::to_eigen(sent.orientation)), 1e-12);
      }
      if (sensor == 10) {
        EXPECT_TRUE(s.filter_flags & bus::filter_flag::initialized);
        EXPECT_EQ(s.gyro_rad_s, sent.angular_velocity);
      }
    }
  }
  const Ros2ImuCounters c = input.counters();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.inputs[i].accepted, got[c.inputs[i].sensor].size());
    EXPECT_EQ(c.inputs[i].received, c.inputs[i].accepted + c.inputs[i].rejected_total());
  }
  EXPECT_EQ(c.inputs[0].rejected_total(), c.inputs[0].rejected[static_cast<std::size_t>(Ros2ImuRejection::NonFinite)]);
}

TEST_P(Ros2ImuOverDds, DriverOrientationsReachTheSkeleton) {
  // Fifteen IMUs of one driver on one topic (told apart by frame_id) hold the calibration poses and
  // then a 45° left elbow flexion; the fusion node (fake bus, manual clock: only the ROS messages
  // cross DDS) calibrates and publishes the elbow at 45°, as with our own samples in
  // fusion_node_test.
  static std::atomic<int> counter{0};
  const std::string topic = "/test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "/imu/data";
  const BodyModel model = make_body_model(1.75);
  const std::vector<SensorMount> mounts = make_mounts(model, default_sensor_map(), Placement::Random, 5);
  io::Ros2ImuMap map;
  for (const auto& m : mounts)
    map.inputs.push_back({topic, "imu_" + std::to_string(m.sensor), m.sensor, io::Ros2EarthFrame::Enu, ""});

  twistmocap::test::FakeParticipant fusion_bus;
  // One clock for the driver's stamps, the input's receive stamps and the fusion (the input's
  // worker reads it): a fusion on the test's time but receive stamps of the wall clock would be
  // a sender years off, whose stamps the fusion maps onto its own clock (time-sync.md).
  std::atomic<std::int64_t> now = kBaseNs;
  FusionNodeParams fp;
  fp.calibrator = twistmocap::test::quick_calibrator();
  FusionNode fusion(fusion_bus, model, default_sensor_map(), fp, [&] { return now.load(); });
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<bus::ImuSample> pending;  // from the input's worker, offered on this thread
  auto p_in = bus::make_participant(loopback(GetParam().input, "ros2_imu_input"));
  auto p_out = bus::make_participant(loopback(GetParam().writer, "ros2_imu_driver"));
  Ros2ImuInput input(
      *p_in, map, FilterParams{},
      [&](const bus::ImuSample& s) {
        {
          std::lock_guard lock(mutex);
          pending.push_back(s);
        }
        cv.notify_all();
      },
      [&] { return now.load(); });
  input.start();
  bus::WriterOptions wo;
  wo.qos = bus::QosProfile::Ros2SensorData;
  wo.topic_name = bus::ros2_dds_topic(topic);
  auto writer = p_out->make_writer<bus::ros2::Imu>(wo);
  ASSERT_TRUE(writer->wait_for_matched(1, 20s));

  std::size_t lost = 0;
  auto hold = [&](const twistmocap::test::SegmentOrientations& pose, int ticks) {
    for (int k = 0; k < ticks; ++k) {
      for (const auto& m : mounts) {
        bus::ros2::Imu msg;
        msg.header.stamp = ros_time(now);
        msg.header.frame_id = "imu_" + std::to_string(m.sensor);
        msg.orientation = bus::to_wire(twistmocap::test::earth_R_sensor(m, pose));
        writer->write(msg);
      }
      std::vector<bus::ImuSample> batch;
      {
        std::unique_lock lock(mutex);
        if (!cv.wait_for(lock, 500ms, [&] { return pending.size() >= mounts.size(); })) ++lost;
        batch.swap(pending);
      }
      for (const auto& s : batch) fusion.offer(s);
      fusion.spin_once();
      now += 25'000'000;
    }
  };
  hold(twistmocap::test::reference_pose(CalibrationPose::NPose), 60);
  hold(twistmocap::test::reference_pose(CalibrationPose::TPose), 60);
  hold(twistmocap::test::reference_pose(CalibrationPose::NPose), 10);
  hold(twistmocap::test::left_elbow_flexed(45.0), 20);
  input.stop();

  EXPECT_LT(lost, 10u) << "ticks with lost messages (best effort on loopback)";
  const auto& skeletons = fusion_bus.written<bus::Skeleton>();
  ASSERT_FALSE(skeletons.empty());
  const bus::Skeleton& last = skeletons.back();
  EXPECT_TRUE(last.calibrated);
  EXPECT_EQ(last.fusion_state, bus::FusionState::Tracking);
  EXPECT_NEAR(last.joints[index(JointId::LeftElbow)].isb_first_deg, 45.0, 1e-5);
  EXPECT_NEAR(last.joints[index(JointId::RightElbow)].isb_first_deg, 0.0, 1e-5);
  EXPECT_NEAR(last.joints[index(JointId::LeftKnee)].isb_first_deg, 0.0, 1e-5);
  const Ros2ImuCounters c = input.counters();
  for (const auto& in : c.inputs) EXPECT_EQ(in.rejected_total(), 0u) << describe(c);
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, Ros2ImuOverDds,
                         ::testing::Values(Combo{bus::Vendor::FastDds, bus::Vendor::FastDds},
                                           Combo{bus::Vendor::Cyclone, bus::Vendor::Cyclone},
                                           Combo{bus::Vendor::FastDds, bus::Vendor::Cyclone},
                                           Combo{bus::Vendor::Cyclone, bus::Vendor::FastDds}),
                         combo_name);

}  // namespace
}  // namespace twistmocap::nodes::test
