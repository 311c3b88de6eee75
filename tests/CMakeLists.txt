find_package(GTest REQUIRED)
include(GoogleTest)

# twistmocap_unit_test(<name> SOURCES ... LIBS ...): a GoogleTest executable whose cases are
# registered one by one with label `unit`. Link the smallest target that holds what it tests.
function(twistmocap_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main twistmocap_warnings)
  target_compile_definitions(${name} PRIVATE TWISTMOCAP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(web)
add_subdirectory(dds)
add_subdirectory(nodes)
add_subdirectory(bench)
add_subdirectory(cli)
add_subdirectory(ros2)
add_subdirectory(record)
add_subdirectory(netns)
add_subdirectory(install)
