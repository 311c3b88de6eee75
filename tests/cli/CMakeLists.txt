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
