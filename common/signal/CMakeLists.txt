# SPDX-License-Identifier: Apache-2.0
# tb_signal: seeded PRNG, noise, step, ramp and band-limited random test signals.
tb_add_library(tb_signal SOURCES src/signal.c DEPS tb_error PRIVATE_DEPS m)
target_link_libraries(tb_signal INTERFACE m)
tb_add_test(test_signal SOURCES tests/test_signal.c DEPS tb_signal LABELS unit TIMEOUT 60)
