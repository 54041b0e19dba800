# SPDX-License-Identifier: Apache-2.0
# Installs the bench, vehicle, profile and scenario files and the systemd units.
foreach(dir cyclonedds vehicles profiles scenarios benches systemd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${dir} DESTINATION ${CMAKE_INSTALL_DATADIR}/trackbench)
  endif()
endforeach()
