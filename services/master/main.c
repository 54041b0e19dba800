/* SPDX-License-Identifier: Apache-2.0 */
/* tb-master: runs a scenario file on both load stations over DDS and gives a verdict. */
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "tb/cli.h"
#include "tb/calib.h"
#include "tb/calib_file.h"
#include "tb/scenario.h"
#include "tb/scenario_pace.h"
#include "tb/svc.h"
#include "tb/topics.h"
#include "tb/wire.h"

#define TAKE_MAX 32
/* Lock-step pacing (docs/lockstep.md): station time granted per sync point, and how long
 * the wall clock may go without a sync point before the master gives pacing up (a hung
 * process: not a verdict on the bench, which is judged on station time only). */
#define PACE_GRANT_S  0.1
#define PACE_STALL_NS 60000000000LL

struct options {
  const char *scenario;
  const char *partition;
  const char *run_base;
  const char *calibration;  /* --calibration FILE (NULL: none) */
  struct tb_cal_table *cal; /* the table loaded from it */
  double cal_inertia_kgm2;  /* J_e corrected through it */
  dds_domainid_t domain;
  double discover_s;
  int json;
  int check;
  int quiet;
  int no_record; /* --no-record: a run need not be recorded */
};

struct master {
  const struct options *opt;
  const struct tb_scn *scn;
  struct tb_scn_seq *seq;
  dds_entity_t participant, guard, waitset;
  dds_entity_t w_vehicle, w_profile, w_control, w_grant, w_claim, r_claim;
  tb_MasterClaim claim; /* this master's */
  dds_entity_t r_status, r_samples, r_control, r_recorder;
  uint32_t max_seq_seen;
  int seen[2];
  int paced[2]; /* a sample with a non-zero wake-up latency was seen: a real-time clock */
  uint64_t n_samples[2];
  struct tb_scn_pace pace;
  struct tb_scn_status held[2]; /* paced: the status to feed at the next sync point */
  int have_held[2];
  int freed;          /* a grant of UINT64_MAX is in force */
  int recorder_found; /* during discovery: a live recorder */
};

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: tb-master --scenario FILE [OPTIONS]\n"
          "\n"
          "Runs a scenario (docs/scenarios.md) on both load stations: publishes the vehicle\n"
          "parameters and slope profiles (durable), sends run control, follows both stations'\n"
          "status and samples, checks each step's criteria and stops both stations on any\n"
          "fault, loss (liveliness 3 s, or no status for 3 s) or timeout.\n"
          "Progress lines go to stderr; the verdict to stderr and, with --json, to stdout.\n"
          "\n"
          "Options:\n"
          "  --scenario FILE    scenario YAML (deploy/scenarios/)\n"
          "  --domain N         DDS domain id, 0..230 (default 0)\n"
          "  --partition NAME   DDS partition of the bench (default " TB_DEFAULT_PARTITION ")\n"
          "  --insecure         DDS without security: development only (also TB_INSECURE=1)\n"
          "  --run-id ID        base run id, at most 28 characters; run N of the scenario is\n"
          "                     ID-rN (default: the scenario name and the UTC time)\n"
          "  --calibration FILE electrical-inertia calibration table (tb-calib electrical\n"
          "                     --table-out; docs/calibration.md): J_e is published corrected\n"
          "                     through it and its id as the vehicle's calibration_id\n"
          "  --discover-s S     wait up to S s for both stations before the first command,\n"
          "                     0..60 (default 2); the configure step waits longer\n"
          "  --no-record        run without a recorder: by default a run does not start\n"
          "                     without a live tb-recorder and fails when the recorder goes,\n"
          "                     fails, reports a gap or lags (docs/run-protocol.md); for\n"
          "                     development and tests that do not record, said at start\n"
          "  --check            load and validate the scenario, print it, touch no DDS\n"
          "  --json             the verdict (or, with --check, the scenario) as JSON on stdout\n"
          "  --quiet            no progress lines\n"
          "  --help, -h         this text\n"
          "  --version          the program's name and version\n"
          "\n"
          "Network settings come from Cyclone XML in CYCLONEDDS_URI (deploy/cyclonedds/).\n"
          "Exit status: 0 every step passed, 1 a step failed or DDS failed, 2 bad usage or a\n"
          "bad scenario file (the message names file:line: field), 128+signal when stopped\n"
          "by SIGINT/SIGTERM (both stations are stopped first).\n");
}

/* ---- JSON (strings through tb_svc_json_str, that is jansson) -------------------------- */

static const char *result_name(enum tb_scn_result r)
{
  switch (r) {
  case TB_SCN_PASS: return "pass";
  case TB_SCN_FAIL: return "fail";
  case TB_SCN_NOT_RUN: return "not_run";
  case TB_SCN_PENDING: break;
  }
  return "pending";
}

static void print_scenario_json(const struct tb_scn *s, FILE *out)
{
  fprintf(out, "{\"scenario\": ");
  tb_svc_json_str(out, s->name);
  fprintf(out, ", \"file\": ");
  tb_svc_json_str(out, s->path);
  fprintf(out, ", \"vehicle\": ");
  tb_svc_json_str(out, s->vehicle_path);
  fprintf(out, ", \"vehicle_id\": ");
  tb_svc_json_str(out, s->vehicle.name);
  fprintf(out, ", \"bench\": ");
  tb_svc_json_str(out, s->bench_path);
  fprintf(out, ", \"control_rate_hz\": %g, \"profiles\": [", s->control_rate_hz);
  for (size_t i = 0; i < s->n_profiles; i++) {
    fprintf(out, "%s{\"id\": ", i ? ", " : "");
    tb_svc_json_str(out, s->profiles[i].id);
    fprintf(out, ", \"segments\": %zu}", s->profiles[i].profile.n);
  }
  fprintf(out, "], \"steps\": [");
  for (size_t i = 0; i < s->n_steps; i++) {
    fprintf(out, "%s{\"kind\": \"%s\", \"name\": ", i ? ", " : "",
            tb_scn_kind_name(s->steps[i].kind));
    tb_svc_json_str(out, s->steps[i].name);
    fprintf(out, ", \"line\": %lu}", s->steps[i].line);
  }
  fprintf(out, "], \"report\": ");
  if (s->report.present)
    fprintf(out, "{\"analysis\": \"%s\", \"windows\": %zu}",
            tb_scn_analysis_name(s->report.analysis), s->report.n_windows);
  else
    fprintf(out, "null");
  fprintf(out, "}\n");
}

static void print_verdict_json(const struct tb_scn_seq *q, int signo, FILE *out)
{
  const struct tb_scn *s = q->scn;
  fprintf(out, "{\"scenario\": ");
  tb_svc_json_str(out, s->name);
  fprintf(out, ", \"file\": ");
  tb_svc_json_str(out, s->path);
  fprintf(out, ", \"report\": ");
  if (s->report.present)
    fprintf(out, "\"%s\"", tb_scn_analysis_name(s->report.analysis));
  else
    fprintf(out, "null");
  fprintf(out, ", \"run_base\": ");
  tb_svc_json_str(out, q->run_base);
  fprintf(out, ", \"bench\": ");
  tb_svc_json_str(out, s->bench_path);
  fprintf(out, ", \"verdict\": \"%s\", \"signal\": %d, \"record_required\": %s, \"steps\": [",
          tb_scn_seq_passed(q) ? "pass" : "fail", signo, q->record_required ? "true" : "false");
  for (size_t i = 0; i < s->n_steps; i++) {
    const struct tb_scn_step *st = &s->steps[i];
    const struct tb_scn_step_result *r = &q->results[i];
    fprintf(out, "%s\n  {\"index\": %zu, \"kind\": \"%s\", \"name\": ", i ? "," : "", i + 1,
            tb_scn_kind_name(st->kind));
    tb_svc_json_str(out, st->name);
    fprintf(out, ", \"result\": \"%s\", \"reason\": ", result_name(r->result));
    tb_svc_json_str(out, r->reason);
    double dur = r->t_end_ns > r->t_start_ns ? (double)(r->t_end_ns - r->t_start_ns) * 1e-9 : 0;
    fprintf(out, ", \"duration_s\": %.3f", dur);
    if (st->kind == TB_SCN_RUN) {
      char id[TB_SCN_ID_MAX + 1] = "";
      if (tb_scn_run_id(s, i, q->run_base, id, sizeof id) != TB_OK)
        id[0] = '\0';
      fprintf(out, ", \"run_id\": ");
      tb_svc_json_str(out, id);
      fprintf(out, ", \"sides\": [");
      for (int k = 0; k < 2; k++) {
        const struct tb_scn_run_stats *x = &r->side[k];
        fprintf(out,
                "%s{\"side\": \"%s\", \"samples\": %" PRIu64 ", \"expected\": %" PRIu64
                ", \"missing\": %" PRIu64
                ", \"max_speed_error_rad_s\": %.6g, \"distance_m\": %.3f, "
                "\"max_alarm_severity\": \"%s\", \"running_s\": %.3f}",
                k ? ", " : "", k ? "right" : "left", x->samples, x->expected, x->missing,
                x->max_speed_error_rad_s, x->distance_m, tb_scn_sev_name(x->max_severity),
                x->running_s);
      }
      fprintf(out, "]");
    }
    fprintf(out, "}");
  }
  fprintf(out, "\n]}\n");
}

static void print_verdict_text(const struct tb_scn_seq *q, FILE *out)
{
  const struct tb_scn *s = q->scn;
  fprintf(out, "tb-master: scenario %s (runs %s-rN): %s%s\n", s->name, q->run_base,
          tb_scn_seq_passed(q) ? "PASS" : "FAIL",
          q->record_required ? "" : " (--no-record: the record was not checked)");
  for (size_t i = 0; i < s->n_steps; i++) {
    const struct tb_scn_step_result *r = &q->results[i];
    fprintf(out, "  %2zu %-14s %-20s %-7s %s\n", i + 1, tb_scn_kind_name(s->steps[i].kind),
            s->steps[i].name, result_name(r->result), r->reason);
  }
  if (!s->report.present)
    return;
  /* The paper's figures come from the recording: say how to get them. */
  for (size_t i = 0; i < s->n_steps; i++) {
    char id[TB_SCN_ID_MAX + 1];
    if (s->steps[i].kind == TB_SCN_RUN && q->results[i].result == TB_SCN_PASS &&
        tb_scn_run_id(s, i, q->run_base, id, sizeof id) == TB_OK)
      fprintf(out, "tb-master: %s: tb-report --db DB --run %s --scenario %s\n",
              tb_scn_analysis_name(s->report.analysis), id, s->path);
  }
}

/* ---- DDS ------------------------------------------------------------------------------ */

/* In the signal thread: the waitset wakes at once. */
static void wake_guard(void *arg, int signo)
{
  (void)signo;
  (void)dds_set_guardcondition(*(const dds_entity_t *)arg, true);
}

static dds_entity_t make_writer(dds_entity_t pub, dds_entity_t pp, enum tb_topic t)
{
  dds_entity_t topic = tb_topic_create(pp, t);
  dds_qos_t *qos = tb_topic_qos(t);
  if (topic < 0 || !qos) {
    dds_delete_qos(qos);
    return topic < 0 ? topic : DDS_RETCODE_OUT_OF_RESOURCES;
  }
  dds_entity_t w = dds_create_writer(pub, topic, qos, NULL);
  dds_delete_qos(qos);
  return w;
}

static dds_entity_t make_reader(struct master *m, dds_entity_t sub, enum tb_topic t, int keep_all,
                                uint32_t status_mask)
{
  dds_entity_t topic = tb_topic_create(m->participant, t);
  dds_qos_t *qos = tb_topic_qos(t);
  if (topic < 0 || !qos) {
    dds_delete_qos(qos);
    return topic < 0 ? topic : DDS_RETCODE_OUT_OF_RESOURCES;
  }
  if (keep_all)
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_entity_t r = dds_create_reader(sub, topic, qos, NULL);
  dds_delete_qos(qos);
  if (r < 0)
    return r;
  dds_entity_t cond = dds_create_readcondition(r, DDS_ANY_STATE);
  if (cond < 0 || dds_waitset_attach(m->waitset, cond, r) < 0)
    return DDS_RETCODE_ERROR;
  if (status_mask) {
    if (dds_set_status_mask(r, status_mask) < 0 || dds_waitset_attach(m->waitset, r, r) < 0)
      return DDS_RETCODE_ERROR;
  }
  return r;
}

static int setup_dds(struct master *m)
{
  m->participant = tb_topic_participant(m->opt->domain, "master");
  if (m->participant < 0) {
    fprintf(stderr, "tb-master: cannot create DDS participant on domain %d: %s\n",
            (int)m->opt->domain, dds_strretcode(m->participant));
    return TB_EIO;
  }
  m->guard = dds_create_guardcondition(m->participant);
  m->waitset = dds_create_waitset(m->participant);
  dds_entity_t pub = tb_topic_publisher(m->participant, m->opt->partition);
  dds_entity_t sub = tb_topic_subscriber(m->participant, m->opt->partition);
  if (m->guard < 0 || m->waitset < 0 || pub < 0 || sub < 0 ||
      dds_waitset_attach(m->waitset, m->guard, 0) < 0)
    goto fail;
  m->w_vehicle = make_writer(pub, m->participant, TB_TOPIC_VEHICLE_PARAMS);
  m->w_profile = make_writer(pub, m->participant, TB_TOPIC_SLOPE_PROFILE);
  m->w_control = make_writer(pub, m->participant, TB_TOPIC_RUN_CONTROL);
  m->w_grant = make_writer(pub, m->participant, TB_TOPIC_LOCKSTEP_GRANT);
  m->w_claim = make_writer(pub, m->participant, TB_TOPIC_MASTER_CLAIM);
  if (m->w_vehicle < 0 || m->w_profile < 0 || m->w_control < 0 || m->w_grant < 0 || m->w_claim < 0)
    goto fail;
  m->r_status = make_reader(m, sub, TB_TOPIC_STATION_STATUS, 0,
                            DDS_REQUESTED_DEADLINE_MISSED_STATUS | DDS_LIVELINESS_CHANGED_STATUS);
  m->r_samples = make_reader(m, sub, TB_TOPIC_STATION_SAMPLES, 1, 0);
  m->r_control = make_reader(m, sub, TB_TOPIC_RUN_CONTROL, 0, 0);
  /* read, not taken, and not on the waitset (a read condition on kept samples stays
   * triggered): looked at when deciding whether this master may run */
  /* The recorders' status: read (the latest of each), polled in drain_all, not on the
   * waitset (a read condition on kept samples stays triggered). */
  dds_qos_t *rq = tb_topic_qos(TB_TOPIC_RECORDER_STATUS);
  m->r_recorder =
      dds_create_reader(sub, tb_topic_create(m->participant, TB_TOPIC_RECORDER_STATUS), rq, NULL);
  dds_delete_qos(rq);
  dds_qos_t *cq = tb_topic_qos(TB_TOPIC_MASTER_CLAIM);
  m->r_claim =
      dds_create_reader(sub, tb_topic_create(m->participant, TB_TOPIC_MASTER_CLAIM), cq, NULL);
  dds_delete_qos(cq);
  if (m->r_status < 0 || m->r_samples < 0 || m->r_control < 0 || m->r_claim < 0 ||
      m->r_recorder < 0)
    goto fail;
  return TB_OK;
fail:
  fprintf(stderr, "tb-master: cannot set up DDS readers and writers\n");
  return TB_EIO;
}

static void status_to_scn(const tb_StationStatus *in, struct tb_scn_status *out)
{
  memset(out, 0, sizeof *out);
  out->state =
      (unsigned)in->state < TB_SCN_ST_COUNT ? (enum tb_scn_state)in->state : TB_SCN_ST_FAULT;
  out->command_seq = in->command_seq;
  out->samples_published = in->samples_published;
  snprintf(out->run_id, sizeof out->run_id, "%s", in->run_id);
  snprintf(out->message, sizeof out->message, "%s", in->message);
  out->run_samples = in->run_samples;
  out->history_samples = in->history_samples;
  out->n_alarms = (int)in->alarms._length;
  out->max_severity = TB_SCN_SEV_INFO;
  for (uint32_t i = 0; i < in->alarms._length; i++) {
    const tb_Alarm *a = &in->alarms._buffer[i];
    enum tb_scn_sev sev =
        (unsigned)a->severity <= TB_SCN_SEV_ESTOP ? (enum tb_scn_sev)a->severity : TB_SCN_SEV_ESTOP;
    if (a->code == tb_ALARM_PARAM_REJECTED)
      out->param_rejected = 1;
    if (a->code == tb_ALARM_RECORD_LOST) {
      out->record_lost = 1;
      snprintf(out->record_text, sizeof out->record_text, "%s", a->text);
    }
    if (i == 0 || sev > out->max_severity) {
      out->max_severity = sev;
      snprintf(out->alarm_text, sizeof out->alarm_text, "ALARM_%s (%s): %s",
               tb_svc_name(TB_SVC_NAMES_ALARM, (int)a->code), tb_scn_sev_name(sev), a->text);
    }
  }
}

static int drain_status(struct master *m, int64_t now)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n = dds_take(m->r_status, samples, infos, TAKE_MAX, TAKE_MAX);
  if (n < 0)
    return TB_EIO;
  for (int i = 0; i < n; i++) {
    const tb_StationStatus *st = samples[i];
    int side = (unsigned)st->side <= tb_SIDE_RIGHT ? (int)st->side : -1;
    if (side < 0)
      continue;
    if (!infos[i].valid_data) {
      if (infos[i].instance_state != DDS_IST_ALIVE && m->seq)
        tb_scn_seq_lost(m->seq, side, now);
      continue;
    }
    m->seen[side] = 1;
    if (st->command_seq > m->max_seq_seen)
      m->max_seq_seen = st->command_seq;
    struct tb_scn_pace_side ps = {.paced = st->lockstep_paced,
                                  .held = st->lockstep_held,
                                  .cycle = st->lockstep_cycle,
                                  .run_samples = st->run_samples};
    snprintf(ps.run_id, sizeof ps.run_id, "%s", st->run_id);
    tb_scn_pace_status(&m->pace, side, &ps, now);
    struct tb_scn_status s;
    status_to_scn(st, &s);
    if (m->pace.active) { /* fed at the sync point, on station time */
      m->held[side] = s;
      m->have_held[side] = 1;
    } else if (m->seq) {
      tb_scn_seq_status(m->seq, side, &s, tb_scn_pace_now(&m->pace, 0, now));
    }
  }
  if (n > 0)
    dds_return_loan(m->r_status, samples, n);
  /* A missed status deadline (500 ms) is only reported: on a loaded machine a status can
   * come late. Loss is liveliness lost (the instance is not alive, above) or no status
   * for TB_SCN_STATUS_LOSS_NS (the sequencer). */
  dds_requested_deadline_missed_status_t dl;
  if (dds_get_requested_deadline_missed_status(m->r_status, &dl) == 0 &&
      dl.total_count_change > 0 && !m->opt->quiet)
    fprintf(stderr, "tb-master: a station's status came later than its 500 ms deadline\n");
  dds_liveliness_changed_status_t lc;
  (void)dds_get_liveliness_changed_status(m->r_status, &lc); /* resets the status */
  return n == TAKE_MAX ? TB_EAGAIN : TB_OK;
}

static int drain_samples(struct master *m)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n;
  while ((n = dds_take(m->r_samples, samples, infos, TAKE_MAX, TAKE_MAX)) > 0) {
    for (int i = 0; i < n; i++) {
      const tb_StationSampleBatch *b = samples[i];
      if (!infos[i].valid_data || (unsigned)b->side > tb_SIDE_RIGHT || !m->seq)
        continue;
      for (uint32_t k = 0; k < b->samples._length; k++) {
        const tb_StationSample *x = &b->samples._buffer[k];
        /* A lock-step station never sleeps: every wake-up latency is exactly 0. */
        if (x->wakeup_latency_ns != 0)
          m->paced[b->side] = 1;
        m->n_samples[b->side]++;
        tb_scn_pace_sample(&m->pace, (int)b->side, b->run_id, x->seq);
        tb_scn_seq_sample(m->seq, (int)b->side, b->run_id, x->seq, x->target_speed_rad_s,
                          x->speed_meas_rad_s, x->distance_m);
        tb_scn_seq_command(m->seq, (int)b->side, b->run_id, x->seq, x->torque_cmd_nm);
      }
    }
    dds_return_loan(m->r_samples, samples, n);
  }
  if (m->seq)
    for (int side = 0; side < 2; side++)
      tb_scn_seq_lockstep(m->seq, side, m->n_samples[side] > 0 && !m->paced[side]);
  return n < 0 ? TB_EIO : TB_OK;
}

static int drain_control(struct master *m)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n = dds_take(m->r_control, samples, infos, TAKE_MAX, TAKE_MAX);
  if (n < 0)
    return TB_EIO;
  for (int i = 0; i < n; i++) {
    const tb_RunControl *rc = samples[i];
    if (!infos[i].valid_data)
      continue;
    if (rc->command_seq > m->max_seq_seen)
      m->max_seq_seen = rc->command_seq;
    if (m->seq)
      tb_scn_seq_observe_command(m->seq, rc->command_seq);
  }
  if (n > 0)
    dds_return_loan(m->r_control, samples, n);
  return TB_OK;
}

/* Every live recorder's latest status, summed up for the sequencer: present when one is
 * alive; an error when one reports it; per side, the recorder furthest along the run in
 * progress. */
static int drain_recorders(struct master *m)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n = dds_read(m->r_recorder, samples, infos, TAKE_MAX, TAKE_MAX);
  if (n < 0)
    return TB_EIO;
  struct tb_scn_recorder sum;
  memset(&sum, 0, sizeof sum);
  const char *run = m->seq ? m->seq->run_id : "";
  int best[2] = {-1, -1};
  for (int i = 0; i < n; i++) {
    const tb_RecorderStatus *r = samples[i];
    if (!infos[i].valid_data)
      continue;
    /* An error counts even when its recorder has gone since (it exits after publishing it):
     * read after the recorder's exit, its instance is no longer alive, and skipping it made
     * the verdict "lost" instead of the reason (recorder_record_disk-full). */
    if (r->state == tb_RECORDER_ERROR && !sum.error) {
      sum.error = 1;
      snprintf(sum.id, sizeof sum.id, "%s", r->recorder_id);
      snprintf(sum.text, sizeof sum.text, "%s", r->error[0] ? r->error : "(no reason given)");
    }
    if (infos[i].instance_state != DDS_IST_ALIVE)
      continue;
    if (!sum.present && !sum.error)
      snprintf(sum.id, sizeof sum.id, "%s", r->recorder_id);
    sum.present = 1;
    for (int k = 0; k < 2; k++) {
      const tb_RecorderStatus *b = best[k] >= 0 ? samples[best[k]] : NULL;
      int mine = strcmp(r->side_run_id[k], run) == 0;
      if (!b || (mine && (strcmp(b->side_run_id[k], run) != 0 ||
                          r->committed_until_seq[k] > b->committed_until_seq[k])))
        best[k] = i;
    }
  }
  for (int k = 0; k < 2; k++)
    if (best[k] >= 0) {
      const tb_RecorderStatus *b = samples[best[k]];
      snprintf(sum.run_id[k], sizeof sum.run_id[k], "%s", b->side_run_id[k]);
      sum.committed_until_seq[k] = b->committed_until_seq[k];
      sum.gaps[k] = b->side_gaps[k];
      sum.missing[k] = b->side_missing[k];
    }
  if (n > 0)
    dds_return_loan(m->r_recorder, samples, n);
  if (m->seq)
    tb_scn_seq_recorder(m->seq, &sum, tb_mono_ns());
  else
    m->recorder_found = sum.present;
  return TB_OK;
}

static int drain_all(struct master *m)
{
  int64_t now = tb_mono_ns();
  int ret;
  while ((ret = drain_status(m, now)) == TB_EAGAIN)
    ;
  if (ret == TB_OK)
    ret = drain_samples(m);
  if (ret == TB_OK)
    ret = drain_control(m);
  if (ret == TB_OK)
    ret = drain_recorders(m);
  return ret;
}

static int publish(struct master *m, const struct tb_scn_command *c)
{
  const struct tb_scn *s = m->scn;
  tb_RunControl rc;
  memset(&rc, 0, sizeof rc);
  if (c->kind == TB_SCN_CMD_CONFIGURE) {
    static tb_VehicleParams vp;
    static tb_SlopeSegment segbuf[TB_VEH_MAX_SEGMENTS];
    static tb_SlopeProfile sp;
    const struct tb_scn_profile *p = &s->profiles[c->profile];
    struct tb_veh_params params = s->vehicle.params;
    if (m->opt->cal)
      params.equivalent_inertia_kgm2 = m->opt->cal_inertia_kgm2;
    tb_wire_vehicle_to_dds(&params, s->vehicle.left_share, s->vehicle.name,
                           m->opt->cal ? m->opt->cal->id : "", &vp);
    tb_wire_profile_to_dds(&p->profile, p->id, segbuf, &sp);
    dds_return_t r1 = dds_write(m->w_vehicle, &vp);
    dds_return_t r2 = dds_write(m->w_profile, &sp);
    if (r1 < 0 || r2 < 0) {
      fprintf(stderr, "tb-master: publishing vehicle/profile failed: %s\n",
              dds_strretcode(r1 < 0 ? r1 : r2));
      return TB_EIO;
    }
    snprintf(rc.profile_id, sizeof rc.profile_id, "%s", p->id);
  }
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "%s", s->vehicle.name);
  if (c->kind != TB_SCN_CMD_CONFIGURE) {
    /* name what is in force, for the recorder's runs table: the profile of the latest
     * configure step at or before the current one */
    int prof = 0;
    for (size_t i = 0; i <= m->seq->step && i < s->n_steps; i++)
      if (s->steps[i].kind == TB_SCN_CONFIGURE || s->steps[i].kind == TB_SCN_CHANGE_PROFILE)
        prof = s->steps[i].profile;
    snprintf(rc.profile_id, sizeof rc.profile_id, "%s", s->profiles[prof].id);
  }
  snprintf(rc.run_id, sizeof rc.run_id, "%s", c->run_id);
  snprintf(rc.scenario, sizeof rc.scenario, "%s", s->name);
  rc.command_seq = c->seq;
  rc.command = (tb_RunCommand)c->kind;
  for (int k = 0; k < 2; k++) {
    rc.side[k].mode = (tb_StationMode)c->side[k].mode;
    rc.side[k].torque_setpoint_nm = c->side[k].torque_setpoint_nm;
    rc.side[k].inertia_setpoint_kgm2 = c->side[k].inertia_setpoint_kgm2;
  }
  rc.issued_realtime_ns = tb_real_ns();
  dds_return_t r = dds_write(m->w_control, &rc);
  if (r < 0) {
    fprintf(stderr, "tb-master: publishing run control failed: %s\n", dds_strretcode(r));
    return TB_EIO;
  }
  return TB_OK;
}

static int publish_claim(struct master *m, const struct tb_scn *scn)
{
  char host[40] = "";
  (void)gethostname(host, sizeof host - 1);
  snprintf(m->claim.holder, sizeof m->claim.holder, "%.40s:%ld", host, (long)getpid());
  snprintf(m->claim.scenario, sizeof m->claim.scenario, "%s", scn->name);
  m->claim.claimed_realtime_ns = tb_real_ns();
  dds_return_t r = dds_write(m->w_claim, &m->claim);
  if (r < 0) {
    fprintf(stderr, "tb-master: publishing the claim on the bench failed: %s\n", dds_strretcode(r));
    return TB_EIO;
  }
  return TB_OK;
}

/* Another live master whose claim is older (or as old and named first) holds the bench. */
static int bench_held(struct master *m, char *holder, size_t len)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n = dds_read(m->r_claim, samples, infos, TAKE_MAX, TAKE_MAX), held = 0;
  for (int i = 0; i < n && !held; i++) {
    const tb_MasterClaim *c = samples[i];
    if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE ||
        strcmp(c->holder, m->claim.holder) == 0)
      continue;
    if (c->claimed_realtime_ns < m->claim.claimed_realtime_ns ||
        (c->claimed_realtime_ns == m->claim.claimed_realtime_ns &&
         strcmp(c->holder, m->claim.holder) < 0)) {
      snprintf(holder, len, "tb-master %s (scenario %s, since %.3f s ago)", c->holder, c->scenario,
               (double)(m->claim.claimed_realtime_ns - c->claimed_realtime_ns) * 1e-9);
      held = 1;
    }
  }
  if (n > 0)
    dds_return_loan(m->r_claim, samples, n);
  return held;
}

static int publish_grant(struct master *m, uint64_t until_cycle)
{
  tb_LockstepGrant g = {.until_cycle = until_cycle, .command_seq = m->seq ? m->seq->seq : 0};
  dds_return_t r = dds_write(m->w_grant, &g);
  if (r < 0) {
    fprintf(stderr, "tb-master: publishing the lock-step grant failed: %s\n", dds_strretcode(r));
    return TB_EIO;
  }
  return TB_OK;
}

static void print_progress(const struct master *m, const char *text)
{
  if (m->opt->quiet || !text)
    return;
  const char *p = text;
  while (*p) {
    const char *nl = strchr(p, '\n');
    int n = nl ? (int)(nl - p) : (int)strlen(p);
    fprintf(stderr, "tb-master: %.*s\n", n, p);
    p += n + (nl ? 1 : 0);
  }
}

static int run_master(const struct options *opt, const struct tb_scn *scn, struct tb_svc_sig *sig)
{
  static struct tb_scn_seq seq;
  struct master m = {.opt = opt, .scn = scn};
  char base[TB_SCN_RUN_BASE_MAX + 1];
  if (opt->run_base)
    snprintf(base, sizeof base, "%s", opt->run_base);
  else
    tb_scn_default_run_base(scn, tb_real_ns() / 1000000000, base, sizeof base);
  int exit_code = 1;
  if (tb_scn_pace_init(&m.pace, scn->control_rate_hz, PACE_GRANT_S) != TB_OK) {
    fprintf(stderr, "tb-master: control rate %g Hz cannot be paced\n", scn->control_rate_hz);
    return 2;
  }
  if (setup_dds(&m) != TB_OK)
    goto out_dds;
  int perr = 0;
  if (tb_svc_sig_start(sig, wake_guard, &m.guard, &perr) != TB_OK) {
    fprintf(stderr, "tb-master: pthread_create: %s\n", strerror(perr));
    goto out_dds;
  }
  if (!opt->quiet)
    fprintf(stderr, "tb-master: scenario %s, %zu steps, domain %d partition %s, runs %s-rN\n",
            scn->name, scn->n_steps, (int)opt->domain, opt->partition, base);

  /* The claim on the bench first: one master at a time (docs/run-protocol.md). */
  if (publish_claim(&m, scn) != TB_OK)
    goto out_thread;
  /* Discovery: both stations' status (durable) and any run control in force, so that the
   * first command_seq is above everything the stations have taken; and at least 2 s (within
   * --discover-s) for the claims of masters started at the same moment: on the secured bench
   * the other master's handshake took longer than 0.5 s in 2 of 4 runs of
   * master_one_at_a_time, and both masters ran. */
  const double claim_window_s = 2.0;
  int64_t t0 = tb_mono_ns(), t_end = t0 + (int64_t)(opt->discover_s * 1e9);
  int64_t t_claims =
      t0 + (int64_t)((opt->discover_s < claim_window_s ? opt->discover_s : claim_window_s) * 1e9);
  while (tb_svc_sig_signo(sig) == 0 && tb_mono_ns() < t_end &&
         !(m.seen[0] && m.seen[1] && (opt->no_record || m.recorder_found) &&
           tb_mono_ns() >= t_claims)) {
    dds_attach_t trig[8];
    (void)dds_waitset_wait(m.waitset, trig, 8, DDS_MSECS(50));
    if (drain_all(&m) != TB_OK)
      break;
  }
  char holder[256];
  if (bench_held(&m, holder, sizeof holder)) {
    fprintf(stderr, "tb-master: the bench is held by %s; nothing sent\n", holder);
    exit_code = 1;
    goto out_thread;
  }
  if (tb_scn_seq_init(&seq, scn, base, m.max_seq_seen, tb_mono_ns()) != TB_OK) {
    fprintf(stderr, "tb-master: --run-id: '%s' is not a valid id of 1..%d characters\n", base,
            TB_SCN_RUN_BASE_MAX);
    exit_code = 2;
    goto out_thread;
  }
  m.seq = &seq;
  tb_scn_seq_require_record(&seq, !opt->no_record);
  if (opt->no_record)
    fprintf(stderr, "tb-master: --no-record: runs may go unrecorded, the record is not checked "
                    "(development only)\n");
  /* The durable status read during discovery is fed again: read the latest per side. */
  {
    void *samples[TAKE_MAX] = {NULL};
    dds_sample_info_t infos[TAKE_MAX];
    int n = dds_read(m.r_status, samples, infos, TAKE_MAX, TAKE_MAX);
    for (int i = 0; i < n; i++) {
      const tb_StationStatus *st = samples[i];
      if (infos[i].valid_data && (unsigned)st->side <= tb_SIDE_RIGHT) {
        struct tb_scn_status s;
        status_to_scn(st, &s);
        tb_scn_seq_status(&seq, (int)st->side, &s, tb_mono_ns());
      }
    }
    if (n > 0)
      dds_return_loan(m.r_status, samples, n);
  }
  int going = 1, signalled = 0;
  exit_code = 0;
  while (going) {
    int signo = tb_svc_sig_signo(sig);
    if (signo != 0 && !signalled) {
      char why[64];
      snprintf(why, sizeof why, "stopped by signal %d (%s)", signo, strsignal(signo));
      tb_scn_seq_abort(&seq, why, tb_scn_pace_now(&m.pace, m.pace.last_cycle, tb_mono_ns()));
      signalled = 1;
    }
    if (drain_all(&m) != TB_OK) {
      fprintf(stderr, "tb-master: DDS read failed\n");
      tb_scn_seq_abort(&seq, "DDS read failed",
                       tb_scn_pace_now(&m.pace, m.pace.last_cycle, tb_mono_ns()));
    }
    struct tb_scn_command cmd;
    const char *progress;
    int64_t wall = tb_mono_ns();
    /* A paced station while pacing is not in force (the other is missing or on the wall
     * clock, or pacing was given up) runs freely; pacing once in force grants ahead. */
    tb_scn_pace_poll(&m.pace, wall);
    if (tb_scn_pace_waiting(&m.pace) && !signalled) {
      /* both paced, not yet both holding (still booting): wait for them, decide nothing */
      dds_attach_t trig[8];
      (void)dds_waitset_wait(m.waitset, trig, 8, DDS_MSECS(5));
      continue;
    }
    if (!m.pace.active && !m.freed && (m.pace.side[0].paced || m.pace.side[1].paced)) {
      m.freed = publish_grant(&m, UINT64_MAX) == TB_OK;
    } else if (m.pace.active && m.pace.need_grant) {
      m.pace.need_grant = publish_grant(&m, m.pace.granted) != TB_OK;
      m.freed = 0;
    }
    if (m.pace.active) {
      /* Lock-step pacing: decide only at sync points, on station time. */
      uint64_t cycle = 0;
      int lost = seq.station[0].lost || seq.station[1].lost;
      if (lost || tb_svc_sig_signo(sig) != 0 || wall - m.pace.last_sync_wall > PACE_STALL_NS) {
        if (!lost && tb_svc_sig_signo(sig) == 0) {
          char why[256];
          snprintf(why, sizeof why,
                   "lock-step stalled: no sync point for %.0f s of wall time (left %s at cycle "
                   "%llu, right %s at cycle %llu, granted %llu)",
                   (double)PACE_STALL_NS * 1e-9, m.pace.side[0].held ? "held" : "running",
                   (unsigned long long)m.pace.side[0].cycle,
                   m.pace.side[1].held ? "held" : "running",
                   (unsigned long long)m.pace.side[1].cycle, (unsigned long long)m.pace.granted);
          tb_scn_seq_abort(&seq, why, tb_scn_pace_now(&m.pace, m.pace.last_cycle, wall));
        }
        tb_scn_pace_end(&m.pace, wall);
        m.freed = publish_grant(&m, UINT64_MAX) == TB_OK; /* the stations run on freely */
        if (!opt->quiet)
          fprintf(stderr, "tb-master: lock-step pacing given up, on the wall clock from here\n");
        continue;
      }
      if (tb_scn_pace_ready(&m.pace, &cycle)) {
        int64_t now = tb_scn_pace_now(&m.pace, cycle, wall);
        for (int k = 0; k < 2; k++)
          if (m.have_held[k])
            tb_scn_seq_status(&seq, k, &m.held[k], now);
        /* Every decision this station time allows, up to one command. */
        for (int pass = 0; pass < 16; pass++) {
          size_t step0 = seq.step;
          enum tb_scn_phase phase0 = seq.phase;
          going = tb_scn_seq_step(&seq, now, &cmd, &progress);
          print_progress(&m, progress);
          if (cmd.kind == TB_SCN_CMD_START)
            tb_scn_pace_run(&m.pace, cmd.run_id);
          if (cmd.kind != TB_SCN_CMD_NONE && publish(&m, &cmd) != TB_OK)
            tb_scn_seq_abort(&seq, "publishing failed", now);
          if (!going || cmd.kind != TB_SCN_CMD_NONE || (seq.step == step0 && seq.phase == phase0))
            break;
        }
        if (publish_grant(&m, tb_scn_pace_grant(&m.pace, cycle, wall)) != TB_OK)
          tb_scn_seq_abort(&seq, "publishing failed", now);
        if (!going)
          break;
      }
    } else {
      int64_t now = tb_scn_pace_now(&m.pace, 0, wall);
      going = tb_scn_seq_step(&seq, now, &cmd, &progress);
      print_progress(&m, progress);
      if (cmd.kind != TB_SCN_CMD_NONE && publish(&m, &cmd) != TB_OK)
        tb_scn_seq_abort(&seq, "publishing failed", now);
      if (!going)
        break;
    }
    dds_attach_t trig[8];
    dds_return_t n = dds_waitset_wait(m.waitset, trig, 8, DDS_MSECS(m.pace.active ? 5 : 50));
    if (n < 0) {
      fprintf(stderr, "tb-master: waitset: %s\n", dds_strretcode(n));
      tb_scn_seq_abort(&seq, "waitset failed",
                       tb_scn_pace_now(&m.pace, m.pace.last_cycle, tb_mono_ns()));
    }
    (void)dds_take_guardcondition(m.guard, &(bool){false});
  }
  /* The last stop must reach the stations before the writer (and its liveliness) goes. */
  (void)dds_wait_for_acks(m.w_control, DDS_SECS(2));
  print_verdict_text(&seq, stderr);
  if (opt->json)
    print_verdict_json(&seq, tb_svc_sig_signo(sig), stdout);
  /* Stopped by a signal: 128 + signo even when a step failed (both stations were stopped). */
  exit_code = tb_scn_seq_passed(&seq) || tb_svc_sig_signo(sig) ? tb_svc_sig_exit_code(sig, 0) : 1;
out_thread:
  tb_svc_sig_stop(sig);
out_dds:
  if (m.participant > 0)
    dds_delete(m.participant);
  return exit_code;
}

int main(int argc, char **argv)
{
  static const struct option longopts[] = {{"scenario", required_argument, NULL, 's'},
                                           {"domain", required_argument, NULL, 'D'},
                                           {"partition", required_argument, NULL, 'p'},
                                           {"run-id", required_argument, NULL, 'r'},
                                           {"discover-s", required_argument, NULL, 'd'},
                                           {"calibration", required_argument, NULL, 'C'},
                                           {"check", no_argument, NULL, 'c'},
                                           {"no-record", no_argument, NULL, 'N'},
                                           {"json", no_argument, NULL, 'j'},
                                           {"quiet", no_argument, NULL, 'q'},
                                           {"help", no_argument, NULL, 'h'},
                                           TB_SVC_OPTION_VERSION,
                                           TB_TOPIC_OPTION_INSECURE,
                                           {NULL, 0, NULL, 0}};
  struct options opt = {.partition = TB_DEFAULT_PARTITION, .discover_s = 2.0};
  int c;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case 's': opt.scenario = optarg; break;
    case 'p': opt.partition = optarg; break;
    case 'r': opt.run_base = optarg; break;
    case 'C': opt.calibration = optarg; break;
    case 'c': opt.check = 1; break;
    case 'N': opt.no_record = 1; break;
    case 'j': opt.json = 1; break;
    case 'q': opt.quiet = 1; break;
    case 'D': {
      long v;
      if (tb_cli_long("tb-master", "--domain", optarg, 0, 230, &v) != TB_OK)
        return 2;
      opt.domain = (dds_domainid_t)v;
      break;
    }
    case 'd':
      if (tb_cli_double("tb-master", "--discover-s", optarg, 0, 60, &opt.discover_s) != TB_OK)
        return 2;
      break;
    case 'h': usage(stdout); return 0;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version("tb-master");
    case TB_TOPIC_OPT_INSECURE: tb_topic_set_insecure(); break;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "tb-master: unexpected argument '%s' (see --help)\n", argv[optind]);
    return 2;
  }
  if (!opt.scenario) {
    fprintf(stderr, "tb-master: --scenario FILE is required (see --help)\n");
    return 2;
  }
  if (opt.run_base) {
    size_t n = strlen(opt.run_base);
    int bad = n == 0 || n > TB_SCN_RUN_BASE_MAX;
    for (size_t i = 0; i < n; i++)
      bad |= opt.run_base[i] <= ' ' || opt.run_base[i] > '~';
    if (bad) {
      fprintf(stderr,
              "tb-master: --run-id: '%s' must be 1..%d printable characters without spaces\n",
              opt.run_base, TB_SCN_RUN_BASE_MAX);
      return 2;
    }
  }
  static struct tb_scn scn; /* about 300 KiB: not on the stack */
  char err[1024];
  int ret = tb_scn_load(&scn, opt.scenario, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-master: %s\n", err[0] ? err : tb_strerror(ret));
    return 2;
  }
  static struct tb_cal_table cal;
  if (opt.calibration) {
    /* The station simulates its share of J_e: correct that share through the table (the
     * table's set points are one station's inertia) and scale back to the whole vehicle. */
    double share = scn.vehicle.left_share, input = 0.0;
    double want = share * scn.vehicle.params.equivalent_inertia_kgm2;
    ret = tb_cal_table_load(opt.calibration, &cal, err, sizeof err);
    if (ret == TB_OK && tb_cal_table_correct(&cal, want, &input) != TB_OK) {
      snprintf(err, sizeof err,
               "%s: the vehicle's share %.2f kg·m² (%.3f of J_e %.2f) is outside the table's "
               "measured range %.2f..%.2f kg·m²",
               opt.calibration, want, share, scn.vehicle.params.equivalent_inertia_kgm2,
               cal.pt[0].measured_kgm2, cal.pt[cal.n - 1].measured_kgm2);
      ret = TB_ERANGE;
    }
    if (ret != TB_OK) {
      fprintf(stderr, "tb-master: --calibration: %s\n", err[0] ? err : tb_strerror(ret));
      return 2;
    }
    opt.cal = &cal;
    opt.cal_inertia_kgm2 = input / share;
    if (!opt.quiet)
      fprintf(stderr, "tb-master: calibration %s: J_e %.2f kg·m² requested, %.2f published\n",
              cal.id, scn.vehicle.params.equivalent_inertia_kgm2, opt.cal_inertia_kgm2);
  }
  if (opt.check) {
    if (opt.json)
      print_scenario_json(&scn, stdout);
    else
      printf("%s: scenario %s, vehicle %s, bench %s, %zu profiles, %zu steps (%zu runs), "
             "report %s\n",
             opt.scenario, scn.name, scn.vehicle.name, scn.bench_path[0] ? scn.bench_path : "-",
             scn.n_profiles, scn.n_steps, scn.n_runs,
             scn.report.present ? tb_scn_analysis_name(scn.report.analysis) : "-");
    return 0;
  }
  /* Block the stop signals in every thread (DDS starts its own); one thread sigwait()s. */
  static struct tb_svc_sig sig;
  int perr = 0;
  if (tb_svc_sig_block(&sig, &perr) != TB_OK) {
    fprintf(stderr, "tb-master: pthread_sigmask: %s\n", strerror(perr));
    return 1;
  }
  return run_master(&opt, &scn, &sig);
}
