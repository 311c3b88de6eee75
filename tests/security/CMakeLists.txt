# DDS-Security per vendor (docs/security.md): real processes on loopback, each vendor on its own
# domain, enclaves made by `twistmocap security init` in the build tree. The wire checks need
# capture rights on lo (root, as in CI) and are skipped without them.
foreach(case fastdds:80 cyclone:81)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 vendor)
  list(GET parts 1 domain)
  add_test(NAME security.${vendor}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh $<TARGET_FILE:twistmocap> ${vendor} ${domain}
                   ${CMAKE_CURRENT_BINARY_DIR}/work/${vendor})
  set_tests_properties(security.${vendor} PROPERTIES LABELS "dds;security" TIMEOUT 120
    ENVIRONMENT "CYCLONEDDS_URI=;TWISTMOCAP_DDS=;ROS_DOMAIN_ID="
    ENVIRONMENT_MODIFICATION "FASTRTPS_DEFAULT_PROFILES_FILE=unset:")
endforeach()
# The enclave check of bus::validate (no DDS): each missing file named, a complete one accepted.
twistmocap_unit_test(security_options_test SOURCES security_options_test.cpp LIBS twistmocap_bus)
