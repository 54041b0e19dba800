# SPDX-License-Identifier: Apache-2.0
# tb_store: the recorder's SQLite database, the sequence-gap tracker, the ingest of sample
# batches (runs, resume points, gaps) and the reader of tb-report and tb-calib.
tb_add_library(tb_store SOURCES src/store.c src/seq_tracker.c src/ingest.c src/reader.c
  DEPS tb_idl tb_error PRIVATE_DEPS PkgConfig::SQLITE3 m)
tb_add_test(test_store SOURCES tests/test_store.c DEPS tb_store PkgConfig::SQLITE3)
# The ingest and the reader against the store's own database in a temporary folder.
tb_add_test(test_store_ingest SOURCES tests/test_store_ingest.c DEPS tb_store PkgConfig::SQLITE3)
