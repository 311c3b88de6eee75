cmake_minimum_required(VERSION 3.25)
project(twistmocap VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Wearable inertial motion capture over DDS: twists, product of exponentials, clinical joint angles")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TWISTMOCAP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(TWISTMOCAP_BUILD_TESTS "Build the tests and benchmarks" ON)
option(TWISTMOCAP_FUZZ "Only core, io, bus (CDR) and the libFuzzer targets of tests/fuzz, with clang (docs/fuzzing.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings for our own code only (generated DDS code is compiled without them).
add_library(twistmocap_warnings INTERFACE)
target_compile_options(twistmocap_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)

if(TWISTMOCAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

# The fuzz build (preset `fuzz`, build-fuzz/): the parsers and the sample validation only,
# instrumented for libFuzzer; no DDS backend, node, cli or web, so that it stays cheap to build.
if(TWISTMOCAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TWISTMOCAP_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(src/core)
  add_subdirectory(src/io)
  add_subdirectory(src/bus)  # messages + CDR codec: no vendor header
  set_target_properties(twistmocap_hdf5 PROPERTIES EXCLUDE_FROM_ALL ON)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(src)
include(cmake/install.cmake)  # install and export rules, twistmocap::* aliases
include(cmake/cpack.cmake)    # cpack -G DEB
add_subdirectory(examples)
if(TWISTMOCAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
