find_package(nlohmann_json 3 REQUIRED)
# Node tests: real participants on loopback (discovery localhost), each executable on its own
# domain id in 150–199 (the bus tests use 100–149), and unique topic names per test case.
# The user's vendor config is ignored.

# twistmocap_nodes_test(<name> DOMAIN <id> LABELS <labels> SOURCES ... [DEFINITIONS ...])
function(twistmocap_nodes_test name)
  cmake_parse_arguments(ARG "" "DOMAIN" "LABELS;SOURCES;DEFINITIONS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE twistmocap_nodes twistmocap_dds GTest::gtest_main Threads::Threads
                        twistmocap_warnings)
  target_compile_definitions(${name} PRIVATE TWISTMOCAP_TEST_DOMAIN_ID=${ARG_DOMAIN} ${ARG_DEFINITIONS})
  # One ctest test per executable (its cases run in one process, on its own domain):
  # gtest_discover_tests cannot pass list-valued LABELS / ENVIRONMENT through.
  add_test(NAME ${name} COMMAND ${name})
  set(env "CYCLONEDDS_URI=;TWISTMOCAP_DDS=")
  if(TWISTMOCAP_SANITIZE)
    list(APPEND env "ASAN_OPTIONS=new_delete_type_mismatch=0")  # inside libfastrtps 2.9 (tests/dds)
  endif()
  set_tests_properties(${name} PROPERTIES
    LABELS "${ARG_LABELS}" TIMEOUT 180
    ENVIRONMENT "${env}"
    ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
endfunction()

twistmocap_unit_test(nodes_stream_stats_test SOURCES stream_stats_test.cpp LIBS twistmocap_nodes)

twistmocap_nodes_test(nodes_pipeline_test DOMAIN 150 LABELS dds
  SOURCES pipeline_test.cpp DEFINITIONS TWISTMOCAP_CROSS_VENDOR=0)
twistmocap_nodes_test(nodes_cross_vendor_test DOMAIN 151 LABELS "dds;cross_vendor"
  SOURCES pipeline_test.cpp DEFINITIONS TWISTMOCAP_CROSS_VENDOR=1)
twistmocap_nodes_test(nodes_health_test DOMAIN 152 LABELS dds SOURCES health_test.cpp)
# Domains 153 (pipeline) and 154 (empty bus).
twistmocap_nodes_test(nodes_cli_test DOMAIN 153 LABELS "dds;cross_vendor" SOURCES cli_process_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_cli_test twistmocap)

# `twistmocap command` against fusion and IMU processes (domain 159).
add_test(NAME nodes_command_cli_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/command_cli_test.sh $<TARGET_FILE:twistmocap> 159)
set_tests_properties(nodes_command_cli_test PROPERTIES LABELS dds TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=;TWISTMOCAP_DDS="
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")

# The fusion node's logic on a fake participant (tests/support/fake_participant.hpp): no DDS.
twistmocap_unit_test(nodes_fusion_node_test SOURCES fusion_node_test.cpp LIBS twistmocap_nodes)
# Two fusion nodes sharing a calibration (should_adopt), the state dir, on one fake bus: no DDS.
twistmocap_unit_test(nodes_failover_node_test SOURCES failover_node_test.cpp LIBS twistmocap_nodes)
# ROS 2 Imu input (conversion, routing, rejections) into the fusion node on a fake participant: no DDS.
twistmocap_unit_test(nodes_ros2_imu_input_test SOURCES ros2_imu_input_test.cpp LIBS twistmocap_nodes)
# ROS 2 Imu from real writers of each vendor into Ros2ImuInput of each vendor (domain 165).
twistmocap_nodes_test(nodes_ros2_imu_dds_test DOMAIN 165 LABELS "dds;cross_vendor;ros2" SOURCES ros2_imu_dds_test.cpp)
target_include_directories(nodes_ros2_imu_dds_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/: fake bus, posed sensors

# The ROS 2 bridge on a fake participant: conversions, writers, the standalone node, and the
# independent FK check (the published URDF through liburdfdom + orocos-kdl, posed by the
# published joint_states, against the published tf) when both libraries are installed.
twistmocap_unit_test(nodes_ros2_bridge_test SOURCES ros2_messages_test.cpp ros2_bridge_test.cpp LIBS twistmocap_nodes)
find_package(orocos_kdl QUIET)
find_package(urdfdom QUIET)
if(orocos_kdl_FOUND AND urdfdom_FOUND)
  target_link_libraries(nodes_ros2_bridge_test PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model)
  target_include_directories(nodes_ros2_bridge_test SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(nodes_ros2_bridge_test PRIVATE TWISTMOCAP_HAVE_URDFDOM)
endif()
# The standalone bridge between real participants, every vendor pair (domain 157).
twistmocap_nodes_test(nodes_ros2_bridge_dds_test DOMAIN 157 LABELS "dds;cross_vendor;ros2" SOURCES ros2_bridge_dds_test.cpp)
# `twistmocap ros2-bridge` help, usage errors, an empty bus (domain 158).
add_test(NAME nodes_ros2_bridge_cli_test
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DDOMAIN=158 -P ${CMAKE_CURRENT_SOURCE_DIR}/ros2_bridge_cli.cmake)
set_tests_properties(nodes_ros2_bridge_cli_test PROPERTIES LABELS "dds;cli" TIMEOUT 60
  ENVIRONMENT "CYCLONEDDS_URI=;TWISTMOCAP_DDS=;ROS_DOMAIN_ID="
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
# tf / joint_states conversions allocate nothing per frame (own binary: it replaces operator new).
twistmocap_unit_test(nodes_ros2_no_alloc_test SOURCES ros2_no_alloc_test.cpp LIBS twistmocap_nodes)

# The dashboard participant between real participants and a real WebSocket client (domain 155).
twistmocap_nodes_test(nodes_dashboard_test DOMAIN 155 LABELS "dds;dashboard" SOURCES dashboard_node_test.cpp)
target_link_libraries(nodes_dashboard_test PRIVATE twistmocap_ws_test_client nlohmann_json::nlohmann_json)
twistmocap_unit_test(nodes_dashboard_messages_test SOURCES dashboard_messages_test.cpp
  LIBS twistmocap_nodes nlohmann_json::nlohmann_json)
# twistmocap/imu_hub into the fusion node and out of the IMU node, on fake buses: no DDS.
twistmocap_unit_test(nodes_fusion_hub_test SOURCES fusion_hub_test.cpp LIBS twistmocap_nodes)
# `twistmocap imu --hub` → `twistmocap fusion` → `twistmocap echo` as processes, both vendor
# arrangements (domain 161).
twistmocap_nodes_test(nodes_hub_cli_test DOMAIN 161 LABELS "dds;cross_vendor" SOURCES hub_cli_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_hub_cli_test twistmocap)
# IMU node SIGKILLed and restarted, and IMU hosts on skewed clocks, as processes (issue 13:
# imu_restart_test domains 60–61, clock_offset_process_test 62–63).
twistmocap_nodes_test(nodes_imu_restart_test DOMAIN 60 LABELS dds SOURCES imu_restart_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_imu_restart_test twistmocap)
twistmocap_nodes_test(nodes_clock_offset_process_test DOMAIN 62 LABELS dds SOURCES clock_offset_process_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_clock_offset_process_test twistmocap)
# The IMU node's skewed-clock stamps (--clock-offset-ms, --clock-drift-ppm) on a fake bus: no DDS.
twistmocap_unit_test(nodes_clock_offset_imu_node_test SOURCES clock_offset_imu_node_test.cpp LIBS twistmocap_nodes)
# Hot standby and restarts with real processes (issue 13; docs/failover.md): SIGKILL of the
# primary fusion → the standby's skeletons within 1 s, same calibration, every vendor pair
# (domain 40); a restarted fusion restores its calibration from --state-dir (domain 41).
twistmocap_nodes_test(nodes_failover_process_test DOMAIN 40 LABELS "dds;cross_vendor" SOURCES failover_process_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_failover_process_test twistmocap)
twistmocap_nodes_test(nodes_fusion_restart_process_test DOMAIN 41 LABELS "dds;cross_vendor" SOURCES fusion_restart_process_test.cpp
  DEFINITIONS "TWISTMOCAP_CLI=\"$<TARGET_FILE:twistmocap>\"")
add_dependencies(nodes_fusion_restart_process_test twistmocap)
