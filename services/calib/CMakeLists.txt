# SPDX-License-Identifier: Apache-2.0
# tb-calib: inertia calibration on the simulated rigs (tb_plant + tb_stc in-process).
# jansson writes the --json output (found in the top CMakeLists.txt).
tb_add_program(tb-calib SOURCES main.c procs.c rig.c dbread.c
  DEPS tb_calib tb_calib_file tb_cli tb_svc tb_analysis tb_plant tb_station tb_station_file tb_store PkgConfig::JANSSON
  PkgConfig::SQLITE3 m)
