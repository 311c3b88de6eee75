# Fast DDS backend (C++ API, fastddsgen types). Private to twistmocap_dds.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Types: generated at build time into <build>/gen/fastdds, never committed. One fastddsgen run
# for all files, because every run also rewrites the included Common.* (two runs in parallel
# would race on them). Never -typeobject: Cyclone drops endpoints with Fast DDS type objects.
set(TWISTMOCAP_IDL_NAMES Common ImuSample ImuHubSample Skeleton Calibration Command Status)
set(_gen ${PROJECT_BINARY_DIR}/gen/fastdds)
set(_idl_files "")
set(_gen_sources "")
set(_gen_outputs "")
foreach(n ${TWISTMOCAP_IDL_NAMES})
  list(APPEND _idl_files ${PROJECT_SOURCE_DIR}/idl/${n}.idl)
  list(APPEND _gen_sources ${_gen}/${n}.cxx ${_gen}/${n}PubSubTypes.cxx)
  list(APPEND _gen_outputs ${_gen}/${n}.cxx ${_gen}/${n}PubSubTypes.cxx ${_gen}/${n}.h ${_gen}/${n}PubSubTypes.h)
endforeach()
add_custom_command(
  OUTPUT ${_gen_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${FASTDDSGEN} -replace -d ${_gen} ${_idl_files}
  DEPENDS ${_idl_files}
  COMMENT "fastddsgen: twistmocap IDL -> gen/fastdds"
  VERBATIM)

# ROS 2 types (idl/ros2): fastddsgen writes every included file flat into its output folder
# while the #include lines keep their paths (DDS-NOTES). So each IDL gets its own scratch run
# (no two runs write the same file), and only its own four files are copied to
# gen/fastdds_ros2/<pkg>/msg/, where the included paths resolve.
include(${PROJECT_SOURCE_DIR}/idl/ros2/ros2_idl.cmake)
set(_ros2_gen ${PROJECT_BINARY_DIR}/gen/fastdds_ros2)
set(_ros2_idl_files "")
foreach(rel ${TWISTMOCAP_ROS2_IDL})
  list(APPEND _ros2_idl_files ${TWISTMOCAP_ROS2_IDL_DIR}/${rel}.idl)
endforeach()
foreach(rel ${TWISTMOCAP_ROS2_IDL})
  get_filename_component(n ${rel} NAME)
  get_filename_component(pkg_dir ${rel} DIRECTORY)
  string(REPLACE "/" "_" run_name ${rel})
  set(run ${_ros2_gen}/_runs/${run_name})
  set(out ${_ros2_gen}/${pkg_dir})
  set(files ${n}.h ${n}.cxx ${n}PubSubTypes.h ${n}PubSubTypes.cxx)
  set(outputs "")
  foreach(f ${files})
    list(APPEND outputs ${out}/${f})
  endforeach()
  list(TRANSFORM files PREPEND ${run}/ OUTPUT_VARIABLE run_files)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${run} ${out}
    COMMAND ${FASTDDSGEN} -replace -I ${TWISTMOCAP_ROS2_IDL_DIR} -d ${run} ${TWISTMOCAP_ROS2_IDL_DIR}/${rel}.idl
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${run_files} ${out}
    DEPENDS ${_ros2_idl_files}
    COMMENT "fastddsgen: ROS 2 ${rel}.idl -> gen/fastdds_ros2"
    VERBATIM)
  list(APPEND _gen_sources ${out}/${n}.cxx ${out}/${n}PubSubTypes.cxx)
endforeach()

# Generated code: compiled without our warning flags (it is not ours to fix).
add_library(twistmocap_idl_fastdds STATIC ${_gen_sources})
target_include_directories(twistmocap_idl_fastdds SYSTEM PUBLIC ${_gen} ${_ros2_gen})
target_link_libraries(twistmocap_idl_fastdds PUBLIC fastrtps fastcdr)

add_library(twistmocap_backend_fastdds STATIC participant.cpp convert.cpp convert_ros2.cpp)
target_include_directories(twistmocap_backend_fastdds PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(twistmocap_backend_fastdds
  PUBLIC twistmocap_bus
  PRIVATE twistmocap_idl_fastdds Threads::Threads twistmocap_warnings)
