# SPDX-License-Identifier: Apache-2.0
# tb-canlog: a CAN bus (the udpbus or SocketCAN) as can-utils' log format (candump -l).
tb_add_program(tb-canlog SOURCES main.c DEPS tb_can tb_cli tb_svc tb_rt Threads::Threads)
