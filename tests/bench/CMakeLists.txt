# Google Benchmark programs: built by default, never registered with ctest (timings are not tests).
# bench_kinematics: PoE vs per-DoF rotation chain vs orocos-kdl, and one full frame.
find_package(benchmark QUIET)
find_package(orocos_kdl QUIET)

if(orocos_kdl_FOUND)
  # The body model as a KDL tree; also linked by the KDL agreement unit test.
  add_library(twistmocap_kdl_body STATIC kdl_body.cpp)
  target_include_directories(twistmocap_kdl_body PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(twistmocap_kdl_body SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(twistmocap_kdl_body PUBLIC twistmocap_core ${orocos_kdl_LIBRARIES} PRIVATE twistmocap_warnings)
endif()

if(benchmark_FOUND AND orocos_kdl_FOUND)
  add_executable(bench_kinematics bench_kinematics.cpp)
  target_link_libraries(bench_kinematics PRIVATE twistmocap_core twistmocap_kdl_body benchmark::benchmark
                                                 twistmocap_warnings)
else()
  message(WARNING "bench_kinematics not built: needs Google Benchmark and orocos-kdl (libbenchmark-dev, liborocos-kdl-dev)")
endif()

# bench_filters: one orientation-filter update, 6D and 9D, both filters (helper "filters").
if(benchmark_FOUND)
  add_executable(bench_filters bench_filters.cpp)
  target_link_libraries(bench_filters PRIVATE twistmocap_core benchmark::benchmark twistmocap_warnings)
endif()

# bench_process: offline pipeline (`process`) throughput as a multiple of real time; filter cost per sample.
if(benchmark_FOUND)
  add_executable(bench_process bench_process.cpp)
  target_link_libraries(bench_process PRIVATE twistmocap_core twistmocap_io benchmark::benchmark twistmocap_warnings)
endif()

# bench_mcap: recording throughput (io::McapWriter + bus::cdr) and compression of an IMU stream.
if(benchmark_FOUND)
  add_executable(bench_mcap bench_mcap.cpp)
  target_link_libraries(bench_mcap PRIVATE twistmocap_core twistmocap_io twistmocap_bus benchmark::benchmark
                                           twistmocap_warnings)
endif()

# bench_hub_write: one instant of a 15-sensor subject as 15 ImuSample writes vs one
# ImuHubSample write, per vendor, reader matched on loopback (DDS domain 162).
if(benchmark_FOUND)
  add_executable(bench_hub_write bench_hub_write.cpp)
  target_link_libraries(bench_hub_write PRIVATE twistmocap_dds benchmark::benchmark Threads::Threads twistmocap_warnings)
endif()
