/* SPDX-License-Identifier: Apache-2.0 */
/* tb_store internals shared by the database (store.c), the ingest and the reader. */
#ifndef TB_STORE_PRIV_H
#define TB_STORE_PRIV_H

#include <sqlite3.h>
#include <stdbool.h>

#include "tb/store.h"

/* The prepared statements of a store opened for writing (none when read-only). */
enum stmt_id {
  ST_SAMPLE,
  ST_STATUS,
  ST_ALARM,
  ST_VEHICLE,
  ST_PROFILE,
  ST_RUN_CONTROL,
  ST_RUN_START,
  ST_RUN_END,
  ST_GAP,
  ST_GAP_FIND,
  ST_GAP_DELETE,
  ST_GAP_SET,
  ST_RESUME,
  ST_COUNT_SIDE,
  ST_COUNT_ALL,
  ST_CALIBRATION,
  ST_RUN_FILL_PARAMS,
  ST_RUN_FILL_PROFILE,
  ST_N
};

struct tb_store {
  sqlite3 *db;
  sqlite3_stmt *st[ST_N];
  bool in_txn;
  bool read_only;
  sqlite3_stmt *truth_insert; /* truth.c's, prepared at the first truth row */
};

/* Formats into err when err is non-NULL and len > 0. */
void store_set_err(char *err, size_t len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Inserts one sample (INSERT OR IGNORE); *added: whether the row is new. TB_OK or TB_EIO. */
int store_insert_sample(tb_store *s, const char *run_id, tb_Side side, const tb_StationSample *x,
                        bool *added);

/* Takes seq out of the gaps row of (run, side) that holds it, if one does: the row shrinks,
 * splits in two or goes. TB_OK or TB_EIO. */
int store_gap_fill(tb_store *s, const char *run_id, tb_Side side, uint64_t seq);

/* The schema version of an open database (PRAGMA user_version). TB_OK or TB_EIO. */
int store_schema_version(sqlite3 *db, int *version);

/* Brings a database opened for writing to TB_STORE_SCHEMA_VERSION (src/schema.c: lookup
 * tables, views, indexes) in one transaction; refuses a newer one. TB_OK, TB_EPARSE, TB_EIO. */
int store_schema_migrate(sqlite3 *db, const char *path, char *err, size_t err_len);

/* Refuses a database of a newer schema version than this program's. TB_OK, TB_EPARSE. */
int store_schema_check_read(sqlite3 *db, const char *path, char *err, size_t err_len);

/* Finalises truth.c's statement (tb_store_close). */
void store_truth_fini(tb_store *s);

#endif
