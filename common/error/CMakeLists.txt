# SPDX-License-Identifier: Apache-2.0
# tb_error: the one return-code type of trackbench and tb_strerror().
tb_add_library(tb_error SOURCES src/error.c)
tb_add_test(test_error SOURCES tests/test_error.c DEPS tb_error)
