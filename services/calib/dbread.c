/* SPDX-License-Identifier: Apache-2.0 */
/* tb-calib: one side of a recorded run out of the recorder's samples table (SQLite). */
#include "dbread.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/error.h"

void db_series_free(struct db_series *s)
{
  free(s->t_s);
  free(s->speed_rad_s);
  free(s->torque_nm);
  memset(s, 0, sizeof *s);
}

int db_read_series(const char *path, const char *run_id, int side, double rate_hz, double sign,
                   struct db_series *out, char *err, size_t err_len)
{
  memset(out, 0, sizeof *out);
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  int ret = TB_EIO;
  if (sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
    snprintf(err, err_len, "%s: %s", path, db ? sqlite3_errmsg(db) : "cannot open");
    goto out_db;
  }
  if (sqlite3_prepare_v2(db,
                         "SELECT seq, speed_meas_rad_s, torque_meas_nm FROM samples"
                         " WHERE run_id = ?1 AND side = ?2 ORDER BY seq",
                         -1, &st, NULL) != SQLITE_OK) {
    snprintf(err, err_len, "%s: %s", path, sqlite3_errmsg(db));
    goto out_db;
  }
  sqlite3_bind_text(st, 1, run_id, -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(st, 2, side);
  size_t cap = 0;
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    if (out->n == cap) {
      cap = cap ? 2 * cap : 4096;
      double *a = realloc(out->t_s, cap * sizeof *a);
      if (a)
        out->t_s = a;
      double *b = realloc(out->speed_rad_s, cap * sizeof *b);
      if (b)
        out->speed_rad_s = b;
      double *c = realloc(out->torque_nm, cap * sizeof *c);
      if (c)
        out->torque_nm = c;
      if (!a || !b || !c) {
        snprintf(err, err_len, "out of memory");
        ret = TB_ENOMEM;
        goto out_st;
      }
    }
    out->t_s[out->n] = (double)sqlite3_column_int64(st, 0) / rate_hz;
    out->speed_rad_s[out->n] = sqlite3_column_double(st, 1);
    out->torque_nm[out->n] = sign * sqlite3_column_double(st, 2);
    out->n++;
  }
  if (rc != SQLITE_DONE) {
    snprintf(err, err_len, "%s: %s", path, sqlite3_errmsg(db));
    goto out_st;
  }
  if (out->n == 0) {
    snprintf(err, err_len, "%s: run '%s' has no samples of the %s side", path, run_id,
             side ? "right" : "left");
    ret = TB_ENOENT;
    goto out_st;
  }
  ret = TB_OK;
out_st:
  sqlite3_finalize(st);
out_db:
  sqlite3_close(db);
  if (ret != TB_OK)
    db_series_free(out);
  return ret;
}
