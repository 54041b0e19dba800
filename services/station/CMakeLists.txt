# SPDX-License-Identifier: Apache-2.0
# tb-station: one load station (DDS participant, CANopen master, control cycle).
tb_add_program(tb-station SOURCES main.c control.c writer.c station_config.c
  DEPS tb_station tb_station_file tb_cli tb_svc tb_canopen tb_can tb_topics tb_wire tb_ring tb_rt tb_config
       PkgConfig::SYSTEMD Threads::Threads m)
