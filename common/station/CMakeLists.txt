# SPDX-License-Identifier: Apache-2.0
# tb_station: the load station's I/O-free logic: state machine and the control-cycle core
# (safety, vehicle model, 2-DOF loop, calibration modes) and the whole cycle from the CANopen
# master's view of the bus to the frames to send; tb_station_file reads its settings.
tb_add_library(tb_station SOURCES src/station_sm.c src/core.c src/cycle.c src/peer.c src/history.c
  DEPS tb_error tb_control tb_safety tb_vehicle tb_canopen PRIVATE_DEPS tb_can m)
# tb_station_file: the station-core keys of a station file (tb-station and tb-calib).
tb_add_library(tb_station_file SOURCES src/station_file.c DEPS tb_station tb_config)
tb_add_test(test_station_sm SOURCES tests/test_station_sm.c DEPS tb_station tb_idl)
tb_add_test(test_station_core SOURCES tests/test_station_core.c DEPS tb_station)
tb_add_test(test_station_hull SOURCES tests/test_station_hull.c DEPS tb_station tb_vehicle_file
  LABELS unit TIMEOUT 120)
tb_add_test(test_station_peer SOURCES tests/test_station_peer.c DEPS tb_station LABELS unit)
# The durable sample history against the recorder's acknowledgement (ALARM_RECORD_LOST).
tb_add_test(test_station_history SOURCES tests/test_station_history.c DEPS tb_station)
tb_add_test(test_station_file SOURCES tests/test_station_file.c DEPS tb_station_file LABELS unit)
# Stability margins of the loop each station file builds, over the robustness corners.
tb_add_test(test_station_margins SOURCES tests/test_station_margins.c DEPS tb_station_file
  LABELS unit)
# The whole cycle against the bench simulator's core on an in-memory bus (every fault of
# docs/station.md that the cycle maps or takes as input).
tb_add_test(test_station_cycle SOURCES tests/test_station_cycle.c
  DEPS tb_station tb_station_file tb_bsim tb_plant LABELS unit TIMEOUT 120)
