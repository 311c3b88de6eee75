# web: HTTP + WebSocket (Foxglove protocol v1) serving, and the dashboard's page. No DDS here:
# nodes/dashboard_node bridges the bus to it.
find_package(nlohmann_json 3 REQUIRED)

# websocketpp 0.8.2 (Debian 12) does not compile as C++20: its one file is C++17 (ws_server.hpp).
add_library(twistmocap_ws_transport STATIC ws_server.cpp)
set_target_properties(twistmocap_ws_transport PROPERTIES CXX_STANDARD 17)
target_include_directories(twistmocap_ws_transport PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(twistmocap_ws_transport PRIVATE ASIO_STANDALONE)
target_link_libraries(twistmocap_ws_transport PUBLIC Threads::Threads PRIVATE twistmocap_warnings)

option(TWISTMOCAP_DASHBOARD_APP "Bundle the dashboard page (needs node and `npm ci --prefix src/web/app`)" ON)
set(app_dir ${PROJECT_SOURCE_DIR}/src/web/app)
if(TWISTMOCAP_DASHBOARD_APP)
  find_program(NODE_EXECUTABLE node)
  if(NOT NODE_EXECUTABLE OR NOT EXISTS ${app_dir}/node_modules)
    message(FATAL_ERROR "The dashboard page needs Node.js and its npm packages: run `bash .ci/install-npm.sh` "
                        "(or `npm ci --prefix src/web/app`), or configure with -DTWISTMOCAP_DASHBOARD_APP=OFF.")
  endif()
  file(GLOB_RECURSE app_sources CONFIGURE_DEPENDS ${app_dir}/src/* ${app_dir}/*.html ${app_dir}/*.css)
  set(bundle_dir ${PROJECT_BINARY_DIR}/web/app)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/web/app.stamp
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${bundle_dir}
    COMMAND ${NODE_EXECUTABLE} ${app_dir}/build.mjs --out ${bundle_dir}
    COMMAND ${CMAKE_COMMAND} -E touch ${PROJECT_BINARY_DIR}/web/app.stamp
    DEPENDS ${app_sources} ${app_dir}/build.mjs ${app_dir}/package-lock.json
    COMMENT "Bundling the dashboard page (esbuild)"
    VERBATIM)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/web/embedded_assets.cpp
    COMMAND ${CMAKE_COMMAND} -DDIR=${bundle_dir} -DOUT=${PROJECT_BINARY_DIR}/web/embedded_assets.cpp
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
    DEPENDS ${PROJECT_BINARY_DIR}/web/app.stamp ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
    COMMENT "Embedding the dashboard page"
    VERBATIM)
  set(asset_source ${PROJECT_BINARY_DIR}/web/embedded_assets.cpp)
else()
  set(asset_source no_embedded_assets.cpp)
endif()

add_library(twistmocap_web STATIC foxglove_protocol.cpp foxglove_server.cpp static_assets.cpp ${asset_source})
target_include_directories(twistmocap_web PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(twistmocap_web PUBLIC twistmocap_ws_transport PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> twistmocap_warnings)
