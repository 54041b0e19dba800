/* SPDX-License-Identifier: Apache-2.0 */
/* The recorder's SQLite database: schema, prepared inserts, resume points, CSV export. */
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store_priv.h"

#define COL_DECL(name, sql_type, c_type)  ", " #name " " #sql_type
#define COL_NAME(name, sql_type, c_type)  ", " #name
#define COL_PARAM(name, sql_type, c_type) ",?"

static const char schema[] =
    "CREATE TABLE IF NOT EXISTS runs("
    " run_id TEXT PRIMARY KEY, scenario TEXT, vehicle_id TEXT, profile_id TEXT,"
    " params_json TEXT, profile_json TEXT, calibration_id TEXT, software_version TEXT,"
    " started_realtime_ns INTEGER, ended_realtime_ns INTEGER, end_command TEXT);"
    "CREATE TABLE IF NOT EXISTS samples(run_id TEXT NOT NULL, side INTEGER NOT NULL,"
    " seq INTEGER NOT NULL" TB_STORE_SAMPLE_COLUMNS(
        COL_DECL) ", PRIMARY KEY(run_id, side, seq))"
                  " WITHOUT ROWID;"
                  "CREATE TABLE IF NOT EXISTS status(rx_realtime_ns INTEGER, side INTEGER, state "
                  "INTEGER,"
                  " mode INTEGER, run_id TEXT, command_seq INTEGER, message TEXT, control_rate_hz "
                  "REAL,"
                  " cycles INTEGER, overruns INTEGER, wakeup_latency_p99_ns INTEGER,"
                  " wakeup_latency_max_ns INTEGER, cycle_time_max_ns INTEGER, samples_published "
                  "INTEGER,"
                  " ring_overflows INTEGER, can_rx_frames INTEGER, can_tx_frames INTEGER,"
                  " can_errors INTEGER, can_drops INTEGER, can_bus_load REAL, can_bus_off INTEGER);"
                  "CREATE TABLE IF NOT EXISTS alarms(run_id TEXT, side INTEGER, code INTEGER,"
                  " severity INTEGER, t_real_ns INTEGER, text TEXT, UNIQUE(side, code, t_real_ns));"
                  "CREATE TABLE IF NOT EXISTS vehicle_params(rx_realtime_ns INTEGER, vehicle_id "
                  "TEXT,"
                  " params_json TEXT);"
                  "CREATE TABLE IF NOT EXISTS slope_profiles(rx_realtime_ns INTEGER, profile_id "
                  "TEXT,"
                  " segments_json TEXT);"
                  "CREATE TABLE IF NOT EXISTS run_control(rx_realtime_ns INTEGER, run_id TEXT,"
                  " scenario TEXT, command_seq INTEGER, command INTEGER, vehicle_id TEXT, "
                  "profile_id TEXT,"
                  " left_mode INTEGER, left_torque_setpoint_nm REAL, left_inertia_setpoint_kgm2 "
                  "REAL,"
                  " right_mode INTEGER, right_torque_setpoint_nm REAL, right_inertia_setpoint_kgm2 "
                  "REAL,"
                  " issued_realtime_ns INTEGER, UNIQUE(run_id, command_seq));"
                  "CREATE TABLE IF NOT EXISTS gaps(run_id TEXT, side INTEGER, from_seq INTEGER,"
                  " to_seq INTEGER, rx_realtime_ns INTEGER);"
                  "CREATE TABLE IF NOT EXISTS calibrations(calibration_id TEXT NOT NULL,"
                  " kind TEXT NOT NULL, setpoint_kgm2 REAL, measured_kgm2 REAL,"
                  " reference_kgm2 REAL, deviation REAL, result_json TEXT,"
                  " software_version TEXT, created_realtime_ns INTEGER);";

static const char *const stmt_sql[ST_N] = {
    [ST_SAMPLE] = "INSERT OR IGNORE INTO samples(run_id, side, seq" TB_STORE_SAMPLE_COLUMNS(
        COL_NAME) ") VALUES(?,?,?" TB_STORE_SAMPLE_COLUMNS(COL_PARAM) ")",
    [ST_STATUS] = "INSERT INTO status VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
    [ST_ALARM] = "INSERT OR IGNORE INTO alarms VALUES(?,?,?,?,?,?)",
    [ST_VEHICLE] = "INSERT INTO vehicle_params VALUES(?,?,?)",
    [ST_PROFILE] = "INSERT INTO slope_profiles VALUES(?,?,?)",
    [ST_RUN_CONTROL] = "INSERT OR IGNORE INTO run_control VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
    [ST_RUN_START] =
        "INSERT OR IGNORE INTO runs(run_id, scenario, vehicle_id, profile_id, params_json,"
        " profile_json, calibration_id, software_version, started_realtime_ns)"
        " VALUES(?1, ?2, ?3, ?4,"
        " (SELECT params_json FROM vehicle_params WHERE vehicle_id = ?3 ORDER BY rowid DESC"
        "  LIMIT 1),"
        " (SELECT segments_json FROM slope_profiles WHERE profile_id = ?4 ORDER BY rowid DESC"
        "  LIMIT 1),"
        " (SELECT json_extract(params_json, '$.calibration_id') FROM vehicle_params"
        "  WHERE vehicle_id = ?3 ORDER BY rowid DESC LIMIT 1),"
        " ?5, ?6)",
    /* Parameters or a profile that reach the recorder after the run's START (topics are
     * read one after the other, and DDS orders samples only within a topic) fill the runs
     * that name them and have none yet. */
    [ST_RUN_FILL_PARAMS] = "UPDATE runs SET params_json = ?2,"
                           " calibration_id = json_extract(?2, '$.calibration_id')"
                           " WHERE vehicle_id = ?1 AND params_json IS NULL",
    [ST_RUN_FILL_PROFILE] = "UPDATE runs SET profile_json = ?2"
                            " WHERE profile_id = ?1 AND profile_json IS NULL",
    [ST_RUN_END] = "UPDATE runs SET ended_realtime_ns = ?2, end_command = ?3 WHERE run_id = ?1"
                   " AND ended_realtime_ns IS NULL",
    [ST_GAP] = "INSERT INTO gaps VALUES(?,?,?,?,?)",
    [ST_GAP_FIND] = "SELECT rowid, from_seq, to_seq, rx_realtime_ns FROM gaps"
                    " WHERE run_id = ?1 AND side = ?2 AND from_seq <= ?3 AND to_seq >= ?3"
                    " ORDER BY rowid LIMIT 1",
    [ST_GAP_DELETE] = "DELETE FROM gaps WHERE rowid = ?1",
    [ST_GAP_SET] = "UPDATE gaps SET from_seq = ?2, to_seq = ?3 WHERE rowid = ?1",
    [ST_RESUME] = "SELECT max(seq) FROM samples WHERE run_id = ? AND side = ?",
    [ST_COUNT_SIDE] = "SELECT count(*) FROM samples WHERE run_id = ? AND side = ?",
    [ST_COUNT_ALL] = "SELECT count(*) FROM samples WHERE run_id = ?",
    [ST_CALIBRATION] = "INSERT INTO calibrations VALUES(?,?,?,?,?,?,?,?,?)",
};

void store_set_err(char *err, size_t len, const char *fmt, ...)
{
  if (!err || len == 0)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, len, fmt, ap);
  va_end(ap);
}

/* The functions that write refuse a read-only store. */
#define WRITABLE_OR_RETURN(s)                                                                      \
  do {                                                                                             \
    if ((s)->read_only)                                                                            \
      return TB_ESTATE;                                                                            \
  } while (0)

int tb_store_open(tb_store **out, const char *path, char *err, size_t err_len)
{
  if (!out || !path) {
    store_set_err(err, err_len, "no database path");
    return TB_EINVAL;
  }
  int ret = TB_ENOMEM;
  tb_store *s = calloc(1, sizeof(*s));
  if (!s)
    goto err_alloc;
  ret = TB_EIO;
  if (sqlite3_open_v2(path, &s->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL) !=
      SQLITE_OK) {
    store_set_err(err, err_len, "%s: %s", path, s->db ? sqlite3_errmsg(s->db) : "cannot open");
    goto err_open;
  }
  sqlite3_busy_timeout(s->db, 5000);
  char *msg = NULL;
  if (sqlite3_exec(s->db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;", NULL, NULL,
                   &msg) != SQLITE_OK ||
      sqlite3_exec(s->db, schema, NULL, NULL, &msg) != SQLITE_OK) {
    store_set_err(err, err_len, "%s: %s", path, msg ? msg : sqlite3_errmsg(s->db));
    sqlite3_free(msg);
    goto err_schema;
  }
  ret = store_schema_migrate(s->db, path, err, err_len);
  if (ret != TB_OK)
    goto err_schema;
  ret = TB_EIO;
  for (int i = 0; i < ST_N; i++) {
    if (sqlite3_prepare_v3(s->db, stmt_sql[i], -1, SQLITE_PREPARE_PERSISTENT, &s->st[i], NULL) !=
        SQLITE_OK) {
      store_set_err(err, err_len, "%s: preparing statement %d: %s", path, i, sqlite3_errmsg(s->db));
      goto err_schema;
    }
  }
  *out = s;
  return TB_OK;

err_schema:
  for (int i = 0; i < ST_N; i++)
    sqlite3_finalize(s->st[i]);
err_open:
  sqlite3_close(s->db);
  free(s);
err_alloc:
  return ret;
}

int tb_store_open_read(tb_store **out, const char *path, char *err, size_t err_len)
{
  if (!out || !path) {
    store_set_err(err, err_len, "no database path");
    return TB_EINVAL;
  }
  tb_store *s = calloc(1, sizeof(*s));
  if (!s) {
    store_set_err(err, err_len, "%s: out of memory", path);
    return TB_ENOMEM;
  }
  s->read_only = true;
  int ret = TB_EIO;
  if (sqlite3_open_v2(path, &s->db, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
    store_set_err(err, err_len, "%s: cannot open: %s", path,
                  s->db ? sqlite3_errmsg(s->db) : "no memory");
    goto err_open;
  }
  sqlite3_busy_timeout(s->db, 5000);
  sqlite3_stmt *st = NULL;
  int rc = sqlite3_prepare_v2(
      s->db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'samples'", -1, &st,
      NULL);
  if (rc == SQLITE_OK)
    rc = sqlite3_step(st);
  sqlite3_finalize(st);
  if (rc != SQLITE_ROW) {
    store_set_err(err, err_len, "%s: not a trackbench recorder database (%s)", path,
                  rc == SQLITE_DONE ? "no samples table" : sqlite3_errmsg(s->db));
    ret = rc == SQLITE_DONE || rc == SQLITE_NOTADB ? TB_EPARSE : TB_EIO;
    goto err_open;
  }
  ret = store_schema_check_read(s->db, path, err, err_len);
  if (ret != TB_OK)
    goto err_open;
  *out = s;
  return TB_OK;

err_open:
  sqlite3_close(s->db);
  free(s);
  return ret;
}

void tb_store_close(tb_store **s)
{
  if (!s || !*s)
    return;
  if ((*s)->in_txn && tb_store_commit(*s) != TB_OK)
    sqlite3_exec((*s)->db, "ROLLBACK", NULL, NULL, NULL);
  for (int i = 0; i < ST_N; i++)
    sqlite3_finalize((*s)->st[i]);
  store_truth_fini(*s);
  sqlite3_close((*s)->db);
  free(*s);
  *s = NULL;
}

int tb_store_begin(tb_store *s)
{
  if (!s || s->in_txn)
    return TB_ESTATE;
  if (sqlite3_exec(s->db, "BEGIN", NULL, NULL, NULL) != SQLITE_OK)
    return TB_EIO;
  s->in_txn = true;
  return TB_OK;
}

int tb_store_commit(tb_store *s)
{
  if (!s || !s->in_txn)
    return TB_ESTATE;
  if (sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK)
    return TB_EIO;
  s->in_txn = false;
  return TB_OK;
}

int tb_store_rollback(tb_store *s)
{
  if (!s || !s->in_txn)
    return TB_OK;
  s->in_txn = false;
  /* SQLite may have rolled the transaction back itself (SQLITE_FULL, SQLITE_IOERR): then
   * there is none to roll back, which is what was asked. */
  if (sqlite3_get_autocommit(s->db))
    return TB_OK;
  return sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL) == SQLITE_OK ? TB_OK : TB_EIO;
}

void tb_store_last_error(const tb_store *s, char *out, size_t len)
{
  if (!out || len == 0)
    return;
  if (!s || !s->db) {
    snprintf(out, len, "no database");
    return;
  }
  int sys = sqlite3_system_errno(s->db);
  if (sys != 0)
    snprintf(out, len, "%s (errno %d: %s)", sqlite3_errmsg(s->db), sys, strerror(sys));
  else
    snprintf(out, len, "%s", sqlite3_errmsg(s->db));
}

/* A prepared statement: those of a read-only store are prepared when first used. NULL when
 * preparing fails. */
static sqlite3_stmt *stmt(tb_store *s, enum stmt_id id)
{
  if (!s->st[id] && sqlite3_prepare_v3(s->db, stmt_sql[id], -1, SQLITE_PREPARE_PERSISTENT,
                                       &s->st[id], NULL) != SQLITE_OK)
    s->st[id] = NULL;
  return s->st[id];
}

/* Run a prepared statement to completion and reset it. */
static int run(sqlite3_stmt *st)
{
  if (!st)
    return TB_EIO;
  int rc = sqlite3_step(st);
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  return rc == SQLITE_DONE || rc == SQLITE_ROW ? TB_OK : TB_EIO;
}

static void bind_text(sqlite3_stmt *st, int i, const char *text)
{
  sqlite3_bind_text(st, i, text, -1, SQLITE_TRANSIENT);
}

int store_insert_sample(tb_store *s, const char *run_id, tb_Side side, const tb_StationSample *x,
                        bool *added)
{
  sqlite3_stmt *st = stmt(s, ST_SAMPLE);
  if (!st)
    return TB_EIO;
  int k = 1;
  bind_text(st, k++, run_id);
  sqlite3_bind_int(st, k++, (int)side);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->seq);
#define BIND_COL_INTEGER(name)           sqlite3_bind_int64(st, k++, (sqlite3_int64)x->name)
#define BIND_COL_REAL(name)              sqlite3_bind_double(st, k++, x->name)
#define BIND_COL(name, sql_type, c_type) BIND_COL_##sql_type(name);
  TB_STORE_SAMPLE_COLUMNS(BIND_COL)
#undef BIND_COL
#undef BIND_COL_REAL
#undef BIND_COL_INTEGER
  if (run(st) != TB_OK)
    return TB_EIO;
  *added = sqlite3_changes(s->db) > 0;
  return TB_OK;
}

int tb_store_add_samples(tb_store *s, const tb_StationSampleBatch *b, unsigned *inserted)
{
  if (!s || !b)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  unsigned n_new = 0;
  for (uint32_t i = 0; i < b->samples._length; i++) {
    bool added = false;
    if (store_insert_sample(s, b->run_id, b->side, &b->samples._buffer[i], &added) != TB_OK)
      return TB_EIO;
    n_new += added ? 1u : 0u;
  }
  if (inserted)
    *inserted = n_new;
  return TB_OK;
}

int tb_store_add_status(tb_store *s, const tb_StationStatus *x, int64_t rx_realtime_ns)
{
  if (!s || !x)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  sqlite3_stmt *st = stmt(s, ST_STATUS);
  int k = 1;
  sqlite3_bind_int64(st, k++, rx_realtime_ns);
  sqlite3_bind_int(st, k++, (int)x->side);
  sqlite3_bind_int(st, k++, (int)x->state);
  sqlite3_bind_int(st, k++, (int)x->mode);
  bind_text(st, k++, x->run_id);
  sqlite3_bind_int64(st, k++, x->command_seq);
  bind_text(st, k++, x->message);
  sqlite3_bind_double(st, k++, x->control_rate_hz);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->cycles);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->overruns);
  sqlite3_bind_int64(st, k++, x->wakeup_latency_p99_ns);
  sqlite3_bind_int64(st, k++, x->wakeup_latency_max_ns);
  sqlite3_bind_int64(st, k++, x->cycle_time_max_ns);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->samples_published);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->ring_overflows);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->can_rx_frames);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->can_tx_frames);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->can_errors);
  sqlite3_bind_int64(st, k++, (sqlite3_int64)x->can_drops);
  sqlite3_bind_double(st, k++, x->can_bus_load);
  sqlite3_bind_int(st, k++, x->can_bus_off ? 1 : 0);
  if (run(st) != TB_OK)
    return TB_EIO;
  for (uint32_t i = 0; i < x->alarms._length; i++) {
    const tb_Alarm *a = &x->alarms._buffer[i];
    sqlite3_stmt *sa = stmt(s, ST_ALARM);
    bind_text(sa, 1, x->run_id);
    sqlite3_bind_int(sa, 2, (int)x->side);
    sqlite3_bind_int(sa, 3, (int)a->code);
    sqlite3_bind_int(sa, 4, (int)a->severity);
    sqlite3_bind_int64(sa, 5, a->t_real_ns);
    bind_text(sa, 6, a->text);
    if (run(sa) != TB_OK)
      return TB_EIO;
  }
  return TB_OK;
}

/* JSON text of the parameters, built by SQLite's json_object so that quoting is right. */
static char *vehicle_json(sqlite3 *db, const tb_VehicleParams *v)
{
  static const char sql[] =
      "SELECT json_object('vehicle_id', ?1, 'mass_kg', ?2, 'sprocket_radius_m', ?3,"
      " 'equivalent_inertia_kgm2', ?4, 'slip_ratio', ?5, 'left_share', ?6,"
      " 'road_load_model', ?7, 'rolling_resistance_coeff', ?8, 'drag_coefficient', ?9,"
      " 'frontal_area_m2', ?10, 'air_density_kg_m3', ?11, 'coastdown_a_n', ?12,"
      " 'coastdown_b_n_per_m_s', ?13, 'coastdown_c_n_per_m2_s2', ?14, 'gravity_m_s2', ?15,"
      " 'contact_length_m', ?16, 'centroid_height_m', ?17, 'centroid_offset_m', ?18,"
      " 'calibration_id', ?19)";
  sqlite3_stmt *st = NULL;
  char *json = NULL;
  if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
    return NULL;
  const double d[] = {v->mass_kg,
                      v->sprocket_radius_m,
                      v->equivalent_inertia_kgm2,
                      v->slip_ratio,
                      v->left_share,
                      (double)v->road_load_model,
                      v->rolling_resistance_coeff,
                      v->drag_coefficient,
                      v->frontal_area_m2,
                      v->air_density_kg_m3,
                      v->coastdown_a_n,
                      v->coastdown_b_n_per_m_s,
                      v->coastdown_c_n_per_m2_s2,
                      v->gravity_m_s2,
                      v->contact_length_m,
                      v->centroid_height_m,
                      v->centroid_offset_m};
  bind_text(st, 1, v->vehicle_id);
  for (int i = 0; i < (int)(sizeof d / sizeof d[0]); i++)
    sqlite3_bind_double(st, i + 2, d[i]);
  bind_text(st, 19, v->calibration_id);
  if (sqlite3_step(st) == SQLITE_ROW)
    json = strdup((const char *)sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  return json;
}

/* A parameter set or profile as received (its table's row: time, id, JSON), then the runs
 * that name it and have none yet get it (fill). Frees json. */
static int add_as_received(tb_store *s, enum stmt_id add, enum stmt_id fill, int64_t rx_realtime_ns,
                           const char *id, char *json)
{
  sqlite3_stmt *st = stmt(s, add);
  int ret = TB_EIO;
  if (st) {
    sqlite3_bind_int64(st, 1, rx_realtime_ns);
    bind_text(st, 2, id);
    bind_text(st, 3, json);
    ret = run(st);
  }
  if (ret == TB_OK) {
    st = stmt(s, fill);
    if (st) {
      bind_text(st, 1, id);
      bind_text(st, 2, json);
    }
    ret = run(st); /* TB_EIO for a statement that did not prepare */
  }
  free(json);
  return ret;
}

int tb_store_add_vehicle(tb_store *s, const tb_VehicleParams *v, int64_t rx_realtime_ns)
{
  if (!s || !v)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  char *json = vehicle_json(s->db, v);
  if (!json)
    return TB_EIO;
  return add_as_received(s, ST_VEHICLE, ST_RUN_FILL_PARAMS, rx_realtime_ns, v->vehicle_id, json);
}

int tb_store_add_profile(tb_store *s, const tb_SlopeProfile *p, int64_t rx_realtime_ns)
{
  if (!s || !p)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  /* [[length_m, grade_rad], ...] with full double precision. */
  size_t cap = 32 + (size_t)p->segments._length * 56;
  char *json = malloc(cap);
  if (!json)
    return TB_ENOMEM;
  size_t len = 0;
  json[len++] = '[';
  for (uint32_t i = 0; i < p->segments._length; i++)
    len += (size_t)snprintf(json + len, cap - len, "%s[%.17g,%.17g]", i ? "," : "",
                            p->segments._buffer[i].length_m, p->segments._buffer[i].grade_rad);
  snprintf(json + len, cap - len, "]");
  return add_as_received(s, ST_PROFILE, ST_RUN_FILL_PROFILE, rx_realtime_ns, p->profile_id, json);
}

static const char *command_name(tb_RunCommand c)
{
  switch (c) {
  case tb_CMD_IDLE: return "idle";
  case tb_CMD_CONFIGURE: return "configure";
  case tb_CMD_START: return "start";
  case tb_CMD_STOP: return "stop";
  case tb_CMD_ESTOP: return "estop";
  case tb_CMD_RESET: return "reset";
  }
  return "unknown";
}

int tb_store_add_run_control(tb_store *s, const tb_RunControl *rc, int64_t rx_realtime_ns)
{
  if (!s || !rc)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  sqlite3_stmt *st = stmt(s, ST_RUN_CONTROL);
  int k = 1;
  sqlite3_bind_int64(st, k++, rx_realtime_ns);
  bind_text(st, k++, rc->run_id);
  bind_text(st, k++, rc->scenario);
  sqlite3_bind_int64(st, k++, rc->command_seq);
  sqlite3_bind_int(st, k++, (int)rc->command);
  bind_text(st, k++, rc->vehicle_id);
  bind_text(st, k++, rc->profile_id);
  for (int side = 0; side < 2; side++) {
    sqlite3_bind_int(st, k++, (int)rc->side[side].mode);
    sqlite3_bind_double(st, k++, rc->side[side].torque_setpoint_nm);
    sqlite3_bind_double(st, k++, rc->side[side].inertia_setpoint_kgm2);
  }
  sqlite3_bind_int64(st, k++, rc->issued_realtime_ns);
  if (run(st) != TB_OK)
    return TB_EIO;
  if (rc->command == tb_CMD_START) {
    sqlite3_stmt *rs = stmt(s, ST_RUN_START);
    bind_text(rs, 1, rc->run_id);
    bind_text(rs, 2, rc->scenario);
    bind_text(rs, 3, rc->vehicle_id);
    bind_text(rs, 4, rc->profile_id);
    bind_text(rs, 5, TB_SOFTWARE_VERSION);
    sqlite3_bind_int64(rs, 6, rc->issued_realtime_ns);
    return run(rs);
  }
  if (rc->command == tb_CMD_STOP || rc->command == tb_CMD_ESTOP) {
    sqlite3_stmt *re = stmt(s, ST_RUN_END);
    bind_text(re, 1, rc->run_id);
    sqlite3_bind_int64(re, 2, rc->issued_realtime_ns);
    bind_text(re, 3, command_name(rc->command));
    return run(re);
  }
  return TB_OK;
}

int tb_store_add_gap(tb_store *s, const char *run_id, tb_Side side, uint64_t from_seq,
                     uint64_t to_seq, int64_t rx_realtime_ns)
{
  if (!s || !run_id || to_seq < from_seq)
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  sqlite3_stmt *st = stmt(s, ST_GAP);
  bind_text(st, 1, run_id);
  sqlite3_bind_int(st, 2, (int)side);
  sqlite3_bind_int64(st, 3, (sqlite3_int64)from_seq);
  sqlite3_bind_int64(st, 4, (sqlite3_int64)to_seq);
  sqlite3_bind_int64(st, 5, rx_realtime_ns);
  return run(st);
}

int store_gap_fill(tb_store *s, const char *run_id, tb_Side side, uint64_t seq)
{
  sqlite3_stmt *st = stmt(s, ST_GAP_FIND);
  if (!st)
    return TB_EIO;
  bind_text(st, 1, run_id);
  sqlite3_bind_int(st, 2, (int)side);
  sqlite3_bind_int64(st, 3, (sqlite3_int64)seq);
  int rc = sqlite3_step(st);
  sqlite3_int64 row = 0, rx_ns = 0;
  uint64_t from = 0, to = 0;
  if (rc == SQLITE_ROW) {
    row = sqlite3_column_int64(st, 0);
    from = (uint64_t)sqlite3_column_int64(st, 1);
    to = (uint64_t)sqlite3_column_int64(st, 2);
    rx_ns = sqlite3_column_int64(st, 3);
  }
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  if (rc != SQLITE_ROW)
    return rc == SQLITE_DONE ? TB_OK : TB_EIO;
  if (from == to) {
    st = stmt(s, ST_GAP_DELETE);
    if (st)
      sqlite3_bind_int64(st, 1, row);
    return run(st);
  }
  /* [from, seq - 1] stays (or [seq + 1, to] when seq is the first); a seq inside the range
   * splits it and [seq + 1, to] becomes a row of its own, found at the same time. */
  st = stmt(s, ST_GAP_SET);
  if (!st)
    return TB_EIO;
  sqlite3_bind_int64(st, 1, row);
  sqlite3_bind_int64(st, 2, (sqlite3_int64)(seq == from ? seq + 1 : from));
  sqlite3_bind_int64(st, 3, (sqlite3_int64)(seq == from ? to : seq - 1));
  int ret = run(st);
  if (ret == TB_OK && seq > from && seq < to)
    ret = tb_store_add_gap(s, run_id, side, seq + 1, to, rx_ns);
  return ret;
}

static void bind_real_or_null(sqlite3_stmt *st, int i, double v)
{
  if (isfinite(v))
    sqlite3_bind_double(st, i, v);
  else
    sqlite3_bind_null(st, i);
}

int tb_store_add_calibration(tb_store *s, const struct tb_store_calibration *c)
{
  if (!s || !c || !c->calibration_id || !c->kind || c->calibration_id[0] == '\0' ||
      c->kind[0] == '\0')
    return TB_EINVAL;
  WRITABLE_OR_RETURN(s);
  sqlite3_stmt *st = stmt(s, ST_CALIBRATION);
  bind_text(st, 1, c->calibration_id);
  bind_text(st, 2, c->kind);
  bind_real_or_null(st, 3, c->setpoint_kgm2);
  bind_real_or_null(st, 4, c->measured_kgm2);
  bind_real_or_null(st, 5, c->reference_kgm2);
  bind_real_or_null(st, 6, c->deviation);
  if (c->result_json)
    bind_text(st, 7, c->result_json);
  else
    sqlite3_bind_null(st, 7);
  bind_text(st, 8, TB_SOFTWARE_VERSION);
  sqlite3_bind_int64(st, 9, c->created_realtime_ns);
  return run(st);
}

int tb_store_resume_point(tb_store *s, const char *run_id, tb_Side side, bool *found,
                          uint64_t *next_seq)
{
  if (!s || !run_id || !found || !next_seq)
    return TB_EINVAL;
  sqlite3_stmt *st = stmt(s, ST_RESUME);
  if (!st)
    return TB_EIO;
  bind_text(st, 1, run_id);
  sqlite3_bind_int(st, 2, (int)side);
  int ret = TB_EIO;
  if (sqlite3_step(st) == SQLITE_ROW) {
    *found = sqlite3_column_type(st, 0) != SQLITE_NULL;
    *next_seq = *found ? (uint64_t)sqlite3_column_int64(st, 0) + 1 : 0;
    ret = TB_OK;
  }
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  return ret;
}

int tb_store_count_samples(tb_store *s, const char *run_id, int side, uint64_t *count)
{
  if (!s || !run_id || !count)
    return TB_EINVAL;
  sqlite3_stmt *st = stmt(s, side < 0 ? ST_COUNT_ALL : ST_COUNT_SIDE);
  if (!st)
    return TB_EIO;
  bind_text(st, 1, run_id);
  if (side >= 0)
    sqlite3_bind_int(st, 2, side);
  int ret = TB_EIO;
  if (sqlite3_step(st) == SQLITE_ROW) {
    *count = (uint64_t)sqlite3_column_int64(st, 0);
    ret = TB_OK;
  }
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  return ret;
}

/* CSV field: numbers as stored (REAL with 17 digits), text quoted when needed. */
static void csv_field(FILE *out, sqlite3_stmt *st, int col)
{
  switch (sqlite3_column_type(st, col)) {
  case SQLITE_INTEGER: fprintf(out, "%lld", (long long)sqlite3_column_int64(st, col)); break;
  case SQLITE_FLOAT: fprintf(out, "%.17g", sqlite3_column_double(st, col)); break;
  case SQLITE_NULL: break;
  default: {
    const char *t = (const char *)sqlite3_column_text(st, col);
    if (strpbrk(t, ",\"\n")) {
      fputc('"', out);
      for (; *t; t++) {
        if (*t == '"')
          fputc('"', out);
        fputc(*t, out);
      }
      fputc('"', out);
    } else {
      fputs(t, out);
    }
  }
  }
}

/* The tables and views that export writes: how a run selects its rows, the order, and
 * whether rows have a side. */
static const struct export_table {
  const char *name, *run_filter, *order;
  bool has_side;
} export_tables[] = {
    {"samples", "run_id = ?1", "side, seq", true},
    {"status", "run_id = ?1", "rx_realtime_ns", true},
    {"alarms", "run_id = ?1", "t_real_ns", true},
    {"gaps", "run_id = ?1", "side, from_seq", true},
    {"run_control", "run_id = ?1", "command_seq", false},
    {"runs", "run_id = ?1", "started_realtime_ns", false},
    /* Not keyed by run: a run selects the parameters, profile and calibration it names. */
    {"vehicle_params", "vehicle_id = (SELECT vehicle_id FROM runs WHERE run_id = ?1)",
     "rx_realtime_ns", false},
    {"slope_profiles", "profile_id = (SELECT profile_id FROM runs WHERE run_id = ?1)",
     "rx_realtime_ns", false},
    {"calibrations", "calibration_id = (SELECT calibration_id FROM runs WHERE run_id = ?1)",
     "created_realtime_ns", false},
    /* The simulator's truth (tests, a simulated bench only): a run selects its time span. */
    {"simulator_truth",
     "rx_realtime_ns BETWEEN (SELECT started_realtime_ns FROM runs WHERE run_id = ?1) AND"
     " coalesce((SELECT ended_realtime_ns FROM runs WHERE run_id = ?1), 9223372036854775807)",
     "rowid", false},
    /* The views with names and station time (schema version 1). */
    {"samples_named", "run_id = ?1", "side, seq", true},
    {"status_named", "run_id = ?1", "rx_realtime_ns", true},
    {"alarms_named", "run_id = ?1", "t_real_ns", true},
    {"gaps_named", "run_id = ?1", "side, from_seq", true},
    {"run_control_named", "run_id = ?1", "command_seq", false},
};

const char *tb_store_export_table_names(void)
{
  return "samples, status, alarms, gaps, run_control, runs, vehicle_params, slope_profiles,"
         " calibrations, simulator_truth, samples_named, status_named, alarms_named, gaps_named,"
         " run_control_named";
}

static bool table_exists(sqlite3 *db, const char *name)
{
  sqlite3_stmt *st = NULL;
  bool found = false;
  if (sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE name = ?1", -1, &st, NULL) ==
      SQLITE_OK) {
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    found = sqlite3_step(st) == SQLITE_ROW;
  }
  sqlite3_finalize(st);
  return found;
}

int tb_store_export_csv(tb_store *s, const char *table, const char *run_id, int side, FILE *out,
                        char *err, size_t err_len)
{
  if (!s || !table || !out)
    return TB_EINVAL;
  const struct export_table *t = NULL;
  for (size_t i = 0; i < sizeof export_tables / sizeof export_tables[0]; i++)
    if (strcmp(export_tables[i].name, table) == 0)
      t = &export_tables[i];
  if (!t) {
    store_set_err(err, err_len, "unknown table '%s' (allowed: %s)", table,
                  tb_store_export_table_names());
    return TB_EINVAL;
  }
  if (!table_exists(s->db, t->name)) {
    store_set_err(err, err_len, "this database has no %s (%s)", t->name,
                  strcmp(t->name, "simulator_truth") == 0
                      ? "recorded without the bench simulator"
                      : "written before schema version 1: open it once with tb-recorder");
    return TB_ENOENT;
  }
  char sql[512];
  snprintf(sql, sizeof sql, "SELECT * FROM %s WHERE (?1 IS NULL OR %s)%s ORDER BY %s", t->name,
           t->run_filter, t->has_side ? " AND (?2 < 0 OR side = ?2)" : "", t->order);
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK) {
    store_set_err(err, err_len, "%s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  if (run_id)
    bind_text(st, 1, run_id);
  if (t->has_side)
    sqlite3_bind_int(st, 2, side);
  int ncol = sqlite3_column_count(st);
  for (int c = 0; c < ncol; c++)
    fprintf(out, "%s%s", c ? "," : "", sqlite3_column_name(st, c));
  fputc('\n', out);
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    for (int c = 0; c < ncol; c++) {
      if (c)
        fputc(',', out);
      csv_field(out, st, c);
    }
    fputc('\n', out);
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) {
    store_set_err(err, err_len, "%s", sqlite3_errmsg(s->db));
    return TB_EIO;
  }
  return ferror(out) ? TB_EIO : TB_OK;
}
