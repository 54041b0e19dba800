# SPDX-License-Identifier: Apache-2.0
# tb_safety: the load station's safety monitor (graded actions, latched alarms).
tb_add_library(tb_safety SOURCES src/safety.c DEPS tb_error PRIVATE_DEPS m)
tb_add_test(test_safety SOURCES tests/test_safety.c DEPS tb_safety tb_idl)
