# SPDX-License-Identifier: Apache-2.0
# tbctl: bench supervision over DDS (status, monitor, start/stop/estop/reset).
tb_add_program(tbctl SOURCES main.c DEPS tb_topics tb_cli tb_svc Threads::Threads)
