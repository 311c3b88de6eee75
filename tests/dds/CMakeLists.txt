# DDS tests: real participants on loopback, a unique domain id per test executable
# (labels dds, cross_vendor). Each executable's domain id is a compile-time constant in
# 100–199; the environment is made hermetic: the user's vendor config files are ignored.

# twistmocap_dds_test(<name> DOMAIN <id> LABELS <labels> SOURCES ... [DEFINITIONS ...])
function(twistmocap_dds_test name)
  cmake_parse_arguments(ARG "OWN_MAIN" "DOMAIN" "LABELS;SOURCES;DEFINITIONS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_OWN_MAIN)
    set(gtest GTest::gtest)
  else()
    set(gtest GTest::gtest_main)
  endif()
  target_link_libraries(${name} PRIVATE twistmocap_dds ${gtest} Threads::Threads twistmocap_warnings)
  target_compile_definitions(${name} PRIVATE TWISTMOCAP_TEST_DOMAIN_ID=${ARG_DOMAIN} ${ARG_DEFINITIONS}
                             TWISTMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # One ctest test per executable (its cases run in one process, on its own domain);
  # gtest_discover_tests cannot pass list-valued LABELS / ENVIRONMENT through.
  add_test(NAME ${name} COMMAND ${name})
  set(env "CYCLONEDDS_URI=;TWISTMOCAP_DDS=")
  if(TWISTMOCAP_SANITIZE)
    # libfastrtps 2.9 itself deletes an RTPSWriter with a mismatched sized delete (in
    # ~RTPSWriter, not our code); everything else stays checked.
    list(APPEND env "ASAN_OPTIONS=new_delete_type_mismatch=0")
  endif()
  set_tests_properties(${name} PROPERTIES
    LABELS "${ARG_LABELS}" TIMEOUT 180
    ENVIRONMENT "${env}"
    ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
endfunction()

twistmocap_unit_test(bus_options_test SOURCES bus_options_test.cpp LIBS twistmocap_bus)
twistmocap_unit_test(ros2_names_test SOURCES ros2_names_test.cpp LIBS twistmocap_bus)
# The vendor-free CDR codec (bus/cdr.hpp) of what MCAP recordings hold.
twistmocap_unit_test(cdr_test SOURCES cdr_test.cpp LIBS twistmocap_bus)

twistmocap_dds_test(dds_same_vendor_test DOMAIN 101 LABELS dds
  SOURCES pubsub_test.cpp DEFINITIONS TWISTMOCAP_CROSS_VENDOR=0)
twistmocap_dds_test(dds_cross_vendor_test DOMAIN 102 LABELS "dds;cross_vendor"
  SOURCES pubsub_test.cpp DEFINITIONS TWISTMOCAP_CROSS_VENDOR=1)

# Same and cross vendor across processes (an echo child): the wire, not in-process delivery.
twistmocap_dds_test(dds_process_test OWN_MAIN DOMAIN 104 LABELS "dds;cross_vendor" SOURCES process_test.cpp)

# Third-party tools on the wire (tshark, tcpdump); skipped without capture rights.
twistmocap_dds_test(dds_wire_test DOMAIN 103 LABELS "dds;cross_vendor" SOURCES wire_test.cpp)

# ROS 2 types on the wire, every vendor pair: values, large samples, late joiners, ROS QoS.
twistmocap_dds_test(dds_ros2_wire_test DOMAIN 105 LABELS "dds;cross_vendor;ros2" SOURCES ros2_wire_test.cpp)
# What discovery shows of our ROS endpoints (type names, USER_DATA type hash), both vendors,
# read with Cyclone's builtin topics.
find_package(CycloneDDS REQUIRED)
twistmocap_dds_test(dds_ros2_discovery_test DOMAIN 106 LABELS "dds;cross_vendor;ros2" SOURCES ros2_discovery_test.cpp)
target_link_libraries(dds_ros2_discovery_test PRIVATE CycloneDDS::ddsc)
# bus::cdr byte for byte against what both vendors' writers put on the wire (raw Cyclone reader).
twistmocap_dds_test(dds_cdr_wire_test DOMAIN 232 LABELS "dds;cross_vendor" SOURCES cdr_wire_test.cpp)
target_link_libraries(dds_cdr_wire_test PRIVATE twistmocap_idl_cyclone CycloneDDS::ddsc)
# twistmocap/imu_hub (a bounded sequence of structs) every vendor pair, and its wire bytes
# against bus::cdr (raw Cyclone reader) for both vendors' writers.
twistmocap_dds_test(dds_hub_test DOMAIN 160 LABELS "dds;cross_vendor" SOURCES hub_test.cpp)
target_link_libraries(dds_hub_test PRIVATE twistmocap_idl_cyclone CycloneDDS::ddsc)

# Scale-out (docs/scale-out.md): DDS partitions on loopback, every vendor pair — a reader gets
# only its own partition's writers, the default partition is unchanged, bad names are refused.
twistmocap_dds_test(dds_partition_test DOMAIN 170 LABELS "dds;cross_vendor" SOURCES partition_test.cpp)
# The fusion's partition rule on a fake bus: a Command alone adopts no subject.
twistmocap_unit_test(fusion_partition_rule_test SOURCES fusion_partition_rule_test.cpp LIBS twistmocap_nodes)
# The discovery-server options (parsing, host:port, refused combinations; no DDS).
twistmocap_unit_test(discovery_server_options_test SOURCES discovery_server_options_test.cpp LIBS twistmocap_bus)
