find_package(nlohmann_json 3 REQUIRED)
# nodes: IMU node, fusion node, echo, recorder, dashboard — classes on top of bus + core (+ io for files).
# Never includes a vendor header: nodes receive a bus::Participant&.
add_library(twistmocap_nodes STATIC stream_stats.cpp imu_node.cpp fusion_node.cpp fusion_messages.cpp imu_sources.cpp echo_node.cpp
  ros2_imu_messages.cpp ros2_imu_input.cpp
  ros2_messages.cpp ros2_bridge.cpp ros2_bridge_node.cpp
  session.cpp recorder_node.cpp session_replay_node.cpp
  skeleton_messages.cpp dashboard_messages.cpp dashboard_analysis.cpp dashboard_node.cpp)
target_include_directories(twistmocap_nodes PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(twistmocap_nodes
  PUBLIC twistmocap_bus twistmocap_core twistmocap_io twistmocap_web Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> twistmocap_warnings)
# The version a session file records (nodes/session.hpp).
set_source_files_properties(session.cpp PROPERTIES COMPILE_DEFINITIONS TWISTMOCAP_VERSION="${PROJECT_VERSION}")
