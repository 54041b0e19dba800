/* SPDX-License-Identifier: Apache-2.0 */
/* The scenario master's step sequencer: docs/run-protocol.md as a pure state machine. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "tb/scenario.h"

static const char *const side_name[2] = {"left", "right"};

static void say(struct tb_scn_seq *q, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void say(struct tb_scn_seq *q, const char *fmt, ...)
{
  size_t used = strlen(q->pending);
  if (used + 2 >= sizeof q->pending)
    return; /* full: later lines are dropped until the next step call */
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(q->pending + used, sizeof q->pending - used - 1, fmt, ap);
  va_end(ap);
  used = strlen(q->pending);
  q->pending[used] = '\n';
  q->pending[used + 1] = '\0';
}

/* command_seq comparison that survives wrap-around. */
static int seq_taken(uint32_t station_seq, uint32_t want)
{
  return (int32_t)(station_seq - want) >= 0;
}

static double secs(int64_t ns)
{
  return (double)ns * 1e-9;
}

int tb_scn_seq_init(struct tb_scn_seq *q, const struct tb_scn *s, const char *run_base,
                    uint32_t first_seq, int64_t now_ns)
{
  if (!q || !s || !run_base || s->n_steps == 0)
    return TB_EINVAL;
  size_t n = strlen(run_base);
  if (n == 0 || n > TB_SCN_RUN_BASE_MAX)
    return TB_ERANGE;
  for (size_t i = 0; i < n; i++)
    if (run_base[i] <= ' ' || run_base[i] > '~')
      return TB_ERANGE;
  memset(q, 0, sizeof *q);
  q->scn = s;
  snprintf(q->run_base, sizeof q->run_base, "%s", run_base);
  q->seq = first_seq;
  q->started_ns = now_ns;
  q->t_phase_ns = now_ns;
  q->phase = TB_SCN_PH_ENTER;
  for (size_t i = 0; i < s->n_steps; i++)
    q->results[i].result = TB_SCN_PENDING;
  return TB_OK;
}

static int in_run(const struct tb_scn_seq *q)
{
  return q->step < q->scn->n_steps && q->scn->steps[q->step].kind == TB_SCN_RUN &&
         (q->phase == TB_SCN_PH_WAIT || q->phase == TB_SCN_PH_RUN ||
          q->phase == TB_SCN_PH_STOPPING);
}

void tb_scn_seq_status(struct tb_scn_seq *q, int side, const struct tb_scn_status *st,
                       int64_t now_ns)
{
  if (!q || !st || side < 0 || side > 1)
    return;
  __typeof__(q->station[0]) *s = &q->station[side];
  if (!s->present)
    say(q, "%s station found: %s", side_name[side], tb_scn_state_name(st->state));
  else if (s->lost)
    say(q, "%s station is back: %s", side_name[side], tb_scn_state_name(st->state));
  else if (s->have_state && s->prev_state != st->state)
    say(q, "%s station: %s -> %s%s%s", side_name[side], tb_scn_state_name(s->prev_state),
        tb_scn_state_name(st->state), st->message[0] ? ": " : "", st->message);
  /* A newer command than ours (tbctl, another master): number ours above it, so that
   * the stations do not take our next command for one they have seen. */
  tb_scn_seq_observe_command(q, st->command_seq);
  s->present = 1;
  s->lost = 0;
  s->t_status_ns = now_ns;
  s->st = *st;
  s->have_state = 1;
  s->prev_state = st->state;
  if (in_run(q) && q->step < q->scn->n_steps) {
    struct tb_scn_run_stats *rs = &q->results[q->step].side[side];
    if (st->max_severity > rs->max_severity && st->n_alarms > 0)
      rs->max_severity = st->max_severity;
    if (st->state == TB_SCN_ST_RUNNING && s->t_running_ns == 0)
      s->t_running_ns = now_ns;
  }
}

void tb_scn_seq_require_record(struct tb_scn_seq *q, int required)
{
  if (q)
    q->record_required = required != 0;
}

void tb_scn_seq_recorder(struct tb_scn_seq *q, const struct tb_scn_recorder *r, int64_t now_ns)
{
  (void)now_ns;
  if (!q || !r)
    return;
  if (r->present && !q->recorder.present)
    say(q, "recorder %s %s", r->id, q->recorder_seen ? "is back" : "found");
  else if (!r->present && q->recorder.present)
    say(q, "recorder %s lost", q->recorder.id);
  if (r->error && !q->recorder.error)
    say(q, "recorder %s: %s", r->id, r->text);
  char id[TB_SCN_ID_MAX + 1], text[TB_SCN_MSG_MAX];
  snprintf(id, sizeof id, "%s", r->present ? r->id : q->recorder.id);
  /* A recorder that published its error and went (it exits on one) keeps its error: that is
   * why it went. */
  int keep_error = !r->present && q->recorder.error;
  snprintf(text, sizeof text, "%s", q->recorder.text);
  q->recorder = *r;
  snprintf(q->recorder.id, sizeof q->recorder.id, "%s", id); /* the lost one keeps its name */
  if (keep_error) {
    q->recorder.error = 1;
    snprintf(q->recorder.text, sizeof q->recorder.text, "%s", text);
  }
  q->recorder_seen |= r->present;
}

void tb_scn_seq_observe_command(struct tb_scn_seq *q, uint32_t command_seq)
{
  if (q && (int32_t)(command_seq - q->seq) > 0)
    q->seq = command_seq;
}

void tb_scn_seq_lost(struct tb_scn_seq *q, int side, int64_t now_ns)
{
  (void)now_ns;
  if (!q || side < 0 || side > 1 || !q->station[side].present)
    return;
  q->station[side].lost = 1;
}

void tb_scn_seq_lockstep(struct tb_scn_seq *q, int side, int lockstep)
{
  if (q && side >= 0 && side <= 1)
    q->station[side].lockstep = lockstep != 0;
}

void tb_scn_seq_sample(struct tb_scn_seq *q, int side, const char *run_id, uint64_t seq_no,
                       double target_speed_rad_s, double speed_meas_rad_s, double distance_m)
{
  if (!q || !run_id || side < 0 || side > 1 || !in_run(q) || strcmp(run_id, q->run_id) != 0)
    return;
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  struct tb_scn_run_stats *rs = &q->results[q->step].side[side];
  __typeof__(q->station[0]) *s = &q->station[side];
  if (seq_no < s->next_seq)
    return; /* a repeat (durable history) */
  rs->missing += seq_no - s->next_seq;
  s->next_seq = seq_no + 1;
  rs->samples++;
  rs->distance_m = distance_m;
  /* Speed error while running only: skip the start, and stop counting at the samples
   * received when CMD_STOP went out. */
  double t_s = (double)seq_no / q->scn->control_rate_hz;
  if (t_s < st->crit.speed_error_skip_s)
    return;
  if (q->t_stop_ns != 0 && seq_no >= s->stop_seq)
    return; /* after CMD_STOP: the stop ramp */
  double e = fabs(target_speed_rad_s - speed_meas_rad_s);
  if (e > rs->max_speed_error_rad_s)
    rs->max_speed_error_rad_s = e;
}

void tb_scn_seq_command(struct tb_scn_seq *q, int side, const char *run_id, uint64_t seq_no,
                        double torque_cmd_nm)
{
  if (!q || !run_id || side < 0 || side > 1 || !in_run(q) || strcmp(run_id, q->run_id) != 0)
    return;
  const __typeof__(q->station[0]) *s = &q->station[side];
  if (seq_no + 1 != s->next_seq || (q->t_stop_ns != 0 && seq_no >= s->stop_seq))
    return; /* a repeat, or the stop ramp */
  tb_scn_cmd_add(&q->results[q->step].side[side].cmd, &q->scn->steps[q->step].crit,
                 q->scn->control_rate_hz, (double)seq_no / q->scn->control_rate_hz, torque_cmd_nm);
}

/* ---- failure and the controlled stop of both sides ------------------------------------ */

static void issue(struct tb_scn_seq *q, enum tb_scn_cmd_kind kind, struct tb_scn_command *cmd)
{
  memset(cmd, 0, sizeof *cmd);
  cmd->kind = kind;
  cmd->seq = ++q->seq;
  snprintf(cmd->run_id, sizeof cmd->run_id, "%s", q->run_id);
}

static void fail(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd, const char *fmt,
                 ...) __attribute__((format(printf, 4, 5)));

static void fail(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd, const char *fmt,
                 ...)
{
  struct tb_scn_step_result *r = &q->results[q->step];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(r->reason, sizeof r->reason, fmt, ap);
  va_end(ap);
  r->result = TB_SCN_FAIL;
  r->t_end_ns = now_ns;
  say(q, "step %zu %s '%s': FAIL: %s", q->step + 1, tb_scn_kind_name(q->scn->steps[q->step].kind),
      q->scn->steps[q->step].name, r->reason);
  say(q, "stopping both stations");
  issue(q, TB_SCN_CMD_STOP, cmd);
  q->phase = TB_SCN_PH_ABORT;
  q->t_phase_ns = now_ns;
}

void tb_scn_seq_abort(struct tb_scn_seq *q, const char *reason, int64_t now_ns)
{
  (void)now_ns;
  if (!q || q->aborting_signal || q->phase == TB_SCN_PH_DONE)
    return;
  q->aborting_signal = 1;
  snprintf(q->abort_reason, sizeof q->abort_reason, "%s", reason ? reason : "aborted");
}

static int alive(const struct tb_scn_seq *q, int side, int64_t now_ns)
{
  const __typeof__(q->station[0]) *s = &q->station[side];
  return s->present && !s->lost && now_ns - s->t_status_ns <= TB_SCN_STATUS_LOSS_NS;
}

/* Faults and losses seen in any phase: the reason, or 0 when all is well. */
static int station_problem(struct tb_scn_seq *q, int64_t now_ns, char *why, size_t len)
{
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  int stop_expected = q->phase == TB_SCN_PH_STOPPING || st->kind == TB_SCN_STOP;
  for (int k = 0; k < 2; k++) {
    const __typeof__(q->station[0]) *s = &q->station[k];
    if (!s->present)
      continue;
    if (!alive(q, k, now_ns)) {
      snprintf(why, len, "%s station lost (%s, last status %.1f s ago)", side_name[k],
               s->lost ? "liveliness lost" : "no status for 3 s", secs(now_ns - s->t_status_ns));
      return 1;
    }
    if (s->st.state == TB_SCN_ST_FAULT || s->st.state == TB_SCN_ST_ESTOP ||
        (s->st.state == TB_SCN_ST_STOPPING && !stop_expected) ||
        (s->st.n_alarms > 0 && s->st.max_severity >= TB_SCN_SEV_CONTROLLED_STOP)) {
      int latched = s->st.state == TB_SCN_ST_FAULT || s->st.state == TB_SCN_ST_ESTOP;
      const char *text = s->st.alarm_text[0] ? s->st.alarm_text : s->st.message;
      snprintf(why, len, "%s station %s%s%s%s", side_name[k], tb_scn_state_name(s->st.state),
               text[0] ? ": " : "", text,
               latched && q->phase == TB_SCN_PH_WAIT && st->kind == TB_SCN_CONFIGURE
                   ? " (it needs a reset: tbctl reset)"
                   : "");
      return 1;
    }
  }
  return 0;
}

/* The record of the run in progress (tb_scn_seq_require_record): the reason, or 0. */
static int record_problem(const struct tb_scn_seq *q, char *why, size_t len)
{
  const struct tb_scn_recorder *r = &q->recorder;
  if (r->error) {
    snprintf(why, len, "recorder %s failed: %.200s", r->id, r->text);
    return 1;
  }
  if (!r->present) {
    snprintf(why, len,
             q->recorder_seen ? "recorder %s lost (liveliness): the run is not recorded"
                              : "no recorder%s: the run would not be recorded",
             q->recorder_seen ? r->id : "");
    return 1;
  }
  for (int k = 0; k < 2; k++) {
    const __typeof__(q->station[0]) *s = &q->station[k];
    if (s->present && s->st.record_lost) {
      snprintf(why, len, "%s station ALARM_RECORD_LOST: %.200s", side_name[k], s->st.record_text);
      return 1;
    }
    int this_run = strcmp(r->run_id[k], q->run_id) == 0;
    if (this_run && r->gaps[k] > 0) {
      snprintf(why, len, "recorder %s: %llu samples of the %s side missing in %llu gaps of run %s",
               r->id, (unsigned long long)r->missing[k], side_name[k],
               (unsigned long long)r->gaps[k], q->run_id);
      return 1;
    }
    /* Lag in samples, not time: the same rule in lock-step and on the wall clock. */
    uint64_t have = this_run ? r->committed_until_seq[k] : 0;
    uint64_t made = s->present && strcmp(s->st.run_id, q->run_id) == 0 ? s->st.run_samples : 0;
    uint64_t window = s->st.history_samples;
    if (window > 0 && made > have && made - have > window / 2) {
      snprintf(why, len,
               "recorder %s lags the %s station by %llu samples (committed %llu of %llu), more "
               "than half its sample history of %llu",
               r->id, side_name[k], (unsigned long long)(made - have), (unsigned long long)have,
               (unsigned long long)made, (unsigned long long)window);
      return 1;
    }
  }
  return 0;
}

/* ---- steps ------------------------------------------------------------------------------ */

static void next_step(struct tb_scn_seq *q, int64_t now_ns)
{
  q->step++;
  q->phase = TB_SCN_PH_ENTER;
  q->t_phase_ns = now_ns;
}

static void pass(struct tb_scn_seq *q, int64_t now_ns, const char *detail)
{
  struct tb_scn_step_result *r = &q->results[q->step];
  r->result = TB_SCN_PASS;
  r->t_end_ns = now_ns;
  say(q, "step %zu %s '%s': pass (%.1f s)%s%s", q->step + 1,
      tb_scn_kind_name(q->scn->steps[q->step].kind), q->scn->steps[q->step].name,
      secs(now_ns - r->t_start_ns), detail[0] ? ": " : "", detail);
  next_step(q, now_ns);
}

static void enter(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd)
{
  const struct tb_scn *s = q->scn;
  const struct tb_scn_step *st = &s->steps[q->step];
  struct tb_scn_step_result *r = &q->results[q->step];
  r->t_start_ns = now_ns;
  q->t_phase_ns = now_ns;
  q->phase = TB_SCN_PH_WAIT;
  switch (st->kind) {
  case TB_SCN_CONFIGURE:
  case TB_SCN_CHANGE_PROFILE:
    issue(q, TB_SCN_CMD_CONFIGURE, cmd);
    cmd->profile = st->profile;
    say(q, "step %zu/%zu %s '%s': vehicle %s, profile %s (command %u)", q->step + 1, s->n_steps,
        tb_scn_kind_name(st->kind), st->name, s->vehicle.name, s->profiles[st->profile].id,
        cmd->seq);
    break;
  case TB_SCN_RUN:
    if (tb_scn_run_id(s, q->step, q->run_base, q->run_id, sizeof q->run_id) != TB_OK)
      snprintf(q->run_id, sizeof q->run_id, "%s", q->run_base);
    if (q->record_required) {
      /* No start without a record (a recorder seen earlier that went is refused the same). */
      char why[TB_SCN_MSG_MAX];
      const struct tb_scn_recorder *rec = &q->recorder;
      if (!rec->present || rec->error) {
        (void)record_problem(q, why, sizeof why);
        fail(q, now_ns, cmd, "not started: %.230s", why);
        return;
      }
    }
    for (int k = 0; k < 2; k++) {
      q->station[k].t_running_ns = 0;
      q->station[k].next_seq = 0;
      q->station[k].stop_seq = 0;
    }
    q->t_running_ns = q->t_stop_ns = 0;
    q->t_progress_ns = now_ns;
    issue(q, TB_SCN_CMD_START, cmd);
    cmd->side[0] = st->side[0];
    cmd->side[1] = st->side[1];
    say(q, "step %zu/%zu run '%s' (run id %s): left %s, right %s, until %s%g %s (command %u)",
        q->step + 1, s->n_steps, st->name, q->run_id, tb_scn_mode_name(st->side[0].mode),
        tb_scn_mode_name(st->side[1].mode), st->duration_s > 0 ? "" : "distance ",
        st->duration_s > 0 ? st->duration_s : st->distance_m, st->duration_s > 0 ? "s" : "m",
        cmd->seq);
    break;
  case TB_SCN_STOP:
    issue(q, TB_SCN_CMD_STOP, cmd);
    say(q, "step %zu/%zu stop '%s' (command %u)", q->step + 1, s->n_steps, st->name, cmd->seq);
    break;
  case TB_SCN_WAIT_READY:
  case TB_SCN_PAUSE:
  case TB_SCN_KIND_COUNT:
    say(q, "step %zu/%zu %s '%s'", q->step + 1, s->n_steps, tb_scn_kind_name(st->kind), st->name);
    break;
  }
}

static void describe_wait(const struct tb_scn_seq *q, int k, char *out, size_t len)
{
  const __typeof__(q->station[0]) *s = &q->station[k];
  if (!s->present)
    snprintf(out, len, "%s station not found", side_name[k]);
  else
    snprintf(out, len, "%s station %s, command %u of %u%s%s", side_name[k],
             tb_scn_state_name(s->st.state), s->st.command_seq, q->seq,
             s->st.message[0] ? ": " : "", s->st.message);
}

static void wait_configured(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd)
{
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  int done = 0;
  for (int k = 0; k < 2; k++) {
    const __typeof__(q->station[0]) *s = &q->station[k];
    if (!s->present || !seq_taken(s->st.command_seq, q->seq))
      continue;
    /* IDLE with the command taken is a rejection only once the station says so: it may
     * still be waiting for the durable parameters, which come from other writers. */
    if (s->st.state == TB_SCN_ST_IDLE && (s->st.param_rejected || s->st.message[0])) {
      fail(q, now_ns, cmd, "%s station rejected the parameters: %s", side_name[k],
           s->st.message[0] ? s->st.message : "(no message)");
      return;
    }
    if (s->st.state == TB_SCN_ST_CONFIGURED || s->st.state == TB_SCN_ST_READY)
      done++;
  }
  if (done == 2) {
    pass(q, now_ns, "");
    return;
  }
  if (now_ns - q->t_phase_ns > (int64_t)(st->timeout_s * 1e9)) {
    char a[128], b[128];
    describe_wait(q, 0, a, sizeof a);
    describe_wait(q, 1, b, sizeof b);
    fail(q, now_ns, cmd, "not configured within %g s (%s; %s)", st->timeout_s, a, b);
  }
}

static void wait_state(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd,
                       enum tb_scn_state want, double timeout_s, const char *what)
{
  int done = 0;
  for (int k = 0; k < 2; k++)
    if (q->station[k].present && q->station[k].st.state == want &&
        seq_taken(q->station[k].st.command_seq, q->seq))
      done++;
  if (done == 2) {
    if (want == TB_SCN_ST_RUNNING) {
      q->phase = TB_SCN_PH_RUN;
      q->t_running_ns = now_ns;
      say(q, "both stations running (%.2f s after the start command)",
          secs(now_ns - q->t_phase_ns));
      q->t_phase_ns = now_ns;
    } else {
      pass(q, now_ns, "");
    }
    return;
  }
  if (now_ns - q->t_phase_ns > (int64_t)(timeout_s * 1e9)) {
    char a[128], b[128];
    describe_wait(q, 0, a, sizeof a);
    describe_wait(q, 1, b, sizeof b);
    fail(q, now_ns, cmd, "not %s within %g s (%s; %s)", what, timeout_s, a, b);
  }
}

static double min_distance(const struct tb_scn_seq *q)
{
  const struct tb_scn_step_result *r = &q->results[q->step];
  return fmin(r->side[0].distance_m, r->side[1].distance_m);
}

/* Station time of the run: the samples received, seq / rate, the slower side. It is wall
 * time on a real bench and simulated time on a lock-step bench simulator. */
static double station_time_s(const struct tb_scn_seq *q)
{
  uint64_t n = q->station[0].next_seq < q->station[1].next_seq ? q->station[0].next_seq
                                                               : q->station[1].next_seq;
  return (double)n / q->scn->control_rate_hz;
}

static void watch_run(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd)
{
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  struct tb_scn_step_result *r = &q->results[q->step];
  double wall_s = secs(now_ns - q->t_running_ns), t_s = station_time_s(q);
  int by_time = st->duration_s > 0 && t_s >= st->duration_s;
  int by_distance = st->distance_m > 0 && r->side[0].samples > 0 && r->side[1].samples > 0 &&
                    min_distance(q) >= st->distance_m;
  if (now_ns - q->t_progress_ns >= 5000000000LL) {
    q->t_progress_ns = now_ns;
    say(q, "run '%s': %.1f s (station time %.1f s), distance %.1f m, samples left %llu right %llu",
        st->name, wall_s, t_s, min_distance(q), (unsigned long long)r->side[0].samples,
        (unsigned long long)r->side[1].samples);
  }
  if (!by_time && !by_distance) {
    if (wall_s > st->timeout_s)
      fail(q, now_ns, cmd,
           "run did not end within %g s (station time %.2f s of %g s, distance %.2f m of %g m)",
           st->timeout_s, t_s, st->duration_s, min_distance(q), st->distance_m);
    return;
  }
  issue(q, TB_SCN_CMD_STOP, cmd);
  q->t_stop_ns = now_ns;
  for (int k = 0; k < 2; k++)
    q->station[k].stop_seq = q->station[k].next_seq;
  q->phase = TB_SCN_PH_STOPPING;
  q->t_phase_ns = now_ns;
  say(q, "run '%s': %s reached after %.1f s (station time %.2f s), %.1f m: stopping (command %u)",
      st->name, by_distance ? "distance" : "duration", wall_s, t_s, min_distance(q), cmd->seq);
}

/* The torque command of a finished run (issue 14): its figures go into detail; beyond the
 * limits it fails the run (command_verdict: fail) or is a warning in detail (warn). */
static int judge_command(struct tb_scn_seq *q, char *why, size_t len, char *detail, size_t dlen)
{
  const struct tb_scn_criteria *c = &q->scn->steps[q->step].crit;
  const struct tb_scn_step_result *r = &q->results[q->step];
  size_t used = strlen(detail);
  for (int k = 0; k < 2; k++) {
    const struct tb_scn_cmd_stats *cs = &r->side[k].cmd;
    if (cs->judged == 0)
      continue;
    double pct = tb_scn_cmd_limit_pct(cs), chatter = tb_scn_cmd_chatter_nm(cs);
    if (used < dlen)
      used += (size_t)snprintf(detail + used, dlen - used,
                               ", %s command at its limit %.3f %%, chatter %.0f N·m", side_name[k],
                               pct, chatter);
    int over = (c->max_command_limit_pct >= 0 && pct > c->max_command_limit_pct) ||
               (c->max_command_chatter_nm >= 0 && chatter > c->max_command_chatter_nm);
    if (!over)
      continue;
    if (c->command_verdict_fail) {
      snprintf(why, len,
               "%s station: torque command at its limit %.3f %% of cycles (allowed %.3g %%), "
               "chatter %.0f N·m (allowed %.0f N·m)",
               side_name[k], pct, c->max_command_limit_pct, chatter, c->max_command_chatter_nm);
      return 0;
    }
    if (used < dlen)
      used += (size_t)snprintf(detail + used, dlen - used,
                               " (WARNING: beyond %.3g %% / %.0f N·m; command_verdict: warn)",
                               c->max_command_limit_pct, c->max_command_chatter_nm);
  }
  return 1;
}

/* Criteria of a finished run; 0 and a reason when one fails. */
static int judge(struct tb_scn_seq *q, char *why, size_t len, char *detail, size_t dlen)
{
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  struct tb_scn_step_result *r = &q->results[q->step];
  const struct tb_scn_criteria *c = &st->crit;
  int ok = 1;
  why[0] = '\0';
  for (int k = 0; k < 2; k++) {
    struct tb_scn_run_stats *rs = &r->side[k];
    rs->running_s = secs(q->t_stop_ns - q->station[k].t_running_ns);
    rs->expected = (uint64_t)llround(q->scn->control_rate_hz * fmax(rs->running_s, 0.0));
  }
  snprintf(detail, dlen,
           "samples %llu/%llu and %llu/%llu expected, missing %llu/%llu, max speed error "
           "%.4f/%.4f rad/s, distance %.1f/%.1f m",
           (unsigned long long)r->side[0].samples, (unsigned long long)r->side[0].expected,
           (unsigned long long)r->side[1].samples, (unsigned long long)r->side[1].expected,
           (unsigned long long)r->side[0].missing, (unsigned long long)r->side[1].missing,
           r->side[0].max_speed_error_rad_s, r->side[1].max_speed_error_rad_s,
           r->side[0].distance_m, r->side[1].distance_m);
  for (int k = 0; k < 2 && ok; k++) {
    const struct tb_scn_run_stats *rs = &r->side[k];
    const char *n = side_name[k];
    if (rs->max_severity > c->max_alarm_severity) {
      snprintf(why, len, "%s station raised a %s alarm (allowed up to %s)", n,
               tb_scn_sev_name(rs->max_severity), tb_scn_sev_name(c->max_alarm_severity));
      ok = 0;
    } else if (!q->station[k].lockstep &&
               (double)rs->samples < c->min_sample_fraction * (double)rs->expected) {
      snprintf(why, len, "%s station: %llu samples received, below %.3g x %llu expected", n,
               (unsigned long long)rs->samples, c->min_sample_fraction,
               (unsigned long long)rs->expected);
      ok = 0;
    } else if (c->max_missing_samples >= 0 && rs->missing > (uint64_t)c->max_missing_samples) {
      snprintf(why, len, "%s station: %llu samples missing (allowed %ld)", n,
               (unsigned long long)rs->missing, c->max_missing_samples);
      ok = 0;
    } else if (c->max_speed_error_rad_s >= 0 &&
               rs->max_speed_error_rad_s > c->max_speed_error_rad_s) {
      snprintf(why, len, "%s station: max speed error %.4g rad/s above %.4g rad/s", n,
               rs->max_speed_error_rad_s, c->max_speed_error_rad_s);
      ok = 0;
    } else if (c->min_distance_m >= 0 && rs->distance_m < c->min_distance_m) {
      snprintf(why, len, "%s station: distance %.2f m below %.2f m", n, rs->distance_m,
               c->min_distance_m);
      ok = 0;
    }
  }
  if (ok)
    ok = judge_command(q, why, len, detail, dlen);
  return ok;
}

static void wait_stopped(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd)
{
  const struct tb_scn_step *st = &q->scn->steps[q->step];
  int done = 0;
  for (int k = 0; k < 2; k++) {
    const __typeof__(q->station[0]) *s = &q->station[k];
    if (s->present && seq_taken(s->st.command_seq, q->seq) &&
        (s->st.state == TB_SCN_ST_CONFIGURED || s->st.state == TB_SCN_ST_IDLE))
      done++;
  }
  if (done == 2) {
    char why[TB_SCN_MSG_MAX], detail[2 * TB_SCN_MSG_MAX];
    if (judge(q, why, sizeof why, detail, sizeof detail)) {
      pass(q, now_ns, detail);
    } else {
      say(q, "run '%s': %s", st->name, detail);
      fail(q, now_ns, cmd, "%s", why);
    }
    return;
  }
  if (now_ns - q->t_phase_ns > (int64_t)(st->crit.stopped_within_s * 1e9)) {
    char a[128], b[128];
    describe_wait(q, 0, a, sizeof a);
    describe_wait(q, 1, b, sizeof b);
    fail(q, now_ns, cmd, "not stopped within %g s (%s; %s)", st->crit.stopped_within_s, a, b);
  }
}

static void wait_abort(struct tb_scn_seq *q, int64_t now_ns)
{
  int still = 0;
  for (int k = 0; k < 2; k++)
    if (alive(q, k, now_ns) && (q->station[k].st.state == TB_SCN_ST_RUNNING ||
                                q->station[k].st.state == TB_SCN_ST_STOPPING))
      still++;
  int timed_out = now_ns - q->t_phase_ns > TB_SCN_ABORT_TIMEOUT_NS;
  if (still && !timed_out)
    return;
  if (timed_out)
    say(q, "stations did not confirm the stop within %.0f s", secs(TB_SCN_ABORT_TIMEOUT_NS));
  else
    say(q, "both stations stopped");
  for (size_t i = q->step + 1; i < q->scn->n_steps; i++)
    q->results[i].result = TB_SCN_NOT_RUN;
  q->phase = TB_SCN_PH_DONE;
  q->verdict_pass = 0;
}

int tb_scn_seq_step(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd,
                    const char **progress)
{
  struct tb_scn_command dummy;
  if (!cmd)
    cmd = &dummy;
  memset(cmd, 0, sizeof *cmd);
  if (progress)
    *progress = NULL;
  if (!q)
    return 0;
  if (q->phase != TB_SCN_PH_DONE) {
    if (q->step >= q->scn->n_steps) {
      q->phase = TB_SCN_PH_DONE;
      q->verdict_pass = 1;
      for (size_t i = 0; i < q->scn->n_steps; i++)
        if (q->results[i].result != TB_SCN_PASS)
          q->verdict_pass = 0;
      say(q, "scenario '%s': %s", q->scn->name, q->verdict_pass ? "PASS" : "FAIL");
    } else if (q->phase == TB_SCN_PH_ABORT) {
      wait_abort(q, now_ns);
      if (q->phase == TB_SCN_PH_DONE)
        say(q, "scenario '%s': FAIL", q->scn->name);
    } else {
      char why[TB_SCN_MSG_MAX];
      const struct tb_scn_step *st = &q->scn->steps[q->step];
      if (q->aborting_signal) {
        if (q->results[q->step].t_start_ns == 0)
          q->results[q->step].t_start_ns = now_ns;
        fail(q, now_ns, cmd, "%s", q->abort_reason);
      } else if (q->phase != TB_SCN_PH_ENTER && station_problem(q, now_ns, why, sizeof why)) {
        fail(q, now_ns, cmd, "%s", why);
      } else if (q->record_required && in_run(q) && record_problem(q, why, sizeof why)) {
        fail(q, now_ns, cmd, "%s", why);
      } else {
        switch (q->phase) {
        case TB_SCN_PH_ENTER: enter(q, now_ns, cmd); break;
        case TB_SCN_PH_WAIT:
          switch (st->kind) {
          case TB_SCN_CONFIGURE:
          case TB_SCN_CHANGE_PROFILE: wait_configured(q, now_ns, cmd); break;
          case TB_SCN_WAIT_READY:
            wait_state(q, now_ns, cmd, TB_SCN_ST_READY, st->timeout_s, "ready");
            break;
          case TB_SCN_RUN:
            wait_state(q, now_ns, cmd, TB_SCN_ST_RUNNING, st->crit.running_within_s, "running");
            break;
          case TB_SCN_PAUSE:
            if (now_ns - q->t_phase_ns >= (int64_t)(st->duration_s * 1e9))
              pass(q, now_ns, "");
            break;
          case TB_SCN_STOP: {
            int done = 0;
            for (int k = 0; k < 2; k++) {
              enum tb_scn_state s = q->station[k].st.state;
              if (q->station[k].present && seq_taken(q->station[k].st.command_seq, q->seq) &&
                  s != TB_SCN_ST_RUNNING && s != TB_SCN_ST_STOPPING)
                done++;
            }
            if (done == 2)
              pass(q, now_ns, "");
            else if (now_ns - q->t_phase_ns > (int64_t)(st->timeout_s * 1e9))
              fail(q, now_ns, cmd, "not stopped within %g s", st->timeout_s);
            break;
          }
          case TB_SCN_KIND_COUNT: break;
          }
          break;
        case TB_SCN_PH_RUN: watch_run(q, now_ns, cmd); break;
        case TB_SCN_PH_STOPPING: wait_stopped(q, now_ns, cmd); break;
        case TB_SCN_PH_ABORT:
        case TB_SCN_PH_DONE: break;
        }
        /* A step that passed lets the next one issue its command at once. */
        if (q->phase == TB_SCN_PH_ENTER && cmd->kind == TB_SCN_CMD_NONE &&
            q->step < q->scn->n_steps)
          enter(q, now_ns, cmd);
      }
    }
  }
  if (q->pending[0]) {
    memcpy(q->progress, q->pending, sizeof q->progress);
    q->pending[0] = '\0';
    if (progress)
      *progress = q->progress;
  }
  return q->phase != TB_SCN_PH_DONE;
}

int tb_scn_seq_passed(const struct tb_scn_seq *q)
{
  return q && q->phase == TB_SCN_PH_DONE && q->verdict_pass;
}
