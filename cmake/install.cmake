# What `cmake --install` puts where, and the package config that lets an outside project write
#   find_package(twistmocap REQUIRED)
#   target_link_libraries(app PRIVATE twistmocap::core twistmocap::bus twistmocap::dds)
# Included from the top CMakeLists.txt after src/ (it refers to the targets by name).
#
#   bin/twistmocap                          the CLI
#   include/twistmocap/…                    the headers (core, io, bus, nodes)
#   lib/libtwistmocap_*.a                   the static libraries
#   lib/cmake/twistmocap/                   twistmocapConfig.cmake, version, exported targets
#   share/twistmocap/config/                body model, sensor maps, BVH mappings, DDS profiles
#   share/doc/twistmocap/                   README, docs/*.md, examples/ (buildable, see there)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The libraries a user links, by their exported name (twistmocap::<name>).
set(TWISTMOCAP_PUBLIC_LIBRARIES
  core twistmocap_core     # Eigen only: body model, calibration, FrameSolver, filters, simulation
  io twistmocap_io         # YAML, CSV, BVH
  bus twistmocap_bus       # vendor-neutral messages, QoS, Participant interface
  dds twistmocap_dds       # make_participant(): both vendors
  nodes twistmocap_nodes)  # IMU, fusion and echo nodes

# Paths in the source or build tree are valid in the build tree only: keep them there (the
# installed targets get include/ from INCLUDES DESTINATION). Our own INTERFACE libraries in the
# link interface (the warning flags, Cyclone's idlc_generate target whose sources are compiled
# into twistmocap_idl_cyclone already) carry nothing to link: build tree only as well.
function(twistmocap_keep_build_paths_in_build_tree target)
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs ${target} ${prop})
    if(NOT dirs)
      continue()
    endif()
    set(wrapped "")
    foreach(d IN LISTS dirs)
      if(d MATCHES "^\\$<")
        list(APPEND wrapped "${d}")
      else()
        list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
      endif()
    endforeach()
    set_property(TARGET ${target} PROPERTY ${prop} "${wrapped}")
  endforeach()
endfunction()

# The static libraries a static library links privately must be installed and exported with it
# (CMake puts them in its link interface as $<LINK_ONLY:…>), e.g. twistmocap_dds → both
# backends → the generated type libraries. Walks the link interfaces from the public libraries
# and exports every library of ours it reaches as twistmocap::<name without twistmocap_> (not
# meant to be used directly), so a new internal library needs no change here.
set(_installed_targets "")
set(_todo "")
set(pairs ${TWISTMOCAP_PUBLIC_LIBRARIES})
while(pairs)
  list(POP_FRONT pairs export_name target)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "cmake/install.cmake: no target ${target} (renamed? update TWISTMOCAP_PUBLIC_LIBRARIES)")
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  add_library(twistmocap::${export_name} ALIAS ${target})  # in the tree the installed names too
  list(APPEND _todo ${target})
endwhile()
while(_todo)
  list(POP_FRONT _todo target)
  if(target IN_LIST _installed_targets)
    continue()
  endif()
  list(APPEND _installed_targets ${target})
  twistmocap_keep_build_paths_in_build_tree(${target})
  get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  if(NOT libs)
    continue()
  endif()
  set(kept "")
  foreach(l IN LISTS libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${l}")
    if(TARGET ${dep})
      get_target_property(aliased ${dep} ALIASED_TARGET)
      if(aliased)
        set(dep ${aliased})
      endif()
      get_target_property(imported ${dep} IMPORTED)
      get_target_property(type ${dep} TYPE)
      if(NOT imported AND type STREQUAL "INTERFACE_LIBRARY")
        set(l "$<BUILD_INTERFACE:${l}>")
      elseif(NOT imported)
        get_target_property(name ${dep} EXPORT_NAME)
        if(NOT name)
          string(REGEX REPLACE "^twistmocap_" "" name ${dep})
          set_target_properties(${dep} PROPERTIES EXPORT_NAME ${name})
        endif()
        list(APPEND _todo ${dep})
      endif()
    endif()
    list(APPEND kept "${l}")
  endforeach()
  set_property(TARGET ${target} PROPERTY INTERFACE_LINK_LIBRARIES "${kept}")
endwhile()

install(TARGETS twistmocap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS ${_installed_targets} EXPORT twistmocapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# broad_hdf5.hpp belongs to twistmocap_hdf5 (the CLI's BROAD reader), which is not installed.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/twistmocap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT development PATTERN broad_hdf5.hpp EXCLUDE)

set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/twistmocap)
install(EXPORT twistmocapTargets NAMESPACE twistmocap:: DESTINATION ${_cmake_dir} COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/twistmocapConfig.cmake.in
  ${PROJECT_BINARY_DIR}/twistmocapConfig.cmake INSTALL_DESTINATION ${_cmake_dir} PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/twistmocapConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/twistmocapConfig.cmake ${PROJECT_BINARY_DIR}/twistmocapConfigVersion.cmake
  DESTINATION ${_cmake_dir} COMPONENT development)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/twistmocap/config
  COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples
  COMPONENT development)
