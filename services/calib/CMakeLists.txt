# SPDX-License-Identifier: Apache-2.0
# tb-calib: inertia calibration on the simulated rigs (common/calib's tb_calib_procs) and on
# recordings (common/store's reader). jansson writes the --json output (found in the top
# CMakeLists.txt).
tb_add_program(tb-calib SOURCES main.c
  DEPS tb_calib_procs tb_calib tb_calib_file tb_calib_rig tb_cli tb_svc tb_analysis tb_station_file tb_store
       PkgConfig::JANSSON m)
