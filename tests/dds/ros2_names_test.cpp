// ROS 2 name rules and mangling (bus/ros2_names.hpp), against the rules of ROS2-NOTES.md and
// rcl's topic-name validation (tokens of [A-Za-z0-9_], not starting with a digit).
#include <gtest/gtest.h>

#include <cstdlib>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/bus/topics.hpp"

namespace twistmocap::bus {
namespace {

TEST(Ros2Names, TopicsAreMangledWithRtPrefix) {
  EXPECT_EQ(ros2_dds_topic("/tf"), "rt/tf");
  EXPECT_EQ(ros2_dds_topic("/patient1/joint_states"), "rt/patient1/joint_states");
  EXPECT_EQ(ros2_join("/twistmocap/subject1", "joint_states"), "/twistmocap/subject1/joint_states");
  EXPECT_EQ(ros2_join("/", "joint_states"), "/joint_states");
  EXPECT_EQ(ros2_frame_prefix("/twistmocap/subject1"), "twistmocap/subject1/");
  EXPECT_EQ(ros2_frame_prefix("/"), "");
}

TEST(Ros2Names, BadNamesNameTheCharacterAndPosition) {
  auto message = [](std::string_view n) {
    try {
      validate_ros2_name(n, "ROS namespace");
    } catch (const BusError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("/ok/name_2"), "accepted");
  EXPECT_NE(message("relative").find("must start with '/' at position 1"), std::string::npos);
  EXPECT_NE(message("/a//b").find("'//'"), std::string::npos);
  EXPECT_NE(message("/a/b/").find("must not end"), std::string::npos);
  EXPECT_NE(message("/a-b").find("character '-' not allowed"), std::string::npos);
  EXPECT_NE(message("/a-b").find("position 3"), std::string::npos);
  EXPECT_NE(message("/1abc").find("must not start with a digit"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
  EXPECT_THROW(ros2_dds_topic("/"), BusError);
}

TEST(Ros2Names, TopicTypeNamesAndHashes) {
  EXPECT_EQ(type_name(Topic::Ros2Tf), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(type_name(Topic::Ros2JointStates), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(type_name(Topic::Ros2RobotDescription), "std_msgs::msg::dds_::String_");
  EXPECT_EQ(type_name(Topic::Ros2Imu), "sensor_msgs::msg::dds_::Imu_");
  EXPECT_TRUE(is_ros2(Topic::Ros2TfStatic));
  EXPECT_FALSE(is_ros2(Topic::Skeleton));
  for (Topic t : {Topic::Ros2Tf, Topic::Ros2TfStatic, Topic::Ros2JointStates, Topic::Ros2RobotDescription,
                  Topic::Ros2Imu}) {
    const auto h = ros2_type_hash(t);
    ASSERT_EQ(h.size(), 7u + 64u) << topic_name(t);
    EXPECT_EQ(h.substr(0, 7), "RIHS01_");
  }
  EXPECT_TRUE(ros2_type_hash(Topic::Imu).empty());
}

TEST(Ros2Names, RosDomainIdFromEnvironment) {
  ::unsetenv("ROS_DOMAIN_ID");
  EXPECT_FALSE(ros_domain_id_from_environment().has_value());
  ::setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(ros_domain_id_from_environment(), 42);
  ::setenv("ROS_DOMAIN_ID", "4x", 1);
  EXPECT_THROW(ros_domain_id_from_environment(), BusError);
  ::setenv("ROS_DOMAIN_ID", "300", 1);
  EXPECT_THROW(ros_domain_id_from_environment(), BusError);
  ::unsetenv("ROS_DOMAIN_ID");
}

}  // namespace
}  // namespace twistmocap::bus
