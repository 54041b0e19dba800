/* SPDX-License-Identifier: Apache-2.0 */
/* The database's schema version (PRAGMA user_version), its migration, and what explains the
 * data to a person with sqlite3: the enums' lookup tables, views with names, indexes. */
#include <stdio.h>
#include <string.h>

#include "store_priv.h"
#include "tb/svc.h"

/* The lookup tables: one per wire enum, (value, name) with the names of common/svc. */
static const struct {
  const char *table;
  enum tb_svc_names names;
} lookups[] = {
    {"enum_side", TB_SVC_NAMES_SIDE},         {"enum_station_state", TB_SVC_NAMES_STATE},
    {"enum_station_mode", TB_SVC_NAMES_MODE}, {"enum_severity", TB_SVC_NAMES_SEVERITY},
    {"enum_alarm_code", TB_SVC_NAMES_ALARM},  {"enum_run_command", TB_SVC_NAMES_COMMAND},
};

#define COL_S(name, sql_type, c_type) ", s." #name

/* Version 1: the indexes for per-run queries and the views that give names and station
 * time. The tables of version 0 are unchanged, so version 0 moves to 1 by adding these. */
static const char v1_sql[] =
    "CREATE INDEX IF NOT EXISTS status_run_side ON status(run_id, side, rx_realtime_ns);"
    "CREATE INDEX IF NOT EXISTS alarms_run_side ON alarms(run_id, side, t_real_ns);"
    "CREATE INDEX IF NOT EXISTS gaps_run_side ON gaps(run_id, side, from_seq);"
    "CREATE INDEX IF NOT EXISTS run_control_run ON run_control(run_id, command_seq);"
    /* The control rate of each run and side: the mean of its status rows (as tb-report). */
    "CREATE VIEW IF NOT EXISTS run_rates AS SELECT run_id, side, avg(control_rate_hz) AS"
    " control_rate_hz FROM status WHERE control_rate_hz > 0 GROUP BY run_id, side;"
    /* Samples on the station-time axis: t_station_s = seq / control rate (docs/recorder.md). */
    "CREATE VIEW IF NOT EXISTS samples_named AS SELECT s.run_id, s.side, n.name AS side_name,"
    " s.seq, s.seq / r.control_rate_hz AS t_station_s" TB_STORE_SAMPLE_COLUMNS(
        COL_S) " FROM samples s"
               " LEFT JOIN enum_side n ON n.value = s.side"
               " LEFT JOIN run_rates r ON r.run_id = s.run_id AND r.side = s.side;"
               "CREATE VIEW IF NOT EXISTS status_named AS SELECT n.name AS side_name, st.name AS"
               " state_name, m.name AS mode_name, s.* FROM status s"
               " LEFT JOIN enum_side n ON n.value = s.side"
               " LEFT JOIN enum_station_state st ON st.value = s.state"
               " LEFT JOIN enum_station_mode m ON m.value = s.mode;"
               "CREATE VIEW IF NOT EXISTS alarms_named AS SELECT n.name AS side_name, c.name AS "
               "code_name,"
               " v.name AS severity_name, a.* FROM alarms a"
               " LEFT JOIN enum_side n ON n.value = a.side"
               " LEFT JOIN enum_alarm_code c ON c.value = a.code"
               " LEFT JOIN enum_severity v ON v.value = a.severity;"
               "CREATE VIEW IF NOT EXISTS run_control_named AS SELECT c.name AS command_name,"
               " lm.name AS left_mode_name, rm.name AS right_mode_name, r.* FROM run_control r"
               " LEFT JOIN enum_run_command c ON c.value = r.command"
               " LEFT JOIN enum_station_mode lm ON lm.value = r.left_mode"
               " LEFT JOIN enum_station_mode rm ON rm.value = r.right_mode;"
               "CREATE VIEW IF NOT EXISTS gaps_named AS SELECT n.name AS side_name,"
               " g.to_seq - g.from_seq + 1 AS missing, g.* FROM gaps g"
               " LEFT JOIN enum_side n ON n.value = g.side;";

static int exec(sqlite3 *db, const char *path, const char *sql, char *err, size_t err_len)
{
  char *msg = NULL;
  if (sqlite3_exec(db, sql, NULL, NULL, &msg) == SQLITE_OK)
    return TB_OK;
  store_set_err(err, err_len, "%s: %s", path, msg ? msg : sqlite3_errmsg(db));
  sqlite3_free(msg);
  return TB_EIO;
}

int store_schema_version(sqlite3 *db, int *version)
{
  sqlite3_stmt *st = NULL;
  int ret = TB_EIO;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, NULL) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    *version = sqlite3_column_int(st, 0);
    ret = TB_OK;
  }
  sqlite3_finalize(st);
  return ret;
}

/* Fill (or refresh: a newer program may know more names) the lookup tables. */
static int fill_lookups(sqlite3 *db, const char *path, char *err, size_t err_len)
{
  for (size_t i = 0; i < sizeof lookups / sizeof lookups[0]; i++) {
    char sql[256];
    snprintf(sql, sizeof sql,
             "CREATE TABLE IF NOT EXISTS %s(value INTEGER PRIMARY KEY, name TEXT NOT NULL);",
             lookups[i].table);
    if (exec(db, path, sql, err, err_len) != TB_OK)
      return TB_EIO;
    snprintf(sql, sizeof sql, "INSERT OR REPLACE INTO %s VALUES(?, ?)", lookups[i].table);
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK) {
      store_set_err(err, err_len, "%s: %s", path, sqlite3_errmsg(db));
      return TB_EIO;
    }
    int n = tb_svc_name_count(lookups[i].names), rc = SQLITE_DONE;
    for (int v = 0; v < n && rc == SQLITE_DONE; v++) {
      sqlite3_bind_int(st, 1, v);
      sqlite3_bind_text(st, 2, tb_svc_name(lookups[i].names, v), -1, SQLITE_STATIC);
      rc = sqlite3_step(st);
      sqlite3_reset(st);
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
      store_set_err(err, err_len, "%s: %s: %s", path, lookups[i].table, sqlite3_errmsg(db));
      return TB_EIO;
    }
  }
  return TB_OK;
}

int store_schema_check_read(sqlite3 *db, const char *path, char *err, size_t err_len)
{
  int version = 0;
  if (store_schema_version(db, &version) != TB_OK) {
    store_set_err(err, err_len, "%s: reading user_version: %s", path, sqlite3_errmsg(db));
    return TB_EIO;
  }
  if (version > TB_STORE_SCHEMA_VERSION) {
    store_set_err(err, err_len,
                  "%s: schema version %d is newer than this program's (%d): use the trackbench "
                  "that wrote it",
                  path, version, TB_STORE_SCHEMA_VERSION);
    return TB_EPARSE;
  }
  return TB_OK;
}

int store_schema_migrate(sqlite3 *db, const char *path, char *err, size_t err_len)
{
  int ret = store_schema_check_read(db, path, err, err_len); /* not newer than this program */
  if (ret != TB_OK)
    return ret;
  /* One transaction: a database is at one version or the next, never half-way. */
  if (exec(db, path, "BEGIN", err, err_len) != TB_OK)
    return TB_EIO;
  char set[64];
  snprintf(set, sizeof set, "PRAGMA user_version = %d", TB_STORE_SCHEMA_VERSION);
  if (fill_lookups(db, path, err, err_len) != TB_OK ||
      exec(db, path, v1_sql, err, err_len) != TB_OK || exec(db, path, set, err, err_len) != TB_OK) {
    sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
    return TB_EIO;
  }
  return exec(db, path, "COMMIT", err, err_len);
}
