# SPDX-License-Identifier: Apache-2.0
# tb_station: the load station's I/O-free logic (state machine; more as issue 6 lands).
tb_add_library(tb_station SOURCES src/station_sm.c DEPS tb_error)
tb_add_test(test_station_sm SOURCES tests/test_station_sm.c DEPS tb_station tb_idl)
