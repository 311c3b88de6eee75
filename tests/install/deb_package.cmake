# ctest: `cpack -G DEB` with the build tree's CPack config, into a scratch directory; the .deb
# must hold the CLI, headers, libraries, package config, config/ and docs, and depend on the
# DDS libraries. -DBUILD=<build dir> -DWORK=<scratch dir>
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND cpack -G DEB --config ${BUILD}/CPackConfig.cmake -B ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(GLOB deb ${WORK}/*.deb)
if(NOT rc EQUAL 0 OR NOT deb)
  message(FATAL_ERROR "cpack -G DEB failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND dpkg-deb -c ${deb} OUTPUT_VARIABLE files RESULT_VARIABLE rc)
execute_process(COMMAND dpkg-deb -f ${deb} Package Version Depends OUTPUT_VARIABLE control)
foreach(f ./usr/bin/twistmocap ./usr/include/twistmocap/core/frame/frame_solver.hpp
          ./usr/include/twistmocap/bus/participant.hpp ./usr/lib/libtwistmocap_core.a ./usr/lib/libtwistmocap_dds.a
          ./usr/lib/cmake/twistmocap/twistmocapConfig.cmake ./usr/lib/cmake/twistmocap/twistmocapTargets.cmake
          ./usr/share/twistmocap/config/sensors/full_body.yaml ./usr/share/twistmocap/config/dds/fastdds-loopback.xml
          ./usr/share/doc/twistmocap/README.md ./usr/share/doc/twistmocap/dds.md
          ./usr/share/doc/twistmocap/examples/solve_frame.cpp)
  string(FIND "${files}" " ${f}\n" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${deb} lacks ${f}:\n${files}")
  endif()
endforeach()
foreach(dep "Package: twistmocap" "Version: @VERSION@" "libfastrtps" "libddsc" "libyaml-cpp" "libeigen3-dev")
  string(REPLACE "@VERSION@" "${VERSION}" dep "${dep}")
  string(FIND "${control}" "${dep}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${deb}: control lacks '${dep}':\n${control}")
  endif()
endforeach()
message(STATUS "${deb}:\n${control}")
file(REMOVE_RECURSE ${WORK})
