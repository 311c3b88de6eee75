# The independent ROS 2 client's fixture: a publisher of deterministic ROS 2 messages through
# our bus (either vendor) that writes what it wrote; tests/netns/ros2_client.sh runs it with the
# npm client (package.json here; installed by .ci/install-npm.sh) in a network namespace.
find_package(nlohmann_json 3 REQUIRED)
add_executable(ros2_fixture_publisher ros2_fixture_publisher.cpp)
target_link_libraries(ros2_fixture_publisher PRIVATE twistmocap_dds twistmocap_bus CLI11::CLI11
                      nlohmann_json::nlohmann_json twistmocap_warnings)

# The independent MCAP reader (@mcap/core, package.json here): mcap_fixture_writer writes known
# messages of every type with bus::cdr + io::McapWriter; mcap_summary.mjs reads them back (the
# same script checks live recordings of `twistmocap record`). Skipped without node / npm packages.
add_executable(mcap_fixture_writer mcap_fixture_writer.cpp)
target_include_directories(mcap_fixture_writer PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(mcap_fixture_writer PRIVATE twistmocap_bus twistmocap_io CLI11::CLI11
                      nlohmann_json::nlohmann_json twistmocap_warnings)
foreach(compression zstd lz4 none)
  add_test(NAME mcap_independent_reader_${compression}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check.sh $<TARGET_FILE:mcap_fixture_writer> ${compression})
endforeach()
# A file its writer never closed (no summary, no footer): read by the streaming reader.
add_test(NAME mcap_independent_reader_unclosed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check.sh $<TARGET_FILE:mcap_fixture_writer> zstd --unclosed)
set_tests_properties(mcap_independent_reader_zstd mcap_independent_reader_lz4 mcap_independent_reader_none
                     mcap_independent_reader_unclosed PROPERTIES LABELS "mcap" SKIP_RETURN_CODE 77 TIMEOUT 60)
