# SPDX-License-Identifier: Apache-2.0
# The robustness matrix (issue 14, docs/testing.md): one test per case of matrix.yaml, each
# running the short lock-step scenario variants in one process (tb_robust) with the station
# file deploy/stations/robust.yaml; label robustness.
if(TARGET tb_station_file AND TARGET tb_bsim AND TARGET tb_scenario)
  add_executable(tb_robust robust.c)
  set_target_properties(tb_robust PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(tb_robust PRIVATE tb_station_file tb_station tb_bsim tb_plant tb_scenario tb_analysis
                        tb_config tb_warnings tb_sanitizers m)
  set(matrix ${CMAKE_CURRENT_SOURCE_DIR}/matrix.yaml)
  set(station ${PROJECT_SOURCE_DIR}/deploy/stations/robust.yaml)
  # The case names, read from the matrix at configure time (re-run when it changes).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${matrix})
  file(READ ${matrix} text)
  string(FIND "${text}" "\ncases:" at)
  string(SUBSTRING "${text}" ${at} -1 text)
  string(REGEX MATCHALL "\n  - {?name: *[A-Za-z0-9_.+-]+" case_lines "${text}")
  foreach(line ${case_lines})
    string(REGEX REPLACE "^\n  - {?name: *" "" case "${line}")
    add_test(NAME robust_${case}
      COMMAND tb_robust --matrix ${matrix} --station ${station} --case ${case})
    set_tests_properties(robust_${case} PROPERTIES LABELS robustness TIMEOUT 300)
  endforeach()
endif()
