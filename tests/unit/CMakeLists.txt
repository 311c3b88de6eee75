foreach(area lie body kinematics calibration angles frame assembly fusion metrics sim filters io cli pipeline)
  add_subdirectory(${area})
endforeach()
