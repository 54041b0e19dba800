/* SPDX-License-Identifier: Apache-2.0 */
/* Sequencer tests on simulated time: two simulated stations that follow
 * docs/run-protocol.md, and every way a run can fail. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "tb/scenario.h"

/* cmocka 1.1 compares floats in single precision: use doubles. */
#define assert_near(a, b, tol) assert_true(fabs((double)(a) - (double)(b)) <= (double)(tol))

#define MS 1000000LL

static char src_dir[1024];

/* A simulated station: takes each new command once, as docs/run-protocol.md says. */
struct sim {
  enum tb_scn_state state;
  uint32_t command_seq;
  int64_t t_state_ns;
  int reject;          /* configure leaves it IDLE with a message */
  int silent_after_ms; /* stops publishing status after this much running (0: never) */
  int fault_after_ms;  /* goes to FAULT after this much running */
  int warn_after_ms;   /* raises a warning alarm */
  int drop_every;      /* skip a sample every N */
  double speed_error;  /* measured = target - this */
  double speed_m_s;    /* distance rate */
  int speedup;         /* batches per 10 ms tick: a lock-step simulator faster than real time */
  int no_samples;      /* runs but publishes no samples */
  uint64_t seq;
  int warn;
  int enabling;
  int slow_configure_ms; /* stays IDLE, command taken, this long (waiting for parameters) */
  int configuring;
  char run_id[TB_SCN_ID_MAX + 1];
};

/* A simulated recorder: commits what the stations made, until told otherwise. */
struct simrec {
  int on;              /* publishes its status (every 100 ms) */
  int freeze_after_ms; /* of the first run: commits nothing more (SIGSTOP) */
  int error_after_ms;  /* reports RECORDER_ERROR */
  int lost_after_ms;   /* its status goes (liveliness lost) */
  int gap_after_ms;    /* reports a gap on the right side */
  uint64_t committed[2];
};

struct world {
  struct tb_scn *scn;
  struct tb_scn_seq q;
  struct sim st[2];
  struct simrec rec;
  uint64_t history_samples; /* what each station's sample history holds */
  int record_lost_after_ms; /* the left station raises ALARM_RECORD_LOST */
  int64_t now;
  struct tb_scn_command cmds[64];
  int n_cmds;
};

static void sim_command(struct sim *s, const struct tb_scn_command *c, int64_t now)
{
  if (c->seq == s->command_seq)
    return;
  s->command_seq = c->seq;
  enum tb_scn_state old = s->state;
  switch (c->kind) {
  case TB_SCN_CMD_CONFIGURE:
    if (s->state == TB_SCN_ST_IDLE || s->state == TB_SCN_ST_CONFIGURED)
      s->state = s->reject || s->slow_configure_ms ? TB_SCN_ST_IDLE : TB_SCN_ST_CONFIGURED;
    s->enabling = !s->reject;
    s->configuring = s->slow_configure_ms > 0;
    s->t_state_ns = now;
    break;
  case TB_SCN_CMD_START:
    if (s->state == TB_SCN_ST_READY) {
      s->state = TB_SCN_ST_RUNNING;
      s->seq = 0;
      snprintf(s->run_id, sizeof s->run_id, "%s", c->run_id);
    }
    break;
  case TB_SCN_CMD_STOP:
    if (s->state == TB_SCN_ST_RUNNING)
      s->state = TB_SCN_ST_STOPPING;
    else if (s->state == TB_SCN_ST_READY)
      s->state = TB_SCN_ST_CONFIGURED;
    break;
  case TB_SCN_CMD_ESTOP: s->state = TB_SCN_ST_ESTOP; break;
  default: break;
  }
  if (s->state != old)
    s->t_state_ns = now;
}

static void sim_tick(struct sim *s, int64_t now)
{
  if (s->configuring && now - s->t_state_ns >= s->slow_configure_ms * MS) {
    s->configuring = 0;
    s->state = TB_SCN_ST_CONFIGURED;
    s->t_state_ns = now;
  }
  /* drive enabled 200 ms after a configure (not after a stop) */
  if (s->state == TB_SCN_ST_CONFIGURED && s->enabling && now - s->t_state_ns >= 200 * MS) {
    s->state = TB_SCN_ST_READY;
    s->t_state_ns = now;
    s->enabling = 0;
  }
  if (s->state == TB_SCN_ST_STOPPING && now - s->t_state_ns >= 300 * MS) {
    s->state = TB_SCN_ST_CONFIGURED;
    s->t_state_ns = now;
  }
  if (s->state == TB_SCN_ST_RUNNING && s->fault_after_ms &&
      now - s->t_state_ns >= s->fault_after_ms * MS) {
    s->state = TB_SCN_ST_FAULT;
    s->t_state_ns = now;
  }
  if (s->state == TB_SCN_ST_RUNNING && s->warn_after_ms &&
      now - s->t_state_ns >= s->warn_after_ms * MS)
    s->warn = 1;
}

static void world_init(struct world *w, struct tb_scn *scn)
{
  memset(w, 0, sizeof *w);
  w->scn = scn;
  w->now = 1000 * MS;
  for (int k = 0; k < 2; k++)
    w->st[k].speed_m_s = 5.0;
  assert_int_equal(tb_scn_seq_init(&w->q, scn, "unit-20261214T180000Z", 41, w->now), TB_OK);
}

static void world_status(struct world *w, int k)
{
  struct sim *s = &w->st[k];
  struct tb_scn_status st = {.state = s->state, .command_seq = s->command_seq};
  if (s->reject && s->state == TB_SCN_ST_IDLE && s->command_seq) {
    snprintf(st.message, sizeof st.message, "vehicle_params.mass_kg: -3 is below 100");
    st.param_rejected = 1;
  }
  if (s->warn) {
    st.n_alarms = 1;
    st.max_severity = TB_SCN_SEV_WARN;
    snprintf(st.alarm_text, sizeof st.alarm_text, "tracking error");
  }
  snprintf(st.run_id, sizeof st.run_id, "%s", s->run_id);
  st.run_samples = s->seq;
  st.history_samples = w->history_samples;
  if (k == 0 && w->record_lost_after_ms && s->state == TB_SCN_ST_RUNNING &&
      w->now - s->t_state_ns >= w->record_lost_after_ms * MS) {
    st.n_alarms = 1;
    st.max_severity = TB_SCN_SEV_WARN;
    st.record_lost = 1;
    snprintf(st.record_text, sizeof st.record_text, "seq 0..99 left the history uncommitted");
  }
  if (s->state == TB_SCN_ST_FAULT) {
    st.n_alarms = 1;
    st.max_severity = TB_SCN_SEV_CONTROLLED_STOP;
    snprintf(st.alarm_text, sizeof st.alarm_text, "ALARM_DRIVE_FAULT: drive fault");
  }
  tb_scn_seq_status(&w->q, k, &st, w->now);
}

/* The simulated recorder's status; times count from the first run's start. */
static void world_recorder(struct world *w, int64_t t_run)
{
  struct simrec *r = &w->rec;
  int64_t ms = t_run ? (w->now - t_run) / MS : -1;
  struct tb_scn_recorder out = {.present = 1};
  snprintf(out.id, sizeof out.id, "r-1");
  if (r->lost_after_ms && ms >= r->lost_after_ms)
    out.present = 0;
  if (r->error_after_ms && ms >= r->error_after_ms) {
    out.error = 1;
    snprintf(out.text, sizeof out.text, "run.db: commit: database or disk is full");
  }
  for (int k = 0; k < 2; k++) {
    if (!(r->freeze_after_ms && ms >= r->freeze_after_ms))
      r->committed[k] = w->st[k].seq;
    snprintf(out.run_id[k], sizeof out.run_id[k], "%s", w->st[k].run_id);
    out.committed_until_seq[k] = r->committed[k];
  }
  if (r->gap_after_ms && ms >= r->gap_after_ms) {
    out.gaps[1] = 1;
    out.missing[1] = 40;
  }
  tb_scn_seq_recorder(&w->q, &out, w->now);
}

/* Run until the sequencer ends or limit_s of simulated time passes. @return 1 if ended. */
static int world_run(struct world *w, double limit_s)
{
  const int64_t end = w->now + (int64_t)(limit_s * 1e9);
  const int per_batch = (int)(w->scn->control_rate_hz / 100);
  int64_t t_run[2] = {0, 0};
  for (; w->now < end; w->now += 10 * MS) {
    for (int k = 0; k < 2; k++) {
      struct sim *s = &w->st[k];
      sim_tick(s, w->now);
      if (s->state == TB_SCN_ST_RUNNING || s->state == TB_SCN_ST_STOPPING) {
        if (t_run[k] == 0)
          t_run[k] = w->now;
        /* A station gone silent (a dead process) sends neither status nor samples. */
        int gone = s->silent_after_ms && t_run[k] && w->now - t_run[k] > s->silent_after_ms * MS;
        int n = s->no_samples || gone ? 0 : per_batch * (s->speedup ? s->speedup : 1);
        for (int i = 0; i < n; i++, s->seq++) {
          if (s->drop_every && s->seq % (uint64_t)s->drop_every == 5)
            continue;
          double t = (double)s->seq / w->scn->control_rate_hz;
          tb_scn_seq_sample(&w->q, k, s->run_id, s->seq, 10.0, 10.0 - s->speed_error,
                            s->speed_m_s * t);
        }
      } else {
        t_run[k] = 0;
      }
      int silent = s->silent_after_ms && t_run[k] && w->now - t_run[k] > s->silent_after_ms * MS;
      if ((w->now / MS) % 100 == (k ? 50 : 0) && !silent)
        world_status(w, k);
    }
    if (w->rec.on && (w->now / MS) % 100 == 20)
      world_recorder(w, t_run[0]);
    struct tb_scn_command c;
    const char *progress;
    int going = tb_scn_seq_step(&w->q, w->now, &c, &progress);
    if (progress && getenv("TB_VERBOSE"))
      printf("%8.2f %s", (double)w->now * 1e-9, progress);
    if (c.kind != TB_SCN_CMD_NONE) {
      assert_true(w->n_cmds < 64);
      w->cmds[w->n_cmds++] = c;
      for (int k = 0; k < 2; k++)
        sim_command(&w->st[k], &c, w->now);
    }
    if (!going)
      return 1;
  }
  return 0;
}

static const char *scenario_text =
    "name: seq-test\n"
    "vehicle: deploy/vehicles/tracked-30t.yaml\n"
    "control_rate_hz: 1000\n"
    "profiles:\n"
    "  flat: {segments: [{length_m: 1000, grade_deg: 0}]}\n"
    "  hill: {segments: [{length_m: 20, grade_deg: 0}, {length_m: 50, grade_deg: 10}]}\n"
    "steps:\n"
    "  - {kind: configure, profile: flat}\n"
    "  - {kind: wait_ready, timeout_s: 2}\n"
    "  - {kind: run, name: first, duration_s: 2,\n"
    "     criteria: {max_speed_error_rad_s: 0.5, min_distance_m: 9}}\n"
    "  - {kind: change_profile, profile: hill}\n"
    "  - {kind: wait_ready}\n"
    "  - {kind: run, name: hill, distance_m: 5, duration_s: 30, left: {mode: road_load}}\n"
    "  - {kind: pause, duration_s: 0.5}\n"
    "  - {kind: stop}\n";

static struct tb_scn *load(const char *text)
{
  static struct tb_scn scn;
  char err[1024] = "";
  int ret = tb_scn_parse(&scn, "seq.yaml", text, strlen(text), src_dir, err, sizeof err);
  if (ret != TB_OK)
    fail_msg("%s", err);
  return &scn;
}

static void test_happy_path(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
  /* configure, start, stop, configure, start, stop, stop; seq from 42 up by one */
  static const enum tb_scn_cmd_kind want[] = {
      TB_SCN_CMD_CONFIGURE, TB_SCN_CMD_START, TB_SCN_CMD_STOP, TB_SCN_CMD_CONFIGURE,
      TB_SCN_CMD_START,     TB_SCN_CMD_STOP,  TB_SCN_CMD_STOP};
  assert_int_equal(w.n_cmds, 7);
  for (int i = 0; i < 7; i++) {
    assert_int_equal(w.cmds[i].kind, want[i]);
    assert_int_equal(w.cmds[i].seq, 42 + i);
  }
  assert_int_equal(w.cmds[0].profile, 0);
  assert_int_equal(w.cmds[3].profile, 1);
  assert_string_equal(w.cmds[1].run_id, "unit-20261214T180000Z-r1");
  assert_string_equal(w.cmds[4].run_id, "unit-20261214T180000Z-r2");
  assert_int_equal(w.cmds[1].side[0].mode, TB_SCN_MODE_ROAD_LOAD);
  const struct tb_scn_step_result *r = &w.q.results[2];
  assert_int_equal(r->result, TB_SCN_PASS);
  for (int k = 0; k < 2; k++) {
    assert_int_equal(r->side[k].missing, 0);
    /* expected = 1000 Hz x the time from this side's first RUNNING status to CMD_STOP.
     * The run ends at 2 s of station time (samples); the station started up to one status
     * period (100 ms) before the master saw it RUNNING, and a 10 ms tick of slack: 1.9 s
     * to 2.01 s. The station ran longer (from the command, through the stop ramp). */
    assert_in_range(r->side[k].expected, 1890, 2010);
    assert_true(r->side[k].samples >= r->side[k].expected);
    assert_true(r->side[k].distance_m >= 10.0);
  }
  /* distance run: 5 m at 5 m/s ends after about 1 s of the 30 s limit */
  const struct tb_scn_step_result *h = &w.q.results[5];
  assert_int_equal(h->result, TB_SCN_PASS);
  assert_true(h->side[0].running_s < 1.5);
}

static int first_cmd(const struct world *w, enum tb_scn_cmd_kind kind, int from)
{
  for (int i = from; i < w->n_cmds; i++)
    if (w->cmds[i].kind == kind)
      return i;
  return -1;
}

/* ---- the record is part of the run (tb_scn_seq_require_record) ---------------------- */

static void record_world(struct world *w)
{
  world_init(w, load(scenario_text));
  tb_scn_seq_require_record(&w->q, 1);
  w->rec.on = 1;
  w->history_samples = 2000; /* 2 s at 1 kHz: half of it is 1000 samples */
}

static void test_record_followed_passes(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
}

static void test_no_recorder_no_start(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.rec.on = 0;
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_int_equal(w.q.results[0].result, TB_SCN_PASS); /* configure needs no record */
  assert_int_equal(w.q.results[1].result, TB_SCN_PASS);
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_string_equal(w.q.results[2].reason, "not started: no recorder: the run would not be "
                                             "recorded");
  assert_int_equal(first_cmd(&w, TB_SCN_CMD_START, 0), -1); /* nothing started */
  /* without the requirement the same bench passes */
  world_init(&w, load(scenario_text));
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
}

/* A recorder that stops committing (SIGSTOP) 300 ms into the run: the run fails once a
 * station is more than half its history (1000 of 2000 samples) ahead of the record, on
 * sample counts, before the 2 s run ends. */
static void test_recorder_lag_fails(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.rec.freeze_after_ms = 300;
  assert_true(world_run(&w, 30));
  const struct tb_scn_step_result *r = &w.q.results[2];
  assert_int_equal(r->result, TB_SCN_FAIL);
  assert_non_null(strstr(r->reason, "recorder r-1 lags the "));
  assert_non_null(strstr(r->reason, "more than half its sample history of 2000"));
  /* lag above 1000 samples, seen at a station status (100 ms: 100 samples) and the recorder
   * status (100 ms) after the freeze at about 300 samples: committed 200..400 */
  unsigned long long lag = 0, have = 0, made = 0;
  assert_non_null(strstr(r->reason, " station by "));
  assert_int_equal(sscanf(strstr(r->reason, " by "), " by %llu samples (committed %llu of %llu)",
                          &lag, &have, &made),
                   3);
  assert_in_range(lag, 1001, 1200);
  assert_in_range(have, 200, 400);
  assert_true(r->t_end_ns - w.q.t_running_ns < 2000 * MS);
  assert_int_equal(w.cmds[w.n_cmds - 1].kind, TB_SCN_CMD_STOP);
}

static void test_recorder_error_fails(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.rec.error_after_ms = 500;
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_string_equal(w.q.results[2].reason,
                      "recorder r-1 failed: run.db: commit: database or disk is full");
  /* Its error and its going between two decisions (lock-step decides at sync points only):
   * the verdict gives the error, why it went. */
  record_world(&w);
  for (int i = 0; i < 400 && w.q.phase != TB_SCN_PH_RUN; i++)
    (void)world_run(&w, 0.01);
  assert_int_equal(w.q.phase, TB_SCN_PH_RUN);
  struct tb_scn_recorder r = {.present = 1, .error = 1};
  snprintf(r.id, sizeof r.id, "r-2");
  snprintf(r.text, sizeof r.text, "run.db: commit: database or disk is full");
  tb_scn_seq_recorder(&w.q, &r, w.now);
  tb_scn_seq_recorder(&w.q, &(struct tb_scn_recorder){.present = 0}, w.now);
  w.rec.on = 0;
  assert_true(world_run(&w, 30));
  assert_string_equal(w.q.results[2].reason,
                      "recorder r-2 failed: run.db: commit: database or disk is full");
}

static void test_recorder_lost_fails(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.rec.lost_after_ms = 500;
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_string_equal(w.q.results[2].reason,
                      "recorder r-1 lost (liveliness): the run is not recorded");
  /* the next run does not start without it either: not run after the failure */
  assert_int_equal(w.q.results[5].result, TB_SCN_NOT_RUN);
}

static void test_recorder_gap_fails(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.rec.gap_after_ms = 500;
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_string_equal(w.q.results[2].reason,
                      "recorder r-1: 40 samples of the right side missing in 1 gaps of run "
                      "unit-20261214T180000Z-r1");
}

static void test_station_record_lost_fails(void **state)
{
  (void)state;
  static struct world w;
  record_world(&w);
  w.record_lost_after_ms = 500;
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_string_equal(w.q.results[2].reason, "left station ALARM_RECORD_LOST: seq 0..99 left the "
                                             "history uncommitted");
}

static void test_rejected(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[1].reject = 1;
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_int_equal(w.q.results[0].result, TB_SCN_FAIL);
  assert_non_null(strstr(w.q.results[0].reason, "right station rejected the parameters: "
                                                "vehicle_params.mass_kg"));
  assert_int_equal(w.cmds[w.n_cmds - 1].kind, TB_SCN_CMD_STOP);
  for (size_t i = 1; i < w.scn->n_steps; i++)
    assert_int_equal(w.q.results[i].result, TB_SCN_NOT_RUN);
}

/* A station that has taken the configure command but waits for the durable parameters
 * (IDLE, no message, no alarm) is not a rejection. */
static void test_slow_configure_is_no_rejection(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].slow_configure_ms = 800;
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
  /* the configure step lasted at least the 800 ms the left station waited */
  assert_true(w.q.results[0].t_end_ns - w.q.results[0].t_start_ns >= 800 * MS);
}

/* Durations are station time: a lock-step bench three times faster than real time ends a
 * 2 s run after about 0.7 s of wall time. */
static void test_duration_is_station_time(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].speedup = w.st[1].speedup = 3;
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
  const struct tb_scn_step_result *r = &w.q.results[2];
  /* 2 s / 3 = 0.67 s after both were running, plus the status lag (<= 0.1 s) and a tick */
  assert_in_range(r->side[0].running_s * 1000, 600, 800);
  assert_true(r->side[0].samples >= 2000);
}

/* A station that runs but sends no samples cannot hold the run: the wall-clock timeout
 * (default 2 x 2 s + 10 s) fails it. */
static void test_run_timeout_without_samples(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[1].no_samples = 1;
  assert_true(world_run(&w, 60));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_non_null(strstr(w.q.results[2].reason, "run did not end within 14 s (station time "
                                                "0.00 s of 2 s"));
  assert_int_equal(w.cmds[w.n_cmds - 1].kind, TB_SCN_CMD_STOP);
}

static void test_lost_station_stops_both(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].silent_after_ms = 700; /* left stops publishing status 0.7 s into the run */
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_non_null(strstr(w.q.results[2].reason, "left station lost"));
  int stop = first_cmd(&w, TB_SCN_CMD_STOP, 0);
  assert_true(stop > 0);
  /* the loss is noticed TB_SCN_STATUS_LOSS_NS (3 s) after the last status: a late status
   * (500 ms deadline missed) alone is not a loss */
  assert_int_equal(w.st[1].state, TB_SCN_ST_CONFIGURED); /* the other side stopped */
  assert_int_equal(w.q.results[3].result, TB_SCN_NOT_RUN);
}

static void test_fault_stops_both(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[1].fault_after_ms = 500;
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_non_null(strstr(w.q.results[2].reason, "right station fault: ALARM_DRIVE_FAULT"));
  assert_int_equal(w.st[0].state, TB_SCN_ST_CONFIGURED);
  assert_int_equal(w.cmds[w.n_cmds - 1].kind, TB_SCN_CMD_STOP);
}

static void test_speed_error_fails(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].speed_error = 0.6; /* limit 0.5 rad/s in the scenario */
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_non_null(strstr(w.q.results[2].reason, "left station: max speed error 0.6 rad/s"));
  assert_near(w.q.results[2].side[0].max_speed_error_rad_s, 0.6, 1e-12);
  assert_near(w.q.results[2].side[1].max_speed_error_rad_s, 0.0, 1e-12);
}

static void test_missing_samples_fail(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[1].drop_every = 100; /* 1 in 100 lost: 20 in a 2 s run, allowed 0 */
  assert_true(world_run(&w, 30));
  assert_int_equal(w.q.results[2].result, TB_SCN_FAIL);
  assert_non_null(strstr(w.q.results[2].reason, "right station:"));
  assert_non_null(strstr(w.q.results[2].reason, "samples missing (allowed 0)"));
  assert_in_range(w.q.results[2].side[1].missing, 20, 25);
}

static void test_warning_allowed_info_not(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].warn_after_ms = 300; /* a warning: allowed by the default max_alarm_severity */
  assert_true(world_run(&w, 60));
  assert_true(tb_scn_seq_passed(&w.q));
  assert_int_equal(w.q.results[2].side[0].max_severity, TB_SCN_SEV_WARN);

  char text[2048];
  snprintf(text, sizeof text, "%s",
           "name: seq-info\n"
           "vehicle: deploy/vehicles/tracked-30t.yaml\n"
           "control_rate_hz: 1000\n"
           "profiles: {flat: {segments: [{length_m: 1000, grade_deg: 0}]}}\n"
           "steps:\n"
           "  - {kind: configure}\n"
           "  - {kind: wait_ready}\n"
           "  - {kind: run, duration_s: 1, criteria: {max_alarm_severity: info}}\n");
  world_init(&w, load(text));
  w.st[0].warn_after_ms = 300;
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_non_null(strstr(w.q.results[2].reason, "left station raised a warn alarm"));
}

static void test_abort_signal(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  assert_false(world_run(&w, 2.0)); /* into the first run */
  assert_int_equal(w.st[0].state, TB_SCN_ST_RUNNING);
  tb_scn_seq_abort(&w.q, "SIGINT", w.now);
  assert_true(world_run(&w, 20));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_string_equal(w.q.results[2].reason, "SIGINT");
  assert_int_equal(w.st[0].state, TB_SCN_ST_CONFIGURED);
  assert_int_equal(w.st[1].state, TB_SCN_ST_CONFIGURED);
}

static void test_no_station_times_out(void **state)
{
  (void)state;
  static struct tb_scn_seq q;
  struct tb_scn *scn = load(scenario_text);
  assert_int_equal(tb_scn_seq_init(&q, scn, "x", 0, 0), TB_OK);
  struct tb_scn_command c;
  int64_t t = 0;
  assert_int_equal(tb_scn_seq_step(&q, t, &c, NULL), 1);
  assert_int_equal(c.kind, TB_SCN_CMD_CONFIGURE);
  assert_int_equal(c.seq, 1);
  /* configure timeout 10 s (default): still waiting at 9.9 s, failed after 10 s */
  assert_int_equal(tb_scn_seq_step(&q, 9900 * MS, &c, NULL), 1);
  assert_int_equal(c.kind, TB_SCN_CMD_NONE);
  assert_int_equal(tb_scn_seq_step(&q, 10100 * MS, &c, NULL), 1);
  assert_int_equal(c.kind, TB_SCN_CMD_STOP);
  assert_non_null(strstr(q.results[0].reason, "not configured within 10 s (left station not "
                                              "found; right station not found)"));
  assert_int_equal(tb_scn_seq_step(&q, 10200 * MS, &c, NULL), 0); /* nobody to wait for */
  assert_false(tb_scn_seq_passed(&q));
}

/* A station still in FAULT from before fails the first configure with a hint. */
static void test_fault_before_start(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  w.st[0].state = TB_SCN_ST_FAULT;
  assert_true(world_run(&w, 30));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_non_null(strstr(w.q.results[0].reason, "left station fault: ALARM_DRIVE_FAULT: drive "
                                                "fault (it needs a reset: tbctl reset)"));
}

/* Another writer's command (tbctl estop with seq 100) is seen in the status: the master's
 * next command (its stop after the failure) is numbered above it. */
static void test_foreign_command_renumbers(void **state)
{
  (void)state;
  static struct world w;
  world_init(&w, load(scenario_text));
  assert_false(world_run(&w, 2.0)); /* into the first run */
  struct tb_scn_command estop = {.kind = TB_SCN_CMD_ESTOP, .seq = 100};
  for (int k = 0; k < 2; k++)
    sim_command(&w.st[k], &estop, w.now);
  assert_true(world_run(&w, 20));
  assert_false(tb_scn_seq_passed(&w.q));
  assert_non_null(strstr(w.q.results[2].reason, "station estop"));
  assert_int_equal(w.cmds[w.n_cmds - 1].kind, TB_SCN_CMD_STOP);
  assert_int_equal(w.cmds[w.n_cmds - 1].seq, 101);
  tb_scn_seq_observe_command(&w.q, 200);
  tb_scn_seq_observe_command(&w.q, 150); /* older: no change */
  assert_int_equal(w.q.seq, 200);
}

static void test_init_checks(void **state)
{
  (void)state;
  static struct tb_scn_seq q;
  struct tb_scn *scn = load(scenario_text);
  assert_int_equal(tb_scn_seq_init(NULL, scn, "x", 0, 0), TB_EINVAL);
  assert_int_equal(tb_scn_seq_init(&q, scn, "", 0, 0), TB_ERANGE);
  assert_int_equal(tb_scn_seq_init(&q, scn, "has space", 0, 0), TB_ERANGE);
  assert_int_equal(tb_scn_seq_init(&q, scn, "12345678901234567890123456789", 0, 0), TB_ERANGE);
  assert_int_equal(tb_scn_seq_init(&q, scn, "1234567890123456789012345678", 0, 0), TB_OK);
  /* command_seq wraps: 0xffffffff then 0 is still a newer command */
  assert_int_equal(tb_scn_seq_init(&q, scn, "w", 0xfffffffeu, 0), TB_OK);
  struct tb_scn_command c;
  (void)tb_scn_seq_step(&q, 0, &c, NULL);
  assert_int_equal(c.seq, 0xffffffffu);
}

int main(void)
{
  const char *s = getenv("TB_SOURCE_DIR");
  snprintf(src_dir, sizeof src_dir, "%s", s ? s : ".");
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_happy_path),
      cmocka_unit_test(test_rejected),
      cmocka_unit_test(test_record_followed_passes),
      cmocka_unit_test(test_no_recorder_no_start),
      cmocka_unit_test(test_recorder_lag_fails),
      cmocka_unit_test(test_recorder_error_fails),
      cmocka_unit_test(test_recorder_lost_fails),
      cmocka_unit_test(test_recorder_gap_fails),
      cmocka_unit_test(test_station_record_lost_fails),
      cmocka_unit_test(test_slow_configure_is_no_rejection),
      cmocka_unit_test(test_duration_is_station_time),
      cmocka_unit_test(test_run_timeout_without_samples),
      cmocka_unit_test(test_lost_station_stops_both),
      cmocka_unit_test(test_fault_stops_both),
      cmocka_unit_test(test_speed_error_fails),
      cmocka_unit_test(test_missing_samples_fail),
      cmocka_unit_test(test_warning_allowed_info_not),
      cmocka_unit_test(test_abort_signal),
      cmocka_unit_test(test_no_station_times_out),
      cmocka_unit_test(test_fault_before_start),
      cmocka_unit_test(test_foreign_command_renumbers),
      cmocka_unit_test(test_init_checks),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
