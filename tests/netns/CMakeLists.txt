# Multi-host tests: IMU node, fusion and echo each in its own network namespace, joined by
# veth links with namespace-only addresses that the script creates and removes (needs root;
# skipped otherwise). Label `netns`.
set(_netns_runs
  "fastdds\;fastdds\;fastdds\;220"
  "cyclone\;cyclone\;cyclone\;221"
  "fastdds\;cyclone\;fastdds\;222")
foreach(run IN LISTS _netns_runs)
  list(GET run 0 v_imu)
  list(GET run 1 v_fusion)
  list(GET run 2 v_echo)
  list(GET run 3 domain)
  set(name netns_pipeline_${v_imu}_${v_fusion}_${v_echo})
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_pipeline.sh $<TARGET_FILE:twistmocap>
                   ${v_imu} ${v_fusion} ${v_echo} ${domain})
  set_tests_properties(${name} PROPERTIES LABELS "netns;dds" SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# An independent ROS 2 implementation from npm (tests/ros2, installed by .ci/install-npm.sh)
# decodes what our participants publish, in a network namespace of its own with multicast
# on its loopback only (ros2_client.sh; needs root; skipped otherwise). Label `ros2`.
set(_ros2_client_runs
  "imu\;fastdds\;223" "imu\;cyclone\;224"
  # Latched topics rewritten every second, the client joining once they exist.
  "fixture\;fastdds\;225\;republish\;present" "fixture\;cyclone\;226\;republish\;present"
  # Late joiner: the latched topics are written once, before the client exists — only
  # transient local (a reliable writer's history, repaired on the client's ACKNACK) delivers.
  "late_joiner\;fastdds\;227\;once\;present" "late_joiner\;cyclone\;228\;once\;present"
  # The unfixed library replies to Fast DDS writers on the wrong port (tests/ros2/rtps_fixes.mjs):
  # no late-joiner sample then. Asserted, so that a library change shows.
  "late_joiner_library_acknack\;fastdds\;229\;once\;absent\;--library-acknack"
  # `twistmocap demo --ros2`: subject 1's tf, tf_static, joint_states, robot_description
  # (true orientations: the ROS output is under test here, not the onboard filter).
  "demo\;fastdds\;230\;--motion\;upper_limb\;--source\;quaternion" "demo\;cyclone\;231\;--motion\;upper_limb\;--source\;quaternion")
foreach(run IN LISTS _ros2_client_runs)
  list(GET run 0 mode)
  list(GET run 1 vendor)
  list(GET run 2 domain)
  set(name ros2_client_${mode}_${vendor})
  if(mode STREQUAL "imu")
    set(args imu)
  elseif(mode STREQUAL "demo")
    list(SUBLIST run 3 -1 demo_args)
    set(args demo ${demo_args})
  else()
    list(SUBLIST run 3 -1 fixture_args)
    set(args fixture $<TARGET_FILE:ros2_fixture_publisher> ${fixture_args})
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_client.sh $<TARGET_FILE:twistmocap> ${vendor} ${domain} ${args})
  set_tests_properties(${name} PROPERTIES LABELS "netns;dds;ros2" SKIP_RETURN_CODE 77 TIMEOUT 90)
  if(mode STREQUAL "demo")
    # Four processes of ours plus the client on 2 cores: alone, or (seen under ASan) the IMU
    # node's samples come later than the fusion's bounded wait and no calibration completes.
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()

# Scale-out (docs/scale-out.md): two fusions share 20 subjects by DDS partition (ward-a /
# ward-b), one echo sees every subject, each from exactly its own fusion. Five namespaces,
# 23 processes: alone (RUN_SERIAL). Vendors: IMU, fusion A, fusion B, echo.
set(_scaleout_runs
  "fastdds\;fastdds\;fastdds\;fastdds\;171"
  "cyclone\;cyclone\;cyclone\;cyclone\;172"
  "fastdds\;cyclone\;fastdds\;cyclone\;173")
foreach(run IN LISTS _scaleout_runs)
  list(GET run 0 v_imu)
  list(GET run 1 v_fa)
  list(GET run 2 v_fb)
  list(GET run 3 v_echo)
  list(GET run 4 domain)
  set(name netns_scaleout_${v_imu}_${v_fa}_${v_fb}_${v_echo})
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_scaleout.sh $<TARGET_FILE:twistmocap>
                   ${v_imu} ${v_fa} ${v_fb} ${v_echo} ${domain})
  set_tests_properties(${name} PROPERTIES LABELS "netns;dds" SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
endforeach()

# Discovery server on a network without multicast (Fast DDS; Cyclone is a usage error).
add_test(NAME netns_discovery_server
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_discovery_server.sh $<TARGET_FILE:twistmocap> 174)
set_tests_properties(netns_discovery_server PROPERTIES LABELS "netns;dds" SKIP_RETURN_CODE 77 TIMEOUT 120)
# Two servers relaying to each other: the IMU node knows only server 0, fusion and echo only 1.
add_test(NAME netns_discovery_server_two
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_discovery_server.sh $<TARGET_FILE:twistmocap> 175 two)
set_tests_properties(netns_discovery_server_two PROPERTIES LABELS "netns;dds" SKIP_RETURN_CODE 77 TIMEOUT 120)
