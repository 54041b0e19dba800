# SPDX-License-Identifier: Apache-2.0
# tb_vehicle: tracked-vehicle physics (inertia, road load, slope, dynamics), free of I/O.
# tb_vehicle_file: reads vehicle, slope-profile and torque-profile YAML files into it.
tb_add_library(tb_vehicle SOURCES src/check.c src/inertia.c src/road.c src/profile.c src/model.c
  src/hull.c
  DEPS tb_error PRIVATE_DEPS tb_ode m)
tb_add_library(tb_vehicle_file SOURCES src/vehicle_file.c DEPS tb_vehicle tb_config PRIVATE_DEPS m)

tb_add_test(test_veh_inertia SOURCES tests/test_inertia.c DEPS tb_vehicle LABELS unit TIMEOUT 60)
tb_add_test(test_veh_road SOURCES tests/test_road.c DEPS tb_vehicle LABELS unit TIMEOUT 60)
tb_add_test(test_veh_profile SOURCES tests/test_profile.c DEPS tb_vehicle LABELS unit TIMEOUT 60)
tb_add_test(test_veh_model SOURCES tests/test_model.c DEPS tb_vehicle LABELS unit TIMEOUT 60)
tb_add_test(test_veh_hull SOURCES tests/test_hull.c DEPS tb_vehicle LABELS unit TIMEOUT 120)
tb_add_test(test_veh_file SOURCES tests/test_vehicle_file.c DEPS tb_vehicle_file LABELS unit
  TIMEOUT 60)

# Figures, not pass/fail: the cost of one model step at 1 and 5 kHz (ctest -L bench -V).
add_executable(bench_veh_model tests/bench_model.c)
set_target_properties(bench_veh_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(bench_veh_model PRIVATE tb_vehicle tb_ode tb_warnings tb_sanitizers m)
add_test(NAME bench_veh_model COMMAND bench_veh_model)
set_tests_properties(bench_veh_model PROPERTIES LABELS bench TIMEOUT 120)
