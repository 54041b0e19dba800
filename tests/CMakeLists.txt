# SPDX-License-Identifier: Apache-2.0
# Adds every folder below tests/ that has a CMakeLists.txt.
tb_add_subdirectories()

# Every test runs secured with the build's bench files (tools/CMakeLists.txt, build/security)
# unless its caller set TB_SECURITY_DIR or TB_INSECURE: ctest reads this when it loads the
# tests, so each test process inherits it (docs/security.md).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/security_env.cmake
  "if(NOT DEFINED ENV{TB_SECURITY_DIR})\n  set(ENV{TB_SECURITY_DIR} \"${TB_BUILD_SECURITY_DIR}\")\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/security_env.cmake)
