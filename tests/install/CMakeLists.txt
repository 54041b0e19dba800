# SPDX-License-Identifier: Apache-2.0
# The install into a DESTDIR with the build's prefix (/usr/local by default): the files of
# docs/install.md, systemd-analyze verify on the installed units, the services' stop exit
# codes against SuccessExitStatus=. Skipped (77) without systemd-analyze.
add_test(NAME install_systemd
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_INSTALL_PREFIX})
set_tests_properties(install_systemd PROPERTIES LABELS integration TIMEOUT 120
                     SKIP_RETURN_CODE 77)
