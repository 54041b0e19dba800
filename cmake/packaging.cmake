# SPDX-License-Identifier: Apache-2.0
# The host's configuration directory (/etc/trackbench for the prefix /usr) and the Debian
# package (cpack -G DEB): one package, trackbench, for every PC of a bench; which services
# a PC runs is which units it enables (docs/deployment.md says why one package).
#
# SYSCONFDIR/trackbench holds what differs from host to host and is edited there:
#   cyclonedds.xml   Cyclone DDS for the bench network (from deploy/cyclonedds/multi-pc.xml)
#   station.yaml     the station file (from deploy/stations/station.yaml)
#   security/        the bench's DDS Security files (tb-security bench; mode 0750, empty)
# The units default to these (deploy/systemd). A reinstall from source keeps an edited
# copy (as the environment file, deploy/CMakeLists.txt); in the package they are conffiles,
# with SYSCONFDIR/default/trackbench.
set(TB_CONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/trackbench)
set(TB_CONFFILES "")

# tb_install_conffile(SOURCE NAME): SOURCE into TB_CONFDIR/NAME, unless an edited copy is
# there already (then it is kept and said so; the original stays in the data directory).
function(tb_install_conffile source name)
  install(CODE "
    set(installed \"\$ENV{DESTDIR}${TB_CONFDIR}/${name}\")
    file(READ \"${source}\" want)
    if(EXISTS \"\${installed}\")
      file(READ \"\${installed}\" have)
    endif()
    if(EXISTS \"\${installed}\" AND NOT have STREQUAL want)
      message(STATUS \"Kept: \${installed} (edited; the original is ${source})\")
    else()
      file(INSTALL DESTINATION \"${TB_CONFDIR}\" TYPE FILE FILES \"${source}\"
           RENAME \"${name}\")
    endif()")
  set(TB_CONFFILES ${TB_CONFFILES} ${TB_CONFDIR}/${name} PARENT_SCOPE)
endfunction()

tb_install_conffile(${PROJECT_SOURCE_DIR}/deploy/cyclonedds/multi-pc.xml cyclonedds.xml)
tb_install_conffile(${PROJECT_SOURCE_DIR}/deploy/stations/station.yaml station.yaml)
# The place for the certificates and keys: readable by root and the group only.
install(DIRECTORY DESTINATION ${TB_CONFDIR}/security
        DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE)
# The environment file (deploy/CMakeLists.txt installs it).
list(APPEND TB_CONFFILES ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default/trackbench)

# The package. Build it from a tree configured for the prefix /usr (the units name absolute
# paths, cmake/install.cmake): cmake -B build-deb -DCMAKE_INSTALL_PREFIX=/usr ... &&
# cmake --build build-deb && (cd build-deb && cpack -G DEB).
set(CPACK_PACKAGE_NAME trackbench)
set(CPACK_PACKAGE_VENDOR "trackbench")
set(CPACK_PACKAGE_CONTACT "trackbench maintainers <trackbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
       "Load stations, scenario master, recorder, supervision and bench simulator of a\n"
       "tracked-vehicle load-simulation test bench over Cyclone DDS and CANopen. One package\n"
       "for every PC of a bench: enable the units of the services the PC runs.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
# Install with DESTDIR below the configured prefix, so that the absolute paths of the units,
# SYSCONFDIR (/etc for /usr) and the install checks hold in the package as in an install.
set(CPACK_SET_DESTDIR ON)
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The shared libraries' packages from dpkg-shlibdeps (Cyclone DDS, SUNDIALS, SQLite, ...);
# the rest by hand: tb-security runs openssl, the units need systemd. (The security
# plugins, loaded at run time, are in libddsc0debian, which shlibdeps brings.)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "openssl, systemd")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils, iproute2, sqlite3")
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "trackbench: install prefix ${CMAKE_INSTALL_PREFIX}; a Debian package wants "
                 "-DCMAKE_INSTALL_PREFIX=/usr (docs/deployment.md)")
endif()
# conffiles (dpkg keeps what an administrator changed) and the maintainer scripts.
string(REPLACE ";" "\n" tb_conffiles_text "${TB_CONFFILES}")
file(WRITE ${CMAKE_BINARY_DIR}/debian/conffiles "${tb_conffiles_text}\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/debian/conffiles)
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/deploy/systemd/deb-${script} ${CMAKE_BINARY_DIR}/debian/${script}
                 COPYONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
                 GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  list(APPEND CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/debian/${script})
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
