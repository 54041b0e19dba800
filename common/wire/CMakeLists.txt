# SPDX-License-Identifier: Apache-2.0
# tb_wire: DDS wire types to and from the library structs, validated: vehicle parameters and
# profiles (tb_vehicle), a station's samples and status (tb_station, tb_safety, tb_can's
# statistics).
tb_add_library(tb_wire SOURCES src/wire.c
  DEPS tb_idl tb_vehicle tb_station tb_safety tb_can tb_error)
tb_add_test(test_wire SOURCES tests/test_wire.c DEPS tb_wire tb_vehicle_file
  ARGS ${PROJECT_SOURCE_DIR})
