# End-to-end tests of the offline commands: run the built executable (simulate → process →
# evaluate) in a temporary directory under the build tree and check the numbers it writes.
# Each test is one CMake script run (offline_e2e.cmake, CASE selects what it checks).
set(_e2e ${CMAKE_CURRENT_SOURCE_DIR}/offline_e2e.cmake)
foreach(case noise_free_builtin noisy_raw_builtin noisy_bvh errors)
  add_test(NAME cli.offline.${case}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DCASE=${case}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${case} -DDATA=${PROJECT_SOURCE_DIR}/tests/data
                   -P ${_e2e})
  set_tests_properties(cli.offline.${case} PROPERTIES LABELS "unit;cli" TIMEOUT 120)
endforeach()
add_test(NAME cli.urdf
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/urdf
                 -DDATA=${PROJECT_SOURCE_DIR}/tests/data -P ${CMAKE_CURRENT_SOURCE_DIR}/urdf_cli.cmake)
set_tests_properties(cli.urdf PROPERTIES LABELS "unit;cli" TIMEOUT 60)
add_test(NAME cli.fusion_ros2
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DDOMAIN=166 -DCONFIG=${PROJECT_SOURCE_DIR}/config
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/fusion_ros2_cli.cmake)
set_tests_properties(cli.fusion_ros2 PROPERTIES LABELS "dds;cli" TIMEOUT 60
  ENVIRONMENT "CYCLONEDDS_URI=;TWISTMOCAP_DDS=;ROS_DOMAIN_ID="
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
add_test(NAME cli.export
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/export
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/export_cli.cmake)
set_tests_properties(cli.export PROPERTIES LABELS "unit;cli" TIMEOUT 120)
# `process` on the real vendor recordings (tests/data/imu; docs/real-data.md): the runs write
# skeleton CSVs (fixtures), test_vendor_real_data checks them; "errors" checks vendor input errors.
set(_vendor ${CMAKE_CURRENT_SOURCE_DIR}/vendor_e2e.cmake)
foreach(case dot mt opensense one_pose_sim errors)
  add_test(NAME cli.vendor.${case}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DCASE=${case}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/vendor/${case} -DDATA=${PROJECT_SOURCE_DIR}/tests/data
                   -P ${_vendor})
  set_tests_properties(cli.vendor.${case} PROPERTIES LABELS "unit;cli" TIMEOUT 120)
endforeach()
set_tests_properties(cli.vendor.dot PROPERTIES FIXTURES_SETUP vendor_dot)
set_tests_properties(cli.vendor.mt PROPERTIES FIXTURES_SETUP vendor_mt)
set_tests_properties(cli.vendor.opensense PROPERTIES FIXTURES_SETUP vendor_opensense)
add_executable(test_vendor_real_data test_vendor_real_data.cpp)
target_link_libraries(test_vendor_real_data PRIVATE twistmocap_io GTest::gtest_main twistmocap_warnings)
target_compile_definitions(test_vendor_real_data PRIVATE TWISTMOCAP_VENDOR_WORK="${CMAKE_CURRENT_BINARY_DIR}/work/vendor")
add_test(NAME cli.vendor.check_dot COMMAND test_vendor_real_data --gtest_filter=XsensDot.*)
add_test(NAME cli.vendor.check_mt COMMAND test_vendor_real_data --gtest_filter=XsensMt.*)
set_tests_properties(cli.vendor.check_dot PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vendor_dot)
set_tests_properties(cli.vendor.check_mt PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vendor_mt)
add_test(NAME cli.vendor.check_opensense COMMAND test_vendor_real_data --gtest_filter=OpenSense.*)
set_tests_properties(cli.vendor.check_opensense PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vendor_opensense)
# `twistmocap soak` (docs/benchmarks.md "Soak"): its line fit against known data, its log parsers
# against the children's own printers, and one short run of the real processes (DDS domain 126).
add_executable(test_soak_fit test_soak_fit.cpp ${PROJECT_SOURCE_DIR}/src/cli/soak_support.cpp)
target_include_directories(test_soak_fit PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(test_soak_fit PRIVATE twistmocap_nodes GTest::gtest_main twistmocap_warnings)
add_test(NAME cli.soak.fit COMMAND test_soak_fit)
set_tests_properties(cli.soak.fit PROPERTIES LABELS "unit;cli")
add_test(NAME cli.soak.smoke
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:twistmocap> -DDOMAIN=126 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/soak
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/soak_cli.cmake)
set_tests_properties(cli.soak.smoke PROPERTIES LABELS "dds;cli" TIMEOUT 60
  ENVIRONMENT "CYCLONEDDS_URI=;TWISTMOCAP_DDS=;ROS_DOMAIN_ID="
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
