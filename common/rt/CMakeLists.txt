# SPDX-License-Identifier: Apache-2.0
# tb_rt: real-time thread set-up, periodic timer, latency histogram.
tb_add_library(tb_rt SOURCES src/rt.c DEPS tb_error Threads::Threads PRIVATE_DEPS m)
tb_add_test(test_rt SOURCES tests/test_rt.c DEPS tb_rt)
