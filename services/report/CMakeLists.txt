# SPDX-License-Identifier: Apache-2.0
# tb-report: paper-style results (text, JSON) and gnuplot PNG plots of a recorded run.
# jansson writes the --json output (found in the top CMakeLists.txt); the recorder's database
# is read through tb_store's reader (common/store), which owns its schema.
tb_add_program(tb-report SOURCES main.c options.c rundata.c analyze.c output.c plot.c scenario.c
  truth.c command.c
  DEPS tb_analysis tb_vehicle tb_cli tb_svc tb_store tb_error PkgConfig::JANSSON m)
# --scenario needs tb_scenario (common/scenario); a TB_ONLY build without it still builds
# tb-report, whose --scenario then says so.
if(TARGET tb_scenario)
  target_link_libraries(tb-report PRIVATE tb_scenario)
  target_compile_definitions(tb-report PRIVATE TB_REPORT_HAVE_SCENARIO)
endif()
tb_add_test(test_tb_report SOURCES tests/test_tb_report.c DEPS tb_store tb_idl tb_error PkgConfig::JANSSON
  LABELS unit TIMEOUT 60
  ARGS $<TARGET_FILE:tb-report> $<$<TARGET_EXISTS:tb-vehicle>:$<TARGET_FILE:tb-vehicle>>)
add_dependencies(test_tb_report tb-report)
if(TARGET tb_scenario)
  target_compile_definitions(test_tb_report PRIVATE TB_REPORT_HAVE_SCENARIO)
endif()
# The truthful load error catches a torque meter reading 1 % high (issue 14): two short
# lock-step §5.2 runs end to end.
add_test(NAME report_truth_meter_gain
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_truth_gain.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(report_truth_meter_gain PROPERTIES TIMEOUT 240 LABELS integration)
