# SPDX-License-Identifier: Apache-2.0
# tb_store: the recorder's SQLite database and the sequence-gap tracker.
tb_add_library(tb_store SOURCES src/store.c src/seq_tracker.c
  DEPS tb_idl tb_error PRIVATE_DEPS PkgConfig::SQLITE3)
tb_add_test(test_store SOURCES tests/test_store.c DEPS tb_store PkgConfig::SQLITE3)
