# SPDX-License-Identifier: Apache-2.0
# tb-vehicle: inertia breakdown and offline simulation of a vehicle over a slope profile.
tb_add_program(tb-vehicle SOURCES main.c DEPS tb_vehicle tb_vehicle_file tb_cli tb_svc m)
tb_add_test(test_tb_vehicle SOURCES tests/test_tb_vehicle.c DEPS tb_error LABELS unit TIMEOUT 60
  ARGS $<TARGET_FILE:tb-vehicle>)
add_dependencies(test_tb_vehicle tb-vehicle)
