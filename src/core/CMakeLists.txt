# core: Eigen only. No DDS, no files, no threads, no clocks.
add_library(twistmocap_core STATIC)
target_include_directories(twistmocap_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(twistmocap_core PUBLIC Eigen3::Eigen PRIVATE twistmocap_warnings)
foreach(area lie body kinematics calibration angles frame assembly fusion metrics sim filters pipeline)
  add_subdirectory(${area})
endforeach()
