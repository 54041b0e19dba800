# SPDX-License-Identifier: Apache-2.0
# Every program of tb_add_program (the TB_PROGRAMS property) answers --version with its name
# and the project's version, and --help and -h, each with exit status 0.
get_property(tb_programs GLOBAL PROPERTY TB_PROGRAMS)
set(tb_program_files)
foreach(prog ${tb_programs})
  list(APPEND tb_program_files $<TARGET_FILE:${prog}>)
endforeach()
add_test(NAME programs_version
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_version.sh ${PROJECT_VERSION} ${tb_program_files})
set_tests_properties(programs_version PROPERTIES TIMEOUT 60 LABELS "integration")
