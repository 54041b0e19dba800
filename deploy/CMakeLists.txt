# SPDX-License-Identifier: Apache-2.0
# Installs the bench, vehicle, profile and scenario files and the systemd units.
foreach(dir cyclonedds vehicles profiles scenarios benches stations)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${dir} DESTINATION ${CMAKE_INSTALL_DATADIR}/trackbench)
  endif()
endforeach()
install(DIRECTORY systemd/ DESTINATION lib/systemd/system)
