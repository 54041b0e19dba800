# SPDX-License-Identifier: Apache-2.0
# tb_plant: bench, rig and vehicle physics (SUNDIALS via tb_ode), sensors, fault schedule, clock.
tb_add_library(tb_plant SOURCES src/plant.c src/fault.c src/clock.c src/bench.c
  DEPS tb_error tb_signal
  PRIVATE_DEPS tb_ode tb_config m)
target_link_libraries(tb_plant INTERFACE m)
tb_add_test(test_plant SOURCES tests/test_plant.c DEPS tb_plant LABELS unit TIMEOUT 60)
tb_add_test(test_plant_fault SOURCES tests/test_plant_fault.c DEPS tb_plant LABELS unit TIMEOUT 60)
tb_add_test(test_plant_clock SOURCES tests/test_plant_clock.c DEPS tb_plant LABELS unit TIMEOUT 60)
tb_add_test(test_plant_bench SOURCES tests/test_plant_bench.c DEPS tb_plant LABELS unit TIMEOUT 60)
tb_add_test(test_plant_solver SOURCES tests/test_plant_solver.c DEPS tb_plant LABELS unit TIMEOUT 120)
