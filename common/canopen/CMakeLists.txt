# SPDX-License-Identifier: Apache-2.0
# tb_canopen: CANopen subset (CiA 301 + CiA 402) without I/O: codecs, master, drive and sensor nodes.
tb_add_library(tb_canopen
  SOURCES src/codec.c src/cia402.c src/slave.c src/drive.c src/sensor.c src/master.c
  DEPS tb_error
  PRIVATE_DEPS m)
tb_add_test(test_canopen_codec SOURCES tests/test_canopen_codec.c DEPS tb_canopen LABELS unit TIMEOUT 60)
tb_add_test(test_canopen_cia402 SOURCES tests/test_canopen_cia402.c DEPS tb_canopen LABELS unit TIMEOUT 60)
tb_add_test(test_canopen_system SOURCES tests/test_canopen_system.c DEPS tb_canopen LABELS unit TIMEOUT 60)
