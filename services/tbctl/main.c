/* SPDX-License-Identifier: Apache-2.0 */
/* tbctl: supervision of a bench over DDS: status, live monitor, start/stop/estop/reset. */
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "tb/cli.h"
#include "tb/svc.h"
#include "tb/topics.h"

#define TAKE_MAX 32

/* The wire enums' names (tb_svc's tables; "?" for a value outside them). */
#define NAME(table, v) tb_svc_name(TB_SVC_NAMES_##table, (int)(v))

struct options {
  dds_domainid_t domain;
  const char *partition;
  double timeout_s;
  int json;
  long count;
  double interval_s;
  double duration_s;
  const char *run_id;
  int mode;
  double torque_nm, inertia_kgm2;
};

struct ctl {
  const struct options *opt;
  dds_entity_t pp, sub, pub;
  dds_entity_t r_status, r_control, r_samples, r_vehicle, r_profile, r_recorder, r_claim;
  dds_entity_t w_control, w_estop;
  int have[2];
  int alive[2];
  tb_StationStatus status[2];
  tb_Alarm alarm_buf[2][16];
  int have_control;
  tb_RunControl control;
  char vehicle_id[33], profile_id[33];
  int n_vehicles, n_profiles;
  int have_sample[2];
  tb_StationSample last_sample[2];
  char sample_run[2][33];
  int have_recorder, recorder_alive;
  int have_claim;       /* a live master holds the bench */
  tb_MasterClaim claim; /* the oldest live claim */
  tb_RecorderStatus recorder;
};

/* SIGINT/SIGTERM are blocked in every thread; tb_svc's thread sigwait()s and records the
 * signal, which the loops poll (they wait in short sleeps, so no guard condition is needed). */
static struct tb_svc_sig stop;

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: tbctl [OPTIONS] COMMAND\n"
          "\n"
          "Supervises a trackbench bench over DDS; stations and services are found by DDS\n"
          "discovery in the partition (no peer list on one network).\n"
          "\n"
          "Commands:\n"
          "  status            stations (state, mode, run, alarms), loop statistics, CAN\n"
          "                    health, the parameters in force, who is on the bench\n"
          "  monitor           one line per station every --interval-s, until Ctrl-C or\n"
          "                    --count N lines per station\n"
          "  start             CMD_START on both stations (they must be READY); stays as\n"
          "                    the run's controller until Ctrl-C or --duration-s, then stops\n"
          "                    both (a station stops by itself when its controller goes)\n"
          "  stop | estop | reset\n"
          "                    send the command and wait until both stations took it\n"
          "\n"
          "Options:\n"
          "  --domain N         DDS domain id, 0..230 (default 0)\n"
          "  --partition NAME   DDS partition of the bench (default " TB_DEFAULT_PARTITION ")\n"
          "  --insecure         DDS without security: development only (also TB_INSECURE=1)\n"
          "  --timeout S        discovery / confirmation wait, 0.1..60 s (default 2)\n"
          "  --json             status as JSON on stdout\n"
          "  --count N          monitor: stop after N lines per station\n"
          "  --interval-s S     monitor: seconds between lines, 0.05..60 (default 1)\n"
          "  --mode M           start: road_load (default), torque or inertia\n"
          "  --torque-nm T      start: torque set-point for --mode torque\n"
          "  --inertia-kgm2 J   start: inertia set-point for --mode inertia\n"
          "  --run-id ID        start: run id (default tbctl-UTC time)\n"
          "  --duration-s S     start: stop after S seconds\n"
          "  --help, -h         this text\n"
          "  --version          the program's name and version\n"
          "\n"
          "Network settings come from Cyclone XML in CYCLONEDDS_URI (deploy/cyclonedds/).\n"
          "Exit status: 0 done (status: both stations found), 1 a station missing or a\n"
          "command not confirmed, 2 bad usage, 128+signal when interrupted (monitor: 0).\n");
}

static dds_entity_t make_reader(struct ctl *c, enum tb_topic t)
{
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t topic = tb_topic_create(c->pp, t);
  dds_entity_t r = topic < 0 || !q ? DDS_RETCODE_ERROR : dds_create_reader(c->sub, topic, q, NULL);
  dds_delete_qos(q);
  return r;
}

static int connect_bench(struct ctl *c, int with_samples, int with_writer)
{
  c->pp = tb_topic_participant(c->opt->domain, "operator");
  if (c->pp < 0) {
    fprintf(stderr, "tbctl: cannot create DDS participant on domain %d: %s\n", (int)c->opt->domain,
            dds_strretcode(c->pp));
    return -1;
  }
  c->sub = tb_topic_subscriber(c->pp, c->opt->partition);
  c->r_status = make_reader(c, TB_TOPIC_STATION_STATUS);
  c->r_control = make_reader(c, TB_TOPIC_RUN_CONTROL);
  c->r_vehicle = make_reader(c, TB_TOPIC_VEHICLE_PARAMS);
  c->r_profile = make_reader(c, TB_TOPIC_SLOPE_PROFILE);
  c->r_recorder = make_reader(c, TB_TOPIC_RECORDER_STATUS);
  c->r_claim = make_reader(c, TB_TOPIC_MASTER_CLAIM);
  c->r_samples = with_samples ? make_reader(c, TB_TOPIC_STATION_SAMPLES) : 0;
  if (c->sub < 0 || c->r_status < 0 || c->r_control < 0 || c->r_vehicle < 0 || c->r_profile < 0 ||
      c->r_samples < 0 || c->r_recorder < 0 || c->r_claim < 0)
    goto fail;
  if (with_writer) {
    c->pub = tb_topic_publisher(c->pp, c->opt->partition);
    dds_qos_t *q = tb_topic_qos(TB_TOPIC_RUN_CONTROL);
    dds_entity_t topic = tb_topic_create(c->pp, TB_TOPIC_RUN_CONTROL);
    c->w_control = c->pub < 0 || topic < 0 || !q ? DDS_RETCODE_ERROR
                                                 : dds_create_writer(c->pub, topic, q, NULL);
    dds_delete_qos(q);
    q = tb_topic_qos(TB_TOPIC_ESTOP);
    topic = tb_topic_create(c->pp, TB_TOPIC_ESTOP);
    c->w_estop = c->pub < 0 || topic < 0 || !q ? DDS_RETCODE_ERROR
                                               : dds_create_writer(c->pub, topic, q, NULL);
    dds_delete_qos(q);
    if (c->w_control < 0 || c->w_estop < 0)
      goto fail;
  }
  return 0;
fail:
  fprintf(stderr, "tbctl: cannot create DDS readers/writers\n");
  return -1;
}

/* Read everything new into c (status is kept per side, with its alarms copied). */
static void poll_bench(struct ctl *c)
{
  void *buf[TAKE_MAX] = {NULL};
  dds_sample_info_t info[TAKE_MAX];
  int n = dds_read(c->r_status, buf, info, TAKE_MAX, TAKE_MAX);
  for (int i = 0; i < n; i++) {
    const tb_StationStatus *s = buf[i];
    if ((unsigned)s->side > tb_SIDE_RIGHT)
      continue;
    int k = (int)s->side;
    c->alive[k] = info[i].instance_state == DDS_IST_ALIVE;
    if (!info[i].valid_data)
      continue;
    c->have[k] = 1;
    c->status[k] = *s;
    uint32_t na = s->alarms._length > 16 ? 16 : s->alarms._length;
    if (na > 0)
      memcpy(c->alarm_buf[k], s->alarms._buffer, na * sizeof(tb_Alarm));
    c->status[k].alarms._buffer = c->alarm_buf[k];
    c->status[k].alarms._length = na;
  }
  if (n > 0)
    dds_return_loan(c->r_status, buf, n);
  /* The recorder's own status (the newest recorder, if there are several). */
  n = dds_read(c->r_recorder, buf, info, TAKE_MAX, TAKE_MAX);
  for (int i = 0; i < n; i++) {
    int alive = info[i].instance_state == DDS_IST_ALIVE;
    /* A recorder that died leaves its last status behind: an alive one wins. */
    if (info[i].valid_data && (alive || !c->recorder_alive)) {
      c->have_recorder = 1;
      c->recorder_alive = alive;
      c->recorder = *(const tb_RecorderStatus *)buf[i];
    }
  }
  if (n > 0)
    dds_return_loan(c->r_recorder, buf, n);
  /* Who holds the bench: the oldest live master's claim. */
  c->have_claim = 0;
  n = dds_read(c->r_claim, buf, info, TAKE_MAX, TAKE_MAX);
  for (int i = 0; i < n; i++) {
    const tb_MasterClaim *m = buf[i];
    if (info[i].valid_data && info[i].instance_state == DDS_IST_ALIVE &&
        (!c->have_claim || m->claimed_realtime_ns < c->claim.claimed_realtime_ns)) {
      c->claim = *m;
      c->have_claim = 1;
    }
  }
  if (n > 0)
    dds_return_loan(c->r_claim, buf, n);
  n = dds_read(c->r_control, buf, info, TAKE_MAX, TAKE_MAX);
  for (int i = 0; i < n; i++)
    if (info[i].valid_data) {
      c->have_control = 1;
      c->control = *(const tb_RunControl *)buf[i];
    }
  if (n > 0)
    dds_return_loan(c->r_control, buf, n);
  n = dds_read(c->r_vehicle, buf, info, TAKE_MAX, TAKE_MAX);
  c->n_vehicles = 0;
  for (int i = 0; i < n; i++)
    if (info[i].valid_data && info[i].instance_state == DDS_IST_ALIVE) {
      c->n_vehicles++;
      snprintf(c->vehicle_id, sizeof c->vehicle_id, "%s",
               ((const tb_VehicleParams *)buf[i])->vehicle_id);
    }
  if (n > 0)
    dds_return_loan(c->r_vehicle, buf, n);
  n = dds_read(c->r_profile, buf, info, TAKE_MAX, TAKE_MAX);
  c->n_profiles = 0;
  for (int i = 0; i < n; i++)
    if (info[i].valid_data && info[i].instance_state == DDS_IST_ALIVE) {
      c->n_profiles++;
      snprintf(c->profile_id, sizeof c->profile_id, "%s",
               ((const tb_SlopeProfile *)buf[i])->profile_id);
    }
  if (n > 0)
    dds_return_loan(c->r_profile, buf, n);
  if (c->r_samples > 0) {
    while ((n = dds_take(c->r_samples, buf, info, TAKE_MAX, TAKE_MAX)) > 0) {
      for (int i = 0; i < n; i++) {
        const tb_StationSampleBatch *b = buf[i];
        if (!info[i].valid_data || (unsigned)b->side > tb_SIDE_RIGHT || b->samples._length == 0)
          continue;
        int k = (int)b->side;
        c->have_sample[k] = 1;
        c->last_sample[k] = b->samples._buffer[b->samples._length - 1];
        snprintf(c->sample_run[k], sizeof c->sample_run[k], "%s", b->run_id);
      }
      dds_return_loan(c->r_samples, buf, n);
    }
  }
}

/* Wait until both stations are known or the timeout passes. */
static void discover(struct ctl *c)
{
  int64_t end = tb_mono_ns() + (int64_t)(c->opt->timeout_s * 1e9);
  do {
    poll_bench(c);
    if (c->have[0] && c->have[1])
      break;
    dds_sleepfor(DDS_MSECS(50));
  } while (tb_mono_ns() < end && !tb_svc_sig_signo(&stop));
  /* A little longer for the durable parameters, which come from another writer. */
  dds_sleepfor(DDS_MSECS(100));
  poll_bench(c);
}

/* ---- who is on the bench: DDS built-in discovery topics -------------------------------- */

struct endpoint_count {
  int writers[TB_TOPIC_COUNT];
  int readers[TB_TOPIC_COUNT];
  char type_name[TB_TOPIC_COUNT][64]; /**< as a remote endpoint announced it */
  int type_info[TB_TOPIC_COUNT];      /**< it carried XTypes type information */
  int participants;
};

static int in_partition(const dds_qos_t *qos, const char *part)
{
  uint32_t n = 0;
  char **ps = NULL;
  int found = 0;
  if (!qos || !dds_qget_partition(qos, &n, &ps))
    return strcmp(part, "") == 0;
  for (uint32_t i = 0; i < n; i++) {
    if (strcmp(ps[i], part) == 0)
      found = 1;
    dds_free(ps[i]);
  }
  dds_free(ps);
  return found;
}

static void count_endpoints(struct ctl *c, struct endpoint_count *ec)
{
  memset(ec, 0, sizeof *ec);
  dds_guid_t self;
  if (dds_get_guid(c->pp, &self) != DDS_RETCODE_OK)
    memset(&self, 0, sizeof self);
  static const dds_entity_t builtin[2] = {DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                          DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION};
  for (int b = 0; b < 2; b++) {
    dds_entity_t r = dds_create_reader(c->pp, builtin[b], NULL, NULL);
    if (r < 0)
      continue;
    void *buf[64] = {NULL};
    dds_sample_info_t info[64];
    int n = dds_read(r, buf, info, 64, 64);
    for (int i = 0; i < n; i++) {
      const dds_builtintopic_endpoint_t *e = buf[i];
      if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE ||
          memcmp(&e->participant_key, &self, sizeof self) == 0 ||
          !in_partition(e->qos, c->opt->partition))
        continue;
      for (int t = 0; t < TB_TOPIC_COUNT; t++) {
        if (strcmp(e->topic_name, tb_topic_name((enum tb_topic)t)) != 0)
          continue;
        (b == 0 ? ec->writers : ec->readers)[t]++;
        snprintf(ec->type_name[t], sizeof ec->type_name[t], "%s", e->type_name);
#ifdef DDS_HAS_TYPE_DISCOVERY
        /* What generic tools need to show typed data without our IDL. */
        const dds_typeinfo_t *ti = NULL;
        if (dds_builtintopic_get_endpoint_type_info((dds_builtintopic_endpoint_t *)e, &ti) ==
                DDS_RETCODE_OK &&
            ti)
          ec->type_info[t] = 1;
#endif
      }
    }
    if (n > 0)
      dds_return_loan(r, buf, n);
    dds_delete(r);
  }
  dds_entity_t r = dds_create_reader(c->pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
  if (r >= 0) {
    void *buf[64] = {NULL};
    dds_sample_info_t info[64];
    int n = dds_read(r, buf, info, 64, 64);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data && info[i].instance_state == DDS_IST_ALIVE)
        ec->participants++;
    if (n > 0)
      dds_return_loan(r, buf, n);
    dds_delete(r);
    ec->participants--; /* ourselves */
  }
}

/* ---- status ------------------------------------------------------------------------------ */

/* A JSON string on stdout, through jansson (tb_svc). */
static void json_str(const char *s)
{
  tb_svc_json_str(stdout, s);
}

/* recording, error (it said why, and exits), or lost (no longer alive: its last status) */
static const char *recorder_state(const struct ctl *c)
{
  if (!c->recorder_alive)
    return "lost";
  return c->recorder.state == tb_RECORDER_ERROR ? "error" : "recording";
}

static void status_json(const struct ctl *c, const struct endpoint_count *ec)
{
  printf("{\"domain\": %d, \"partition\": ", (int)c->opt->domain);
  json_str(c->opt->partition);
  printf(", \"stations\": [");
  int first = 1;
  for (int k = 0; k < 2; k++) {
    if (!c->have[k])
      continue;
    const tb_StationStatus *s = &c->status[k];
    printf("%s\n  {\"side\": \"%s\", \"alive\": %s, \"state\": \"%s\", \"mode\": \"%s\", "
           "\"run_id\": ",
           first ? "" : ",", NAME(SIDE, k), c->alive[k] ? "true" : "false", NAME(STATE, s->state),
           NAME(MODE, s->mode));
    first = 0;
    json_str(s->run_id);
    printf(", \"command_seq\": %u, \"run_samples\": %llu, \"history_samples\": %llu, "
           "\"history_first_seq\": %llu, \"message\": ",
           s->command_seq, (unsigned long long)s->run_samples,
           (unsigned long long)s->history_samples, (unsigned long long)s->history_first_seq);
    json_str(s->message);
    printf(", \"alarms\": [");
    for (uint32_t i = 0; i < s->alarms._length; i++) {
      const tb_Alarm *a = &s->alarms._buffer[i];
      printf("%s{\"code\": \"ALARM_%s\", \"severity\": \"%s\", \"t_real_ns\": %lld, \"text\": ",
             i ? ", " : "", NAME(ALARM, a->code), NAME(SEVERITY, a->severity),
             (long long)a->t_real_ns);
      json_str(a->text);
      printf("}");
    }
    printf("], \"loop\": {\"control_rate_hz\": %g, \"cycles\": %llu, \"overruns\": %llu, "
           "\"wakeup_latency_p99_ns\": %ld, \"wakeup_latency_max_ns\": %ld, "
           "\"cycle_time_max_ns\": %lu, \"samples_published\": %llu, \"ring_overflows\": %llu}",
           s->control_rate_hz, (unsigned long long)s->cycles, (unsigned long long)s->overruns,
           (long)s->wakeup_latency_p99_ns, (long)s->wakeup_latency_max_ns,
           (unsigned long)s->cycle_time_max_ns, (unsigned long long)s->samples_published,
           (unsigned long long)s->ring_overflows);
    printf(", \"can\": {\"rx_frames\": %llu, \"tx_frames\": %llu, \"errors\": %llu, "
           "\"drops\": %llu, \"bus_load\": %.3f, \"bus_off\": %s}}",
           (unsigned long long)s->can_rx_frames, (unsigned long long)s->can_tx_frames,
           (unsigned long long)s->can_errors, (unsigned long long)s->can_drops, s->can_bus_load,
           s->can_bus_off ? "true" : "false");
  }
  printf("\n], \"vehicle_id\": ");
  json_str(c->n_vehicles ? c->vehicle_id : "");
  printf(", \"profile_id\": ");
  json_str(c->n_profiles ? c->profile_id : "");
  printf(", \"last_command\": ");
  if (c->have_control) {
    printf("{\"command\": \"%s\", \"command_seq\": %u, \"run_id\": ",
           NAME(COMMAND, c->control.command), c->control.command_seq);
    json_str(c->control.run_id);
    printf(", \"scenario\": ");
    json_str(c->control.scenario);
    printf("}");
  } else {
    printf("null");
  }
  printf(", \"discovery\": {\"participants\": %d, \"topics\": {", ec->participants);
  for (int t = 0; t < TB_TOPIC_COUNT; t++)
    printf("%s\"%s\": {\"writers\": %d, \"readers\": %d, \"type\": \"%s\", "
           "\"type_info\": %s}",
           t ? ", " : "", tb_topic_name((enum tb_topic)t), ec->writers[t], ec->readers[t],
           ec->type_name[t], ec->type_info[t] ? "true" : "false");
  /* The recorder's lag: how old the newest sample it has stored is, per side (tb-recorder
   * publishes tb_recorder_status at 1 Hz). */
  printf("}}, \"master\": ");
  if (c->have_claim) {
    printf("{\"holder\": ");
    json_str(c->claim.holder);
    printf(", \"scenario\": ");
    json_str(c->claim.scenario);
    printf("}");
  } else {
    printf("null");
  }
  printf(", \"recorder\": {\"sample_readers\": %d", ec->readers[TB_TOPIC_STATION_SAMPLES]);
  if (c->have_recorder) {
    const tb_RecorderStatus *r = &c->recorder;
    printf(", \"alive\": %s, \"run_id\": ", c->recorder_alive ? "true" : "false");
    json_str(r->run_id);
    printf(", \"db_path\": ");
    json_str(r->db_path);
    printf(", \"state\": \"%s\", \"error\": ", recorder_state(c));
    json_str(r->error);
    printf(", \"side_run_id\": [");
    json_str(r->side_run_id[0]);
    printf(", ");
    json_str(r->side_run_id[1]);
    printf("], \"committed_until_seq\": [%llu, %llu], \"side_gaps\": [%llu, %llu], "
           "\"side_missing\": [%llu, %llu]",
           (unsigned long long)r->committed_until_seq[0],
           (unsigned long long)r->committed_until_seq[1], (unsigned long long)r->side_gaps[0],
           (unsigned long long)r->side_gaps[1], (unsigned long long)r->side_missing[0],
           (unsigned long long)r->side_missing[1]);
    printf(", \"samples_stored\": [%llu, %llu], \"last_seq\": [%llu, %llu], \"gaps\": %llu, "
           "\"lag_s\": [%.3f, %.3f], \"commit_lag_s\": %.3f}}\n",
           (unsigned long long)r->samples_stored[0], (unsigned long long)r->samples_stored[1],
           (unsigned long long)r->last_seq[0], (unsigned long long)r->last_seq[1],
           (unsigned long long)r->gaps, (double)r->newest_sample_age_ns[0] * 1e-9,
           (double)r->newest_sample_age_ns[1] * 1e-9, (double)r->commit_lag_ns * 1e-9);
  } else {
    printf(", \"lag_s\": null}}\n");
  }
}

static void status_text(const struct ctl *c, const struct endpoint_count *ec)
{
  printf("bench: domain %d, partition %s, %d other participants\n", (int)c->opt->domain,
         c->opt->partition, ec->participants);
  for (int k = 0; k < 2; k++) {
    if (!c->have[k]) {
      printf("%-5s  not found\n", NAME(SIDE, k));
      continue;
    }
    const tb_StationStatus *s = &c->status[k];
    printf("%-5s  %s%s, mode %s, run '%s', command %u%s%s\n", NAME(SIDE, k), NAME(STATE, s->state),
           c->alive[k] ? "" : " (NOT ALIVE: last known)", NAME(MODE, s->mode), s->run_id,
           s->command_seq, s->message[0] ? ", " : "", s->message);
    for (uint32_t i = 0; i < s->alarms._length; i++)
      printf("       alarm ALARM_%s (%s): %s\n", NAME(ALARM, s->alarms._buffer[i].code),
             NAME(SEVERITY, s->alarms._buffer[i].severity), s->alarms._buffer[i].text);
    if (s->history_samples > 0)
      printf("       sample history %llu samples, oldest held seq %llu of %llu\n",
             (unsigned long long)s->history_samples, (unsigned long long)s->history_first_seq,
             (unsigned long long)s->run_samples);
    printf("       loop %.0f Hz, %llu cycles, %llu overruns, wake-up p99 %.1f us max %.1f us, "
           "cycle max %.1f us, %llu samples, %llu ring overflows\n",
           s->control_rate_hz, (unsigned long long)s->cycles, (unsigned long long)s->overruns,
           (double)s->wakeup_latency_p99_ns * 1e-3, (double)s->wakeup_latency_max_ns * 1e-3,
           (double)s->cycle_time_max_ns * 1e-3, (unsigned long long)s->samples_published,
           (unsigned long long)s->ring_overflows);
    printf("       CAN rx %llu tx %llu errors %llu drops %llu, bus load %.1f %%%s\n",
           (unsigned long long)s->can_rx_frames, (unsigned long long)s->can_tx_frames,
           (unsigned long long)s->can_errors, (unsigned long long)s->can_drops,
           100.0 * s->can_bus_load, s->can_bus_off ? ", BUS OFF" : "");
  }
  printf("in force: vehicle %s, profile %s", c->n_vehicles ? c->vehicle_id : "-",
         c->n_profiles ? c->profile_id : "-");
  if (c->have_control)
    printf(", last command %s #%u run '%s' scenario '%s'", NAME(COMMAND, c->control.command),
           c->control.command_seq, c->control.run_id, c->control.scenario);
  printf("\nrun control writers (master/tbctl): %d; sample readers (recorder, master, "
         "monitor): %d\n",
         ec->writers[TB_TOPIC_RUN_CONTROL], ec->readers[TB_TOPIC_STATION_SAMPLES]);
  if (c->have_claim)
    printf("bench held by tb-master %s (scenario %s)\n", c->claim.holder, c->claim.scenario);
  else
    printf("bench held by: no master\n");
  if (c->have_recorder) {
    const tb_RecorderStatus *r = &c->recorder;
    printf("recorder %s %s%s%s: run '%s' into %s, stored %llu / %llu samples, %llu gaps, lag "
           "%.3f / %.3f s, commit lag %.3f s\n",
           r->recorder_id, recorder_state(c), r->error[0] ? ": " : "", r->error, r->run_id,
           r->db_path, (unsigned long long)r->samples_stored[0],
           (unsigned long long)r->samples_stored[1], (unsigned long long)r->gaps,
           (double)r->newest_sample_age_ns[0] * 1e-9, (double)r->newest_sample_age_ns[1] * 1e-9,
           (double)r->commit_lag_ns * 1e-9);
  } else {
    printf("recorder: none found\n");
  }
}

static int cmd_status(struct ctl *c)
{
  if (connect_bench(c, 0, 0) < 0)
    return 1;
  discover(c);
  struct endpoint_count ec;
  count_endpoints(c, &ec);
  if (c->opt->json)
    status_json(c, &ec);
  else
    status_text(c, &ec);
  return c->have[0] && c->have[1] ? 0 : 1;
}

/* ---- monitor ----------------------------------------------------------------------------- */

static int cmd_monitor(struct ctl *c)
{
  if (connect_bench(c, 1, 0) < 0)
    return 1;
  discover(c);
  long lines = 0;
  int64_t next = tb_mono_ns();
  while (!tb_svc_sig_signo(&stop) && (c->opt->count <= 0 || lines < c->opt->count)) {
    poll_bench(c);
    int64_t now = tb_mono_ns();
    if (now < next) {
      dds_sleepfor(DDS_MSECS(20));
      continue;
    }
    next += (int64_t)(c->opt->interval_s * 1e9);
    time_t t = (time_t)(tb_real_ns() / 1000000000);
    struct tm tm;
    char stamp[16];
    gmtime_r(&t, &tm);
    strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);
    for (int k = 0; k < 2; k++) {
      const tb_StationStatus *s = &c->status[k];
      if (!c->have[k]) {
        printf("%s %-5s not found\n", stamp, NAME(SIDE, k));
        continue;
      }
      printf("%s %-5s %-10s %-9s run %-20s", stamp, NAME(SIDE, k), NAME(STATE, s->state),
             NAME(MODE, s->mode), s->run_id[0] ? s->run_id : "-");
      if (c->have_sample[k]) {
        const tb_StationSample *x = &c->last_sample[k];
        printf(" seq %-8llu target %8.3f meas %8.3f rad/s torque %9.1f Nm s %8.2f m",
               (unsigned long long)x->seq, x->target_speed_rad_s, x->speed_meas_rad_s,
               x->torque_meas_nm, x->distance_m);
      }
      printf(" overruns %llu alarms %u%s\n", (unsigned long long)s->overruns, s->alarms._length,
             c->alive[k] ? "" : " NOT ALIVE");
    }
    fflush(stdout);
    lines++;
  }
  return 0;
}

/* ---- commands ---------------------------------------------------------------------------- */

static uint32_t next_seq(const struct ctl *c)
{
  uint32_t m = 0;
  for (int k = 0; k < 2; k++)
    if (c->have[k] && c->status[k].command_seq > m)
      m = c->status[k].command_seq;
  if (c->have_control && c->control.command_seq > m)
    m = c->control.command_seq;
  return m + 1;
}

static int send_command(struct ctl *c, tb_RunCommand cmd, const char *run_id, uint32_t seq)
{
  tb_RunControl rc;
  memset(&rc, 0, sizeof rc);
  snprintf(rc.run_id, sizeof rc.run_id, "%s", run_id);
  snprintf(rc.scenario, sizeof rc.scenario, "tbctl");
  rc.command_seq = seq;
  rc.command = cmd;
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "%s", c->n_vehicles ? c->vehicle_id : "");
  snprintf(rc.profile_id, sizeof rc.profile_id, "%s", c->n_profiles ? c->profile_id : "");
  for (int k = 0; k < 2; k++) {
    rc.side[k].mode = cmd == tb_CMD_START ? (int32_t)c->opt->mode : (int32_t)tb_MODE_OFF;
    rc.side[k].torque_setpoint_nm = c->opt->torque_nm;
    rc.side[k].inertia_setpoint_kgm2 = c->opt->inertia_kgm2;
  }
  rc.issued_realtime_ns = tb_real_ns();
  dds_return_t r = dds_write(c->w_control, &rc);
  if (r < 0) {
    fprintf(stderr, "tbctl: write: %s\n", dds_strretcode(r));
    return -1;
  }
  return 0;
}

/* Wait until both known stations report command_seq >= seq. @return 1 confirmed. */
static int confirm(struct ctl *c, uint32_t seq)
{
  int64_t end = tb_mono_ns() + (int64_t)(c->opt->timeout_s * 1e9);
  for (;;) {
    poll_bench(c);
    int ok = 0;
    for (int k = 0; k < 2; k++)
      ok += c->have[k] && (int32_t)(c->status[k].command_seq - seq) >= 0;
    if (ok == 2)
      return 1;
    if (tb_mono_ns() > end || tb_svc_sig_signo(&stop))
      break;
    dds_sleepfor(DDS_MSECS(20));
  }
  for (int k = 0; k < 2; k++)
    if (!c->have[k])
      fprintf(stderr, "tbctl: %s station not found\n", NAME(SIDE, k));
    else if ((int32_t)(c->status[k].command_seq - seq) < 0)
      fprintf(stderr, "tbctl: %s station did not take command %u (it is at %u, %s)\n",
              NAME(SIDE, k), seq, c->status[k].command_seq, NAME(STATE, c->status[k].state));
  return 0;
}

static void print_states(const struct ctl *c)
{
  for (int k = 0; k < 2; k++)
    if (c->have[k])
      fprintf(stderr, "tbctl: %s station %s%s%s\n", NAME(SIDE, k), NAME(STATE, c->status[k].state),
              c->status[k].message[0] ? ": " : "", c->status[k].message);
}

/* E-stop: on its own topic (every sample delivered, whatever the run-control instance
 * holds) and on run control; done only when both stations report ESTOP. */
static int cmd_estop(struct ctl *c)
{
  if (connect_bench(c, 0, 1) < 0)
    return 1;
  discover(c);
  char host[32] = "";
  (void)gethostname(host, sizeof host - 1);
  tb_EStop e = {.issued_realtime_ns = tb_real_ns()};
  snprintf(e.source, sizeof e.source, "tbctl on %.31s pid %ld", host, (long)getpid());
  dds_return_t r = dds_write(c->w_estop, &e);
  uint32_t seq = next_seq(c);
  const char *run = c->have[0] ? c->status[0].run_id : "";
  if (r < 0 || send_command(c, tb_CMD_ESTOP, run, seq) < 0) {
    fprintf(stderr, "tbctl: e-stop not sent: %s\n", r < 0 ? dds_strretcode(r) : "run control");
    return 1;
  }
  fprintf(stderr, "tbctl: e-stop sent (tb_estop and command %u)\n", seq);
  int64_t end = tb_mono_ns() + (int64_t)(c->opt->timeout_s * 1e9);
  int done = 0;
  while (!done && tb_mono_ns() < end && !tb_svc_sig_signo(&stop)) {
    dds_sleepfor(DDS_MSECS(20));
    poll_bench(c);
    done = c->have[0] && c->have[1] && c->status[0].state == tb_STATE_ESTOP &&
           c->status[1].state == tb_STATE_ESTOP;
  }
  print_states(c);
  if (!done)
    fprintf(stderr, "tbctl: e-stop NOT confirmed: both stations must report estop\n");
  (void)dds_wait_for_acks(c->w_estop, DDS_SECS(1));
  (void)dds_wait_for_acks(c->w_control, DDS_SECS(1));
  return done ? 0 : 1;
}

static int cmd_simple(struct ctl *c, tb_RunCommand cmd)
{
  if (connect_bench(c, 0, 1) < 0)
    return 1;
  discover(c);
  uint32_t seq = next_seq(c);
  const char *run = c->have[0] ? c->status[0].run_id : "";
  if (send_command(c, cmd, run, seq) < 0)
    return 1;
  fprintf(stderr, "tbctl: %s sent (command %u)\n", NAME(COMMAND, cmd), seq);
  int ok = confirm(c, seq);
  dds_sleepfor(DDS_MSECS(300)); /* let the state change show in the next status */
  poll_bench(c);
  print_states(c);
  (void)dds_wait_for_acks(c->w_control, DDS_SECS(1));
  return ok ? 0 : 1;
}

static int cmd_start(struct ctl *c)
{
  if (connect_bench(c, 0, 1) < 0)
    return 1;
  discover(c);
  for (int k = 0; k < 2; k++)
    if (!c->have[k] || c->status[k].state != tb_STATE_READY) {
      fprintf(stderr,
              "tbctl: %s station is %s, not ready (configure it first, e.g. with "
              "tb-master)\n",
              NAME(SIDE, k), c->have[k] ? NAME(STATE, c->status[k].state) : "not found");
      return 1;
    }
  char run_id[33];
  if (c->opt->run_id) {
    snprintf(run_id, sizeof run_id, "%s", c->opt->run_id);
  } else {
    time_t t = (time_t)(tb_real_ns() / 1000000000);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(run_id, sizeof run_id, "tbctl-%Y%m%dT%H%M%SZ", &tm);
  }
  uint32_t seq = next_seq(c);
  if (send_command(c, tb_CMD_START, run_id, seq) < 0)
    return 1;
  fprintf(stderr, "tbctl: start sent (command %u, run %s); Ctrl-C stops the run\n", seq, run_id);
  int ok = confirm(c, seq);
  int64_t end = c->opt->duration_s > 0 ? tb_mono_ns() + (int64_t)(c->opt->duration_s * 1e9) : 0;
  while (ok && !tb_svc_sig_signo(&stop) && (end == 0 || tb_mono_ns() < end)) {
    poll_bench(c);
    int running = 0;
    for (int k = 0; k < 2; k++)
      running += c->status[k].state == tb_STATE_RUNNING;
    if (running < 2) {
      fprintf(stderr, "tbctl: a station left running\n");
      print_states(c);
      ok = 0;
      break;
    }
    dds_sleepfor(DDS_MSECS(50));
  }
  int sig = tb_svc_sig_take(&stop); /* the stop below must still be confirmed */
  uint32_t stop_seq = next_seq(c);
  if (stop_seq <= seq)
    stop_seq = seq + 1;
  if (send_command(c, tb_CMD_STOP, run_id, stop_seq) == 0) {
    fprintf(stderr, "tbctl: stop sent (command %u)\n", stop_seq);
    if (!confirm(c, stop_seq))
      ok = 0;
  }
  (void)dds_wait_for_acks(c->w_control, DDS_SECS(1));
  print_states(c);
  if (sig)
    return 128 + sig;
  return ok ? 0 : 1;
}

/* A number option through tb_cli, with tbctl's message. @return 0, or 2 (bad usage). */
static int num(const char *name, const char *text, double lo, double hi, double *out)
{
  double v;
  if (tb_cli_parse_double(text, lo, hi, &v) != TB_OK) {
    fprintf(stderr, "tbctl: %s: '%s' is not in %g..%g\n", name, text, lo, hi);
    return 2;
  }
  *out = v;
  return 0;
}

/* An integer option, the same way. */
static int integer(const char *name, const char *text, long lo, long hi, long *out)
{
  long v;
  if (tb_cli_parse_long(text, lo, hi, &v) != TB_OK) {
    fprintf(stderr, "tbctl: %s: '%s' is not in %g..%g\n", name, text, (double)lo, (double)hi);
    return 2;
  }
  *out = v;
  return 0;
}

/* Options before and after the command. @return -1 go on, else the exit status. */
static int parse_options(int argc, char **argv, const char *optstring, struct options *opt)
{
  static const struct option lo[] = {{"domain", required_argument, NULL, 'D'},
                                     {"partition", required_argument, NULL, 'p'},
                                     {"timeout", required_argument, NULL, 't'},
                                     {"json", no_argument, NULL, 'j'},
                                     {"count", required_argument, NULL, 'n'},
                                     {"interval-s", required_argument, NULL, 'i'},
                                     {"mode", required_argument, NULL, 'm'},
                                     {"torque-nm", required_argument, NULL, 'T'},
                                     {"inertia-kgm2", required_argument, NULL, 'J'},
                                     {"run-id", required_argument, NULL, 'r'},
                                     {"duration-s", required_argument, NULL, 'd'},
                                     {"help", no_argument, NULL, 'h'},
                                     TB_SVC_OPTION_VERSION,
                                     TB_TOPIC_OPTION_INSECURE,
                                     {NULL, 0, NULL, 0}};
  int ch;
  while ((ch = getopt_long(argc, argv, optstring, lo, NULL)) != -1) {
    long v;
    int bad = 0;
    switch (ch) {
    case 'D':
      if ((bad = integer("--domain", optarg, 0, 230, &v)) == 0)
        opt->domain = (dds_domainid_t)v;
      break;
    case 'p': opt->partition = optarg; break;
    case 't': bad = num("--timeout", optarg, 0.1, 60, &opt->timeout_s); break;
    case 'j': opt->json = 1; break;
    case 'n': bad = integer("--count", optarg, 1, 1000000000, &opt->count); break;
    case 'i': bad = num("--interval-s", optarg, 0.05, 60, &opt->interval_s); break;
    case 'm': {
      int mode = tb_MODE_OFF;
      if (tb_svc_name_find(TB_SVC_NAMES_MODE, optarg, &mode) != TB_OK || mode == tb_MODE_OFF) {
        fprintf(stderr, "tbctl: --mode: '%s' is not road_load, torque or inertia\n", optarg);
        return 2;
      }
      opt->mode = mode;
      break;
    }
    case 'T': bad = num("--torque-nm", optarg, -1e5, 1e5, &opt->torque_nm); break;
    case 'J': bad = num("--inertia-kgm2", optarg, 0, 1e6, &opt->inertia_kgm2); break;
    case 'r':
      if (strlen(optarg) == 0 || strlen(optarg) > 32) {
        fprintf(stderr, "tbctl: --run-id: '%s' must be 1..32 characters\n", optarg);
        return 2;
      }
      opt->run_id = optarg;
      break;
    case 'd': bad = num("--duration-s", optarg, 0.01, 86400, &opt->duration_s); break;
    case 'h': usage(stdout); return 0;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version("tbctl");
    case TB_TOPIC_OPT_INSECURE: tb_topic_set_insecure(); break;
    default: usage(stderr); return 2;
    }
    if (bad)
      return bad;
  }
  return -1;
}

int main(int argc, char **argv)
{
  struct options opt = {.partition = TB_DEFAULT_PARTITION,
                        .timeout_s = 2.0,
                        .interval_s = 1.0,
                        .mode = tb_MODE_ROAD_LOAD};
  int ret = parse_options(argc, argv, "+h", &opt);
  if (ret >= 0)
    return ret;
  if (optind >= argc) {
    fprintf(stderr, "tbctl: a command is required: status, monitor, start, stop, estop, "
                    "reset (see --help)\n");
    return 2;
  }
  const char *command = argv[optind];
  optind++;
  if ((ret = parse_options(argc, argv, "h", &opt)) >= 0)
    return ret;
  if (optind < argc) {
    fprintf(stderr, "tbctl: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  int perr = 0;
  if (tb_svc_sig_block(&stop, &perr) != TB_OK ||
      tb_svc_sig_start(&stop, NULL, NULL, &perr) != TB_OK) {
    fprintf(stderr, "tbctl: signal set-up: %s\n", strerror(perr));
    return 1;
  }
  struct ctl c;
  memset(&c, 0, sizeof c);
  c.opt = &opt;
  if (strcmp(command, "status") == 0)
    ret = cmd_status(&c);
  else if (strcmp(command, "monitor") == 0)
    ret = cmd_monitor(&c);
  else if (strcmp(command, "start") == 0)
    ret = cmd_start(&c);
  else if (strcmp(command, "stop") == 0)
    ret = cmd_simple(&c, tb_CMD_STOP);
  else if (strcmp(command, "estop") == 0)
    ret = cmd_estop(&c);
  else if (strcmp(command, "reset") == 0)
    ret = cmd_simple(&c, tb_CMD_RESET);
  else {
    fprintf(stderr, "tbctl: '%s' is not a command (status, monitor, start, stop, estop, reset)\n",
            command);
    ret = 2;
  }
  if (c.pp > 0)
    dds_delete(c.pp);
  tb_svc_sig_stop(&stop);
  /* Interrupted: 128 + signo (monitor ends on Ctrl-C by design: 0). */
  if (strcmp(command, "monitor") != 0)
    ret = tb_svc_sig_exit_code(&stop, ret);
  return ret;
}
