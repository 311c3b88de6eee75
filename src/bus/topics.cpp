#include "twistmocap/bus/topics.hpp"

namespace twistmocap::bus {

std::string_view topic_name(Topic topic) {
  switch (topic) {
    case Topic::Imu: return "twistmocap/imu";
    case Topic::Skeleton: return "twistmocap/skeleton";
    case Topic::Calibration: return "twistmocap/calibration";
    case Topic::Command: return "twistmocap/command";
    case Topic::Status: return "twistmocap/status";
    case Topic::ImuHub: return "twistmocap/imu_hub";
    case Topic::Ros2Tf: return "rt/tf";
    case Topic::Ros2TfStatic: return "rt/tf_static";
    case Topic::Ros2JointStates: return "rt/joint_states";
    case Topic::Ros2RobotDescription: return "rt/robot_description";
    case Topic::Ros2Imu: return "rt/imu/data";
  }
  return "";
}

// Must equal the names both generators derive from idl/ (module twistmocap::msg).
std::string_view type_name(Topic topic) {
  switch (topic) {
    case Topic::Imu: return "twistmocap::msg::ImuSample";
    case Topic::Skeleton: return "twistmocap::msg::Skeleton";
    case Topic::Calibration: return "twistmocap::msg::Calibration";
    case Topic::Command: return "twistmocap::msg::Command";
    case Topic::Status: return "twistmocap::msg::Status";
    case Topic::ImuHub: return "twistmocap::msg::ImuHubSample";
    case Topic::Ros2Tf:
    case Topic::Ros2TfStatic: return "tf2_msgs::msg::dds_::TFMessage_";
    case Topic::Ros2JointStates: return "sensor_msgs::msg::dds_::JointState_";
    case Topic::Ros2RobotDescription: return "std_msgs::msg::dds_::String_";
    case Topic::Ros2Imu: return "sensor_msgs::msg::dds_::Imu_";
  }
  return "";
}

bool is_ros2(Topic topic) { return !ros2_type_hash(topic).empty(); }

// Computed with rosidl's own code from the Jazzy .msg files (../shared/ros2/type_hashes_jazzy.json).
std::string_view ros2_type_hash(Topic topic) {
  switch (topic) {
    case Topic::Ros2Tf:
    case Topic::Ros2TfStatic: return "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087";
    case Topic::Ros2JointStates: return "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e";
    case Topic::Ros2RobotDescription: return "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";
    case Topic::Ros2Imu: return "RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b";
    default: return "";
  }
}

}  // namespace twistmocap::bus
