# SPDX-License-Identifier: Apache-2.0
# tb_store: the recorder's SQLite database, the sequence-gap tracker, the ingest of sample
# batches (runs, resume points, gaps) and the reader of tb-report and tb-calib.
# MCAP chunks: libzstd; its CRC-32s: zlib (Debian libzstd-dev, zlib1g-dev).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
tb_add_library(tb_store SOURCES src/store.c src/seq_tracker.c src/ingest.c src/reader.c
  src/schema.c src/mcap.c src/export_mcap.c src/truth.c
  DEPS tb_idl tb_error PRIVATE_DEPS tb_svc PkgConfig::SQLITE3 PkgConfig::ZSTD PkgConfig::JANSSON
  ZLIB::ZLIB m)
tb_add_test(test_store SOURCES tests/test_store.c DEPS tb_store PkgConfig::SQLITE3)
# The ingest and the reader against the store's own database in a temporary folder.
tb_add_test(test_store_ingest SOURCES tests/test_store_ingest.c DEPS tb_store PkgConfig::SQLITE3)
# Schema version and migration, enum lookups and named views, indexes, export of every table.
tb_add_test(test_store_schema SOURCES tests/test_store_schema.c DEPS tb_store tb_svc PkgConfig::SQLITE3)
# The simulator_truth table (tb_bench_truth): round trip, read-only refusal, absent table.
tb_add_test(test_store_truth SOURCES tests/test_store_truth.c DEPS tb_store)
