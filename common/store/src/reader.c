/* SPDX-License-Identifier: Apache-2.0 */
/* The reader of tb-report and tb-calib: runs, gaps and sample series on station time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "store_priv.h"

#define SELECT_COL(name, sql_type, c_type) ", " #name

static const char series_sql[] = "SELECT seq" TB_STORE_SAMPLE_COLUMNS(
    SELECT_COL) " FROM samples WHERE run_id = ?1 AND side = ?2 ORDER BY seq";

/* One statement for one query: prepared, bound to (run_id[, side]), finalised by the caller. */
static sqlite3_stmt *query(tb_store *s, const char *sql, const char *run_id, int side)
{
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK)
    return NULL;
  if (run_id)
    sqlite3_bind_text(st, 1, run_id, -1, SQLITE_TRANSIENT);
  if (side >= 0)
    sqlite3_bind_int(st, 2, side);
  return st;
}

/* The first column of a one-row query as an integer (*value 0 for NULL). */
static int query_u64(tb_store *s, const char *sql, const char *run_id, int side, uint64_t *value)
{
  sqlite3_stmt *st = query(s, sql, run_id, side);
  int ret = st && sqlite3_step(st) == SQLITE_ROW ? TB_OK : TB_EIO;
  if (ret == TB_OK)
    *value = (uint64_t)sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return ret;
}

int tb_store_series_alloc(struct tb_store_series *out, size_t n)
{
  if (!out)
    return TB_EINVAL;
  memset(out, 0, sizeof *out);
  size_t m = n ? n : 1;
  bool ok = (out->seq = calloc(m, sizeof *out->seq)) != NULL;
  ok = (out->t_s = calloc(m, sizeof *out->t_s)) != NULL && ok;
#define ALLOC_COL(name, sql_type, c_type)                                                          \
  ok = (out->name = calloc(m, sizeof(c_type))) != NULL && ok;
  TB_STORE_SAMPLE_COLUMNS(ALLOC_COL)
#undef ALLOC_COL
  if (!ok) {
    tb_store_series_free(out);
    return TB_ENOMEM;
  }
  out->n = n;
  out->rate_hz = NAN;
  out->rate_source = TB_STORE_RATE_NONE;
  return TB_OK;
}

void tb_store_series_free(struct tb_store_series *s)
{
  if (!s)
    return;
  free(s->seq);
  free(s->t_s);
#define FREE_COL(name, sql_type, c_type) free(s->name);
  TB_STORE_SAMPLE_COLUMNS(FREE_COL)
#undef FREE_COL
  memset(s, 0, sizeof *s);
}

/* The control rate of the time axis: the caller's, the status rows', or the stamps'. */
static int series_rate(tb_store *s, const char *run_id, int side, double rate_hz,
                       struct tb_store_series *x)
{
  if (isfinite(rate_hz) && rate_hz > 0.0) {
    x->rate_hz = rate_hz;
    x->rate_source = TB_STORE_RATE_CALLER;
    return TB_OK;
  }
  sqlite3_stmt *st = query(s,
                           "SELECT avg(control_rate_hz) FROM status WHERE run_id = ?1"
                           " AND side = ?2 AND control_rate_hz > 0",
                           run_id, side);
  if (!st || sqlite3_step(st) != SQLITE_ROW) {
    sqlite3_finalize(st);
    return TB_EIO;
  }
  if (sqlite3_column_type(st, 0) != SQLITE_NULL) {
    x->rate_hz = sqlite3_column_double(st, 0);
    x->rate_source = TB_STORE_RATE_STATUS;
  }
  sqlite3_finalize(st);
  if (x->rate_source == TB_STORE_RATE_NONE && x->n >= 2) {
    int64_t span_ns = x->t_mono_ns[x->n - 1] - x->t_mono_ns[0];
    if (span_ns > 0) {
      x->rate_hz = (double)(x->seq[x->n - 1] - x->seq[0]) * 1e9 / (double)span_ns;
      x->rate_source = TB_STORE_RATE_STAMPS;
    }
  }
  return TB_OK;
}

static int read_rows(tb_store *s, const char *run_id, int side, struct tb_store_series *out,
                     char *err, size_t err_len)
{
  uint64_t n = 0;
  if (query_u64(s, "SELECT count(*) FROM samples WHERE run_id = ?1 AND side = ?2", run_id, side,
                &n) != TB_OK) {
    store_set_err(err, err_len, "counting samples: %s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  if (tb_store_series_alloc(out, (size_t)n) != TB_OK) {
    store_set_err(err, err_len, "out of memory for %llu samples", (unsigned long long)n);
    return TB_ENOMEM;
  }
  sqlite3_stmt *st = query(s, series_sql, run_id, side);
  if (!st) {
    store_set_err(err, err_len, "reading samples: %s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  size_t i = 0;
  while (i < out->n && sqlite3_step(st) == SQLITE_ROW) {
    int k = 0;
    out->seq[i] = (uint64_t)sqlite3_column_int64(st, k++);
#define READ_COL_INTEGER(name, c_type)   out->name[i] = (c_type)sqlite3_column_int64(st, k++);
#define READ_COL_REAL(name, c_type)      out->name[i] = sqlite3_column_double(st, k++);
#define READ_COL(name, sql_type, c_type) READ_COL_##sql_type(name, c_type)
    TB_STORE_SAMPLE_COLUMNS(READ_COL)
#undef READ_COL
#undef READ_COL_REAL
#undef READ_COL_INTEGER
    i++;
  }
  if (i < out->n) { /* the count and the rows are of one transaction: an error */
    store_set_err(err, err_len, "reading samples: %s", sqlite3_errmsg(s->db));
    sqlite3_finalize(st);
    return TB_EIO;
  }
  sqlite3_finalize(st);
  return TB_OK;
}

int tb_store_read_series(tb_store *s, const char *run_id, int side, double rate_hz,
                         struct tb_store_series *out, char *err, size_t err_len)
{
  if (!out)
    return TB_EINVAL;
  memset(out, 0, sizeof *out);
  if (!s || !run_id || (side != tb_SIDE_LEFT && side != tb_SIDE_RIGHT)) {
    store_set_err(err, err_len, "no store, run or side");
    return TB_EINVAL;
  }
  /* One read transaction: the count, the rows and the rate see one state of the file while a
   * recorder commits beside it (WAL). A store inside its own transaction is there already. */
  bool txn = !s->in_txn && sqlite3_exec(s->db, "BEGIN", NULL, NULL, NULL) == SQLITE_OK;
  int ret = read_rows(s, run_id, side, out, err, err_len);
  if (ret == TB_OK && (ret = series_rate(s, run_id, side, rate_hz, out)) != TB_OK)
    store_set_err(err, err_len, "reading the control rate: %s", sqlite3_errmsg(s->db));
  if (txn)
    sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  if (ret != TB_OK) {
    tb_store_series_free(out);
    return ret;
  }
  /* Station time: cycles over the control rate (tb/store.h). */
  for (size_t i = 0; i < out->n; i++)
    out->t_s[i] = (double)out->seq[i] / out->rate_hz;
  return TB_OK;
}

int tb_store_count_gaps(tb_store *s, const char *run_id, int side, uint64_t *count)
{
  if (!s || !run_id || !count || side < 0)
    return TB_EINVAL;
  return query_u64(s, "SELECT count(*) FROM gaps WHERE run_id = ?1 AND side = ?2", run_id, side,
                   count);
}

int tb_store_latest_run(tb_store *s, char *run_id, size_t len)
{
  if (!s || !run_id || len == 0)
    return TB_EINVAL;
  static const char *const latest[2] = {
      "SELECT run_id FROM runs ORDER BY started_realtime_ns DESC LIMIT 1",
      "SELECT run_id FROM samples GROUP BY run_id ORDER BY max(t_real_ns) DESC LIMIT 1"};
  for (int q = 0; q < 2; q++) {
    sqlite3_stmt *st = query(s, latest[q], NULL, -1);
    if (!st)
      return TB_EIO;
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
      const unsigned char *t = sqlite3_column_text(st, 0);
      snprintf(run_id, len, "%s", t ? (const char *)t : "");
    }
    sqlite3_finalize(st);
    if (rc == SQLITE_ROW)
      return TB_OK;
    if (rc != SQLITE_DONE)
      return TB_EIO;
  }
  return TB_ENOENT;
}

/* A run's row: run_id, scenario, vehicle_id, profile_id, calibration_id, end_command,
 * started_realtime_ns, in_runs_table, the parameters, the sample counts per side. The
 * runs that only have samples come after the others (no start time). */
#define RUN_COLUMNS                                                                                \
  "SELECT run_id, scenario, vehicle_id, profile_id, calibration_id, end_command,"                  \
  " started_realtime_ns, in_runs,"                                                                 \
  " json_extract(params_json, '$.equivalent_inertia_kgm2'),"                                       \
  " json_extract(params_json, '$.sprocket_radius_m'), json_extract(params_json, '$.slip_ratio'),"  \
  " json_extract(params_json, '$.left_share'),"                                                    \
  " (SELECT count(*) FROM samples s WHERE s.run_id = r.run_id AND s.side = 0),"                    \
  " (SELECT count(*) FROM samples s WHERE s.run_id = r.run_id AND s.side = 1)"                     \
  " FROM (SELECT run_id, scenario, vehicle_id, profile_id, calibration_id, end_command,"           \
  "  started_realtime_ns, params_json, 1 AS in_runs FROM runs"                                     \
  "  UNION ALL SELECT DISTINCT run_id, NULL, NULL, NULL, NULL, NULL, NULL, NULL, 0 FROM samples"   \
  "  WHERE run_id NOT IN (SELECT run_id FROM runs)) r"

static void column_text(char *dst, size_t len, sqlite3_stmt *st, int col)
{
  const unsigned char *t = sqlite3_column_text(st, col);
  snprintf(dst, len, "%s", t ? (const char *)t : "");
}

static double column_or_nan(sqlite3_stmt *st, int col)
{
  return sqlite3_column_type(st, col) == SQLITE_NULL ? NAN : sqlite3_column_double(st, col);
}

static void run_row(sqlite3_stmt *st, struct tb_store_run *r)
{
  memset(r, 0, sizeof *r);
  column_text(r->run_id, sizeof r->run_id, st, 0);
  column_text(r->scenario, sizeof r->scenario, st, 1);
  column_text(r->vehicle_id, sizeof r->vehicle_id, st, 2);
  column_text(r->profile_id, sizeof r->profile_id, st, 3);
  column_text(r->calibration_id, sizeof r->calibration_id, st, 4);
  column_text(r->end_command, sizeof r->end_command, st, 5);
  r->started_known = sqlite3_column_type(st, 6) != SQLITE_NULL;
  r->started_realtime_ns = sqlite3_column_int64(st, 6);
  r->in_runs_table = sqlite3_column_int(st, 7) != 0;
  r->equivalent_inertia_kgm2 = column_or_nan(st, 8);
  r->sprocket_radius_m = column_or_nan(st, 9);
  r->slip_ratio = column_or_nan(st, 10);
  r->left_share = column_or_nan(st, 11);
  r->samples[0] = (uint64_t)sqlite3_column_int64(st, 12);
  r->samples[1] = (uint64_t)sqlite3_column_int64(st, 13);
}

int tb_store_run_info(tb_store *s, const char *run_id, struct tb_store_run *out)
{
  if (!s || !run_id || !out)
    return TB_EINVAL;
  sqlite3_stmt *st =
      query(s, RUN_COLUMNS " WHERE r.run_id = ?1 ORDER BY in_runs DESC LIMIT 1", run_id, -1);
  int rc = st ? sqlite3_step(st) : SQLITE_ERROR;
  if (rc == SQLITE_ROW)
    run_row(st, out);
  sqlite3_finalize(st);
  if (rc == SQLITE_DONE) { /* named by nothing: no row, no samples */
    memset(out, 0, sizeof *out);
    snprintf(out->run_id, sizeof out->run_id, "%s", run_id);
    out->equivalent_inertia_kgm2 = out->sprocket_radius_m = out->slip_ratio = out->left_share = NAN;
  }
  return rc == SQLITE_ROW || rc == SQLITE_DONE ? TB_OK : TB_EIO;
}

int tb_store_list_runs(tb_store *s, struct tb_store_run **runs, size_t *n, char *err,
                       size_t err_len)
{
  if (!s || !runs || !n)
    return TB_EINVAL;
  *runs = NULL;
  *n = 0;
  sqlite3_stmt *st =
      query(s, RUN_COLUMNS " ORDER BY started_realtime_ns IS NULL, started_realtime_ns, run_id",
            NULL, -1);
  if (!st) {
    store_set_err(err, err_len, "listing runs: %s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  size_t cap = 0;
  int rc, ret = TB_OK;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    if (*n == cap) {
      cap = cap ? 2 * cap : 16;
      struct tb_store_run *more = realloc(*runs, cap * sizeof *more);
      if (!more) {
        store_set_err(err, err_len, "out of memory for %zu runs", cap);
        ret = TB_ENOMEM;
        break;
      }
      *runs = more;
    }
    run_row(st, &(*runs)[(*n)++]);
  }
  if (ret == TB_OK && rc != SQLITE_DONE) {
    store_set_err(err, err_len, "listing runs: %s", sqlite3_errmsg(s->db));
    ret = TB_EIO;
  }
  sqlite3_finalize(st);
  if (ret != TB_OK) {
    free(*runs);
    *runs = NULL;
    *n = 0;
  }
  return ret;
}
