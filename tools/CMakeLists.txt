# SPDX-License-Identifier: Apache-2.0
# Scripts that are programs of their own: tb-security (the bench's DDS Security files).
set(TB_VERSION ${PROJECT_VERSION})
configure_file(tb-security ${CMAKE_BINARY_DIR}/bin/tb-security @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_BINARY_DIR}/bin/tb-security DESTINATION ${CMAKE_INSTALL_BINDIR})

# The build's own bench CA and identities (build/security), for the main job and the
# integration tests on loopback: made once, again when tb-security changes. A deployment
# makes its own with tb-security bench /etc/trackbench/security (docs/security.md).
set(TB_BUILD_SECURITY_DIR ${CMAKE_BINARY_DIR}/security CACHE INTERNAL "")
add_custom_command(OUTPUT ${TB_BUILD_SECURITY_DIR}/bench.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${TB_BUILD_SECURITY_DIR}
  COMMAND ${CMAKE_BINARY_DIR}/bin/tb-security bench ${TB_BUILD_SECURITY_DIR} --org "trackbench build"
  COMMAND ${CMAKE_COMMAND} -E touch ${TB_BUILD_SECURITY_DIR}/bench.stamp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tb-security
  COMMENT "tb-security: the build's bench CA and identities in ${TB_BUILD_SECURITY_DIR}")
add_custom_target(tb_build_security ALL DEPENDS ${TB_BUILD_SECURITY_DIR}/bench.stamp)
