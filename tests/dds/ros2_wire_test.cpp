// The ROS 2 types on real participants over loopback, for every vendor pair (FF, CC, FC, CF):
// each of TFMessage, JointState, String, Imu arrives equal field by field (also a 42-joint
// JointState, a 150-transform TFMessage and a ~100 KB String: larger than fastddsgen's bounds
// of 100 elements / 255 characters), late joiners get robot_description and tf_static, and
// best-effort and reliable readers both get joint_states from a ROS-reliable writer.
// Cross-vendor pairs only match when both vendors announce the same DDS type name.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dds_test_support.hpp"

namespace twistmocap::bus::test {
namespace {

struct Combo {
  Vendor writer;
  Vendor reader;
};

std::string combo_name(const testing::TestParamInfo<Combo>& info) {
  return std::string(name(info.param.writer)) + "_to_" + std::string(name(info.param.reader));
}

/// A DDS topic name as a ROS node would use ("rt/…"), unique per test.
std::string ros_topic(const std::string& base) { return "rt/" + unique_topic(base); }

// Values: every field distinct and non-default, doubles not exactly representable in decimal,
// so a swapped, dropped or rounded field shows. `i` tells the samples of one run apart.
ros2::Header header(int i, const std::string& frame) {
  return {{1'700'000'000 + i, 999'999'999u - static_cast<std::uint32_t>(i)}, frame};
}

ros2::TFMessage make_tf(int i, std::size_t transforms = 15) {
  ros2::TFMessage m;
  for (std::size_t k = 0; k < transforms; ++k) {
    const double d = static_cast<double>(k) + 0.1 * i;
    ros2::TransformStamped t;
    t.header = header(i, k == 0 ? "twistmocap/subject1/world" : "twistmocap/subject1/segment_" + std::to_string(k - 1));
    t.child_frame_id = "twistmocap/subject1/segment_" + std::to_string(k);
    t.transform.translation = {0.1 * d, -0.2 * d, 1.0 / (d + 3.0)};
    const double a = 0.05 * d;
    t.transform.rotation = {std::cos(a), std::sin(a) * 0.6, -std::sin(a) * 0.8, 1e-17 * d};
    m.transforms.push_back(t);
  }
  return m;
}

ros2::JointState make_joints(int i, std::size_t joints = 42) {
  ros2::JointState j;
  j.header = header(i, "twistmocap/subject1/pelvis");
  for (std::size_t k = 0; k < joints; ++k) {
    const double d = static_cast<double>(k);
    j.name.push_back("joint_" + std::to_string(k) + (k % 3 == 0 ? "_flexion" : k % 3 == 1 ? "_abduction" : "_rotation"));
    j.position.push_back(0.01 * d - 1.3 + 1e-3 * i);
    j.velocity.push_back(-0.7 * d / 3.0);
  }
  // effort stays empty: ROS allows empty arrays next to full ones.
  return j;
}

/// `bytes` characters of URDF-like text, starting with `i` so that samples differ.
ros2::String make_text(int i, std::size_t bytes) {
  ros2::String s;
  s.data = "<robot name=\"subject" + std::to_string(i) + "\">";
  for (std::size_t k = 0; s.data.size() < bytes; ++k)
    s.data += "<link name=\"l" + std::to_string(k) + "\"><inertial><mass value=\"" + std::to_string(0.5 + k) +
              "\"/></inertial></link>\n";
  s.data.resize(bytes);
  return s;
}

ros2::Imu make_imu(int i) {
  ros2::Imu m;
  m.header = header(i, "imu_link_" + std::to_string(i));
  m.orientation = {0.5, 0.5, -0.5, 0.5 + 1e-9 * i};
  m.angular_velocity = {0.1 * i, -0.02, 1.0 / 3.0};
  m.linear_acceleration = {0.3, 9.80665, -0.7 * i};
  for (std::size_t k = 0; k < 9; ++k) {
    m.orientation_covariance[k] = k == 0 ? -1.0 : 0.0;  // "no orientation" (ROS convention)
    m.angular_velocity_covariance[k] = 1e-4 * static_cast<double>(k + 1);
    m.linear_acceleration_covariance[k] = 1.0 / static_cast<double>(k + 7);
  }
  return m;
}

/// The run index a sample carries in its stamp (header(i, …)).
int index_of(const ros2::Header& h) { return h.stamp.sec - 1'700'000'000; }

auto at_least(std::size_t n) {
  return [n](const auto& samples, const auto&) { return samples.size() >= n; };
}

class Ros2Wire : public testing::TestWithParam<Combo> {
 protected:
  std::unique_ptr<Participant> writer_side() { return make_participant(loopback(GetParam().writer, "ros2_writer")); }
  std::unique_ptr<Participant> reader_side() { return make_participant(loopback(GetParam().reader, "ros2_reader")); }

  /// Publishes make(i) (default QoS of T) until `n` samples arrived; each arrived sample must
  /// equal the one written with its index.
  template <class T>
  void round_trip(const std::string& base, const std::function<T(int)>& make, int (*index)(const T&),
                  std::size_t n = 3) {
    const auto topic = ros_topic(base);
    auto pw = writer_side();
    auto pr = reader_side();
    Collector<T> got;
    auto reader = pr->make_reader<T>(got.options(topic));
    auto writer = pw->make_writer<T>(writer_options(topic));
    ASSERT_TRUE(publish_until<T>(*writer, got, make, at_least(n))) << "no samples on " << topic;
    for (const auto& s : got.samples()) {
      const int i = index(s);
      EXPECT_TRUE(s == make(i)) << "sample " << i << " differs";
    }
  }
};

TEST_P(Ros2Wire, TFMessageRoundTripIsExact) {
  round_trip<ros2::TFMessage>("tf", [](int i) { return make_tf(i); },
                              [](const ros2::TFMessage& m) { return index_of(m.transforms.at(0).header); });
}

// More transforms than fastddsgen's sequence bound of 100 (its max-size estimate).
TEST_P(Ros2Wire, TFMessageWith150TransformsArrives) {
  round_trip<ros2::TFMessage>("tf_many", [](int i) { return make_tf(i, 150); },
                              [](const ros2::TFMessage& m) { return index_of(m.transforms.at(0).header); });
}

TEST_P(Ros2Wire, JointStateWith42JointsRoundTripIsExact) {
  round_trip<ros2::JointState>("joint_states", [](int i) { return make_joints(i); },
                               [](const ros2::JointState& m) { return index_of(m.header); });
}

TEST_P(Ros2Wire, ImuRoundTripIsExact) {
  round_trip<ros2::Imu>("imu_data", make_imu, [](const ros2::Imu& m) { return index_of(m.header); });
}

// A URDF-sized std_msgs/String: far beyond the 255 characters fastddsgen assumes, and beyond
// one UDP datagram (fragmented on the wire).
TEST_P(Ros2Wire, String100KBRoundTripIsExact) {
  round_trip<ros2::String>(
      "robot_description", [](int i) { return make_text(i, 100 * 1024); },
      [](const ros2::String& s) { return std::stoi(s.data.substr(std::string("<robot name=\"subject").size())); },
      1);
}

TEST_P(Ros2Wire, EmptyMessagesRoundTrip) {
  round_trip<ros2::JointState>(
      "empty_joint_states",
      [](int i) {
        ros2::JointState j;
        j.header.stamp.sec = 1'700'000'000 + i;
        return j;
      },
      [](const ros2::JointState& m) { return index_of(m.header); });
}

// robot_description (Ros2Latched) and tf_static (Ros2TfStatic): a reader whose participant is
// created after the writes gets the last value only (keep last 1; a replay of the first would
// arrive first).
TEST_P(Ros2Wire, LateJoinerReceivesRobotDescription) {
  const auto topic = ros_topic("robot_description_late");
  auto pw = writer_side();
  auto writer = pw->make_writer<ros2::String>(writer_options(topic));
  ASSERT_TRUE(writer->write(make_text(1, 40 * 1024)));
  ASSERT_TRUE(writer->write(make_text(2, 60 * 1024)));
  auto pr = reader_side();
  Collector<ros2::String> got;
  auto reader = pr->make_reader<ros2::String>(got.options(topic));
  ASSERT_TRUE(got.wait_samples(1, kTimeout));
  EXPECT_TRUE(got.samples().front() == make_text(2, 60 * 1024));
}

TEST_P(Ros2Wire, LateJoinerReceivesTfStatic) {
  const auto topic = ros_topic("tf_static");
  auto pw = writer_side();
  WriterOptions wo = writer_options(topic);
  wo.qos = QosProfile::Ros2TfStatic;
  auto writer = pw->make_writer<ros2::TFMessage>(wo);
  ASSERT_TRUE(writer->write(make_tf(1, 20)));
  ASSERT_TRUE(writer->write(make_tf(2, 20)));
  auto pr = reader_side();
  Collector<ros2::TFMessage> got;
  auto reader = pr->make_reader<ros2::TFMessage>(got.options(topic, QosProfile::Ros2TfStatic));
  ASSERT_TRUE(got.wait_samples(1, kTimeout));
  EXPECT_TRUE(got.samples().front() == make_tf(2, 20));
}

// rt/<ns>/joint_states: robot_state_publisher reads best effort depth 5, others reliable;
// both match a Ros2Reliable writer and receive real samples.
TEST_P(Ros2Wire, BestEffortAndReliableReadersBothReceiveJointStates) {
  const auto topic = ros_topic("twistmocap/subject1/joint_states");
  auto pw = writer_side();
  auto pr = reader_side();
  Collector<ros2::JointState> best_effort, reliable;
  auto r1 = pr->make_reader<ros2::JointState>(best_effort.options(topic, QosProfile::Ros2SensorData));
  auto r2 = pr->make_reader<ros2::JointState>(reliable.options(topic, QosProfile::Ros2Reliable));
  WriterOptions wo = writer_options(topic);
  wo.qos = QosProfile::Ros2Reliable;
  auto writer = pw->make_writer<ros2::JointState>(wo);
  ASSERT_TRUE(publish_until<ros2::JointState>(
      *writer, reliable, [](int i) { return make_joints(i); },
      [&](const auto& samples, const auto&) { return samples.size() >= 3 && best_effort.samples().size() >= 3; }));
  for (const auto* c : {&best_effort, &reliable})
    for (const auto& s : c->samples()) EXPECT_TRUE(s == make_joints(index_of(s.header)));
  EXPECT_EQ(writer->matched_count(), 2u);
}

// Keyless topics: nothing to dispose or unregister.
TEST_P(Ros2Wire, KeylessTopicRefusesDispose) {
  auto pw = writer_side();
  auto writer = pw->make_writer<ros2::JointState>(writer_options(ros_topic("dispose")));
  EXPECT_FALSE(writer->dispose({}));
  EXPECT_FALSE(writer->unregister({}));
}

INSTANTIATE_TEST_SUITE_P(SameVendor, Ros2Wire,
                         testing::Values(Combo{Vendor::FastDds, Vendor::FastDds},
                                         Combo{Vendor::Cyclone, Vendor::Cyclone}),
                         combo_name);
INSTANTIATE_TEST_SUITE_P(CrossVendor, Ros2Wire,
                         testing::Values(Combo{Vendor::FastDds, Vendor::Cyclone},
                                         Combo{Vendor::Cyclone, Vendor::FastDds}),
                         combo_name);

}  // namespace
}  // namespace twistmocap::bus::test
