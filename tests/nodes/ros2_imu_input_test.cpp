// ROS 2 sensor_msgs/Imu as sensors (issue 9, "In") on a fake bus (tests/support/fake_participant.hpp):
// - the conversion on its own: ENU passed bit for bit, NED turned into ENU (checked against an
//   independently built NED orientation and against gravity), ROS stamps;
// - a simulated moving subject published as ROS messages through Ros2ImuInput into the fusion node:
//   ENU orientations give the same skeletons as our own ImuSamples with those orientations, NED
//   ones the same angles as ENU, orientation-less raw messages (onboard 6D filter) angles close to
//   the simulated truth;
// - every kind of bad message counted by reason and never handed on;
// - the worker thread, and the reader per distinct topic under its DDS name.
// No DDS, no sleeps: a manual clock, spin_once(), and a condition variable for the worker.

#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>

#include "support/fake_participant.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/ros2_imu_input.hpp"

namespace twistmocap::nodes {
namespace {

using bus::ros2::Imu;

constexpr std::int64_t kBaseNs = 1'700'000'000'000'000'000;  // ROS time of the motion's t = 0
constexpr std::int64_t kLatencyNs = 1'000'000;

bus::ros2::Time ros_time(std::int64_t ns) {
  return {static_cast<std::int32_t>(ns / 1'000'000'000), static_cast<std::uint32_t>(ns % 1'000'000'000)};
}

Imu orientation_message(const Eigen::Quaterniond& q, std::int64_t stamp_ns, const std::string& frame_id = "imu") {
  Imu m;
  m.header.stamp = ros_time(stamp_ns);
  m.header.frame_id = frame_id;
  m.orientation = bus::to_wire(q);
  m.angular_velocity = {0.1, -0.2, 0.3};
  m.linear_acceleration = {0.0, 0.0, 9.81};
  return m;
}

Imu raw_message(const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc, std::int64_t stamp_ns,
                const std::string& frame_id = "imu") {
  Imu m;
  m.header.stamp = ros_time(stamp_ns);
  m.header.frame_id = frame_id;
  m.orientation = {0.0, 0.0, 0.0, 0.0};  // REP 145: zero when there is none; must be ignored
  m.orientation_covariance[0] = -1.0;
  m.angular_velocity = bus::to_wire(gyro);
  m.linear_acceleration = bus::to_wire(acc);
  return m;
}

/// The NED orientation of the same sensor, built on the matrix: NED coordinates of a vector are
/// (north, east, down) = (y, x, −z) of its ENU coordinates, row by row.
Eigen::Quaterniond ned_from_enu_by_rows(const Eigen::Quaterniond& enu_R_sensor) {
  const Eigen::Matrix3d e = enu_R_sensor.toRotationMatrix();
  Eigen::Matrix3d n;
  n.row(0) = e.row(1);
  n.row(1) = e.row(0);
  n.row(2) = -e.row(2);
  return Eigen::Quaterniond(n);
}

// --- conversion --------------------------------------------------------------------------

TEST(Ros2ImuConversion, NedToEnuMapsNorthEastDownAndGravityPointsDown) {
  const Eigen::Quaterniond r = enu_R_ned();
  EXPECT_LT((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);   // north → y
  EXPECT_LT((r * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-15);   // east → x
  EXPECT_LT((r * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm(), 1e-15);   // down → −z
  // A sensor at rest in some orientation: its accelerometer reads the specific force +g·up in its
  // own frame. Through the converted NED orientation that is +z in our earth frame (gravity −z).
  const Eigen::Quaterniond enu_R_sensor =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())).normalized();
  const Eigen::Vector3d acc_sensor = enu_R_sensor.conjugate() * Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Quaterniond ned_R_sensor = ned_from_enu_by_rows(enu_R_sensor);
  EXPECT_LT((ned_R_sensor * acc_sensor - Eigen::Vector3d(0, 0, -9.81)).norm(), 1e-12);  // NED: up is −z
  const Eigen::Quaterniond converted = to_enu(ned_R_sensor, io::Ros2EarthFrame::Ned);
  EXPECT_LT((converted * acc_sensor - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-12);
  EXPECT_LT(converted.angularDistance(enu_R_sensor), 1e-12);
}

TEST(Ros2ImuConversion, StampsAreSecondsTimesTenToTheNinePlusNanoseconds) {
  EXPECT_EQ(checked_stamp_ns({12, 345}), 12'000'000'345);
  EXPECT_EQ(checked_stamp_ns({2'000'000'000, 999'999'999}), 2'000'000'000'999'999'999);
  EXPECT_FALSE(checked_stamp_ns({12, 1'000'000'000}));
  EXPECT_FALSE(checked_stamp_ns({-1, 0}));
}

TEST(Ros2ImuConversion, EnuOrientationAndRawFieldsArePassedBitForBit) {
  Ros2ImuConverter c(4, 9, io::Ros2EarthFrame::Enu, FilterParams{});
  Imu m = orientation_message(Eigen::Quaterniond(0.3, -0.5, 0.1, 0.8).normalized(), 5'000'000'123);
  m.orientation.w += 3e-3;  // within the tolerance: not renormalised either
  const auto r = c.convert(m, 77);
  ASSERT_TRUE(std::holds_alternative<bus::ImuSample>(r));
  const auto& s = std::get<bus::ImuSample>(r);
  EXPECT_EQ(s.subject_id, 4u);
  EXPECT_EQ(s.sensor_id, 9u);
  EXPECT_EQ(s.sequence_number, 0u);
  EXPECT_EQ(s.sensor_stamp_ns, 5'000'000'123);
  EXPECT_EQ(s.publish_stamp_ns, 77);
  EXPECT_EQ(s.earth_R_sensor, m.orientation);
  EXPECT_EQ(s.filter_flags, 0u);
  EXPECT_TRUE(s.has_gyro && s.has_acc && !s.has_mag);
  EXPECT_EQ(s.gyro_rad_s, m.angular_velocity);
  EXPECT_EQ(s.acc_m_s2, m.linear_acceleration);
  // Rates marked "not estimated" are not passed on.
  m.header.stamp.nanosec += 1;
  m.angular_velocity_covariance[0] = -1.0;
  m.angular_velocity.x = std::numeric_limits<double>::quiet_NaN();  // unused, so not a reason to reject
  const auto r2 = c.convert(m, 78);
  ASSERT_TRUE(std::holds_alternative<bus::ImuSample>(r2));
  EXPECT_FALSE(std::get<bus::ImuSample>(r2).has_gyro);
  EXPECT_EQ(std::get<bus::ImuSample>(r2).sequence_number, 1u);
}

TEST(Ros2ImuConversion, RawPathIntegratesTheGyroOverTheStampsAndNotAcrossAPause) {
  Ros2ImuConverter c(1, 1, io::Ros2EarthFrame::Enu, FilterParams{});
  const Eigen::Vector3d up(0, 0, 9.81), yaw_rate(0, 0, 0.5);
  auto orientation = [&](std::int64_t t, const Eigen::Vector3d& gyro) {
    const auto r = c.convert(raw_message(gyro, up, t), 0);
    EXPECT_TRUE(std::holds_alternative<bus::ImuSample>(r));
    const auto& s = std::get<bus::ImuSample>(r);
    EXPECT_TRUE(s.filter_flags & bus::filter_flag::initialized);
    EXPECT_TRUE(s.has_gyro && s.has_acc);
    EXPECT_EQ(s.gyro_rad_s, bus::to_wire(gyro));
    return bus::to_eigen(s.earth_R_sensor);
  };
  const Eigen::Quaterniond q0 = orientation(1'000'000'000, Eigen::Vector3d::Zero());
  // 0.1 s later at 0.5 rad/s about the vertical: the heading turns by 0.05 rad (dt from the stamps).
  const Eigen::Quaterniond q1 = orientation(1'100'000'000, yaw_rate);
  EXPECT_NEAR(q1.angularDistance(q0), 0.05, 1e-3);
  // After a 5 s pause the gyro is integrated over kRos2MaxFilterDtS only, not 5 s.
  const Eigen::Quaterniond q2 = orientation(6'100'000'000, yaw_rate);
  EXPECT_NEAR(q2.angularDistance(q1), 0.5 * kRos2MaxFilterDtS, 1e-3);
}

// --- a moving subject through the fusion ----------------------------------------------------

FusionNodeParams fusion_params() {
  FusionNodeParams p;
  p.calibrator.still_duration_ns = 500'000'000;
  p.calibrator.settle_ns = 500'000'000;
  p.calibrator.min_samples = 15;
  return p;
}

struct Simulation {
  BodyModel model = make_body_model(1.75);
  std::unique_ptr<MotionSource> motion;
  std::vector<SensorMount> mounts = make_mounts(model, default_sensor_map(), Placement::Random, 3);
  ImuRecording rec;
  Simulation() {
    BuiltinMotionParams mp;
    mp.still_start_s = 1.0;
    mp.calibration_still_s = 1.5;
    mp.speed = 2.0;
    mp.start_position_m.z() = standing_root_height(model);
    motion = make_builtin_motion("full_body", mp);
    ImuSimParams ip;
    ip.rate_hz = 100.0;
    ip.end_s = std::min(12.0, motion->duration_s());
    rec = simulate_imus(model, *motion, mounts, ip);
  }
  std::size_t steps() const { return rec.sensors.front().t_ns.size(); }
};

const Simulation& simulation() {
  static const Simulation s;
  return s;
}

/// Sensors 1–7 on a topic each, 8–15 on one shared topic told apart by frame_id.
io::Ros2ImuMap ros_map(io::Ros2EarthFrame frame) {
  io::Ros2ImuMap m;
  m.subject_id = 1;
  for (const auto& mount : simulation().mounts) {
    io::Ros2ImuInputSpec in;
    in.sensor = mount.sensor;
    in.earth_frame = frame;
    if (mount.sensor <= 7) {
      in.topic = "/imu" + std::to_string(mount.sensor) + "/imu/data";
    } else {
      in.topic = "/body/imu/data";
      in.frame_id = "imu_" + std::to_string(mount.sensor);
    }
    m.inputs.push_back(in);
  }
  return m;
}

std::string dds_topic_of(SensorId id) {
  return id <= 7 ? "rt/imu" + std::to_string(id) + "/imu/data" : "rt/body/imu/data";
}
std::string frame_of(SensorId id) { return id <= 7 ? "driver_frame" : "imu_" + std::to_string(id); }

enum class Feed { OwnSamples, RosEnu, RosNed, RosRaw, RosRawOwnHeadings };

/// The fusion node on a fake bus, fed one way with the simulation, on a manual clock.
struct FusionRun {
  test::FakeParticipant bus;
  std::int64_t now = kBaseNs;
  FusionNode fusion;
  std::unique_ptr<Ros2ImuInput> input;

  explicit FusionRun(Feed feed) : fusion(bus, simulation().model, default_sensor_map(), fusion_params(), [this] { return now; }) {
    const Simulation& sim = simulation();
    if (feed != Feed::OwnSamples)
      input = std::make_unique<Ros2ImuInput>(
          bus, ros_map(feed == Feed::RosNed ? io::Ros2EarthFrame::Ned : io::Ros2EarthFrame::Enu), FilterParams{},
          [this](const bus::ImuSample& s) { fusion.offer(s); }, [this] { return now; });
    if (feed == Feed::RosRaw) common_start();
    for (std::size_t k = 0; k < sim.steps(); ++k) {
      const std::int64_t stamp = kBaseNs + sim.rec.sensors.front().t_ns[k];
      now = stamp + kLatencyNs;
      for (const SensorRecording& r : sim.rec.sensors) {
        const SensorId id = r.mount.sensor;
        switch (feed) {
          case Feed::OwnSamples: {
            bus::ImuSample s;
            s.subject_id = 1;
            s.sensor_id = id;
            s.sequence_number = k;
            s.sensor_stamp_ns = stamp;
            s.publish_stamp_ns = now;
            s.earth_R_sensor = bus::to_wire(r.earth_R_sensor[k]);
            s.filter_flags = bus::filter_flag::initialized;
            fusion.offer(s);
            break;
          }
          case Feed::RosEnu: bus.deliver(orientation_message(r.earth_R_sensor[k], stamp, frame_of(id)), dds_topic_of(id)); break;
          case Feed::RosNed:
            bus.deliver(orientation_message(ned_from_enu_by_rows(r.earth_R_sensor[k]), stamp, frame_of(id)), dds_topic_of(id));
            break;
          case Feed::RosRaw:
          case Feed::RosRawOwnHeadings: bus.deliver(raw_message(r.gyro_rad_s[k], r.acc_m_s2[k], stamp, frame_of(id)), dds_topic_of(id)); break;
        }
      }
      if (input) input->spin_once();
      fusion.spin_once();
    }
  }
  const std::vector<bus::Skeleton>& skeletons() { return bus.written<bus::Skeleton>(); }

  /// 6D filters have no common heading. Like the paper's q_I step, every IMU starts level in one
  /// orientation (world axes: the filters initialise with one earth frame), then turns in 1 s at a
  /// constant rate into its place on the body, where the motion's still start finds it.
  void common_start() {
    const Simulation& sim = simulation();
    constexpr int kSteps = 100;
    constexpr std::int64_t kDt = 10'000'000;
    for (int k = 0; k <= kSteps; ++k) {
      const std::int64_t stamp = kBaseNs - kDt - (kSteps - k) * kDt;
      now = stamp + kLatencyNs;
      for (const SensorRecording& r : sim.rec.sensors) {
        const Eigen::AngleAxisd to_mount(r.mount.world_R_earth * r.earth_R_sensor.front());
        const Eigen::Vector3d phi = to_mount.angle() * to_mount.axis();
        const Eigen::Quaterniond world_R_sensor(Eigen::AngleAxisd(to_mount.angle() * k / kSteps, to_mount.axis()));
        const Eigen::Vector3d gyro = k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(phi / (kSteps * 1e-9 * kDt));
        const Eigen::Vector3d acc = world_R_sensor.conjugate() * Eigen::Vector3d(0, 0, 9.81);
        bus.deliver(raw_message(gyro, acc, stamp, frame_of(r.mount.sensor)), dds_topic_of(r.mount.sensor));
      }
      input->spin_once();
      fusion.spin_once();
    }
  }
};

struct TruthError {
  std::size_t compared = 0;
  double max_deg = 0.0;
  double rms_deg = 0.0;
  double max_shoulder_elevation_deg = 0.0;  ///< of the truth: the compared frames must hold motion
};

/// The tracking skeletons against the motion's own joint rotations at the frame time [deg].
TruthError truth_error(const std::vector<bus::Skeleton>& skeletons) {
  const Simulation& sim = simulation();
  TruthError e;
  double sum2 = 0.0;
  std::size_t n = 0;
  for (const auto& s : skeletons) {
    if (!s.calibrated || s.fusion_state != bus::FusionState::Tracking) continue;
    const BodyState truth = sim.motion->state(static_cast<double>(s.frame_stamp_ns - kBaseNs) * 1e-9);
    const IsbAngles isb = isb_angles(truth.parent_R_child);
    // Every joint's rotation (parent_R_child from the published segment orientations) against the
    // truth: the angle of the difference, free of the ISB sequences' gimbal locks (arms down).
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointId joint = static_cast<JointId>(j);
      const Eigen::Quaterniond parent_R_child = bus::to_eigen(s.segments[index(parent(joint))].world_R_segment).conjugate() *
                                                bus::to_eigen(s.segments[index(child(joint))].world_R_segment);
      const double d = parent_R_child.angularDistance(truth.parent_R_child[j]) * 180.0 / 3.14159265358979323846;
      e.max_deg = std::max(e.max_deg, d);
      sum2 += d * d;
      ++n;
    }
    e.max_shoulder_elevation_deg = std::max(e.max_shoulder_elevation_deg, isb.left_shoulder.elevation_deg);
    ++e.compared;
  }
  e.rms_deg = n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  return e;
}

/// Largest difference of any angle of any joint between two runs' skeletons, frame by frame.
double max_angle_difference(const std::vector<bus::Skeleton>& a, const std::vector<bus::Skeleton>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    EXPECT_EQ(a[k].frame_stamp_ns, b[k].frame_stamp_ns);
    EXPECT_EQ(a[k].fusion_state, b[k].fusion_state);
    for (std::size_t j = 0; j < bus::kJoints; ++j) {
      const auto &x = a[k].joints[j], &y = b[k].joints[j];
      EXPECT_EQ(x.isb_valid, y.isb_valid);
      for (double d : {x.isb_first_deg - y.isb_first_deg, x.isb_second_deg - y.isb_second_deg,
                       x.isb_third_deg - y.isb_third_deg, x.inter_segment_deg - y.inter_segment_deg,
                       x.twist_angle_deg - y.twist_angle_deg})
        worst = std::max(worst, std::abs(d));
    }
  }
  return worst;
}

void expect_all_accepted(const Ros2ImuInput& input) {
  const Ros2ImuCounters c = input.counters();
  ASSERT_EQ(c.inputs.size(), 15u);
  for (const auto& in : c.inputs) {
    EXPECT_GE(in.received, simulation().steps()) << "sensor " << in.sensor;
    EXPECT_EQ(in.accepted, in.received) << "sensor " << in.sensor << ": " << describe(c);
  }
  ASSERT_EQ(c.topics.size(), 8u);  // 7 own + 1 shared
  for (const auto& t : c.topics) EXPECT_EQ(t.unmapped_frame_id, 0u);
}

class ThroughFusion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { own_ = new FusionRun(Feed::OwnSamples); }
  static void TearDownTestSuite() { delete own_; }
  static inline FusionRun* own_ = nullptr;
};

TEST_F(ThroughFusion, OwnSamplesMatchTheTruth) {
  const TruthError e = truth_error(own_->skeletons());
  std::printf("own samples: %zu frames, max %.4f deg, rms %.4f deg\n", e.compared, e.max_deg, e.rms_deg);
  EXPECT_GT(e.compared, 150u);
  EXPECT_GT(e.max_shoulder_elevation_deg, 30.0);
  EXPECT_LT(e.max_deg, 0.05);
}

TEST_F(ThroughFusion, EnuMessagesGiveTheSameSkeletonsAsOurOwnSamples) {
  FusionRun ros(Feed::RosEnu);
  expect_all_accepted(*ros.input);
  ASSERT_GT(truth_error(ros.skeletons()).compared, 150u);
  EXPECT_LE(max_angle_difference(ros.skeletons(), own_->skeletons()), 1e-12);
}

TEST_F(ThroughFusion, NedMessagesGiveTheSameAnglesAsEnu) {
  FusionRun ned(Feed::RosNed);
  expect_all_accepted(*ned.input);
  FusionRun enu(Feed::RosEnu);
  ASSERT_GT(truth_error(ned.skeletons()).compared, 150u);
  EXPECT_LE(max_angle_difference(ned.skeletons(), enu.skeletons()), 1e-9);
}

TEST_F(ThroughFusion, RawMessagesThroughTheOnboardFilterGiveAnglesCloseToTheTruth) {
  FusionRun raw(Feed::RosRaw);
  expect_all_accepted(*raw.input);
  const TruthError e = truth_error(raw.skeletons());
  std::printf("raw 6D: %zu frames, max %.3f deg, rms %.3f deg\n", e.compared, e.max_deg, e.rms_deg);
  EXPECT_GT(e.compared, 150u);
  EXPECT_GT(e.max_shoulder_elevation_deg, 30.0);
  // Noise-free readings: the error is the filter's tilt error under the motion's accelerations
  // (up to ~0.4° per sensor here; measured: max 0.44°, rms 0.14° over all joints, against < 0.05°
  // with the true orientations above). Bounds with a ~2× margin.
  EXPECT_LT(e.max_deg, 1.0);
  EXPECT_LT(e.rms_deg, 0.3);
}

TEST_F(ThroughFusion, RawMessagesWithoutACommonStartAreNeverCalibrated) {
  // Each 6D filter's heading is its own: the two-pose calibration finds no common facing and the
  // fusion keeps calibrating instead of publishing wrong angles (docs/body-model.md, ROS 2 IMU inputs).
  FusionRun raw(Feed::RosRawOwnHeadings);
  expect_all_accepted(*raw.input);
  ASSERT_FALSE(raw.skeletons().empty());
  EXPECT_EQ(truth_error(raw.skeletons()).compared, 0u);
  EXPECT_TRUE(raw.bus.written<bus::Calibration>().empty());
}

// --- bad messages, routing, threading --------------------------------------------------------

/// One input on a topic of its own (sensor 1) and two on a shared topic (sensors 2, 3).
io::Ros2ImuMap small_map() {
  io::Ros2ImuMap m;
  m.subject_id = 5;
  m.inputs.push_back({"/pelvis/imu/data", std::nullopt, 1, io::Ros2EarthFrame::Enu, "m.yaml:3"});
  m.inputs.push_back({"/legs/imu/data", "thigh", 2, io::Ros2EarthFrame::Ned, "m.yaml:5"});
  m.inputs.push_back({"/legs/imu/data", "shank", 3, io::Ros2EarthFrame::Enu, "m.yaml:8"});
  return m;
}

struct SmallRig {
  test::FakeParticipant bus;
  std::int64_t now = 1'000;
  std::vector<bus::ImuSample> got;
  Ros2ImuInput input{bus, small_map(), FilterParams{}, [this](const bus::ImuSample& s) { got.push_back(s); },
                     [this] { return now; }};
  void send(const Imu& m, const std::string& topic = "rt/pelvis/imu/data") {
    bus.deliver(m, topic);
    input.spin_once();
  }
};

TEST(Ros2ImuInput, OneReaderPerDistinctTopicUnderItsDdsName) {
  SmallRig rig;
  EXPECT_EQ(rig.bus.readers<Imu>("rt/pelvis/imu/data"), 1u);
  EXPECT_EQ(rig.bus.readers<Imu>("rt/legs/imu/data"), 1u);
  const Ros2ImuCounters c = rig.input.counters();
  ASSERT_EQ(c.topics.size(), 2u);
  EXPECT_EQ(c.topics[0].dds_topic, "rt/pelvis/imu/data");
  EXPECT_EQ(c.topics[1].dds_topic, "rt/legs/imu/data");
}

TEST(Ros2ImuInput, ATopicBreakingTheRosNameRulesNamesTheMapEntry) {
  test::FakeParticipant bus;
  io::Ros2ImuMap m = small_map();
  m.inputs[1].topic = "/legs/2imu";
  m.inputs.pop_back();
  try {
    Ros2ImuInput input(bus, m, FilterParams{}, [](const bus::ImuSample&) {});
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("m.yaml:5"), std::string::npos) << what;
    EXPECT_NE(what.find("/legs/2imu"), std::string::npos) << what;
  }
}

TEST(Ros2ImuInput, SharedTopicIsSplitByFrameIdAndNedIsTurnedIntoEnu) {
  SmallRig rig;
  const Eigen::Quaterniond enu_R_sensor(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, 1, -0.2).normalized()));
  rig.send(orientation_message(ned_from_enu_by_rows(enu_R_sensor), 2'000, "thigh"), "rt/legs/imu/data");
  rig.send(orientation_message(enu_R_sensor, 2'000, "shank"), "rt/legs/imu/data");
  rig.send(orientation_message(enu_R_sensor, 2'000, "foot"), "rt/legs/imu/data");  // not mapped
  ASSERT_EQ(rig.got.size(), 2u);
  EXPECT_EQ(rig.got[0].sensor_id, 2u);
  EXPECT_EQ(rig.got[0].subject_id, 5u);
  EXPECT_LT(bus::to_eigen(rig.got[0].earth_R_sensor).angularDistance(enu_R_sensor), 1e-12);
  EXPECT_EQ(rig.got[1].sensor_id, 3u);
  EXPECT_EQ(rig.got[1].earth_R_sensor, bus::to_wire(enu_R_sensor));
  const Ros2ImuCounters c = rig.input.counters();
  EXPECT_EQ(c.topics[1].received, 3u);
  EXPECT_EQ(c.topics[1].unmapped_frame_id, 1u);
  EXPECT_EQ(c.inputs[1].accepted, 1u);
  EXPECT_EQ(c.inputs[2].accepted, 1u);
  EXPECT_NE(describe(c).find("1 with an unmapped frame_id"), std::string::npos) << describe(c);
}

TEST(Ros2ImuInput, EveryBadMessageIsCountedByReasonAndNeverHandedOn) {
  SmallRig rig;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> good_stamps;
  auto good = [&](std::int64_t t) {
    rig.send(orientation_message(q, t));
    good_stamps.push_back(t);
  };
  good(10'000);
  {
    Imu m = orientation_message(q, 20'000);
    m.header.stamp.nanosec = 1'000'000'000;
    rig.send(m);  // BadStamp
    m.header.stamp = {-1, 0};
    rig.send(m);  // BadStamp
  }
  {
    Imu m = orientation_message(q, 20'000);
    m.orientation.x = nan;
    rig.send(m);  // NonFinite orientation
    m = orientation_message(q, 20'000);
    m.angular_velocity.z = inf;
    rig.send(m);  // NonFinite gyro, used since its covariance is not -1
    m = raw_message({0, 0, 0}, {0, nan, 9.81}, 20'000);
    rig.send(m);  // NonFinite acc
  }
  {
    Imu m = orientation_message(q, 20'000);
    m.orientation = {1.02, 0.0, 0.0, 0.0};
    rig.send(m);  // NonUnit, above the tolerance
    m.orientation = {0.0, 0.0, 0.0, 0.0};
    rig.send(m);  // NonUnit: the zero quaternion
  }
  {
    Imu m = raw_message({0, 0, 0}, {0, 0, 9.81}, 20'000);
    m.angular_velocity_covariance[0] = -1.0;
    rig.send(m);  // NoData: neither orientation nor both rates
  }
  rig.send(orientation_message(q, 10'000));  // OutOfOrder: equal stamp
  rig.send(orientation_message(q, 9'999));   // OutOfOrder: older
  rig.send(raw_message({0, 0, 0}, {0, 0, 0}, 20'000));  // FilterRejected: zero acceleration
  good(20'000);
  rig.send(orientation_message(q, 30'000, "any"), "rt/legs/imu/data");  // UnmappedFrameId (per topic)
  good(30'000);

  using R = Ros2ImuRejection;
  const Ros2ImuInputCounters c = rig.input.counters().inputs[0];
  EXPECT_EQ(c.received, 14u);
  EXPECT_EQ(c.accepted, 3u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::BadStamp)], 2u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::NonFinite)], 3u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::NonUnitOrientation)], 2u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::NoData)], 1u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::OutOfOrder)], 2u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::FilterRejected)], 1u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(R::UnmappedFrameId)], 0u);
  EXPECT_EQ(c.rejected_total(), 11u);
  EXPECT_EQ(c.rejected_total() + c.accepted, c.received);
  EXPECT_EQ(rig.input.counters().topics[1].unmapped_frame_id, 1u);
  // Only the good ones reached the sink, numbered without gaps.
  ASSERT_EQ(rig.got.size(), good_stamps.size());
  for (std::size_t i = 0; i < rig.got.size(); ++i) {
    EXPECT_EQ(rig.got[i].sensor_stamp_ns, good_stamps[i]);
    EXPECT_EQ(rig.got[i].sequence_number, i);
    EXPECT_EQ(rig.got[i].earth_R_sensor, bus::to_wire(q));
  }
  const std::string log = describe(rig.input.counters());
  EXPECT_NE(log.find("sensor 1: 14 received, 3 accepted, 2 bad stamp, 3 non-finite value, 2 non-unit orientation"),
            std::string::npos)
      << log;
}

TEST(Ros2ImuInput, BadMessagesNeverReachTheFusion) {
  // The same bad messages into a fusion node: none is offered, so its own rejection counters
  // stay at zero (no double counting) while the good ones are fused.
  test::FakeParticipant bus;
  std::int64_t now = 10'000'000'000;
  FusionNode fusion(bus, make_body_model(1.75), default_sensor_map(), fusion_params(), [&] { return now; });
  io::Ros2ImuMap m;
  m.inputs.push_back({"/pelvis/imu/data", std::nullopt, 1, io::Ros2EarthFrame::Enu, ""});
  Ros2ImuInput input(bus, m, FilterParams{}, [&](const bus::ImuSample& s) { fusion.offer(s); }, [&] { return now; });
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 10; ++k) {
    Imu good = orientation_message(q, now);
    Imu bad = good;
    bad.orientation.w = 1.5;
    bus.deliver(good, "rt/pelvis/imu/data");
    bus.deliver(bad, "rt/pelvis/imu/data");  // same stamp and non-unit
    input.spin_once();
    fusion.spin_once();
    now += 25'000'000;
  }
  const FusionCounters fc = fusion.counters();
  ASSERT_EQ(fc.subjects.count(1), 1u);
  EXPECT_EQ(fc.subjects.at(1).samples, 10u);
  EXPECT_EQ(fc.subjects.at(1).rejected, 0u);
  EXPECT_EQ(input.counters().inputs[0].rejected_total(), 10u);
}

TEST(Ros2ImuInput, WorkerThreadConvertsWhatTheCallbacksQueue) {
  test::FakeParticipant bus;
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<bus::ImuSample> got;
  Ros2ImuInput input(bus, small_map(), FilterParams{}, [&](const bus::ImuSample& s) {
    {
      std::lock_guard lock(mutex);
      got.push_back(s);
    }
    cv.notify_all();
  });
  input.start();
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 1; k <= 200; ++k) {
    bus.deliver(orientation_message(q, k * 1'000), "rt/pelvis/imu/data");
    bus.deliver(orientation_message(q, k * 1'000, "shank"), "rt/legs/imu/data");
  }
  {
    std::unique_lock lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return got.size() == 400; })) << got.size();
  }
  input.stop();
  const Ros2ImuCounters c = input.counters();
  EXPECT_EQ(c.inputs[0].accepted, 200u);
  EXPECT_EQ(c.inputs[2].accepted, 200u);
  EXPECT_EQ(c.queue_overflow, 0u);
  EXPECT_GE(c.queue_high_water, 1u);
  std::uint64_t last1 = 0;
  for (const auto& s : got)
    if (s.sensor_id == 1) {
      EXPECT_GE(s.sensor_stamp_ns, static_cast<std::int64_t>(last1));
      last1 = static_cast<std::uint64_t>(s.sensor_stamp_ns);
    }
}

}  // namespace
}  // namespace twistmocap::nodes
