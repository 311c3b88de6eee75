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
