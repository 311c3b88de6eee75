# web: the Foxglove protocol's messages (pure) and the server on real loopback sockets.
find_package(nlohmann_json 3 REQUIRED)
add_library(twistmocap_ws_test_client STATIC ws_test_client.cpp)
set_target_properties(twistmocap_ws_test_client PROPERTIES CXX_STANDARD 17)  # websocketpp: see ws_server.hpp
target_compile_definitions(twistmocap_ws_test_client PRIVATE ASIO_STANDALONE)
target_link_libraries(twistmocap_ws_test_client PUBLIC Threads::Threads)
twistmocap_unit_test(test_foxglove_protocol SOURCES test_foxglove_protocol.cpp
  LIBS twistmocap_web nlohmann_json::nlohmann_json)
twistmocap_unit_test(test_foxglove_server SOURCES test_foxglove_server.cpp
  LIBS twistmocap_web twistmocap_ws_test_client nlohmann_json::nlohmann_json)
