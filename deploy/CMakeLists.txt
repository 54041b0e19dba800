# SPDX-License-Identifier: Apache-2.0
# Installs the bench files, the systemd units and the example /etc/default/trackbench
# (docs/install.md). The units and the example name absolute paths, so they are
# configured here from the install directories.
set(TB_DATADIR ${CMAKE_INSTALL_DATADIR}/trackbench)
set(TB_FULL_DATADIR ${CMAKE_INSTALL_FULL_DATADIR}/trackbench)
# systemd looks for system units in /usr/lib/systemd/system and /usr/local/lib/systemd/system
# (systemd.unit(5)), not in a multiarch libdir: so lib/, not CMAKE_INSTALL_LIBDIR.
set(TB_SYSTEMD_UNITDIR lib/systemd/system CACHE STRING
    "Where the systemd units go (relative: below CMAKE_INSTALL_PREFIX)")

foreach(dir cyclonedds vehicles profiles scenarios benches stations calibration canopen fastdds)
  install(DIRECTORY ${dir} DESTINATION ${TB_DATADIR})
endforeach()

file(GLOB units CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/systemd
     ${CMAKE_CURRENT_SOURCE_DIR}/systemd/*.in)
foreach(unit_in ${units})
  string(REGEX REPLACE "\\.in$" "" unit ${unit_in})
  configure_file(systemd/${unit_in} systemd/${unit} @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/systemd/${unit} DESTINATION ${TB_SYSTEMD_UNITDIR})
endforeach()

# The environment file: the example always into the data directory; into
# SYSCONFDIR/default (/etc/default for the prefix /usr) only where no edited copy is
# there, so that a reinstall keeps the bench's settings. FULL_SYSCONFDIR because
# GNUInstallDirs maps the prefix /usr to /etc only in the FULL_ form.
configure_file(default/trackbench.in default/trackbench @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/default/trackbench DESTINATION ${TB_DATADIR}/default)
set(TB_ENV_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default)
install(CODE "
  set(example \"${CMAKE_CURRENT_BINARY_DIR}/default/trackbench\")
  set(installed \"\$ENV{DESTDIR}${TB_ENV_DIR}/trackbench\")
  file(READ \"\${example}\" want)
  if(EXISTS \"\${installed}\")
    file(READ \"\${installed}\" have)
  endif()
  if(EXISTS \"\${installed}\" AND NOT have STREQUAL want)
    message(STATUS \"Kept: \${installed} (edited; the example is in ${TB_FULL_DATADIR}/default)\")
  else()
    file(INSTALL DESTINATION \"${TB_ENV_DIR}\" TYPE FILE FILES \"\${example}\")
  endif()")
