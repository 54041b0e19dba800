/* SPDX-License-Identifier: Apache-2.0 */
/* tb_store's simulator_truth table: the bench simulator's true state (tb_bench_truth). */
#include <stdlib.h>
#include <string.h>

#include "store_priv.h"

/* One row per tb::BenchTruth sample. The table's name says what it is: the simulator's
 * truth, which a real bench does not have (the table is then absent, or empty). */
#define TRUTH_SIDE_COLS(p)                                                                         \
  " " p "speed_rad_s REAL, " p "shaft_torque_nm REAL, " p "motor_torque_nm REAL, " p               \
  "vehicle_torque_nm REAL, " p "temperature_c REAL, " p "drive_enabled INTEGER,"
static const char truth_schema[] =
    "CREATE TABLE IF NOT EXISTS simulator_truth(rx_realtime_ns INTEGER, bench_id TEXT,"
    " sim_time_s REAL, steps INTEGER," TRUTH_SIDE_COLS("l_") TRUTH_SIDE_COLS(
        "r_") " engine_speed_rad_s REAL, gear INTEGER, energy_in_j REAL, energy_stored_j REAL,"
              " energy_lost_j REAL, source TEXT DEFAULT 'simulator');";

static const char truth_insert[] =
    "INSERT INTO simulator_truth VALUES(?,?,?,?, ?,?,?,?,?,?, ?,?,?,?,?,?, ?,?,?,?,?, 'simulator')";

void store_truth_fini(tb_store *s)
{
  sqlite3_finalize(s->truth_insert);
  s->truth_insert = NULL;
}

int tb_store_add_truth(tb_store *s, const tb_BenchTruth *t, int64_t rx_realtime_ns)
{
  if (!s || !t)
    return TB_EINVAL;
  if (s->read_only)
    return TB_ESTATE;
  if (!s->truth_insert && (sqlite3_exec(s->db, truth_schema, NULL, NULL, NULL) != SQLITE_OK ||
                           sqlite3_prepare_v3(s->db, truth_insert, -1, SQLITE_PREPARE_PERSISTENT,
                                              &s->truth_insert, NULL) != SQLITE_OK))
    return TB_EIO;
  sqlite3_stmt *st = s->truth_insert;
  int k = 1;
  sqlite3_bind_int64(st, k++, rx_realtime_ns);
  sqlite3_bind_text(st, k++, t->bench_id, -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, k++, t->sim_time_s);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)t->steps);
  for (int i = 0; i < 2; i++) {
    const tb_BenchSide *b = &t->side[i];
    sqlite3_bind_double(st, k++, b->speed_rad_s);
    sqlite3_bind_double(st, k++, b->shaft_torque_nm);
    sqlite3_bind_double(st, k++, b->motor_torque_nm);
    sqlite3_bind_double(st, k++, b->vehicle_torque_nm);
    sqlite3_bind_double(st, k++, b->temperature_c);
    sqlite3_bind_int(st, k++, b->drive_enabled ? 1 : 0);
  }
  sqlite3_bind_double(st, k++, t->engine_speed_rad_s);
  sqlite3_bind_int(st, k++, (int)t->gear);
  sqlite3_bind_double(st, k++, t->energy_in_j);
  sqlite3_bind_double(st, k++, t->energy_stored_j);
  sqlite3_bind_double(st, k++, t->energy_lost_j);
  int rc = sqlite3_step(st);
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  return rc == SQLITE_DONE ? TB_OK : TB_EIO;
}

void tb_store_truth_free(struct tb_store_truth *t)
{
  if (!t)
    return;
  free(t->rx_realtime_ns);
  free(t->steps);
  free(t->sim_time_s);
  for (int i = 0; i < 2; i++) {
    free(t->speed_rad_s[i]);
    free(t->shaft_torque_nm[i]);
    free(t->motor_torque_nm[i]);
    free(t->vehicle_torque_nm[i]);
    free(t->drive_enabled[i]);
  }
  free(t->engine_speed_rad_s);
  free(t->gear);
  memset(t, 0, sizeof *t);
}

static int truth_alloc(struct tb_store_truth *t, size_t n)
{
  size_t m = n ? n : 1;
  t->rx_realtime_ns = calloc(m, sizeof *t->rx_realtime_ns);
  t->steps = calloc(m, sizeof *t->steps);
  t->sim_time_s = calloc(m, sizeof *t->sim_time_s);
  bool ok = t->rx_realtime_ns && t->steps && t->sim_time_s;
  for (int i = 0; i < 2; i++) {
    t->speed_rad_s[i] = calloc(m, sizeof(double));
    t->shaft_torque_nm[i] = calloc(m, sizeof(double));
    t->motor_torque_nm[i] = calloc(m, sizeof(double));
    t->vehicle_torque_nm[i] = calloc(m, sizeof(double));
    t->drive_enabled[i] = calloc(m, sizeof(bool));
    ok = ok && t->speed_rad_s[i] && t->shaft_torque_nm[i] && t->motor_torque_nm[i] &&
         t->vehicle_torque_nm[i] && t->drive_enabled[i];
  }
  t->engine_speed_rad_s = calloc(m, sizeof(double));
  t->gear = calloc(m, sizeof(int));
  ok = ok && t->engine_speed_rad_s && t->gear;
  if (!ok) {
    tb_store_truth_free(t);
    return TB_ENOMEM;
  }
  return TB_OK;
}

int tb_store_read_truth(tb_store *s, int64_t rx_from_ns, int64_t rx_to_ns,
                        struct tb_store_truth *out, char *err, size_t err_len)
{
  if (!s || !out)
    return TB_EINVAL;
  memset(out, 0, sizeof *out);
  sqlite3_stmt *st = NULL;
  int rc = sqlite3_prepare_v2(
      s->db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'simulator_truth'", -1,
      &st, NULL);
  if (rc == SQLITE_OK)
    rc = sqlite3_step(st);
  sqlite3_finalize(st);
  if (rc == SQLITE_DONE) /* a real bench: no truth */
    return truth_alloc(out, 0);
  if (rc != SQLITE_ROW) {
    store_set_err(err, err_len, "simulator_truth: %s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  /* One read transaction: the count and the rows agree while a recorder writes. */
  if (sqlite3_exec(s->db, "BEGIN", NULL, NULL, NULL) != SQLITE_OK) {
    store_set_err(err, err_len, "simulator_truth: %s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  int ret = TB_EIO;
  static const char where[] = " FROM simulator_truth WHERE rx_realtime_ns BETWEEN ?1 AND ?2";
  char sql[512];
  snprintf(sql, sizeof sql, "SELECT count(*)%s", where);
  if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK)
    goto out_txn;
  sqlite3_bind_int64(st, 1, rx_from_ns);
  sqlite3_bind_int64(st, 2, rx_to_ns);
  size_t n = sqlite3_step(st) == SQLITE_ROW ? (size_t)sqlite3_column_int64(st, 0) : 0;
  sqlite3_finalize(st);
  if ((ret = truth_alloc(out, n)) != TB_OK) {
    store_set_err(err, err_len, "simulator_truth: out of memory for %zu rows", n);
    goto out_txn;
  }
  ret = TB_EIO;
  snprintf(sql, sizeof sql,
           "SELECT rx_realtime_ns, steps, sim_time_s, l_speed_rad_s, l_shaft_torque_nm,"
           " l_motor_torque_nm, l_vehicle_torque_nm, l_drive_enabled, r_speed_rad_s,"
           " r_shaft_torque_nm, r_motor_torque_nm, r_vehicle_torque_nm, r_drive_enabled,"
           " engine_speed_rad_s, gear%s ORDER BY rowid",
           where);
  if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK)
    goto out_free;
  sqlite3_bind_int64(st, 1, rx_from_ns);
  sqlite3_bind_int64(st, 2, rx_to_ns);
  size_t i = 0;
  while (i < n && (rc = sqlite3_step(st)) == SQLITE_ROW) {
    int c = 0;
    out->rx_realtime_ns[i] = sqlite3_column_int64(st, c++);
    out->steps[i] = (uint64_t)sqlite3_column_int64(st, c++);
    out->sim_time_s[i] = sqlite3_column_double(st, c++);
    for (int k = 0; k < 2; k++) {
      out->speed_rad_s[k][i] = sqlite3_column_double(st, c++);
      out->shaft_torque_nm[k][i] = sqlite3_column_double(st, c++);
      out->motor_torque_nm[k][i] = sqlite3_column_double(st, c++);
      out->vehicle_torque_nm[k][i] = sqlite3_column_double(st, c++);
      out->drive_enabled[k][i] = sqlite3_column_int(st, c++) != 0;
    }
    out->engine_speed_rad_s[i] = sqlite3_column_double(st, c++);
    out->gear[i] = sqlite3_column_int(st, c++);
    i++;
  }
  sqlite3_finalize(st);
  out->n = i;
  ret = TB_OK;
  goto out_txn;
out_free:
  tb_store_truth_free(out);
out_txn:
  if (ret != TB_OK && err && !err[0])
    store_set_err(err, err_len, "simulator_truth: %s", sqlite3_errmsg(s->db));
  sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  return ret;
}

/* A column of the run's row as a heap string (NULL when NULL). */
static char *dup_col(sqlite3_stmt *st, int col)
{
  const unsigned char *txt = sqlite3_column_text(st, col);
  return txt ? strdup((const char *)txt) : NULL;
}

int tb_store_run_json(tb_store *s, const char *run_id, char **params_json, char **profile_json,
                      int64_t *ended_realtime_ns)
{
  if (!s || !run_id || !params_json || !profile_json || !ended_realtime_ns)
    return TB_EINVAL;
  *params_json = *profile_json = NULL;
  *ended_realtime_ns = -1;
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(s->db,
                         "SELECT params_json, profile_json, ended_realtime_ns FROM runs"
                         " WHERE run_id = ?1",
                         -1, &st, NULL) != SQLITE_OK)
    return TB_EIO;
  sqlite3_bind_text(st, 1, run_id, -1, SQLITE_TRANSIENT);
  int rc = sqlite3_step(st);
  int ret = rc == SQLITE_ROW || rc == SQLITE_DONE ? TB_OK : TB_EIO;
  if (rc == SQLITE_ROW) {
    *params_json = dup_col(st, 0);
    *profile_json = dup_col(st, 1);
    if (sqlite3_column_type(st, 2) != SQLITE_NULL)
      *ended_realtime_ns = sqlite3_column_int64(st, 2);
    if ((sqlite3_column_type(st, 0) != SQLITE_NULL && !*params_json) ||
        (sqlite3_column_type(st, 1) != SQLITE_NULL && !*profile_json)) {
      free(*params_json);
      free(*profile_json);
      *params_json = *profile_json = NULL;
      ret = TB_ENOMEM;
    }
  }
  sqlite3_finalize(st);
  return ret;
}
