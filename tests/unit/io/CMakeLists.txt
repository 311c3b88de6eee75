# unit tests: io
twistmocap_unit_test(test_sensor_map_yaml SOURCES test_sensor_map_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_ros2_imu_map_yaml SOURCES test_ros2_imu_map_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_body_model_yaml SOURCES test_body_model_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_bvh SOURCES test_bvh.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_skeleton_csv SOURCES test_skeleton_csv.cpp LIBS twistmocap_io)
# URDF → tinyxml2 → orocos-kdl tree, against our forward kinematics (an independent robot_state_publisher).
find_package(orocos_kdl QUIET)
find_package(tinyxml2 QUIET)
if(orocos_kdl_FOUND AND tinyxml2_FOUND)
  twistmocap_unit_test(test_urdf SOURCES test_urdf.cpp LIBS twistmocap_io tinyxml2::tinyxml2 ${orocos_kdl_LIBRARIES})
  target_include_directories(test_urdf SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  # Debian's liburdfdom (what robot_state_publisher parses with) as a second parser, when installed.
  find_package(urdfdom QUIET)
  if(urdfdom_FOUND)
    target_link_libraries(test_urdf PRIVATE urdfdom::urdfdom_model)
    target_compile_definitions(test_urdf PRIVATE TWISTMOCAP_HAVE_URDFDOM)
  endif()
endif()
# Exports (OpenSim .mot, OpenSense .sto, BVH, range of motion), each read by a parser of the test's own.
twistmocap_unit_test(test_opensim_export SOURCES test_opensim_export.cpp LIBS twistmocap_io)
target_compile_definitions(test_opensim_export PRIVATE TWISTMOCAP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
twistmocap_unit_test(test_bvh_writer SOURCES test_bvh_writer.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_skeleton_csv_rows SOURCES test_skeleton_csv_rows.cpp LIBS twistmocap_io)
find_package(nlohmann_json 3 REQUIRED)
twistmocap_unit_test(test_range_of_motion_table SOURCES test_range_of_motion_table.cpp
                     LIBS twistmocap_io nlohmann_json::nlohmann_json)
# Vendor IMU exports (Xsens MT/DOT, APDM, OpenSense) and the vendor map, on the samples in tests/data/imu.
twistmocap_unit_test(test_vendor_imu SOURCES test_vendor_imu.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_vendor_map_yaml SOURCES test_vendor_map_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_mcap SOURCES test_mcap.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_calibration_state SOURCES test_calibration_state.cpp LIBS twistmocap_io)
