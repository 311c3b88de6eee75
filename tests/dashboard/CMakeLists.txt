# The dashboard's browser tests (README.md here): headless Debian Chromium + playwright-core
# (npm ci --prefix tests/dashboard) against mock_server.mjs, no DDS. page_mock_test builds the
# app from src/web/app (needs npm ci --prefix src/web/app) unless DASHBOARD_APP_DIR names a
# built bundle. The fault cases must fail exactly the faulted check: they show the checks can
# fail. Skipped (77) without node, the npm packages or /usr/bin/chromium.
set(DASHBOARD_APP_DIR "" CACHE PATH "A built dashboard bundle for page_mock_test (default: build src/web/app)")
set(_app_args)
if(DASHBOARD_APP_DIR)
  set(_app_args --static ${DASHBOARD_APP_DIR})
endif()
add_test(NAME page_mock_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/page_mock_test.sh ${_app_args}
                 --artifacts ${CMAKE_CURRENT_BINARY_DIR}/page_mock_artifacts)
set(_tests page_mock_test)
foreach(fault plot avatar token)
  add_test(NAME page_mock_fault_${fault}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/page_mock_test.sh ${_app_args} --fault ${fault}
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR}/page_mock_fault_${fault}
                   -- --checks load,${fault})
  list(APPEND _tests page_mock_fault_${fault})
endforeach()
# One browser at a time: the host has 2 cores and the frame-rate figures would suffer.
set_tests_properties(${_tests} PROPERTIES LABELS "dashboard;browser" SKIP_RETURN_CODE 77 TIMEOUT 200
                     RESOURCE_LOCK browser)

# On live data: real IMU, fusion and dashboard processes (live_dashboard_test.sh), one subject
# walking per vendor and across vendors, and ten subjects for the frame-rate figures. Serial: the
# stale check's 100 ms and the frame rate are measured, and 2 cores are all there is.
set(_live)
foreach(spec "fastdds;fastdds;fastdds;121" "cyclone;cyclone;cyclone;122" "fastdds;cyclone;fastdds;123")
  list(GET spec 0 vi)
  list(GET spec 1 vf)
  list(GET spec 2 vd)
  list(GET spec 3 domain)
  if(vi STREQUAL vf)
    set(name dashboard_live_${vi})
  else()
    set(name dashboard_live_cross_vendor)
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_dashboard_test.sh --exe $<TARGET_FILE:twistmocap>
                   --domain ${domain} --imu-dds ${vi} --fusion-dds ${vf} --dashboard-dds ${vd}
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR}/${name})
  list(APPEND _live ${name})
endforeach()
add_test(NAME dashboard_live_10_subjects
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_dashboard_test.sh --exe $<TARGET_FILE:twistmocap>
                 --domain 124 --subjects 10 --artifacts ${CMAKE_CURRENT_BINARY_DIR}/dashboard_live_10_subjects)
list(APPEND _live dashboard_live_10_subjects)
set_tests_properties(${_live} PROPERTIES LABELS "dashboard;browser;dds;process" SKIP_RETURN_CODE 77 TIMEOUT 300
                     RUN_SERIAL TRUE)

# `twistmocap demo --dashboard` (domain 125, port 8797).
add_test(NAME dashboard_demo
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_dashboard_test.sh $<TARGET_FILE:twistmocap> 8797 125)
set_tests_properties(dashboard_demo PROPERTIES LABELS "dashboard;dds;process" SKIP_RETURN_CODE 77 TIMEOUT 180
                     RUN_SERIAL TRUE)

# The page's in-place Skeleton reader (src/web/app/src/fastskel.js) against the generic CDR
# decoder on 500 random messages.
find_program(NODE_FOR_TESTS node)
if(NODE_FOR_TESTS)
  add_test(NAME dashboard_app_fastskel COMMAND ${NODE_FOR_TESTS} ${PROJECT_SOURCE_DIR}/src/web/app/test/fastskel.test.mjs)
  set_tests_properties(dashboard_app_fastskel PROPERTIES LABELS "dashboard;unit" TIMEOUT 60)
endif()
