# SPDX-License-Identifier: Apache-2.0
# tb-recorder: every DDS sample into SQLite; CSV export.
tb_add_program(tb-recorder SOURCES main.c DEPS tb_store tb_cli tb_svc tb_topics Threads::Threads)
