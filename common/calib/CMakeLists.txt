# SPDX-License-Identifier: Apache-2.0
# tb_calib: inertia calibration math and table (I/O-free); tb_calib_file: the table's file.
tb_add_library(tb_calib SOURCES src/calib.c DEPS tb_error PRIVATE_DEPS tb_analysis m)
tb_add_library(tb_calib_file SOURCES src/calib_file.c DEPS tb_calib PRIVATE_DEPS tb_config)
tb_add_test(test_calib SOURCES tests/test_calib.c DEPS tb_calib tb_calib_file m LABELS unit TIMEOUT 60)
