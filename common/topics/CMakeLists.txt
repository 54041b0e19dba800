# SPDX-License-Identifier: Apache-2.0
# tb_topics: DDS topic names, types and QoS in one place, over the generated tb_idl.
tb_add_library(tb_topics SOURCES src/topics.c src/security.c DEPS tb_idl tb_error CycloneDDS::ddsc)

# Cyclone's builtin DDS Security plugins: beside libddsc (Debian: in libddsc0debian/). Found
# at build time as the default; TB_DDS_SECURITY_LIBDIR overrides it at run time.
get_target_property(tb_ddsc_location CycloneDDS::ddsc LOCATION)
get_filename_component(tb_ddsc_dir "${tb_ddsc_location}" DIRECTORY)
find_path(TB_DDS_SECURITY_LIBDIR libdds_security_auth.so
  HINTS ${tb_ddsc_dir} ${tb_ddsc_dir}/libddsc0debian
  DOC "Folder of Cyclone's libdds_security_{auth,ac,crypto}.so")
if(NOT TB_DDS_SECURITY_LIBDIR)
  message(WARNING "Cyclone DDS Security plugins not found beside ${tb_ddsc_location}: "
                  "secured participants need TB_DDS_SECURITY_LIBDIR at run time")
  set(tb_sec_libdir "")
else()
  set(tb_sec_libdir "${TB_DDS_SECURITY_LIBDIR}")
endif()
set_source_files_properties(src/security.c PROPERTIES COMPILE_DEFINITIONS
  "TB_DDS_SECURITY_LIBDIR=\"${tb_sec_libdir}\";TB_SECURITY_DEFAULT_DIR=\"${CMAKE_INSTALL_FULL_SYSCONFDIR}/trackbench/security\"")
tb_add_test(test_topics SOURCES tests/test_topics.c DEPS tb_topics TIMEOUT 60)
tb_add_test(test_topic_security SOURCES tests/test_security.c DEPS tb_topics TIMEOUT 60)
