# SPDX-License-Identifier: Apache-2.0
# tb_calib: inertia calibration math and table (I/O-free); tb_calib_file: the table's file;
# tb_calib_rig: the calibration rig in one process (tb_plant + tb_stc in lock-step), a
# library of its own so that tb_calib's users (tb-master) do not link the plant.
tb_add_library(tb_calib SOURCES src/calib.c DEPS tb_error PRIVATE_DEPS tb_analysis m)
tb_add_library(tb_calib_file SOURCES src/calib_file.c DEPS tb_calib PRIVATE_DEPS tb_config)
tb_add_library(tb_calib_rig SOURCES src/calib_rig.c
  DEPS tb_plant tb_station tb_station_file tb_error PRIVATE_DEPS m)
# tb_calib_procs: the procedures of tb-calib on the rig (two-torque inertia, response tests).
tb_add_library(tb_calib_procs SOURCES src/calib_procs.c
  DEPS tb_calib tb_calib_rig tb_analysis tb_station_file tb_error PRIVATE_DEPS m)
tb_add_test(test_calib SOURCES tests/test_calib.c DEPS tb_calib tb_calib_file m LABELS unit TIMEOUT 60)
tb_add_test(test_calib_rig SOURCES tests/test_calib_rig.c DEPS tb_calib_rig m LABELS unit TIMEOUT 60
  ARGS ${PROJECT_SOURCE_DIR})
tb_add_test(test_calib_procs SOURCES tests/test_calib_procs.c DEPS tb_calib_procs m LABELS unit
  TIMEOUT 120 ARGS ${PROJECT_SOURCE_DIR})
