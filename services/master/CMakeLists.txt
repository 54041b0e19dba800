# SPDX-License-Identifier: Apache-2.0
# tb-master: the scenario master (scenario file -> run control, status and sample checks).
tb_add_program(tb-master SOURCES main.c
  DEPS tb_scenario tb_cli tb_svc tb_wire tb_topics tb_calib tb_calib_file Threads::Threads)
