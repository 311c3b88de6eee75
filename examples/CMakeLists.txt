# Small programs that show how to use the libraries. Two ways to build them, same targets:
#   - in the tree (the top CMakeLists.txt adds this folder; twistmocap::* are aliases there);
#   - as an outside project against an installed twistmocap:
#       cmake -S <prefix>/share/doc/twistmocap/examples -B build -DCMAKE_PREFIX_PATH=<prefix>
#     (tests/install does exactly that).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(twistmocap_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(twistmocap 0.1 REQUIRED)
  add_compile_options(-Wall -Wextra -Wpedantic)
  set(_warnings "")
else()
  set(_warnings twistmocap_warnings)
endif()

# The per-frame API: core only (Eigen), no DDS.
add_executable(solve_frame solve_frame.cpp)
target_link_libraries(solve_frame PRIVATE twistmocap::core ${_warnings})

# A subscriber on the neutral bus; twistmocap::dds brings both vendors' backends, twistmocap::nodes
# the names of the fusion states.
add_executable(subscribe_skeleton subscribe_skeleton.cpp)
target_link_libraries(subscribe_skeleton PRIVATE twistmocap::bus twistmocap::dds twistmocap::nodes ${_warnings})
