/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the data that explains itself (issue 17): schema version and migration, the
 * enums' lookup tables and the views with names and station time, the per-run indexes,
 * the export of every table, and a read-only open that never creates a database. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tb/store.h"
#include "tb/svc.h"

static char dir[64];

static int setup(void **state)
{
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/tb-store-schema-XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  return system(cmd);
}

static void db_path(char *out, size_t len, const char *name)
{
  snprintf(out, len, "%s/%s", dir, name);
}

/* The first column of the first row of sql as text ("" for NULL); 0 when there is no row. */
static int query_text(const char *path, const char *sql, char *out, size_t len)
{
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  int ok = sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL) == SQLITE_OK &&
           sqlite3_prepare_v2(db, sql, -1, &st, NULL) == SQLITE_OK &&
           sqlite3_step(st) == SQLITE_ROW;
  if (ok)
    snprintf(out, len, "%s",
             sqlite3_column_text(st, 0) ? (const char *)sqlite3_column_text(st, 0) : "");
  sqlite3_finalize(st);
  sqlite3_close(db);
  return ok;
}

static void exec_sql(const char *path, const char *sql)
{
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(db);
}

/* A run of 10 samples per side at 1 kHz with one status row each (the rate), one alarm, the
 * run's START, its vehicle and profile, a second vehicle that is not the run's, and its
 * calibration. */
static void fill_run(const char *path)
{
  char err[256] = "";
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  tb_VehicleParams vp = {.mass_kg = 30000.0};
  snprintf(vp.vehicle_id, sizeof vp.vehicle_id, "tracked-30t");
  snprintf(vp.calibration_id, sizeof vp.calibration_id, "cal-7");
  assert_int_equal(tb_store_add_vehicle(s, &vp, 10), TB_OK);
  snprintf(vp.vehicle_id, sizeof vp.vehicle_id, "other");
  assert_int_equal(tb_store_add_vehicle(s, &vp, 11), TB_OK);
  tb_SlopeSegment seg = {.length_m = 100.0, .grade_rad = 0.05};
  tb_SlopeProfile sp = {.segments = {._buffer = &seg, ._length = 1, ._maximum = 1}};
  snprintf(sp.profile_id, sizeof sp.profile_id, "ramp");
  assert_int_equal(tb_store_add_profile(s, &sp, 12), TB_OK);
  tb_RunControl rc = {.command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = 1000};
  snprintf(rc.run_id, sizeof rc.run_id, "run-1");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "tracked-30t");
  snprintf(rc.profile_id, sizeof rc.profile_id, "ramp");
  rc.side[tb_SIDE_LEFT].mode = tb_MODE_ROAD_LOAD;
  assert_int_equal(tb_store_add_run_control(s, &rc, 1001), TB_OK);
  struct tb_store_calibration c = {.calibration_id = "cal-7",
                                   .kind = "electrical",
                                   .setpoint_kgm2 = 2723.6,
                                   .measured_kgm2 = 2744.3,
                                   .reference_kgm2 = 2723.6,
                                   .deviation = 0.0076,
                                   .created_realtime_ns = 5};
  assert_int_equal(tb_store_add_calibration(s, &c), TB_OK);
  c.calibration_id = "cal-8";
  assert_int_equal(tb_store_add_calibration(s, &c), TB_OK);
  static tb_StationSample buf[10];
  for (int side = 0; side < 2; side++) {
    tb_StationSampleBatch b = {.side = (tb_Side)side};
    snprintf(b.run_id, sizeof b.run_id, "run-1");
    for (uint32_t i = 0; i < 10; i++)
      buf[i] = (tb_StationSample){.seq = i, .t_real_ns = 2000 + i, .speed_meas_rad_s = 0.5 * i};
    b.samples._buffer = buf;
    b.samples._length = b.samples._maximum = 10;
    assert_int_equal(tb_store_add_samples(s, &b, NULL), TB_OK);
    tb_Alarm a = {.code = tb_ALARM_OVERSPEED, .severity = tb_SEV_CONTROLLED_STOP, .t_real_ns = 5};
    snprintf(a.text, sizeof a.text, "too fast");
    tb_StationStatus st = {.side = (tb_Side)side,
                           .state = tb_STATE_RUNNING,
                           .mode = tb_MODE_ROAD_LOAD,
                           .control_rate_hz = side == 0 ? 1000.0 : 5000.0,
                           .alarms = {._buffer = &a, ._length = (uint32_t)side, ._maximum = 1}};
    snprintf(st.run_id, sizeof st.run_id, "run-1");
    assert_int_equal(tb_store_add_status(s, &st, 3000), TB_OK);
  }
  tb_store_close(&s);
}

/* user_version is the schema version; a newer one is refused by writer and reader; a
 * database of version 0 (before versions: no lookups, views or indexes) is brought to the
 * current version by the writer, and its rows stay. */
static void test_schema_version_and_migration(void **state)
{
  (void)state;
  char path[128], text[256], err[256] = "";
  db_path(path, sizeof path, "v.db");
  fill_run(path);
  char want[16];
  snprintf(want, sizeof want, "%d", TB_STORE_SCHEMA_VERSION);
  assert_int_equal(query_text(path, "PRAGMA user_version", text, sizeof text), 1);
  assert_string_equal(text, want);
  assert_int_equal(TB_STORE_SCHEMA_VERSION, 1);

  /* Back to version 0 as it was written before issue 17. */
  exec_sql(path, "DROP VIEW samples_named; DROP VIEW status_named; DROP VIEW alarms_named;"
                 " DROP VIEW gaps_named; DROP VIEW run_control_named; DROP VIEW run_rates;"
                 " DROP TABLE enum_side; DROP TABLE enum_station_state;"
                 " DROP INDEX status_run_side; PRAGMA user_version = 0;");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_OK); /* 0 is readable */
  tb_store_close(&s);
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  tb_store_close(&s);
  assert_int_equal(query_text(path, "PRAGMA user_version", text, sizeof text), 1);
  assert_string_equal(text, want);
  assert_int_equal(query_text(path, "SELECT count(*) FROM samples_named", text, sizeof text), 1);
  assert_string_equal(text, "20");
  assert_int_equal(
      query_text(path, "SELECT name FROM enum_station_state WHERE value = 3", text, sizeof text),
      1);
  assert_string_equal(text, "running");

  /* A database from a newer trackbench: both opens refuse it and say why. */
  exec_sql(path, "PRAGMA user_version = 99");
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_EPARSE);
  assert_null(s);
  assert_non_null(strstr(err, "schema version 99 is newer than this program's (1)"));
  err[0] = '\0';
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EPARSE);
  assert_non_null(strstr(err, "schema version 99"));
  assert_int_equal(query_text(path, "PRAGMA user_version", text, sizeof text), 1);
  assert_string_equal(text, "99"); /* left as it was */
}

/* Every value of every wire enum has its name in a lookup table, the one common/svc gives;
 * the views show the names beside the numbers, and samples_named the station time. */
static void test_lookups_and_named_views(void **state)
{
  (void)state;
  char path[128], text[256], sql[256];
  db_path(path, sizeof path, "n.db");
  fill_run(path);
  /* common/svc's tables are checked against idl/tb.idl at compile time (src/names.c), so
   * their counts are the IDL's: every value of every enum. */
  static const struct {
    const char *table;
    enum tb_svc_names names;
  } enums[] = {
      {"enum_side", TB_SVC_NAMES_SIDE},         {"enum_station_state", TB_SVC_NAMES_STATE},
      {"enum_station_mode", TB_SVC_NAMES_MODE}, {"enum_severity", TB_SVC_NAMES_SEVERITY},
      {"enum_alarm_code", TB_SVC_NAMES_ALARM},  {"enum_run_command", TB_SVC_NAMES_COMMAND}};
  for (size_t i = 0; i < sizeof enums / sizeof enums[0]; i++) {
    snprintf(sql, sizeof sql, "SELECT count(*) FROM %s", enums[i].table);
    assert_int_equal(query_text(path, sql, text, sizeof text), 1);
    int count = tb_svc_name_count(enums[i].names);
    assert_true(count >= 2);
    assert_int_equal(atoi(text), count);
    for (int v = 0; v < count; v++) {
      snprintf(sql, sizeof sql, "SELECT name FROM %s WHERE value = %d", enums[i].table, v);
      assert_int_equal(query_text(path, sql, text, sizeof text), 1);
      assert_string_equal(text, tb_svc_name(enums[i].names, v));
    }
  }
  assert_int_equal(query_text(path,
                              "SELECT side_name || ',' || state_name || ',' || mode_name FROM"
                              " status_named WHERE side = 1",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "right,running,road_load");
  assert_int_equal(query_text(path,
                              "SELECT side_name || ',' || code_name || ',' || severity_name || ','"
                              " || text FROM alarms_named",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "right,OVERSPEED,controlled_stop,too fast");
  assert_int_equal(query_text(path,
                              "SELECT command_name || ',' || left_mode_name || ',' ||"
                              " right_mode_name FROM run_control_named",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "start,road_load,off");
  /* Station time = seq / rate of that side's status rows: 7/1000 s left, 7/5000 s right. */
  assert_int_equal(query_text(path,
                              "SELECT t_station_s = 7.0 / 1000.0 FROM samples_named"
                              " WHERE side = 0 AND seq = 7",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "1"); /* the same double, bit for bit */
  assert_int_equal(query_text(path,
                              "SELECT side_name || ',' || printf('%.6f', t_station_s) || ',' ||"
                              " speed_meas_rad_s FROM samples_named WHERE side = 1 AND seq = 7",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "right,0.001400,3.5");
  exec_sql(path, "INSERT INTO gaps VALUES('run-1', 0, 3, 5, 0)");
  assert_int_equal(
      query_text(path, "SELECT side_name || ',' || missing FROM gaps_named", text, sizeof text), 1);
  assert_string_equal(text, "left,3");
}

/* The per-run queries of status, alarms and gaps use an index (not a scan of the table). */
static void test_indexes_used(void **state)
{
  (void)state;
  char path[128];
  db_path(path, sizeof path, "i.db");
  fill_run(path);
  static const struct {
    const char *sql, *index;
  } q[] = {
      {"SELECT * FROM status WHERE run_id = 'run-1' AND side = 0", "status_run_side"},
      {"SELECT * FROM alarms WHERE run_id = 'run-1' AND side = 1", "alarms_run_side"},
      {"SELECT * FROM gaps WHERE run_id = 'run-1' AND side = 0 AND from_seq <= 5", "gaps_run_side"},
      {"SELECT * FROM run_control WHERE run_id = 'run-1'", "run_control_run"},
  };
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
    char sql[256];
    snprintf(sql, sizeof sql, "EXPLAIN QUERY PLAN %s", q[i].sql);
    sqlite3_stmt *st = NULL;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    int used = 0;
    while (sqlite3_step(st) == SQLITE_ROW)
      used |= strstr((const char *)sqlite3_column_text(st, 3), q[i].index) != NULL;
    sqlite3_finalize(st);
    if (!used)
      fail_msg("%s does not use index %s", q[i].sql, q[i].index);
  }
  sqlite3_close(db);
}

/* Export each table of a run into a string; returns the number of data lines. */
static int export_lines(tb_store *s, const char *table, const char *run, char *buf, size_t len,
                        int *ret)
{
  FILE *f = fmemopen(buf, len, "w");
  assert_non_null(f);
  char err[256] = "";
  *ret = tb_store_export_csv(s, table, run, -1, f, err, sizeof err);
  fclose(f);
  int lines = 0;
  for (const char *p = buf; *p; p++)
    lines += *p == '\n';
  return lines - 1; /* the header */
}

/* Every table is exportable; a run selects its own vehicle, profile and calibration. */
static void test_export_every_table(void **state)
{
  (void)state;
  char path[128], err[256] = "";
  static char buf[65536];
  db_path(path, sizeof path, "e.db");
  fill_run(path);
  tb_store *s = NULL;
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_OK);
  int ret = 0;
  assert_int_equal(export_lines(s, "vehicle_params", NULL, buf, sizeof buf, &ret), 2);
  assert_int_equal(export_lines(s, "vehicle_params", "run-1", buf, sizeof buf, &ret), 1);
  assert_non_null(strstr(buf, "tracked-30t"));
  assert_null(strstr(buf, "other"));
  assert_int_equal(export_lines(s, "slope_profiles", "run-1", buf, sizeof buf, &ret), 1);
  assert_non_null(strstr(buf, "ramp,\"[[100,0.050000000000000003]]\""));
  assert_int_equal(export_lines(s, "calibrations", NULL, buf, sizeof buf, &ret), 2);
  assert_int_equal(export_lines(s, "calibrations", "run-1", buf, sizeof buf, &ret), 1);
  if (!strstr(buf, "\ncal-7,electrical,2723.5999999999999,"))
    fail_msg("calibrations of run-1: %s", buf);
  assert_int_equal(export_lines(s, "samples_named", "run-1", buf, sizeof buf, &ret), 20);
  assert_non_null(strstr(buf, "run_id,side,side_name,seq,t_station_s,t_mono_ns"));
  assert_int_equal(export_lines(s, "status_named", "run-1", buf, sizeof buf, &ret), 2);
  assert_int_equal(export_lines(s, "alarms_named", "run-1", buf, sizeof buf, &ret), 1);
  assert_int_equal(export_lines(s, "run_control_named", "run-1", buf, sizeof buf, &ret), 1);
  assert_int_equal(export_lines(s, "gaps_named", "run-1", buf, sizeof buf, &ret), 0);
  assert_int_equal(ret, TB_OK);
  /* No simulator on this bench: the table is absent and the error says so. */
  FILE *f = fmemopen(buf, sizeof buf, "w");
  assert_int_equal(tb_store_export_csv(s, "simulator_truth", NULL, -1, f, err, sizeof err),
                   TB_ENOENT);
  fclose(f);
  assert_non_null(strstr(err, "no simulator_truth"));
  tb_store_close(&s);
}

/* A read-only open of a missing or foreign file fails with the path in the message and
 * creates nothing. */
static void test_read_only_never_creates(void **state)
{
  (void)state;
  char path[128], err[256] = "";
  db_path(path, sizeof path, "typo.db");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EIO);
  assert_null(s);
  assert_non_null(strstr(err, "typo.db: cannot open"));
  struct stat sb;
  assert_int_equal(stat(path, &sb), -1);
  db_path(path, sizeof path, "text.db");
  FILE *f = fopen(path, "w");
  fputs("not a database\n", f);
  fclose(f);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EPARSE);
  assert_non_null(strstr(err, "not a trackbench recorder database"));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_schema_version_and_migration),
      cmocka_unit_test(test_lookups_and_named_views),
      cmocka_unit_test(test_indexes_used),
      cmocka_unit_test(test_export_every_table),
      cmocka_unit_test(test_read_only_never_creates),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
