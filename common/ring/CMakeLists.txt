# SPDX-License-Identifier: Apache-2.0
# tb_ring: lock-free SPSC ring between the control thread and the sample writer thread.
tb_add_library(tb_ring SOURCES src/ring.c DEPS tb_error)
tb_add_test(test_ring SOURCES tests/test_ring.c DEPS tb_ring Threads::Threads)
