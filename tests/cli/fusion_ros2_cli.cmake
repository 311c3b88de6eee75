# `twistmocap fusion` with its ROS 2 options as a user meets them (cmake -P, EXE = the
# executable, DOMAIN = a free domain, CONFIG = config/): usage errors name the fault (exit 2),
# ROS_DOMAIN_ID is the default domain, and with --ros2 --ros2-imu on an empty bus the fusion
# runs, says so, and reports the ROS inputs it subscribed (exit 1: nothing received).
include(${CMAKE_CURRENT_LIST_DIR}/../support/run_cli.cmake)

run(0 out fusion --help)
foreach(s "--ros2" "--ros2-namespace" "{subject}" "--ros2-world-frame" "--ros2-tf-root-only" "--ros2-imu"
          "ROS_DOMAIN_ID" "ros2_imu_example.yaml")
  expect_in("${out}" "${s}")
endforeach()

run(2 out fusion --ros2-imu --duration 0.3 --domain ${DOMAIN})
expect_in("${out}" "--ros2-imu needs --sensors FILE with a ros2_imu section")
run(2 out fusion --ros2-imu --sensors ${CONFIG}/sensors/full_body.yaml --duration 0.3 --domain ${DOMAIN})
expect_in("${out}" "has no ros2_imu section")
run(2 out fusion --ros2 --ros2-namespace "/twistmocap/{subject}" --duration 0.3 --domain ${DOMAIN})
expect_in("${out}" "a token must not start with a digit")

set(ENV{ROS_DOMAIN_ID} "4x")
run(2 out fusion --duration 0.3)
expect_in("${out}" "ROS_DOMAIN_ID '4x' is not a domain id 0..232")

set(ENV{ROS_DOMAIN_ID} "${DOMAIN}")
foreach(vendor fastdds cyclone)
  run(1 out fusion --dds ${vendor} --ros2 --ros2-imu --sensors ${CONFIG}/sensors/ros2_imu_example.yaml --duration 0.5)
  expect_in("${out}" "domain ${DOMAIN}")
  expect_in("${out}" "no IMU sample received")
  expect_in("${out}" "/pelvis_imu/imu/data")
  expect_in("${out}" "left_thigh_imu")
endforeach()
