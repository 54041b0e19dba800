# SPDX-License-Identifier: Apache-2.0
# tb_wire: DDS wire types to and from the vehicle library's structs, validated.
tb_add_library(tb_wire SOURCES src/wire.c DEPS tb_idl tb_vehicle tb_error)
tb_add_test(test_wire SOURCES tests/test_wire.c DEPS tb_wire tb_vehicle_file
  ARGS ${PROJECT_SOURCE_DIR})
