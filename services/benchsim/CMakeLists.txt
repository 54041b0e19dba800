# SPDX-License-Identifier: Apache-2.0
# tb-benchsim: the simulated bench on the stations' CAN buses; its I/O-free core is tb_bsim
# (common/bsim).
tb_add_program(tb-benchsim SOURCES main.c truth.c
  DEPS tb_bsim tb_cli tb_svc tb_can tb_topics tb_ring tb_rt Threads::Threads m)
