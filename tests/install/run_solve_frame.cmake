# ctest: run solve_frame (-DEXE=…) and check what it prints (check_solve_frame.cmake).
include(${CMAKE_CURRENT_LIST_DIR}/check_solve_frame.cmake)
execute_process(COMMAND ${EXE} 1.80 OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "solve_frame exited ${rc}:\n${out}${err}")
endif()
check_solve_frame("${out}")
message(STATUS "solve_frame recovered the pose:\n${out}")
