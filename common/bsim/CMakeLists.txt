# SPDX-License-Identifier: Apache-2.0
# tb_bsim: the bench simulator's I/O-free core (the plant behind CANopen drive and sensor
# nodes, bus faults, the lock-step and real-time clocks); tb-benchsim moves its frames over
# CAN, the station cycle's unit tests over an in-memory bus.
tb_add_library(tb_bsim SOURCES src/bsim.c
  DEPS tb_plant tb_canopen tb_can tb_signal tb_error PRIVATE_DEPS m)
