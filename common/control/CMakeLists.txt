# SPDX-License-Identifier: Apache-2.0
# tb_control: discrete blocks and the 2-DOF load loop; tb_ctlsim_core: the reference simulations.
tb_add_library(tb_control SOURCES src/blocks.c src/drive_comp.c src/linalg.c src/loop.c src/margins.c DEPS tb_error PRIVATE_DEPS m)
target_link_libraries(tb_control INTERFACE m)
tb_add_test(test_control SOURCES tests/test_control.c DEPS tb_control LABELS unit TIMEOUT 60)
tb_add_library(tb_ctl_sim SOURCES src/sim.c DEPS tb_control tb_signal tb_ode tb_error PRIVATE_DEPS m)
tb_add_test(test_ctl_sim SOURCES tests/test_ctl_sim.c DEPS tb_ctl_sim LABELS unit TIMEOUT 120)
tb_add_test(bench_control SOURCES tests/bench_control.c DEPS tb_control LABELS bench TIMEOUT 120)
