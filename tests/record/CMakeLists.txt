# `twistmocap record` / `replay` / `process SESSION` / `recover` / `demo --record` with real
# processes on loopback (docs/recording.md). Domains 190–199 (the node tests' range; 233–239 are
# beyond the RTPS port limit of 232). The independent reader is tests/ros2/mcap_summary.mjs
# (@mcap/core): skipped (77) without node / the npm packages (.ci/install-npm.sh).
set(_record_env "CYCLONEDDS_URI=;TWISTMOCAP_DDS=;ROS_DOMAIN_ID=")
# name, imu vendor, fusion vendor, recorder vendor, first domain (each run uses it and the next two)
set(_record_runs
  "fastdds\;fastdds\;fastdds\;fastdds\;190\;--ros2"
  "cyclone\;cyclone\;cyclone\;cyclone\;193\;--ros2"
  "cross_vendor\;fastdds\;cyclone\;fastdds\;196\;-")
foreach(case IN LISTS _record_runs)
  list(GET case 0 name)
  list(GET case 1 vi)
  list(GET case 2 vf)
  list(GET case 3 vr)
  list(GET case 4 domain)
  list(GET case 5 ros2)
  add_test(NAME record_session_${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_session_test.sh $<TARGET_FILE:twistmocap> ${domain} ${vi} ${vf} ${vr} ${ros2})
  set_tests_properties(record_session_${name} PROPERTIES LABELS "dds;cli;mcap" TIMEOUT 420 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "${_record_env}" ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
endforeach()
# The demo recorded in one command, reprocessed (domain 199; the demo's recorder on cyclone, its
# fusion on Fast DDS: cross-vendor).
add_test(NAME record_demo_cross_vendor
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_record_test.sh $<TARGET_FILE:twistmocap> 199 cyclone fastdds)
set_tests_properties(record_demo_cross_vendor PROPERTIES LABELS "dds;cli;mcap;cross_vendor" TIMEOUT 240 RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77 ENVIRONMENT "${_record_env}" ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
# A full disk (/dev/full) and a path that cannot be created: one line, exit 1 (domain 189).
add_test(NAME record_disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/disk_full_test.sh $<TARGET_FILE:twistmocap> 189)
set_tests_properties(record_disk_full PROPERTIES LABELS "dds;cli" TIMEOUT 120
  ENVIRONMENT "${_record_env}" ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
# The session layout and the recorder node on the in-process fake participant (no DDS).
twistmocap_unit_test(record_session_unit_test SOURCES session_test.cpp LIBS twistmocap_nodes)
