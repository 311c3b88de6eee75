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

# Every installed header compiles with only the exported targets' usage requirements.
file(GLOB_RECURSE headers RELATIVE ${prefix}/include ${prefix}/include/twistmocap/*.hpp)
set(tu "")
foreach(h IN LISTS headers)
  string(APPEND tu "#include \"${h}\"\n")
endforeach()
file(WRITE ${WORK}/headers/all_headers.cpp "${tu}")
file(WRITE ${WORK}/headers/CMakeLists.txt "cmake_minimum_required(VERSION 3.25)
project(all_headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(twistmocap REQUIRED)
add_library(all_headers OBJECT all_headers.cpp)
target_compile_options(all_headers PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(all_headers PRIVATE twistmocap::core twistmocap::io twistmocap::bus twistmocap::dds twistmocap::nodes)
")
set(configure_headers ${configure})
list(TRANSFORM configure_headers REPLACE "^${prefix}/share/doc/twistmocap/examples$" "${WORK}/headers")
list(TRANSFORM configure_headers REPLACE "^${WORK}/build$" "${WORK}/headers/build")
run("configure the all-headers project" ${configure_headers})
list(LENGTH headers n_headers)
if(n_headers LESS 40)
  message(FATAL_ERROR "only ${n_headers} headers installed:\n${headers}")
endif()
run("compile the ${n_headers} installed headers" ${CMAKE_COMMAND} --build ${WORK}/headers/build)

# Links and joins the bus (a domain nobody uses: times out, exit 1, with either vendor).
foreach(vendor fastdds cyclone)
  execute_process(COMMAND ${WORK}/build/subscribe_skeleton --dds ${vendor} --domain ${DOMAIN} --count 1 --timeout 0.2
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR NOT out MATCHES "subscribed to .* \\(${vendor}\\)\ntimeout after 0.2 s")
    message(FATAL_ERROR "subscribe_skeleton --dds ${vendor}: exit ${rc}\n${out}${err}")
  endif()
endforeach()
message(STATUS "installed into ${prefix}; its ${n_headers} headers compile, the examples built against it and ran")
file(REMOVE_RECURSE ${WORK})
