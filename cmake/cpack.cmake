# `cpack -G DEB` (from the build directory): one package with the CLI, the libraries and headers,
# the package config, config/ and the docs (the install rules of cmake/install.cmake).
set(CPACK_PACKAGE_NAME twistmocap)
set(CPACK_PACKAGE_VENDOR "twistmocap")
set(CPACK_PACKAGE_CONTACT "twistmocap maintainers <twistmocap@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "Wearable inertial motion capture middleware: IMU and fusion nodes on \
Fast DDS and Cyclone DDS, sensor-to-segment calibration, product-of-exponentials kinematics and \
ISB joint angles. Contains the twistmocap command, the C++20 static libraries with their headers \
and CMake package config (find_package(twistmocap)), example configuration, examples and \
documentation.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_README ${PROJECT_SOURCE_DIR}/README.md)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Run-time libraries of the CLI from dpkg-shlibdeps; the -dev packages because the installed
# CMake config finds them (find_dependency) and the headers include Eigen.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "libeigen3-dev (>= 3.3), libyaml-cpp-dev, libfastrtps-dev (>= 2.9), libfastcdr-dev, cyclonedds-dev (>= 0.10)")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake (>= 3.25), g++ (>= 12)")

set(CPACK_GENERATOR DEB)
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/build/;/build-asan/;/\\\\.git/")
include(CPack)
