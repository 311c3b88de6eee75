# `twistmocap ros2-bridge` as a user meets it (cmake -P, EXE = the executable): the help says
# why it exists next to `fusion --ros2`, bad names are usage errors (exit 2) naming the fault,
# and on an empty bus it runs for its duration and reports that nothing came (exit 1).
include(${CMAKE_CURRENT_LIST_DIR}/../support/run_cli.cmake)

function(expect_in text what)
  string(FIND "${text}" "${what}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected \"${what}\" in:\n${text}")
  endif()
endfunction()

run(0 out ros2-bridge --help)
foreach(s "fusion --ros2" "ROS_DOMAIN_ID" "--ros2-namespace" "{subject}" "--ros2-world-frame" "--no-tf"
          "--no-joint-states" "--tf-root-only" "--height" "--domain")
  expect_in("${out}" "${s}")
endforeach()

run(2 out ros2-bridge --ros2-namespace "/twistmocap/{subject}" --duration 0.2 --domain ${DOMAIN})
expect_in("${out}" "a token must not start with a digit")
run(2 out ros2-bridge --ros2-namespace "twistmocap/s{subject}" --duration 0.2 --domain ${DOMAIN})
expect_in("${out}" "must start with '/'")
run(2 out ros2-bridge --ros2-world-frame "/map" --duration 0.2 --domain ${DOMAIN})
expect_in("${out}" "no leading '/'")

foreach(vendor fastdds cyclone)
  run(1 out ros2-bridge --dds ${vendor} --duration 0.5 --domain ${DOMAIN})
  expect_in("${out}" "nothing received")
  expect_in("${out}" "namespace /twistmocap/subject{subject} (subject 1: /twistmocap/subject1)")
endforeach()
