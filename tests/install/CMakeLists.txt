# The examples and the installed library, checked.
#   example.solve_frame           the in-tree solve_frame gives back its pose
#   example.subscribe_skeleton    the in-tree subscribe_skeleton against a test publisher
#                                 (domains 185, 186; loopback)
#   install.outside_project       cmake --install into a temporary prefix, then the examples
#                                 built there as an outside project and run (domain 187)
#   install.deb_package           cpack -G DEB: contents and dependencies of the .deb
add_test(NAME example.solve_frame
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:solve_frame> -P ${CMAKE_CURRENT_SOURCE_DIR}/run_solve_frame.cmake)
set_tests_properties(example.solve_frame PROPERTIES LABELS "unit;examples" TIMEOUT 60)

add_executable(example_subscribe_skeleton_test subscribe_skeleton_test.cpp)
target_link_libraries(example_subscribe_skeleton_test PRIVATE twistmocap::dds GTest::gtest_main twistmocap_warnings)
target_compile_definitions(example_subscribe_skeleton_test PRIVATE TWISTMOCAP_TEST_DOMAIN_ID=185
                           "TWISTMOCAP_EXAMPLE=\"$<TARGET_FILE:subscribe_skeleton>\"")
add_dependencies(example_subscribe_skeleton_test subscribe_skeleton)
add_test(NAME example.subscribe_skeleton COMMAND example_subscribe_skeleton_test)
set(_env "CYCLONEDDS_URI=;TWISTMOCAP_DDS=")
if(TWISTMOCAP_SANITIZE)
  list(APPEND _env "ASAN_OPTIONS=new_delete_type_mismatch=0")  # inside libfastrtps 2.9 (tests/dds)
endif()
set_tests_properties(example.subscribe_skeleton PROPERTIES
  LABELS "dds;cross_vendor;examples" TIMEOUT 120
  ENVIRONMENT "${_env}"
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")

# Installs whatever the build tree holds: run it after a full build (ctest does). A sanitized
# tree's libraries need the sanitizer runtime in the outside project too.
set(_flags "")
if(TWISTMOCAP_SANITIZE)
  set(_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install.outside_project
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/outside
                 -DGENERATOR=${CMAKE_GENERATOR} -DLAUNCHER=${CCACHE_PROGRAM} -DDOMAIN=187 -DFLAGS=${_flags}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/outside_project.cmake)
set_tests_properties(install.outside_project PROPERTIES
  LABELS "install" TIMEOUT 300 RUN_SERIAL TRUE
  ENVIRONMENT "${_env}"
  ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")

# cpack -G DEB from the build tree's CPack config (cmake/cpack.cmake) into a scratch directory.
add_test(NAME install.deb_package
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/deb
                 -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/deb_package.cmake)
set_tests_properties(install.deb_package PROPERTIES LABELS "install" TIMEOUT 300 RUN_SERIAL TRUE)
