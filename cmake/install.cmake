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
# Static libraries that twistmocap::dds links privately: installed and exported so that the
# installed libtwistmocap_dds.a can be linked, but not meant to be used directly.
set(TWISTMOCAP_LINK_ONLY_LIBRARIES
  backend_fastdds twistmocap_backend_fastdds
  backend_cyclone twistmocap_backend_cyclone
  idl_fastdds twistmocap_idl_fastdds
  idl_cyclone twistmocap_idl_cyclone)
# Build-tree helpers that must not reach the installed link interface: the warning flags
# (compile-only) and Cyclone's idlc_generate target (its sources are compiled into
# twistmocap_idl_cyclone already).
set(TWISTMOCAP_BUILD_ONLY_DEPENDENCIES twistmocap_warnings twistmocap_idl_cyclone_generated)

# Paths in the source or build tree are valid in the build tree only: keep them there, and let
# INCLUDES DESTINATION give the installed targets include/.
function(twistmocap_keep_paths_in_build_tree target)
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
  get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  if(libs)
    set(kept "")
    foreach(l IN LISTS libs)
      set(build_only FALSE)
      foreach(dep IN LISTS TWISTMOCAP_BUILD_ONLY_DEPENDENCIES)
        if(l STREQUAL dep OR l STREQUAL "$<LINK_ONLY:${dep}>")
          set(build_only TRUE)
        endif()
      endforeach()
      if(build_only)
        list(APPEND kept "$<BUILD_INTERFACE:${l}>")
      else()
        list(APPEND kept "${l}")
      endif()
    endforeach()
    set_property(TARGET ${target} PROPERTY INTERFACE_LINK_LIBRARIES "${kept}")
  endif()
endfunction()

set(_installed_targets "")
foreach(list_name TWISTMOCAP_PUBLIC_LIBRARIES TWISTMOCAP_LINK_ONLY_LIBRARIES)
  set(pairs ${${list_name}})
  while(pairs)
    list(POP_FRONT pairs export_name target)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
    twistmocap_keep_paths_in_build_tree(${target})
    list(APPEND _installed_targets ${target})
    if(list_name STREQUAL "TWISTMOCAP_PUBLIC_LIBRARIES")
      # In the tree the same names as installed (examples/ builds either way).
      add_library(twistmocap::${export_name} ALIAS ${target})
    endif()
  endwhile()
endforeach()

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
