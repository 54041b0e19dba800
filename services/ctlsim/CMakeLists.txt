# SPDX-License-Identifier: Apache-2.0
# tb-ctlsim: runs the load-control reference simulations, prints metrics, writes CSV and a PNG plot.
# jansson writes the --json output (found in the top CMakeLists.txt).
tb_add_program(tb-ctlsim SOURCES main.c
  DEPS tb_ctl_sim tb_control tb_signal tb_cli tb_svc tb_error PkgConfig::JANSSON m)
add_test(NAME ctlsim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_cli.sh $<TARGET_FILE:tb-ctlsim>)
# 27 s of CPU; 164 s of wall time beside 8 other builds and tests: the timeout is for a hang.
set_tests_properties(ctlsim_cli PROPERTIES TIMEOUT 600 LABELS "integration")
