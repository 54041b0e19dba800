# SPDX-License-Identifier: Apache-2.0
# tb-recorder export: errors (a missing database is never created), every table, and the
# MCAP file read back by an independent reader of the MCAP specification.
add_executable(export_fixture export_fixture.c)
set_target_properties(export_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(export_fixture PRIVATE tb_store m tb_warnings tb_sanitizers)
add_test(NAME recorder_export_errors
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_export_errors.sh ${CMAKE_BINARY_DIR}/bin
          $<TARGET_FILE:export_fixture>)
set_tests_properties(recorder_export_errors PROPERTIES LABELS integration TIMEOUT 60)
add_test(NAME recorder_export_mcap
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_export_mcap.sh ${CMAKE_BINARY_DIR}/bin
          $<TARGET_FILE:export_fixture> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/mcap-node)
set_tests_properties(recorder_export_mcap PROPERTIES LABELS integration TIMEOUT 180 SKIP_RETURN_CODE 77)
