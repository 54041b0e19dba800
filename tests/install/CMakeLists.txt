# SPDX-License-Identifier: Apache-2.0
# The install into a DESTDIR with the build's prefix (/usr/local by default): the files of
# docs/install.md, systemd-analyze verify on the installed units, the services' stop exit
# codes against SuccessExitStatus=. Skipped (77) without systemd-analyze.
add_test(NAME install_systemd
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_INSTALL_PREFIX})
set_tests_properties(install_systemd PROPERTIES LABELS integration TIMEOUT 120
                     SKIP_RETURN_CODE 77)

# The Debian package (cmake/packaging.cmake): built from a fresh tree for /usr (the programs
# only: about 25 s of CPU, 1.5 min on a loaded 2-core VM), installed with dpkg into a fresh
# root, conffiles kept and purged, the units verified there (docs/deployment.md). Skipped
# (77) without dpkg-dev, ninja or systemd-analyze.
get_property(tb_programs GLOBAL PROPERTY TB_PROGRAMS)
add_test(NAME install_package
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py ${PROJECT_SOURCE_DIR} ${tb_programs})
set_tests_properties(install_package PROPERTIES LABELS integration TIMEOUT 600
                     SKIP_RETURN_CODE 77)
