# Included by the CLI test scripts (cmake -P): run(<expected exit code> <output var> args...)
# runs ${EXE} with the arguments and fails the test on another exit code, showing both streams.
function(run expect out)
  execute_process(COMMAND ${EXE} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE so ERROR_VARIABLE se)
  if(NOT rc EQUAL ${expect})
    message(FATAL_ERROR "twistmocap ${ARGN}\n exit ${rc}, expected ${expect}\n stdout: ${so}\n stderr: ${se}")
  endif()
  set(${out} "${so}${se}" PARENT_SCOPE)
endfunction()

# expect_in(<text> <what>): fails the test unless <what> occurs in <text>.
function(expect_in text what)
  string(FIND "${text}" "${what}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected \"${what}\" in:\n${text}")
  endif()
endfunction()
