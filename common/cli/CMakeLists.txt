# SPDX-License-Identifier: Apache-2.0
# tb_cli: command-line numbers with one message form (every program's options).
tb_add_library(tb_cli SOURCES src/cli.c DEPS tb_error PRIVATE_DEPS m)
tb_add_test(test_cli SOURCES tests/test_cli.c DEPS tb_cli)
