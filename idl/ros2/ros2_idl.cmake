# The ROS 2 message IDL (idl/ros2/<pkg>/msg/<Type>.idl), relative to idl/ros2 and in include
# order. Written from the Humble/Jazzy .msg layouts (../shared/ROS2-NOTES.md); both backends
# generate them (src/backends/{fastdds,cyclone}/CMakeLists.txt).
set(TWISTMOCAP_ROS2_IDL_DIR ${CMAKE_CURRENT_LIST_DIR})
set(TWISTMOCAP_ROS2_IDL
  builtin_interfaces/msg/Time
  std_msgs/msg/Header
  std_msgs/msg/String
  geometry_msgs/msg/Vector3
  geometry_msgs/msg/Quaternion
  geometry_msgs/msg/Transform
  geometry_msgs/msg/TransformStamped
  tf2_msgs/msg/TFMessage
  sensor_msgs/msg/JointState
  sensor_msgs/msg/Imu)
