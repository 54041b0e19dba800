# SPDX-License-Identifier: Apache-2.0
# trackbench: top-level build. Libraries in common/, programs in services/, wire types in idl/.
# 3.25: what CMakePresets.json (version 6) needs.
cmake_minimum_required(VERSION 3.25)
project(trackbench VERSION 0.1.0 DESCRIPTION "Tracked-vehicle load-simulation test bench" LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(TB_WERROR "Treat compiler warnings as errors" OFF)
option(TB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
include(CTest)

find_package(CycloneDDS REQUIRED)
# tb_ode is written against the SUNDIALS 6 API (realtype, which 7.0 removed, and 6's error
# handling): 6.x only. The check after find_package catches version files that would
# accept any newer version.
find_package(SUNDIALS 6 REQUIRED)
if(NOT SUNDIALS_VERSION VERSION_GREATER_EQUAL 6 OR NOT SUNDIALS_VERSION VERSION_LESS 7)
  message(FATAL_ERROR "SUNDIALS ${SUNDIALS_VERSION} found in ${SUNDIALS_DIR}: trackbench needs "
                      "6.x (the libsundials-dev of Debian 12); point SUNDIALS_DIR at a 6.x install")
endif()
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
# jansson writes JSON (tb_svc, and the --json output of tb-report, tb-calib, tb-ctlsim;
# Debian libjansson-dev, in deploy/install-deps.sh).
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

include(cmake/trackbench.cmake)
include(cmake/install.cmake)
# Before deploy/: the units are configured with TB_CONFDIR.
include(cmake/packaging.cmake)
include(cmake/subdirs.cmake)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(deploy)
