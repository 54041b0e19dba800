/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_store: gap tracking, duplicate-free inserts, resume points, runs table,
 * CSV export, and a kill -9 in the middle of writing that loses no committed batch. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tb/store.h"

static char dir[64];

static int setup(void **state)
{
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/tb-store-XXXXXX");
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

static void test_seq_tracker(void **state)
{
  (void)state;
  struct tb_seq_tracker t;
  uint64_t from = 0, to = 0;
  tb_seq_tracker_init(&t, false, 0);
  assert_int_equal(tb_seq_tracker_update(&t, 0, &from, &to), 0);
  assert_int_equal(tb_seq_tracker_update(&t, 1, &from, &to), 0);
  assert_int_equal(tb_seq_tracker_update(&t, 5, &from, &to), 1);
  assert_int_equal(from, 2);
  assert_int_equal(to, 4);
  assert_int_equal(tb_seq_tracker_update(&t, 3, &from, &to), -1);
  assert_int_equal(tb_seq_tracker_update(&t, 6, &from, &to), 0);
  assert_int_equal(t.gaps, 1);
  assert_int_equal(t.missing, 3);
  assert_int_equal(t.duplicates, 1);
  /* A run whose first sample is not 0 has lost its beginning. */
  tb_seq_tracker_init(&t, false, 0);
  assert_int_equal(tb_seq_tracker_update(&t, 10, &from, &to), 1);
  assert_int_equal(from, 0);
  assert_int_equal(to, 9);
  /* A resumed tracker: replays below the resume point are duplicates, not gaps. */
  tb_seq_tracker_init(&t, true, 100);
  assert_int_equal(tb_seq_tracker_update(&t, 42, &from, &to), -1);
  assert_int_equal(tb_seq_tracker_update(&t, 100, &from, &to), 0);
  assert_int_equal(t.gaps, 0);
}

static tb_StationSample batch_buf[128];

static void make_batch(tb_StationSampleBatch *b, const char *run, tb_Side side, uint64_t first,
                       uint32_t n)
{
  memset(b, 0, sizeof *b);
  b->side = side;
  snprintf(b->run_id, sizeof b->run_id, "%s", run);
  for (uint32_t i = 0; i < n; i++) {
    batch_buf[i] = (tb_StationSample){.seq = first + i,
                                      .t_mono_ns = (int64_t)(first + i) * 1000000,
                                      .speed_meas_rad_s = 0.25 * (double)(first + i),
                                      .torque_meas_nm = 5928.03};
  }
  b->samples._buffer = batch_buf;
  b->samples._length = b->samples._maximum = n;
}

static void test_samples_dedup_resume_and_csv(void **state)
{
  (void)state;
  char path[128], err[256];
  db_path(path, sizeof path, "a.db");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  tb_StationSampleBatch b;
  unsigned n = 0;
  assert_int_equal(tb_store_begin(s), TB_OK);
  make_batch(&b, "run-1", tb_SIDE_LEFT, 0, 10);
  assert_int_equal(tb_store_add_samples(s, &b, &n), TB_OK);
  assert_int_equal(n, 10);
  /* A replay from the writer's history window overlaps: only the new rows count. */
  make_batch(&b, "run-1", tb_SIDE_LEFT, 5, 10);
  assert_int_equal(tb_store_add_samples(s, &b, &n), TB_OK);
  assert_int_equal(n, 5);
  make_batch(&b, "run-1", tb_SIDE_RIGHT, 0, 3);
  assert_int_equal(tb_store_add_samples(s, &b, &n), TB_OK);
  assert_int_equal(tb_store_commit(s), TB_OK);

  uint64_t count = 0, next = 0;
  bool found = false;
  assert_int_equal(tb_store_count_samples(s, "run-1", tb_SIDE_LEFT, &count), TB_OK);
  assert_int_equal(count, 15);
  assert_int_equal(tb_store_count_samples(s, "run-1", -1, &count), TB_OK);
  assert_int_equal(count, 18);
  assert_int_equal(tb_store_resume_point(s, "run-1", tb_SIDE_LEFT, &found, &next), TB_OK);
  assert_true(found);
  assert_int_equal(next, 15);
  assert_int_equal(tb_store_resume_point(s, "run-2", tb_SIDE_LEFT, &found, &next), TB_OK);
  assert_false(found);

  char csv[128];
  db_path(csv, sizeof csv, "samples.csv");
  FILE *f = fopen(csv, "w+");
  assert_non_null(f);
  assert_int_equal(tb_store_export_csv(s, "samples", "run-1", tb_SIDE_RIGHT, f, err, sizeof err),
                   TB_OK);
  rewind(f);
  char line[1024];
  assert_non_null(fgets(line, sizeof line, f));
  assert_non_null(strstr(line, "run_id,side,seq,t_mono_ns"));
  int rows = 0;
  double last_speed = -1.0;
  while (fgets(line, sizeof line, f)) {
    rows++;
    /* run_id,side,seq,t_mono_ns,t_real_ns,torque,speed,... */
    char *p = line;
    for (int c = 0; c < 6; c++)
      p = strchr(p, ',') + 1;
    last_speed = strtod(p, NULL);
  }
  fclose(f);
  assert_int_equal(rows, 3);
  assert_true(last_speed == 0.5);
  f = fopen(csv, "w");
  assert_int_equal(tb_store_export_csv(s, "nope", NULL, -1, f, err, sizeof err), TB_EINVAL);
  fclose(f);
  assert_non_null(strstr(err, "unknown table 'nope'"));
  tb_store_close(&s);
  assert_null(s);
}

static int query_text(const char *path, const char *sql, char *out, size_t len)
{
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  int ok = sqlite3_open(path, &db) == SQLITE_OK &&
           sqlite3_prepare_v2(db, sql, -1, &st, NULL) == SQLITE_OK &&
           sqlite3_step(st) == SQLITE_ROW;
  if (ok)
    snprintf(out, len, "%s",
             sqlite3_column_text(st, 0) ? (const char *)sqlite3_column_text(st, 0) : "");
  sqlite3_finalize(st);
  sqlite3_close(db);
  return ok;
}

static void test_runs_table_keeps_parameters_in_force(void **state)
{
  (void)state;
  char path[128], err[256], text[512];
  db_path(path, sizeof path, "runs.db");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  tb_VehicleParams v = {.mass_kg = 30000.0, .equivalent_inertia_kgm2 = 2723.6};
  snprintf(v.vehicle_id, sizeof v.vehicle_id, "tracked-30t");
  snprintf(v.calibration_id, sizeof v.calibration_id, "cal-7");
  assert_int_equal(tb_store_add_vehicle(s, &v, 1), TB_OK);
  tb_SlopeSegment seg[2] = {{100.0, 0.0}, {50.0, 0.0698}};
  tb_SlopeProfile p = {.segments = {._buffer = seg, ._length = 2, ._maximum = 2}};
  snprintf(p.profile_id, sizeof p.profile_id, "flat-then-4deg");
  assert_int_equal(tb_store_add_profile(s, &p, 2), TB_OK);
  tb_RunControl rc = {.command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = 1000};
  snprintf(rc.run_id, sizeof rc.run_id, "run-9");
  snprintf(rc.scenario, sizeof rc.scenario, "load-test");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "tracked-30t");
  snprintf(rc.profile_id, sizeof rc.profile_id, "flat-then-4deg");
  assert_int_equal(tb_store_add_run_control(s, &rc, 3), TB_OK);
  assert_int_equal(tb_store_add_run_control(s, &rc, 4), TB_OK); /* a repeat is ignored */
  rc.command_seq = 2;
  rc.command = tb_CMD_STOP;
  rc.issued_realtime_ns = 5000;
  assert_int_equal(tb_store_add_run_control(s, &rc, 5), TB_OK);
  tb_store_close(&s);

  assert_true(query_text(path,
                         "SELECT json_extract(params_json, '$.equivalent_inertia_kgm2')"
                         " || ' ' || calibration_id || ' ' || scenario || ' ' ||"
                         " ended_realtime_ns || ' ' || end_command FROM runs",
                         text, sizeof text));
  assert_string_equal(text, "2723.6 cal-7 load-test 5000 stop");
  assert_true(query_text(path, "SELECT profile_json FROM runs", text, sizeof text));
  assert_string_equal(text, "[[100,0],[50,0.069800000000000001]]");
  assert_true(query_text(path, "SELECT count(*) FROM run_control", text, sizeof text));
  assert_string_equal(text, "2");
}

/* The run's START can come before its parameters and profile (DDS orders samples only within
 * one topic): they fill the run when they come, and do not replace ones already there. */
static void test_runs_table_filled_by_late_parameters(void **state)
{
  (void)state;
  char path[128], err[256], text[512];
  db_path(path, sizeof path, "runs-late.db");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  tb_RunControl rc = {.command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = 1000};
  snprintf(rc.run_id, sizeof rc.run_id, "run-late");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "tracked-30t");
  snprintf(rc.profile_id, sizeof rc.profile_id, "flat");
  assert_int_equal(tb_store_add_run_control(s, &rc, 1), TB_OK);
  tb_VehicleParams v = {.mass_kg = 30000.0, .equivalent_inertia_kgm2 = 2723.6};
  snprintf(v.vehicle_id, sizeof v.vehicle_id, "tracked-30t");
  snprintf(v.calibration_id, sizeof v.calibration_id, "cal-8");
  assert_int_equal(tb_store_add_vehicle(s, &v, 2), TB_OK);
  tb_SlopeSegment seg[1] = {{100.0, 0.0}};
  tb_SlopeProfile p = {.segments = {._buffer = seg, ._length = 1, ._maximum = 1}};
  snprintf(p.profile_id, sizeof p.profile_id, "flat");
  assert_int_equal(tb_store_add_profile(s, &p, 3), TB_OK);
  v.equivalent_inertia_kgm2 = 9999.0; /* a later change does not rewrite the run */
  assert_int_equal(tb_store_add_vehicle(s, &v, 4), TB_OK);
  tb_store_close(&s);
  assert_true(query_text(path,
                         "SELECT json_extract(params_json, '$.equivalent_inertia_kgm2')"
                         " || ' ' || calibration_id || ' ' || profile_json FROM runs",
                         text, sizeof text));
  assert_string_equal(text, "2723.6 cal-8 [[100,0]]");
}

/* A child writes batches of 100 samples, one transaction each, and reports each commit
 * on a pipe; it is killed with SIGKILL mid-stream. Every reported batch must be in the
 * database, which must pass SQLite's integrity check. */
static void test_kill_9_keeps_every_committed_batch(void **state)
{
  (void)state;
  char path[128], err[256];
  db_path(path, sizeof path, "kill.db");
  int fds[2];
  assert_int_equal(pipe(fds), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    tb_store *s = NULL;
    if (tb_store_open(&s, path, err, sizeof err) != TB_OK)
      _exit(2);
    tb_StationSampleBatch b;
    for (uint64_t k = 0;; k++) {
      make_batch(&b, "run-k", tb_SIDE_LEFT, k * 100, 100);
      if (tb_store_begin(s) || tb_store_add_samples(s, &b, NULL) || tb_store_commit(s))
        _exit(3);
      if (write(fds[1], &k, sizeof k) != sizeof k)
        _exit(4);
    }
  }
  close(fds[1]);
  uint64_t k = 0, last = 0;
  int got = 0;
  while (got < 50 && read(fds[0], &k, sizeof k) == sizeof k) {
    last = k;
    got++;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fds[0]);
  assert_true(WIFSIGNALED(status));

  char text[64];
  assert_true(query_text(path, "PRAGMA integrity_check", text, sizeof text));
  assert_string_equal(text, "ok");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  uint64_t count = 0, next = 0;
  bool found = false;
  assert_int_equal(tb_store_count_samples(s, "run-k", tb_SIDE_LEFT, &count), TB_OK);
  assert_true(count >= (last + 1) * 100); /* every reported commit is there */
  assert_int_equal(count % 100, 0);       /* and no half batch */
  assert_int_equal(tb_store_resume_point(s, "run-k", tb_SIDE_LEFT, &found, &next), TB_OK);
  assert_int_equal(next, count); /* no hole below the top */
  tb_store_close(&s);
}

/* Calibration results: one row per point, NAN stored as NULL, bad rows refused. */
static void test_calibrations_table(void **state)
{
  (void)state;
  char path[128], err[256], text[512];
  db_path(path, sizeof path, "cal.db");
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  struct tb_store_calibration c = {.calibration_id = "cal-7",
                                   .kind = "electrical",
                                   .setpoint_kgm2 = 2723.6,
                                   .measured_kgm2 = 2744.3,
                                   .reference_kgm2 = NAN,
                                   .deviation = 0.0076,
                                   .result_json = "{\"j\": 2744.3}",
                                   .created_realtime_ns = 5};
  assert_int_equal(tb_store_add_calibration(s, &c), TB_OK);
  c.kind = "";
  assert_int_equal(tb_store_add_calibration(s, &c), TB_EINVAL);
  assert_int_equal(tb_store_add_calibration(s, NULL), TB_EINVAL);
  tb_store_close(&s);
  assert_int_equal(query_text(path,
                              "SELECT calibration_id || ',' || kind || ',' || setpoint_kgm2 || ','"
                              " || measured_kgm2 || ',' || (reference_kgm2 IS NULL) || ',' ||"
                              " result_json FROM calibrations",
                              text, sizeof text),
                   1);
  assert_string_equal(text, "cal-7,electrical,2723.6,2744.3,1,{\"j\": 2744.3}");
}

static void test_open_errors(void **state)
{
  (void)state;
  char err[256] = "";
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, "/nonexistent-dir/x.db", err, sizeof err), TB_EIO);
  assert_non_null(strstr(err, "/nonexistent-dir/x.db"));
  assert_null(s);
  assert_int_equal(tb_store_open(&s, NULL, err, sizeof err), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_seq_tracker),
      cmocka_unit_test(test_samples_dedup_resume_and_csv),
      cmocka_unit_test(test_runs_table_keeps_parameters_in_force),
      cmocka_unit_test(test_runs_table_filled_by_late_parameters),
      cmocka_unit_test(test_kill_9_keeps_every_committed_batch),
      cmocka_unit_test(test_calibrations_table),
      cmocka_unit_test(test_open_errors),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
