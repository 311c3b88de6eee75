# The independent ROS 2 client's fixture: a publisher of deterministic ROS 2 messages through
# our bus (either vendor) that writes what it wrote; tests/netns/ros2_client.sh runs it with the
# npm client (package.json here; installed by .ci/install-npm.sh) in a network namespace.
find_package(nlohmann_json 3 REQUIRED)
add_executable(ros2_fixture_publisher ros2_fixture_publisher.cpp)
target_link_libraries(ros2_fixture_publisher PRIVATE twistmocap_dds twistmocap_bus CLI11::CLI11
                      nlohmann_json::nlohmann_json twistmocap_warnings)
