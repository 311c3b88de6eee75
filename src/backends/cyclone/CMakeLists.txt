# Cyclone DDS backend (C API, idlc types). Private to twistmocap_dds.
find_package(CycloneDDS REQUIRED)

# Types: idlc_generate writes into this directory's build dir (<build>/src/backends/cyclone),
# separate from gen/fastdds: both generators emit the same header names. idlc_generate makes an
# INTERFACE target carrying the .c files; the static library compiles them once, as C.
idlc_generate(TARGET twistmocap_idl_cyclone_generated
  FILES ${PROJECT_SOURCE_DIR}/idl/Common.idl ${PROJECT_SOURCE_DIR}/idl/ImuSample.idl
        ${PROJECT_SOURCE_DIR}/idl/ImuHubSample.idl
        ${PROJECT_SOURCE_DIR}/idl/Skeleton.idl ${PROJECT_SOURCE_DIR}/idl/Calibration.idl
        ${PROJECT_SOURCE_DIR}/idl/Command.idl ${PROJECT_SOURCE_DIR}/idl/Status.idl
  INCLUDES ${PROJECT_SOURCE_DIR}/idl)
# ROS 2 types (idl/ros2): BASE_DIR keeps the <pkg>/msg/ folders, so the generated
# #include "std_msgs/msg/Header.h" lines resolve. NO_TYPE_INFO: no XTypes type information in
# discovery, like rmw_cyclonedds; ROS endpoints match by type name only (ROS2-NOTES).
include(${PROJECT_SOURCE_DIR}/idl/ros2/ros2_idl.cmake)
set(_ros2_idl_files "")
foreach(rel ${TWISTMOCAP_ROS2_IDL})
  list(APPEND _ros2_idl_files ${TWISTMOCAP_ROS2_IDL_DIR}/${rel}.idl)
endforeach()
idlc_generate(TARGET twistmocap_idl_cyclone_ros2_generated NO_TYPE_INFO
  FILES ${_ros2_idl_files}
  BASE_DIR ${TWISTMOCAP_ROS2_IDL_DIR}
  INCLUDES ${TWISTMOCAP_ROS2_IDL_DIR})
add_library(twistmocap_idl_cyclone STATIC)
# PRIVATE: the generated sources must be compiled here only, not again in every consumer.
target_link_libraries(twistmocap_idl_cyclone
  PRIVATE twistmocap_idl_cyclone_generated twistmocap_idl_cyclone_ros2_generated
  PUBLIC CycloneDDS::ddsc)
target_include_directories(twistmocap_idl_cyclone SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

add_library(twistmocap_backend_cyclone STATIC participant.cpp convert.cpp convert_ros2.cpp)
target_include_directories(twistmocap_backend_cyclone PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(twistmocap_backend_cyclone
  PUBLIC twistmocap_bus
  PRIVATE twistmocap_idl_cyclone Threads::Threads twistmocap_warnings)
