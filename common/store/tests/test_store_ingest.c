/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_store's ingest (gaps, a restarted recorder, two runs, out-of-order batches)
 * and its reader (every column, the time axis and its rate, runs, gaps), on the store's own
 * SQLite database in a temporary folder. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/store.h"

static char dir[64];

static int setup(void **state)
{
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/tb-store-ingest-XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  return system(cmd);
}

static tb_store *open_db(const char *name)
{
  char path[128], err[256];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, err, sizeof err), TB_OK);
  return s;
}

/* The events of the ingest, in order. */
struct log {
  size_t n;
  struct tb_store_event ev[32];
  char run[32][TB_STORE_ID_MAX];
};

static void on_event(void *arg, const struct tb_store_event *ev)
{
  struct log *l = arg;
  assert_true(l->n < 32);
  l->ev[l->n] = *ev;
  snprintf(l->run[l->n], sizeof l->run[0], "%s", ev->run_id);
  l->ev[l->n].run_id = l->run[l->n];
  l->n++;
}

static void assert_event(const struct log *l, size_t i, enum tb_store_event_kind kind,
                         uint64_t from, uint64_t to)
{
  assert_true(i < l->n);
  assert_int_equal(l->ev[i].kind, kind);
  assert_int_equal(l->ev[i].from_seq, from);
  assert_int_equal(l->ev[i].to_seq, to);
}

/* Every column a value of its own that tells seq and side apart. */
static void fill_sample(tb_StationSample *x, uint64_t seq, int side)
{
  double k = (double)seq + 0.125 * side;
  *x = (tb_StationSample){.seq = seq,
                          .t_mono_ns = 5000000000LL + (int64_t)seq * 1000000,
                          .t_real_ns = 1700000000000000000LL + (int64_t)seq * 1000000,
                          .torque_meas_nm = 1.0 + k,
                          .speed_meas_rad_s = 2.0 + k,
                          .target_speed_rad_s = 3.0 + k,
                          .target_accel_rad_s2 = 4.0 + k,
                          .torque_cmd_nm = 5.0 + k,
                          .dob_estimate_nm = 6.0 + k,
                          .distance_m = 7.0 + k,
                          .grade_rad = 8.0 + k,
                          .inclination_rad = 9.0 + k,
                          .road_torque_nm = 10.0 + k,
                          .cycle_time_ns = (uint32_t)(11 + seq),
                          .wakeup_latency_ns = -(int32_t)(12 + seq)};
}

static tb_StationSample buf[128];

/* A batch of seq first .. first + n - 1 of one run and side. */
static const tb_StationSampleBatch *batch(const char *run, int side, uint64_t first, uint32_t n)
{
  static tb_StationSampleBatch b;
  memset(&b, 0, sizeof b);
  b.side = (tb_Side)side;
  snprintf(b.run_id, sizeof b.run_id, "%s", run);
  for (uint32_t i = 0; i < n; i++)
    fill_sample(&buf[i], first + i, side);
  b.samples._buffer = buf;
  b.samples._length = b.samples._maximum = n;
  return &b;
}

static void ingest(struct tb_store_ingest *in, const tb_StationSampleBatch *b, unsigned want_new)
{
  unsigned n = 99;
  assert_int_equal(tb_store_ingest_batch(in, b, 42, &n), TB_OK);
  assert_int_equal(n, want_new);
}

static uint64_t count(tb_store *s, const char *run, int side)
{
  uint64_t n = 0;
  assert_int_equal(tb_store_count_samples(s, run, side, &n), TB_OK);
  return n;
}

static uint64_t gap_rows(tb_store *s, const char *run, int side)
{
  uint64_t n = 0;
  assert_int_equal(tb_store_count_gaps(s, run, side, &n), TB_OK);
  return n;
}

static void test_gaps(void **state)
{
  (void)state;
  tb_store *s = open_db("gaps.db");
  struct log log = {0};
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, on_event, &log);
  assert_int_equal(tb_store_begin(s), TB_OK);
  ingest(&in, batch("run-g", tb_SIDE_LEFT, 0, 10), 10);
  ingest(&in, batch("run-g", tb_SIDE_LEFT, 20, 10), 10);
  ingest(&in, batch("run-g", tb_SIDE_LEFT, 30, 5), 5);
  ingest(&in, batch("run-g", tb_SIDE_LEFT, 40, 1), 1);
  assert_int_equal(tb_store_commit(s), TB_OK);
  /* Two holes, two rows, two events; nothing else. */
  assert_int_equal(log.n, 2);
  assert_event(&log, 0, TB_STORE_EV_GAP, 10, 19);
  assert_event(&log, 1, TB_STORE_EV_GAP, 35, 39);
  assert_string_equal(log.ev[0].run_id, "run-g");
  assert_int_equal(log.ev[0].side, tb_SIDE_LEFT);
  assert_int_equal(in.gap_rows, 2);
  assert_int_equal(gap_rows(s, "run-g", tb_SIDE_LEFT), 2);
  const struct tb_store_side_state *t = &in.side[tb_SIDE_LEFT];
  assert_string_equal(t->run_id, "run-g");
  assert_int_equal(t->seq.gaps, 2);
  assert_int_equal(t->seq.missing, 15);
  assert_int_equal(t->stored, 26);
  assert_int_equal(t->last_seq, 40);
  assert_int_equal(t->newest_t_real_ns, 1700000000000000000LL + 40 * 1000000);
  assert_int_equal(count(s, "run-g", tb_SIDE_LEFT), 26);
  /* A run whose beginning was lost: a gap from 0. */
  ingest(&in, batch("run-h", tb_SIDE_RIGHT, 7, 3), 3);
  assert_event(&log, 2, TB_STORE_EV_GAP, 0, 6);
  tb_store_close(&s);
}

static void test_resume_after_restart(void **state)
{
  (void)state;
  tb_store *s = open_db("resume.db");
  struct log log = {0};
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, on_event, &log);
  assert_int_equal(tb_store_begin(s), TB_OK);
  for (uint64_t k = 0; k < 110; k += 10)
    ingest(&in, batch("run-r", tb_SIDE_RIGHT, k, 10), 10);
  assert_int_equal(tb_store_commit(s), TB_OK);
  tb_store_close(&s); /* the recorder stops, or is killed after this commit */

  /* The restarted recorder: a fresh ingest on the same file. The stations' durable history
   * replays from 50; the tracker resumes after the highest stored seq (109), 50..109 are
   * duplicates, nothing is stored twice, no gap. */
  s = open_db("resume.db");
  log.n = 0;
  tb_store_ingest_init(&in, s, on_event, &log);
  assert_int_equal(tb_store_begin(s), TB_OK);
  for (uint64_t k = 50; k < 150; k += 10)
    ingest(&in, batch("run-r", tb_SIDE_RIGHT, k, 10), k < 110 ? 0 : 10);
  assert_int_equal(tb_store_commit(s), TB_OK);
  assert_int_equal(log.n, 1);
  assert_event(&log, 0, TB_STORE_EV_RESUME, 110, 110);
  assert_int_equal(in.side[tb_SIDE_RIGHT].seq.duplicates, 60);
  assert_int_equal(in.side[tb_SIDE_RIGHT].seq.gaps, 0);
  assert_int_equal(in.side[tb_SIDE_RIGHT].stored, 40);
  assert_int_equal(count(s, "run-r", tb_SIDE_RIGHT), 150);
  assert_int_equal(gap_rows(s, "run-r", tb_SIDE_RIGHT), 0);
  tb_store_close(&s);

  /* Restarted too late: the history no longer reaches back to the resume point. */
  s = open_db("resume.db");
  log.n = 0;
  tb_store_ingest_init(&in, s, on_event, &log);
  ingest(&in, batch("run-r", tb_SIDE_RIGHT, 170, 10), 10);
  assert_int_equal(log.n, 2);
  assert_event(&log, 0, TB_STORE_EV_RESUME, 150, 150);
  assert_event(&log, 1, TB_STORE_EV_GAP, 150, 169);
  assert_int_equal(gap_rows(s, "run-r", tb_SIDE_RIGHT), 1);
  tb_store_close(&s);
}

static void test_two_runs(void **state)
{
  (void)state;
  tb_store *s = open_db("two.db");
  struct log log = {0};
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, on_event, &log);
  ingest(&in, batch("run-1", tb_SIDE_LEFT, 0, 20), 20);
  ingest(&in, batch("run-1", tb_SIDE_RIGHT, 0, 20), 20);
  /* The next run starts at 0 again on both sides: a new run, not a replay or a gap. */
  ingest(&in, batch("run-2", tb_SIDE_LEFT, 0, 15), 15);
  assert_string_equal(in.side[tb_SIDE_LEFT].run_id, "run-2");
  assert_string_equal(in.side[tb_SIDE_RIGHT].run_id, "run-1");
  assert_int_equal(in.side[tb_SIDE_LEFT].stored, 15);
  ingest(&in, batch("run-2", tb_SIDE_RIGHT, 0, 15), 15);
  assert_int_equal(log.n, 0);
  assert_int_equal(count(s, "run-1", -1), 40);
  assert_int_equal(count(s, "run-2", -1), 30);
  /* A late batch of the first run: taken up where the database has it (a resume), the
   * second run's tracker is not disturbed by it. */
  ingest(&in, batch("run-1", tb_SIDE_LEFT, 20, 5), 5);
  assert_int_equal(log.n, 1);
  assert_event(&log, 0, TB_STORE_EV_RESUME, 20, 20);
  assert_int_equal(count(s, "run-1", tb_SIDE_LEFT), 25);
  assert_int_equal(gap_rows(s, "run-1", tb_SIDE_LEFT) + gap_rows(s, "run-1", tb_SIDE_RIGHT), 0);
  assert_int_equal(gap_rows(s, "run-2", tb_SIDE_LEFT) + gap_rows(s, "run-2", tb_SIDE_RIGHT), 0);
  tb_store_close(&s);
}

static void test_out_of_order(void **state)
{
  (void)state;
  tb_store *s = open_db("order.db");
  struct log log = {0};
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, on_event, &log);
  assert_int_equal(tb_store_begin(s), TB_OK);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 0, 10), 10);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 20, 10), 10); /* before 10..19 */
  assert_int_equal(gap_rows(s, "run-o", tb_SIDE_LEFT), 1);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 10, 10), 10);
  assert_int_equal(tb_store_commit(s), TB_OK);
  /* Reported as a gap when it was one, as late when it came: the gaps table is empty again,
   * every sample is stored once. */
  assert_int_equal(log.n, 2);
  assert_event(&log, 0, TB_STORE_EV_GAP, 10, 19);
  assert_event(&log, 1, TB_STORE_EV_LATE, 10, 19);
  assert_int_equal(gap_rows(s, "run-o", tb_SIDE_LEFT), 0);
  assert_int_equal(count(s, "run-o", tb_SIDE_LEFT), 30);
  const struct tb_seq_tracker *q = &in.side[tb_SIDE_LEFT].seq;
  assert_int_equal(q->late, 10);
  assert_int_equal(q->duplicates, 0);
  assert_int_equal(q->missing, 0);
  assert_int_equal(in.side[tb_SIDE_LEFT].last_seq, 29);

  /* A hole 40..59 filled in the middle (45..49) and at its start (40..44): the row splits,
   * then shrinks; 50..59 stay missing. A replay of 45..49 is a duplicate, not late. */
  log.n = 0;
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 30, 10), 10);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 60, 5), 5);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 45, 5), 5);
  assert_int_equal(gap_rows(s, "run-o", tb_SIDE_LEFT), 2);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 40, 5), 5);
  ingest(&in, batch("run-o", tb_SIDE_LEFT, 45, 5), 0);
  assert_int_equal(log.n, 3);
  assert_event(&log, 0, TB_STORE_EV_GAP, 40, 59);
  assert_event(&log, 1, TB_STORE_EV_LATE, 45, 49);
  assert_event(&log, 2, TB_STORE_EV_LATE, 40, 44);
  assert_int_equal(gap_rows(s, "run-o", tb_SIDE_LEFT), 1);
  char path[128];
  snprintf(path, sizeof path, "%s/gaps.csv", dir);
  FILE *f = fopen(path, "w+");
  assert_non_null(f);
  char err[256];
  assert_int_equal(tb_store_export_csv(s, "gaps", "run-o", tb_SIDE_LEFT, f, err, sizeof err),
                   TB_OK);
  rewind(f);
  char line[256];
  assert_non_null(fgets(line, sizeof line, f)); /* header */
  assert_non_null(fgets(line, sizeof line, f));
  fclose(f);
  assert_string_equal(line, "run-o,0,50,59,42\n");
  assert_int_equal(q->late, 20);
  assert_int_equal(q->duplicates, 5);
  assert_int_equal(q->missing, 10);
  tb_store_close(&s);
}

static void test_bad_side_and_read_only(void **state)
{
  (void)state;
  tb_store *s = open_db("ro.db");
  struct log log = {0};
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, on_event, &log);
  tb_StationSampleBatch b = *batch("run-b", tb_SIDE_LEFT, 0, 3);
  b.side = (tb_Side)7;
  unsigned n = 9;
  assert_int_equal(tb_store_ingest_batch(&in, &b, 1, &n), TB_OK);
  assert_int_equal(n, 0);
  assert_int_equal(in.ignored_batches, 1);
  assert_int_equal(log.n, 1);
  assert_event(&log, 0, TB_STORE_EV_BAD_SIDE, 7, 7);
  assert_int_equal(tb_store_ingest_batch(NULL, &b, 1, &n), TB_EINVAL);
  assert_int_equal(tb_store_ingest_batch(&in, NULL, 1, &n), TB_EINVAL);
  ingest(&in, batch("run-b", tb_SIDE_LEFT, 0, 3), 3);
  tb_store_close(&s);

  /* A read-only store refuses every write. */
  char path[128], err[256];
  snprintf(path, sizeof path, "%s/ro.db", dir);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_OK);
  tb_store_ingest_init(&in, s, NULL, NULL);
  assert_int_equal(tb_store_ingest_batch(&in, batch("run-b", 0, 3, 3), 1, &n), TB_ESTATE);
  assert_int_equal(tb_store_add_samples(s, batch("run-b", 0, 3, 3), &n), TB_ESTATE);
  assert_int_equal(tb_store_add_gap(s, "run-b", tb_SIDE_LEFT, 1, 2, 0), TB_ESTATE);
  tb_StationStatus st = {0};
  assert_int_equal(tb_store_add_status(s, &st, 0), TB_ESTATE);
  /* Its readers work. */
  assert_int_equal(count(s, "run-b", tb_SIDE_LEFT), 3);
  bool found = false;
  uint64_t next = 0;
  assert_int_equal(tb_store_resume_point(s, "run-b", tb_SIDE_LEFT, &found, &next), TB_OK);
  assert_true(found);
  assert_int_equal(next, 3);
  tb_store_close(&s);
}

static void add_status(tb_store *s, const char *run, int side, double rate_hz)
{
  tb_StationStatus st = {.side = (tb_Side)side, .control_rate_hz = rate_hz};
  snprintf(st.run_id, sizeof st.run_id, "%s", run);
  assert_int_equal(tb_store_add_status(s, &st, 1), TB_OK);
}

static void test_read_series(void **state)
{
  (void)state;
  tb_store *s = open_db("read.db");
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, NULL, NULL);
  /* run-a: both sides, status at 1 kHz (two rows, and a 0 that does not count); its left
   * side lost its first five samples. run-b: no status. run-c: one sample, no status. */
  ingest(&in, batch("run-a", tb_SIDE_LEFT, 5, 100), 100);
  ingest(&in, batch("run-a", tb_SIDE_RIGHT, 0, 105), 105);
  add_status(s, "run-a", tb_SIDE_LEFT, 1000.0);
  add_status(s, "run-a", tb_SIDE_LEFT, 1000.0);
  add_status(s, "run-a", tb_SIDE_LEFT, 0.0);
  add_status(s, "run-a", tb_SIDE_RIGHT, 1000.0);
  ingest(&in, batch("run-b", tb_SIDE_LEFT, 0, 50), 50);
  ingest(&in, batch("run-c", tb_SIDE_LEFT, 0, 1), 1);
  tb_store_close(&s);

  char path[128], err[256];
  snprintf(path, sizeof path, "%s/read.db", dir);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_OK);
  struct tb_store_series x;
  assert_int_equal(tb_store_read_series(s, "run-a", tb_SIDE_LEFT, 0.0, &x, err, sizeof err), TB_OK);
  assert_int_equal(x.n, 100);
  assert_int_equal(x.rate_source, TB_STORE_RATE_STATUS);
  assert_true(x.rate_hz == 1000.0);
  for (size_t i = 0; i < x.n; i++) {
    tb_StationSample want;
    fill_sample(&want, 5 + i, tb_SIDE_LEFT);
    assert_int_equal(x.seq[i], want.seq);
    /* Station time from seq 0, the run start, not from the first sample stored. */
    assert_true(x.t_s[i] == (double)(5 + i) / 1000.0);
#define SAME_COL(name, sql_type, c_type) assert_true(x.name[i] == (c_type)want.name);
    TB_STORE_SAMPLE_COLUMNS(SAME_COL)
#undef SAME_COL
  }
  tb_store_series_free(&x);
  assert_null(x.seq);
  /* The caller's rate wins: tb-calib's --rate-hz. */
  assert_int_equal(tb_store_read_series(s, "run-a", tb_SIDE_RIGHT, 500.0, &x, err, sizeof err),
                   TB_OK);
  assert_int_equal(x.n, 105);
  assert_int_equal(x.rate_source, TB_STORE_RATE_CALLER);
  assert_true(x.t_s[104] == 104.0 / 500.0);
  assert_true(x.torque_meas_nm[3] == 1.0 + 3.125);
  tb_store_series_free(&x);
  /* No status: the stamps' rate, 1 ms per cycle. */
  assert_int_equal(tb_store_read_series(s, "run-b", tb_SIDE_LEFT, NAN, &x, err, sizeof err), TB_OK);
  assert_int_equal(x.rate_source, TB_STORE_RATE_STAMPS);
  assert_true(x.rate_hz == 1000.0);
  assert_true(x.t_s[49] == 49.0 / 1000.0);
  tb_store_series_free(&x);
  /* One sample and no status: no rate, no time. */
  assert_int_equal(tb_store_read_series(s, "run-c", tb_SIDE_LEFT, 0.0, &x, err, sizeof err), TB_OK);
  assert_int_equal(x.n, 1);
  assert_int_equal(x.rate_source, TB_STORE_RATE_NONE);
  assert_true(isnan(x.rate_hz) && isnan(x.t_s[0]));
  tb_store_series_free(&x);
  /* A side without samples is not an error. */
  assert_int_equal(tb_store_read_series(s, "run-b", tb_SIDE_RIGHT, 0.0, &x, err, sizeof err),
                   TB_OK);
  assert_int_equal(x.n, 0);
  tb_store_series_free(&x);
  assert_int_equal(tb_store_read_series(s, "run-b", 2, 0.0, &x, err, sizeof err), TB_EINVAL);
  assert_int_equal(tb_store_read_series(NULL, "run-b", 0, 0.0, &x, err, sizeof err), TB_EINVAL);
  tb_store_close(&s);
}

static void start_run(tb_store *s, const char *run, const char *vehicle, int64_t t_ns)
{
  tb_RunControl rc = {.command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = t_ns};
  snprintf(rc.run_id, sizeof rc.run_id, "%s", run);
  snprintf(rc.scenario, sizeof rc.scenario, "scn-%s", run);
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "%s", vehicle);
  snprintf(rc.profile_id, sizeof rc.profile_id, "flat");
  assert_int_equal(tb_store_add_run_control(s, &rc, t_ns), TB_OK);
}

static void test_runs(void **state)
{
  (void)state;
  tb_store *s = open_db("runs.db");
  struct tb_store_ingest in;
  tb_store_ingest_init(&in, s, NULL, NULL);
  /* Samples only, no START: the latest by its newest sample. */
  ingest(&in, batch("orphan", tb_SIDE_RIGHT, 0, 4), 4);
  char id[TB_STORE_ID_MAX];
  assert_int_equal(tb_store_latest_run(s, id, sizeof id), TB_OK);
  assert_string_equal(id, "orphan");
  tb_VehicleParams v = {.mass_kg = 30000.0,
                        .sprocket_radius_m = 0.2857,
                        .equivalent_inertia_kgm2 = 2723.6,
                        .slip_ratio = 0.05,
                        .left_share = 0.5};
  snprintf(v.vehicle_id, sizeof v.vehicle_id, "tracked-30t");
  snprintf(v.calibration_id, sizeof v.calibration_id, "cal-1");
  assert_int_equal(tb_store_add_vehicle(s, &v, 5), TB_OK);
  start_run(s, "b-second", "tracked-30t", 2000);
  start_run(s, "a-first", "unknown", 1000);
  ingest(&in, batch("a-first", tb_SIDE_LEFT, 0, 7), 7);
  ingest(&in, batch("a-first", tb_SIDE_RIGHT, 0, 6), 6);
  ingest(&in, batch("a-first", tb_SIDE_LEFT, 9, 1), 1); /* a gap row 7..8 */
  tb_RunControl stop = {.command_seq = 2, .command = tb_CMD_STOP, .issued_realtime_ns = 1500};
  snprintf(stop.run_id, sizeof stop.run_id, "a-first");
  assert_int_equal(tb_store_add_run_control(s, &stop, 1500), TB_OK);

  assert_int_equal(tb_store_latest_run(s, id, sizeof id), TB_OK);
  assert_string_equal(id, "b-second");
  struct tb_store_run r;
  assert_int_equal(tb_store_run_info(s, "b-second", &r), TB_OK);
  assert_true(r.in_runs_table && r.started_known);
  assert_string_equal(r.scenario, "scn-b-second");
  assert_string_equal(r.vehicle_id, "tracked-30t");
  assert_string_equal(r.profile_id, "flat");
  assert_string_equal(r.calibration_id, "cal-1");
  assert_string_equal(r.end_command, "");
  assert_int_equal(r.started_realtime_ns, 2000);
  assert_true(r.equivalent_inertia_kgm2 == 2723.6 && r.sprocket_radius_m == 0.2857);
  assert_true(r.slip_ratio == 0.05 && r.left_share == 0.5);
  assert_int_equal(r.samples[0] + r.samples[1], 0);
  assert_int_equal(tb_store_run_info(s, "a-first", &r), TB_OK);
  assert_string_equal(r.end_command, "stop");
  assert_true(isnan(r.equivalent_inertia_kgm2)); /* no parameters for "unknown" */
  assert_int_equal(r.samples[0], 8);
  assert_int_equal(r.samples[1], 6);
  assert_int_equal(tb_store_run_info(s, "orphan", &r), TB_OK);
  assert_false(r.in_runs_table);
  assert_false(r.started_known);
  assert_int_equal(r.samples[1], 4);
  assert_int_equal(tb_store_run_info(s, "nothing", &r), TB_OK);
  assert_false(r.in_runs_table);
  assert_string_equal(r.run_id, "nothing");
  assert_true(isnan(r.left_share));

  struct tb_store_run *all = NULL;
  size_t n = 0;
  char err[256];
  assert_int_equal(tb_store_list_runs(s, &all, &n, err, sizeof err), TB_OK);
  assert_int_equal(n, 3);
  assert_string_equal(all[0].run_id, "a-first"); /* by start time */
  assert_string_equal(all[1].run_id, "b-second");
  assert_string_equal(all[2].run_id, "orphan"); /* samples only: last */
  free(all);

  uint64_t g = 9;
  assert_int_equal(tb_store_count_gaps(s, "a-first", tb_SIDE_LEFT, &g), TB_OK);
  assert_int_equal(g, 1);
  assert_int_equal(tb_store_count_gaps(s, "a-first", tb_SIDE_RIGHT, &g), TB_OK);
  assert_int_equal(g, 0);
  tb_store_close(&s);

  /* An empty database has no latest run. */
  s = open_db("none.db");
  assert_int_equal(tb_store_latest_run(s, id, sizeof id), TB_ENOENT);
  assert_int_equal(tb_store_list_runs(s, &all, &n, err, sizeof err), TB_OK);
  assert_int_equal(n, 0);
  assert_null(all);
  tb_store_close(&s);
}

static void test_open_read_errors(void **state)
{
  (void)state;
  char path[128], err[256] = "";
  tb_store *s = NULL;
  snprintf(path, sizeof path, "%s/missing.db", dir);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EIO);
  assert_non_null(strstr(err, "missing.db: cannot open"));
  assert_null(s);
  snprintf(path, sizeof path, "%s/empty.db", dir);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fclose(f);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EPARSE);
  assert_non_null(strstr(err, "empty.db: not a trackbench recorder database (no samples table)"));
  snprintf(path, sizeof path, "%s/text.db", dir);
  f = fopen(path, "w");
  assert_non_null(f);
  fprintf(f, "this is not SQLite, but it is long enough to have a header of a hundred bytes, "
             "which SQLite checks before it reads any page of the file at all.\n");
  fclose(f);
  assert_int_equal(tb_store_open_read(&s, path, err, sizeof err), TB_EPARSE);
  assert_non_null(strstr(err, "not a trackbench recorder database"));
  assert_int_equal(tb_store_open_read(&s, NULL, err, sizeof err), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_gaps),
      cmocka_unit_test(test_resume_after_restart),
      cmocka_unit_test(test_two_runs),
      cmocka_unit_test(test_out_of_order),
      cmocka_unit_test(test_bad_side_and_read_only),
      cmocka_unit_test(test_read_series),
      cmocka_unit_test(test_runs),
      cmocka_unit_test(test_open_read_errors),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
