# libFuzzer targets (docs/fuzzing.md). Two halves:
#  - in the fuzz build (TWISTMOCAP_FUZZ=ON, clang, build-fuzz/): the targets themselves;
#  - in the default build: one ctest entry per target that runs it briefly from build-fuzz/ on
#    its seed corpus (skips with 77 when build-fuzz/ has not been built, fails then in CI).
set(TWISTMOCAP_FUZZ_TARGETS bvh csv yaml vendor cdr sample mcap)

if(TWISTMOCAP_FUZZ)
  function(twistmocap_fuzz_target name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(fuzz_${name} fuzz_${name}.cpp ${ARG_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS} twistmocap_warnings)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endfunction()
  twistmocap_fuzz_target(bvh LIBS twistmocap_io)
  twistmocap_fuzz_target(csv LIBS twistmocap_io)
  twistmocap_fuzz_target(yaml LIBS twistmocap_io)
  twistmocap_fuzz_target(vendor LIBS twistmocap_io)
  twistmocap_fuzz_target(cdr LIBS twistmocap_bus)
  # The node's own conversions (fusion_messages.cpp: no DDS, no thread), not a copy of them.
  twistmocap_fuzz_target(sample SOURCES ${PROJECT_SOURCE_DIR}/src/nodes/fusion_messages.cpp LIBS twistmocap_bus)
  twistmocap_fuzz_target(mcap LIBS twistmocap_io twistmocap_bus)
  # Writes the seeds tests/data has no small example of (make_seeds.sh); not built by default.
  add_executable(make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
  target_link_libraries(make_seeds PRIVATE twistmocap_io twistmocap_bus twistmocap_warnings)
  return()
endif()

# Default build: the short CI runs (2 s each, fixed seed, new inputs into a scratch directory so
# that the committed corpus never changes).
foreach(name ${TWISTMOCAP_FUZZ_TARGETS})
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_target.sh ${PROJECT_SOURCE_DIR}/build-fuzz/bin/fuzz_${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_${name} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name} 2)
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()
