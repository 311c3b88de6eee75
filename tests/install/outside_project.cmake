# ctest: the library as an outside project sees it. Installs the build tree into a fresh prefix,
# configures and builds the installed examples (share/doc/twistmocap/examples) as their own
# project with find_package(twistmocap), and runs what it built: solve_frame must give back its
# pose (check_solve_frame.cmake) and subscribe_skeleton must join the bus with both vendors.
# -DBUILD=<build dir> -DWORK=<scratch dir> -DGENERATOR=<generator> [-DLAUNCHER=<ccache>]
# -DDOMAIN=<unused domain id> [-DFLAGS=<compile and link flags, e.g. the sanitizers>]
include(${CMAKE_CURRENT_LIST_DIR}/check_solve_frame.cmake)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})

foreach(f bin/twistmocap include/twistmocap/core/frame/frame_solver.hpp include/twistmocap/bus/participant.hpp
          lib/cmake/twistmocap/twistmocapConfig.cmake lib/cmake/twistmocap/twistmocapConfigVersion.cmake
          lib/cmake/twistmocap/twistmocapTargets.cmake share/twistmocap/config/body/default.yaml
          share/doc/twistmocap/architecture.md share/doc/twistmocap/examples/CMakeLists.txt)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
run("installed CLI" ${prefix}/bin/twistmocap --help)

set(configure ${CMAKE_COMMAND} -S ${prefix}/share/doc/twistmocap/examples -B ${WORK}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
if(LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
if(FLAGS)
  list(APPEND configure "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}")
endif()
run("configure the examples against ${prefix}" ${configure})
run("build the examples" ${CMAKE_COMMAND} --build ${WORK}/build -j 2)

run("solve_frame" ${WORK}/build/solve_frame 1.80)
check_solve_frame("${out}")

# Links and joins the bus (a domain nobody uses: times out, exit 1, with either vendor).
foreach(vendor fastdds cyclone)
  execute_process(COMMAND ${WORK}/build/subscribe_skeleton --dds ${vendor} --domain ${DOMAIN} --count 1 --timeout 0.2
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR NOT out MATCHES "subscribed to .* \\(${vendor}\\)\ntimeout after 0.2 s")
    message(FATAL_ERROR "subscribe_skeleton --dds ${vendor}: exit ${rc}\n${out}${err}")
  endif()
endforeach()
message(STATUS "installed into ${prefix}; the examples built against it and ran")
file(REMOVE_RECURSE ${WORK})
