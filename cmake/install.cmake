# SPDX-License-Identifier: Apache-2.0
# Install-time check: the systemd units and the example environment file are configured
# with absolute paths from CMAKE_INSTALL_PREFIX (deploy/CMakeLists.txt), so an install
# under another prefix (cmake --install --prefix) would leave units that name programs
# and files which are not there. Stage with DESTDIR instead, or configure for the prefix.
# Included before the subdirectories, so that it runs before anything is installed.
string(REGEX REPLACE "(.)/+$" "\\1" tb_configured_prefix "${CMAKE_INSTALL_PREFIX}")
install(CODE "
  string(REGEX REPLACE \"(.)/+$\" \"\\\\1\" prefix \"\${CMAKE_INSTALL_PREFIX}\")
  if(NOT prefix STREQUAL \"${tb_configured_prefix}\")
    message(FATAL_ERROR \"trackbench: install prefix \${prefix}, but the build was configured \"
      \"for ${tb_configured_prefix} and its systemd units name paths below that. Configure \"
      \"with -DCMAKE_INSTALL_PREFIX=\${prefix}, or install with DESTDIR=<staging dir> \"
      \"(docs/install.md).\")
  endif()")
