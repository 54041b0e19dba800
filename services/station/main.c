/* SPDX-License-Identifier: Apache-2.0 */
/* tb-station: one load station (one drive sprocket): DDS participant, CANopen master of its
 * own CAN bus, and the fixed-rate control cycle of the paper's speed-tracking method. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <systemd/sd-daemon.h>

#include "station.h"
#include "tb/cli.h"
#include "tb/svc.h"
#include "tb/topics.h"
#include "tb/wire.h"

static struct tb_svc_sig stop_sig; /* SIGINT/SIGTERM, recorded by tb_svc's signal thread */
static dds_entity_t guard;

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: tb-station --side left|right [--config FILE] [OPTIONS]\n"
          "\n"
          "One load station of the tracked-vehicle bench: takes vehicle parameters, slope\n"
          "profile and run control from DDS (docs/run-protocol.md), runs its CAN bus as the\n"
          "CANopen master of one drive and one torque-meter/encoder node (docs/can.md), and\n"
          "each control period computes the vehicle's target sprocket speed and makes the\n"
          "load motor follow it (PI + disturbance observer). Every cycle's sample goes to\n"
          "DDS (tb_station_samples); state, alarms and loop statistics to tb_station_status.\n"
          "\n"
          "Options:\n"
          "  --side left|right   which drive sprocket (required)\n"
          "  --config FILE       station file (deploy/stations/station.yaml); defaults apply\n"
          "                      without one\n"
          "  --can SPEC          this side's CAN bus: socketcan:IFNAME or udpbus:NAME\n"
          "  --rate-hz HZ        control rate, 100..5000 (refused above 60 %% CAN bus load)\n"
          "  --clock realtime|lockstep  lockstep: one period per SYNC exchange, no sleeping\n"
          "                      (tests, with tb-benchsim --clock lockstep)\n"
          "  --lockstep-pace master|free  lock-step only: master (default) runs cycles only\n"
          "                      as far as tb-master's time grant allows, so that a run is\n"
          "                      the same on any machine; free runs them at once (no\n"
          "                      master; docs/lockstep.md)\n"
          "  --domain N          DDS domain (default 0)\n"
          "  --partition NAME    DDS partition of the bench (default " TB_DEFAULT_PARTITION ")\n"
          "  --insecure          DDS without security: development only (also TB_INSECURE=1)\n"
          "  --duration-s S      stop after S seconds of station time\n"
          "  --sample-history-batches N  sample batches kept for a restarted recorder,\n"
          "                      10..100000 (default 1000: 10 s on the wall clock, 100 s of\n"
          "                      station time in lock-step); samples that leave it before\n"
          "                      the recorder committed them raise ALARM_RECORD_LOST\n"
          "  --no-rt             do not lock memory or ask for SCHED_FIFO\n"
          "  --quiet             no progress lines\n"
          "  --help, -h          this text\n"
          "  --version           the program's name and version\n"
          "\n"
          "Test only (tests/station; refused without --allow-test-faults, never on a bench):\n"
          "  --test-stall-writer-ms MS  the sample writer sleeps MS ms (1..60000) at the\n"
          "                      first sample of the first run, so that the sample ring\n"
          "                      overflows (counted, ALARM_RING_OVERFLOW)\n"
          "  --allow-test-faults  accept the --test-* options\n"
          "\n"
          "Network settings come from Cyclone XML in CYCLONEDDS_URI (deploy/cyclonedds/).\n"
          "Under systemd (Type=notify) it reports READY and feeds the watchdog.\n"
          "Exit status: 0 after --duration-s, 1 on errors, 2 on bad input, 128+signal.\n");
}

static void config_defaults(struct station_config *c)
{
  memset(c, 0, sizeof *c);
  c->side = tb_SIDE_LEFT;
  c->rate_hz = 1000.0;
  c->clock = CLOCK_REALTIME_MODE;
  snprintf(c->can_spec[0], sizeof c->can_spec[0], "udpbus:tb-left");
  snprintf(c->can_spec[1], sizeof c->can_spec[1], "udpbus:tb-right");
  c->bitrate_bps = 1e6;
  c->master_node = 1;
  c->drive_node = 5;
  c->sensor_node = 6;
  c->master_hb_ms = 50;
  c->drive_hb_ms = 50;
  c->sensor_hb_ms = 50;
  c->hb_timeout_ms = 200;
  c->rated_torque_nm = 5000.0;
  c->gear_ratio = 1.0;
  tb_stc_settings_default(&c->core);
  c->rt = (struct tb_rt_cfg){.lock_memory = true, .priority = 80, .cpu = -1};
  c->partition = TB_DEFAULT_PARTITION;
  c->lockstep_paced = true;
  c->sample_history_batches = TB_SAMPLE_HISTORY_S * TB_SAMPLE_BATCHES_PER_S;
}

/* ---- signals --------------------------------------------------------------------------- */

/* In the signal thread: the waitset wakes at once. */
static void wake_guard(void *arg, int signo)
{
  (void)arg;
  (void)signo;
  (void)dds_set_guardcondition(guard, true);
}

/* ---- DDS: run control and parameters ---------------------------------------------------- */

struct dds_side {
  dds_entity_t pp, rd_vehicle, rd_profile, rd_control, rd_grant, rd_estop, rd_recorder, wr_status,
      wr_samples, waitset;
  uint32_t last_cmd_seq;
  /* Lock-step pacing: the last command handled (posted, rejected or ignored; a configure
   * waiting for its parameters is not), the grant waiting for a command, and the hold
   * whose status was published. */
  uint32_t handled_seq;
  bool handled_any;
  tb_LockstepGrant grant;
  bool grant_pending;
  uint64_t status_mark;
  bool have_cmd;
  tb_RunControl pending; /* a configure waiting for its parameters */
  bool pending_configure;
  int64_t pending_since_ns;
  int next_slot;
  int configure_slot_posted; /* slot of the last CMD_CONFIGURE, -1 none */
  int64_t reject_t_ns;
  /* ALARM_RECORD_LOST of run record_run (docs/station.md): raised once, kept for the run */
  bool record_lost;
  char record_run[33];
  char record_text[96];
  int64_t record_t_ns;
};

static int post(struct station *st, const struct station_cmd *cmd)
{
  for (int i = 0; i < 100; i++) {
    if (tb_ring_push(&st->cmd_ring, cmd) == TB_OK)
      return 0;
    struct timespec ts = {.tv_sec = 0, .tv_nsec = 1000000};
    nanosleep(&ts, NULL);
  }
  fprintf(stderr, "tb-station: command queue full\n");
  return -1;
}

/* The latest sample of the instance with this key, or false. */
static bool read_by_key(dds_entity_t rd, void *key_sample, void *out)
{
  dds_instance_handle_t ih = dds_lookup_instance(rd, key_sample);
  if (ih == DDS_HANDLE_NIL)
    return false;
  void *samples[1] = {out};
  dds_sample_info_t info;
  int n = dds_read_instance(rd, samples, &info, 1, 1, ih);
  return n == 1 && info.valid_data;
}

static void reject(struct station *st, struct dds_side *d, uint32_t seq, const char *why)
{
  struct station_cmd cmd = {.kind = CMD_REJECT, .command_seq = seq};
  snprintf(cmd.text, sizeof cmd.text, "%s", why);
  (void)post(st, &cmd);
  d->reject_t_ns = tb_real_ns();
  fprintf(stderr, "tb-station %s: parameters rejected: %s\n", st->cfg.side_name, why);
}

/* Try to configure from the parameters named by rc; false while they have not arrived. */
static bool try_configure(struct station *st, struct dds_side *d, const tb_RunControl *rc)
{
  static tb_VehicleParams vkey, vp;
  static tb_SlopeProfile pkey, pp;
  memset(&vkey, 0, sizeof vkey);
  memset(&pkey, 0, sizeof pkey);
  memcpy(vkey.vehicle_id, rc->vehicle_id, sizeof vkey.vehicle_id);
  memcpy(pkey.profile_id, rc->profile_id, sizeof pkey.profile_id);
  memset(&vp, 0, sizeof vp);
  memset(&pp, 0, sizeof pp);
  bool have_v = read_by_key(d->rd_vehicle, &vkey, &vp);
  bool have_p = read_by_key(d->rd_profile, &pkey, &pp);
  if (!have_v || !have_p) {
    if (have_p)
      tb_SlopeProfile_free(&pp, DDS_FREE_CONTENTS);
    return false;
  }
  char why[200] = "";
  struct tb_veh_params params;
  double left_share = 0.5;
  static struct tb_veh_profile profile;
  int ret = tb_wire_vehicle_from_dds(&vp, &params, &left_share, why, sizeof why);
  if (ret == TB_OK)
    ret = tb_wire_profile_from_dds(&pp, params.contact_length_m, &profile, why, sizeof why);
  tb_SlopeProfile_free(&pp, DDS_FREE_CONTENTS);
  if (ret != TB_OK) {
    reject(st, d, rc->command_seq, why);
    return true;
  }
  /* Prepare the vehicle in a slot the control thread does not use. */
  struct station_snapshot snap;
  station_snapshot_read(st, &snap);
  int slot = snap.vehicle_slot_in_use[0] ? 1 : 0;
  double share = st->cfg.side == tb_SIDE_LEFT ? left_share : 1.0 - left_share;
  tb_stc_vehicle_release(&st->vehicle[slot]);
  ret = tb_stc_vehicle_prepare(&st->vehicle[slot], &st->core.cfg, &params, &profile, share, why,
                               sizeof why);
  if (ret != TB_OK) {
    reject(st, d, rc->command_seq, why);
    return true;
  }
  struct station_cmd cmd = {.kind = CMD_CONFIGURE, .command_seq = rc->command_seq, .slot = slot};
  (void)post(st, &cmd);
  d->configure_slot_posted = slot;
  if (!st->cfg.quiet)
    fprintf(stderr, "tb-station %s: configured vehicle %s (J_e share %.1f kg·m²), profile %s\n",
            st->cfg.side_name, rc->vehicle_id, share * params.equivalent_inertia_kgm2,
            rc->profile_id);
  return true;
}

static void handle_run_control(struct station *st, struct dds_side *d)
{
  tb_RunControl rc;
  void *samples[1] = {&rc};
  dds_sample_info_t info;
  while (dds_take(d->rd_control, samples, &info, 1, 1) == 1) {
    /* A command is taken once per command_seq, but an e-stop always: one that carries a
     * number already seen (a tbctl racing the master) must not be dropped. */
    if (!info.valid_data ||
        (d->have_cmd && rc.command_seq == d->last_cmd_seq && rc.command != tb_CMD_ESTOP))
      continue;
    d->have_cmd = true;
    d->last_cmd_seq = rc.command_seq;
    /* handled once this pass is through, unless a configure waits for its parameters */
    d->handled_seq = rc.command_seq;
    d->handled_any = true;
    const tb_SideCommand *sc = &rc.side[st->cfg.side];
    struct station_cmd cmd = {.command_seq = rc.command_seq};
    switch (rc.command) {
    case tb_CMD_IDLE: continue;
    case tb_CMD_CONFIGURE:
      d->pending = rc;
      d->pending_configure = !try_configure(st, d, &rc);
      d->pending_since_ns = tb_mono_ns();
      if (d->pending_configure)
        d->handled_seq = rc.command_seq - 1;
      continue;
    case tb_CMD_START:
      if ((unsigned)sc->mode > tb_MODE_INERTIA) {
        char why[96];
        snprintf(why, sizeof why, "run_control.side[%s].mode: %u is not a known mode (0..3)",
                 st->cfg.side_name, (unsigned)sc->mode);
        reject(st, d, rc.command_seq, why);
        continue;
      }
      cmd.kind = CMD_START;
      cmd.mode = (enum tb_stc_mode)sc->mode;
      cmd.torque_nm = sc->torque_setpoint_nm;
      cmd.inertia_kgm2 = sc->inertia_setpoint_kgm2;
      memcpy(cmd.run_id, rc.run_id, sizeof cmd.run_id);
      break;
    case tb_CMD_STOP: cmd.kind = CMD_STOP; break;
    case tb_CMD_ESTOP: cmd.kind = CMD_ESTOP; break;
    case tb_CMD_RESET: cmd.kind = CMD_RESET; break;
    default: {
      /* a long on the wire (idl/tb.idl): an unknown command reaches here and is refused */
      char why[96];
      snprintf(why, sizeof why, "run_control.command: %d is not a known command (0..5)",
               (int)rc.command);
      reject(st, d, rc.command_seq, why);
      continue;
    }
    }
    d->pending_configure = false;
    if (!st->cfg.quiet)
      fprintf(stderr, "tb-station %s: command %u (%d) run %s\n", st->cfg.side_name, rc.command_seq,
              (int)rc.command, rc.run_id);
    (void)post(st, &cmd);
  }
  /* Parameters may arrive after the command that names them (different topics). */
  if (d->pending_configure) {
    if (try_configure(st, d, &d->pending)) {
      d->pending_configure = false;
      d->handled_seq = d->pending.command_seq;
    } else if (tb_mono_ns() - d->pending_since_ns > 3000000000LL) {
      char why[160];
      snprintf(why, sizeof why, "vehicle '%s' or profile '%s' not received within 3 s",
               d->pending.vehicle_id, d->pending.profile_id);
      reject(st, d, d->pending.command_seq, why);
      d->pending_configure = false;
      d->handled_seq = d->pending.command_seq;
    }
  }
  dds_liveliness_changed_status_t live;
  if (dds_get_liveliness_changed_status(d->rd_control, &live) == DDS_RETCODE_OK) {
    atomic_store(&st->master_alive, live.alive_count > 0);
    if (live.alive_count > 0)
      atomic_store(&st->master_seen, true);
  }
}

/* tb_estop: every sample is an e-stop at once (its own topic, every sample kept: a start
 * published in the same instant cannot overwrite it as on the one run-control instance). */
static void handle_estop(struct station *st, struct dds_side *d)
{
  tb_EStop e;
  void *samples[1] = {&e};
  dds_sample_info_t info;
  while (dds_take(d->rd_estop, samples, &info, 1, 1) == 1) {
    if (!info.valid_data)
      continue;
    struct station_cmd cmd = {.kind = CMD_ESTOP, .command_seq = d->last_cmd_seq};
    fprintf(stderr, "tb-station %s: e-stop from %.64s\n", st->cfg.side_name, e.source);
    (void)post(st, &cmd);
  }
}

/* Lock-step pacing: the newest grant goes to the control thread once every command it
 * names has been handed over (commands and grants come on two topics, in any order). */
static void handle_grant(struct station *st, struct dds_side *d)
{
  tb_LockstepGrant g;
  void *samples[1] = {&g};
  dds_sample_info_t info;
  while (dds_take(d->rd_grant, samples, &info, 1, 1) == 1)
    if (info.valid_data) {
      d->grant = g;
      d->grant_pending = true;
    }
  if (!d->grant_pending)
    return;
  bool commands_in = d->grant.command_seq == 0 ||
                     (d->handled_any && (int32_t)(d->handled_seq - d->grant.command_seq) >= 0);
  if (!commands_in)
    return;
  d->grant_pending = false;
  atomic_store(&st->grant_until, d->grant.until_cycle);
  sem_post(&st->grant_sem);
}

/* The record of this side's run (docs/station.md): what the recorders acknowledge (their
 * status: committed, gaps) against what has left the writer's durable history. */
static void check_record(struct station *st, struct dds_side *d)
{
  struct station_snapshot s;
  station_snapshot_read(st, &s);
  if (strcmp(d->record_run, s.run_id) != 0) { /* a new run: a new record */
    d->record_lost = false;
    copy_text(d->record_run, sizeof d->record_run, s.run_id);
  }
  if (d->record_lost || !s.run_id[0])
    return;
  struct tb_sth_ack ack = {0};
  void *samples[16] = {NULL};
  dds_sample_info_t infos[16];
  int n = dds_read(d->rd_recorder, samples, infos, 16, 16);
  int k = (int)st->cfg.side;
  for (int i = 0; i < n; i++) {
    const tb_RecorderStatus *r = samples[i];
    if (!infos[i].valid_data)
      continue;
    bool alive = infos[i].instance_state == DDS_IST_ALIVE;
    bool mine = strcmp(r->side_run_id[k], s.run_id) == 0;
    if (!alive && !mine)
      continue; /* a recorder gone before this run: not this run's */
    ack.matched = 1;
    if (!ack.recorder[0] || (mine && !ack.reported))
      copy_text(ack.recorder, sizeof ack.recorder, r->recorder_id);
    if (mine && (!ack.reported || r->committed_until_seq[k] > ack.committed_until)) {
      ack.reported = 1;
      ack.committed_until = r->committed_until_seq[k];
      ack.gaps = r->side_gaps[k];
      ack.missing = r->side_missing[k];
      copy_text(ack.recorder, sizeof ack.recorder, r->recorder_id);
    }
  }
  if (n > 0)
    dds_return_loan(d->rd_recorder, samples, n);
  pthread_mutex_lock(&st->hist_lock);
  bool same_run = strcmp(st->hist.run_id, s.run_id) == 0;
  int lost = same_run && tb_sth_record_lost(&st->hist, &ack, d->record_text, sizeof d->record_text);
  pthread_mutex_unlock(&st->hist_lock);
  if (lost) {
    d->record_lost = true;
    d->record_t_ns = tb_real_ns();
    fprintf(stderr, "tb-station %s: ALARM_RECORD_LOST run %s: %s\n", st->cfg.side_name, s.run_id,
            d->record_text);
  }
}

static void publish_status(struct station *st, struct dds_side *d)
{
  struct station_snapshot s;
  station_snapshot_read(st, &s);
  struct tb_wire_status ws = {.side = st->cfg.side,
                              .state = s.state,
                              .mode = s.mode,
                              .command_seq = s.command_seq,
                              .setpoint_rejected = s.setpoint_rejected,
                              .now_real_ns = tb_real_ns(),
                              .reject_t_real_ns = d->reject_t_ns,
                              .control_rate_hz = st->cfg.rate_hz,
                              .cycles = s.cycles,
                              .overruns = s.overruns,
                              .latency_p99_ns = s.latency_p99_ns,
                              .latency_max_ns = s.latency_max_ns,
                              .cycle_time_max_ns = s.cycle_time_max_ns,
                              .samples_published = atomic_load(&st->samples_published),
                              .ring_overflows = s.ring_overflows,
                              .can = s.can,
                              .lockstep_paced =
                                  st->cfg.clock == CLOCK_LOCKSTEP && st->cfg.lockstep_paced,
                              .lockstep_held = s.lockstep_held,
                              .lockstep_cycle = s.lockstep_cycle,
                              .run_samples = s.run_samples};
  snprintf(ws.run_id, sizeof ws.run_id, "%s", s.run_id);
  snprintf(ws.message, sizeof ws.message, "%s", s.message);
  memcpy(ws.alarm_action, s.alarm_action, sizeof ws.alarm_action);
  memcpy(ws.alarm_t_real_ns, s.alarm_t_real_ns, sizeof ws.alarm_t_real_ns);
  tb_Alarm alarms[TB_WIRE_STATUS_ALARMS_MAX];
  tb_StationStatus out;
  /* TB_ENOSPC: more alarms than the IDL holds; the first ones are sent. */
  int ret = tb_wire_status_to_dds(&ws, alarms, TB_WIRE_STATUS_ALARMS_MAX, &out);
  if (ret != TB_OK && ret != TB_ENOSPC) {
    fprintf(stderr, "tb-station: status: %s\n", tb_strerror(ret));
    return;
  }
  /* ALARM_RECORD_LOST is the main thread's (check_record), not the control thread's */
  uint32_t n = out.alarms._length;
  if (d->record_lost && strcmp(d->record_run, s.run_id) == 0 && n < TB_WIRE_STATUS_ALARMS_MAX) {
    alarms[n] = (tb_Alarm){
        .code = tb_ALARM_RECORD_LOST, .severity = tb_SEV_WARN, .t_real_ns = d->record_t_ns};
    copy_text(alarms[n].text, sizeof alarms[n].text, d->record_text);
    out.alarms._length = out.alarms._maximum = n + 1;
  }
  pthread_mutex_lock(&st->hist_lock);
  if (strcmp(st->hist.run_id, s.run_id) == 0) {
    out.history_first_seq = tb_sth_first_seq(&st->hist);
    out.history_samples = tb_sth_capacity(&st->hist);
  }
  pthread_mutex_unlock(&st->hist_lock);
  dds_return_t rc = dds_write(d->wr_status, &out);
  if (rc != DDS_RETCODE_OK)
    fprintf(stderr, "tb-station: status: %s\n", dds_strretcode(rc));
}

static int dds_setup(struct station *st, struct dds_side *d)
{
  d->pp = tb_topic_participant(st->cfg.domain,
                               st->cfg.side == tb_SIDE_LEFT ? "station-left" : "station-right");
  if (d->pp < 0)
    return -1;
  guard = dds_create_guardcondition(d->pp);
  d->waitset = dds_create_waitset(d->pp);
  dds_entity_t sub = tb_topic_subscriber(d->pp, st->cfg.partition);
  dds_entity_t pub = tb_topic_publisher(d->pp, st->cfg.partition);
  if (guard < 0 || d->waitset < 0 || sub < 0 || pub < 0)
    return -1;
  const enum tb_topic in_topics[] = {TB_TOPIC_VEHICLE_PARAMS, TB_TOPIC_SLOPE_PROFILE,
                                     TB_TOPIC_RUN_CONTROL};
  dds_entity_t *in_readers[] = {&d->rd_vehicle, &d->rd_profile, &d->rd_control};
  for (int i = 0; i < 3; i++) {
    dds_qos_t *qos = tb_topic_qos(in_topics[i]);
    dds_entity_t t = tb_topic_create(d->pp, in_topics[i]);
    /* Every run-control sample is kept until taken: two commands in quick succession (an
     * e-stop and the master's stop after it) must not overwrite each other in this reader,
     * whatever the writer keeps for late joiners (its last one). */
    if (in_topics[i] == TB_TOPIC_RUN_CONTROL)
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    *in_readers[i] = dds_create_reader(sub, t, qos, NULL);
    dds_delete_qos(qos);
    if (*in_readers[i] < 0)
      return -1;
    /* Only run control wakes the loop: it is taken, so its condition clears. The parameters
     * are read (kept, durable), and an ANY_STATE condition on them stayed triggered and made
     * the loop spin; a configure waiting for them retries every pass (20 ms at most). */
    if (in_topics[i] != TB_TOPIC_RUN_CONTROL)
      continue;
    dds_entity_t cond = dds_create_readcondition(*in_readers[i], DDS_ANY_STATE);
    if (cond < 0 || dds_waitset_attach(d->waitset, cond, i) < 0)
      return -1;
  }
  dds_qos_t *eq = tb_topic_qos(TB_TOPIC_ESTOP);
  d->rd_estop = dds_create_reader(sub, tb_topic_create(d->pp, TB_TOPIC_ESTOP), eq, NULL);
  dds_delete_qos(eq);
  dds_entity_t econd = d->rd_estop < 0 ? -1 : dds_create_readcondition(d->rd_estop, DDS_ANY_STATE);
  if (econd < 0 || dds_waitset_attach(d->waitset, econd, 12) < 0)
    return -1;
  dds_qos_t *gq = tb_topic_qos(TB_TOPIC_LOCKSTEP_GRANT);
  d->rd_grant = dds_create_reader(sub, tb_topic_create(d->pp, TB_TOPIC_LOCKSTEP_GRANT), gq, NULL);
  dds_delete_qos(gq);
  if (d->rd_grant < 0)
    return -1;
  dds_entity_t gcond = dds_create_readcondition(d->rd_grant, DDS_ANY_STATE);
  st->wake_guard = dds_create_guardcondition(d->pp);
  if (gcond < 0 || dds_waitset_attach(d->waitset, gcond, 10) < 0 || st->wake_guard < 0 ||
      dds_waitset_attach(d->waitset, st->wake_guard, 11) < 0)
    return -1;
  /* The recorders' status: their acknowledgement of this side's samples (check_record). */
  dds_qos_t *rq = tb_topic_qos(TB_TOPIC_RECORDER_STATUS);
  d->rd_recorder =
      dds_create_reader(sub, tb_topic_create(d->pp, TB_TOPIC_RECORDER_STATUS), rq, NULL);
  dds_delete_qos(rq);
  if (d->rd_recorder < 0)
    return -1;
  const enum tb_topic out_topics[] = {TB_TOPIC_STATION_STATUS, TB_TOPIC_STATION_SAMPLES};
  dds_entity_t *writers[] = {&d->wr_status, &d->wr_samples};
  for (int i = 0; i < 2; i++) {
    dds_qos_t *qos = tb_topic_qos(out_topics[i]);
    dds_entity_t t = tb_topic_create(d->pp, out_topics[i]);
    if (out_topics[i] == TB_TOPIC_STATION_SAMPLES) /* the history a recorder catches up from */
      tb_topic_qos_set_history(qos, DDS_HISTORY_KEEP_LAST, (int32_t)st->cfg.sample_history_batches);
    *writers[i] = dds_create_writer(pub, t, qos, NULL);
    dds_delete_qos(qos);
    if (*writers[i] < 0)
      return -1;
  }
  return dds_waitset_attach(d->waitset, guard, -1) < 0 ? -1 : 0;
}

static int parse_options(int argc, char **argv, struct station_config *c, const char **config,
                         const char **can, bool *no_rt, double *rate, int *clock)
{
  bool allow_test_faults = false;
  static const struct option longopts[] = {{"side", required_argument, NULL, 's'},
                                           {"config", required_argument, NULL, 'c'},
                                           {"can", required_argument, NULL, 'b'},
                                           {"rate-hz", required_argument, NULL, 'r'},
                                           {"clock", required_argument, NULL, 'k'},
                                           {"domain", required_argument, NULL, 'D'},
                                           {"partition", required_argument, NULL, 'p'},
                                           {"duration-s", required_argument, NULL, 't'},
                                           {"no-rt", no_argument, NULL, 'n'},
                                           {"quiet", no_argument, NULL, 'q'},
                                           {"help", no_argument, NULL, 'h'},
                                           {"test-stall-writer-ms", required_argument, NULL, 'W'},
                                           {"allow-test-faults", no_argument, NULL, 'A'},
                                           {"lockstep-pace", required_argument, NULL, 'P'},
                                           {"sample-history-batches", required_argument, NULL, 'H'},
                                           TB_SVC_OPTION_VERSION,
                                           TB_TOPIC_OPTION_INSECURE,
                                           {NULL, 0, NULL, 0}};
  int opt;
  bool side_given = false;
  while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (opt) {
    case 's':
      if (strcmp(optarg, "left") == 0)
        c->side = tb_SIDE_LEFT;
      else if (strcmp(optarg, "right") == 0)
        c->side = tb_SIDE_RIGHT;
      else {
        fprintf(stderr, "tb-station: --side: '%s' is not left or right\n", optarg);
        return 2;
      }
      side_given = true;
      break;
    case 'c': *config = optarg; break;
    case 'b': *can = optarg; break;
    case 'r':
      if (tb_cli_double("tb-station", "--rate-hz", optarg, 100, 5000, rate) != TB_OK)
        return 2;
      break;
    case 'k':
      if (strcmp(optarg, "realtime") == 0)
        *clock = CLOCK_REALTIME_MODE;
      else if (strcmp(optarg, "lockstep") == 0)
        *clock = CLOCK_LOCKSTEP;
      else {
        fprintf(stderr, "tb-station: --clock: '%s' is not realtime or lockstep\n", optarg);
        return 2;
      }
      break;
    case 'D': {
      long v;
      if (tb_cli_long("tb-station", "--domain", optarg, 0, 230, &v) != TB_OK)
        return 2;
      c->domain = (dds_domainid_t)v;
      break;
    }
    case 'p': c->partition = optarg; break;
    case 't':
      if (tb_cli_double("tb-station", "--duration-s", optarg, 1e-3, 1e7, &c->duration_s) != TB_OK)
        return 2;
      break;
    case 'n': *no_rt = true; break;
    case 'q': c->quiet = true; break;
    case 'W': {
      long v;
      if (tb_cli_long("tb-station", "--test-stall-writer-ms", optarg, 1, 60000, &v) != TB_OK)
        return 2;
      c->test_writer_stall_ms = (uint32_t)v;
      break;
    }
    case 'A': allow_test_faults = true; break;
    case 'H': {
      long v;
      if (tb_cli_long("tb-station", "--sample-history-batches", optarg, 10, 100000, &v) != TB_OK)
        return 2;
      c->sample_history_batches = (uint32_t)v;
      break;
    }
    case 'P':
      if (strcmp(optarg, "master") == 0 || strcmp(optarg, "free") == 0)
        c->lockstep_paced = strcmp(optarg, "master") == 0;
      else {
        fprintf(stderr, "tb-station: --lockstep-pace: '%s' is not master or free\n", optarg);
        return 2;
      }
      break;
    case 'h': usage(stdout); return 1;
    case TB_SVC_OPT_VERSION: (void)tb_svc_print_version("tb-station"); return 1;
    case TB_TOPIC_OPT_INSECURE: tb_topic_set_insecure(); break;
    default: usage(stderr); return 2;
    }
  }
  if (!side_given) {
    fprintf(stderr, "tb-station: --side left|right is required (see --help)\n");
    return 2;
  }
  if (optind < argc) {
    fprintf(stderr, "tb-station: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  if (c->test_writer_stall_ms > 0 && !allow_test_faults) {
    fprintf(stderr, "tb-station: --test-stall-writer-ms is a test-only fault (it makes the "
                    "sample ring overflow): refused without --allow-test-faults\n");
    return 2;
  }
  return 0;
}

int main(int argc, char **argv)
{
  static struct station st;
  config_defaults(&st.cfg);
  const char *config = NULL, *can = NULL;
  bool no_rt = false;
  double rate = 0;
  int clock = -1;
  int rc = parse_options(argc, argv, &st.cfg, &config, &can, &no_rt, &rate, &clock);
  if (rc != 0)
    return rc == 1 ? 0 : rc;
  tb_Side side = st.cfg.side;
  double duration = st.cfg.duration_s;
  bool quiet = st.cfg.quiet;
  const char *partition = st.cfg.partition;
  dds_domainid_t domain = st.cfg.domain;
  uint32_t test_writer_stall_ms = st.cfg.test_writer_stall_ms;
  bool lockstep_paced = st.cfg.lockstep_paced;
  uint32_t history_batches = st.cfg.sample_history_batches;
  char err[512] = "";
  if (config && station_config_load(&st.cfg, config, err, sizeof err) != TB_OK) {
    fprintf(stderr, "tb-station: %s\n", err);
    return 2;
  }
  /* The command line wins over the file. */
  st.cfg.side = side;
  st.cfg.side_name = tb_svc_name(TB_SVC_NAMES_SIDE, (int)side);
  st.cfg.duration_s = duration;
  st.cfg.quiet = quiet;
  st.cfg.partition = partition;
  st.cfg.domain = domain;
  st.cfg.test_writer_stall_ms = test_writer_stall_ms;
  st.cfg.lockstep_paced = lockstep_paced;
  st.cfg.sample_history_batches = history_batches;
  if (can)
    snprintf(st.cfg.can_spec[side], sizeof st.cfg.can_spec[side], "%s", can);
  if (rate > 0)
    st.cfg.rate_hz = rate;
  if (clock >= 0)
    st.cfg.clock = (enum station_clock)clock;
  if (no_rt)
    st.cfg.rt = (struct tb_rt_cfg){.lock_memory = false, .priority = 0, .cpu = -1};

  st.hist_ring = calloc(st.cfg.sample_history_batches, sizeof *st.hist_ring);
  if (!st.hist_ring || pthread_mutex_init(&st.hist_lock, NULL) != 0 ||
      tb_sth_init(&st.hist, st.hist_ring, st.cfg.sample_history_batches) != TB_OK) {
    fprintf(stderr, "tb-station: out of memory for the sample history\n");
    free(st.hist_ring);
    return 1;
  }
  if (sem_init(&st.grant_sem, 0, 0) != 0 || sem_init(&st.writer_sem, 0, 0) != 0) {
    fprintf(stderr, "tb-station: sem_init: %s\n", strerror(errno));
    return 1;
  }
  /* Set up in dependency order: control (CAN, CANopen, core), DDS, threads. */
  struct dds_side d = {.configure_slot_posted = -1};
  int exit_code = 1;
  int ret = station_control_setup(&st, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-station %s: %s\n", st.cfg.side_name, err);
    exit_code = ret == TB_ERANGE || ret == TB_EINVAL ? 2 : 1;
    goto out_can; /* what the set-up opened before it failed */
  }
  int perr = 0;
  if (tb_svc_sig_block(&stop_sig, &perr) != TB_OK) { /* before DDS starts its threads */
    fprintf(stderr, "tb-station: pthread_sigmask: %s\n", strerror(perr));
    goto out_can;
  }
  if (dds_setup(&st, &d) != 0) {
    fprintf(stderr, "tb-station %s: DDS set-up failed on domain %d\n", st.cfg.side_name,
            (int)st.cfg.domain);
    goto out_dds; /* the participant holds whatever was created */
  }
  pthread_t t_ctl, t_wr;
  struct station_writer_args wa = {.st = &st, .writer = d.wr_samples};
  if (tb_svc_sig_start(&stop_sig, wake_guard, NULL, &perr) != TB_OK) {
    fprintf(stderr, "tb-station: pthread_create: %s\n", strerror(perr));
    goto out_dds;
  }
  if ((perr = pthread_create(&t_wr, NULL, station_writer_thread, &wa)) != 0) {
    fprintf(stderr, "tb-station: pthread_create: %s\n", strerror(perr));
    goto out_sig;
  }
  /* The control thread asks for its real-time settings itself when it starts. */
  if ((perr = pthread_create(&t_ctl, NULL, station_control_thread, &st)) != 0) {
    fprintf(stderr, "tb-station: pthread_create: %s\n", strerror(perr));
    atomic_store(&st.stop, true);
    goto out_writer;
  }
  if (!st.cfg.quiet)
    fprintf(stderr, "tb-station %s: running at %g Hz (%s clock) on %s, domain %d partition %s\n",
            st.cfg.side_name, st.cfg.rate_hz,
            st.cfg.clock == CLOCK_LOCKSTEP ? "lock-step" : "real-time",
            st.cfg.can_spec[st.cfg.side], (int)st.cfg.domain, st.cfg.partition);
  if (st.cfg.test_writer_stall_ms > 0) /* even with --quiet: this is no bench set-up */
    fprintf(stderr,
            "tb-station %s: TEST FAULT armed: the sample writer will stall for %u ms at the "
            "first run (--test-stall-writer-ms); not for a bench\n",
            st.cfg.side_name, st.cfg.test_writer_stall_ms);
  /* systemd: READY once the CANopen start-up is through (the bus runs), and the watchdog fed
   * only while the control thread makes progress: its cycle count moved since the last
   * feed, or it holds at a lock-step grant (waiting for tb-master is no hang). */
  bool ready_sent = false;
  uint64_t watchdog_us = 0, fed_cycles = UINT64_MAX;
  bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0;
  int64_t last_status = 0, last_progress = tb_mono_ns();
  exit_code = 0;
  while (!atomic_load(&st.stop) && tb_svc_sig_signo(&stop_sig) == 0) {
    dds_attach_t trig[4];
    (void)dds_waitset_wait(d.waitset, trig, 4, DDS_MSECS(20));
    (void)dds_take_guardcondition(st.wake_guard, &(bool){false});
    handle_estop(&st, &d);
    handle_run_control(&st, &d);
    handle_grant(&st, &d);
    int64_t now = tb_mono_ns();
    uint64_t flushed = atomic_load(&st.flushed_mark);
    bool hold_news = flushed != 0 && flushed != d.status_mark;
    if (hold_news || now - last_status >= TB_STATUS_PERIOD_NS) {
      d.status_mark = flushed;
      check_record(&st, &d);
      publish_status(&st, &d);
      last_status = now;
      struct station_snapshot s;
      station_snapshot_read(&st, &s);
      if (!ready_sent && s.bus_running) {
        sd_notify(0, "READY=1");
        ready_sent = true;
      }
      if (watchdog && (s.cycles != fed_cycles || s.lockstep_held)) {
        sd_notify(0, "WATCHDOG=1");
        fed_cycles = s.cycles;
      }
    }
    if (!st.cfg.quiet && now - last_progress >= 2000000000LL) {
      struct station_snapshot s;
      station_snapshot_read(&st, &s);
      fprintf(stderr,
              "tb-station %s: %s, %" PRIu64 " cycles, %" PRIu64 " overruns, latency p99 %" PRId64
              " us, %" PRIu64 " samples published, %" PRIu64 " failed calls\n",
              st.cfg.side_name, tb_st_state_name(s.state), s.cycles, s.overruns,
              s.latency_p99_ns / 1000, (uint64_t)atomic_load(&st.samples_published), s.call_errors);
      last_progress = now;
    }
  }
  sd_notify(0, "STOPPING=1");
  atomic_store(&st.stop, true);
  pthread_join(t_ctl, NULL);
out_writer:
  pthread_join(t_wr, NULL);
  /* Everything written is acknowledged by the readers before the participant goes. */
  (void)dds_wait_for_acks(d.wr_samples, DDS_SECS(5));
  publish_status(&st, &d);
out_sig:
  tb_svc_sig_stop(&stop_sig);
out_dds:
  if (d.pp > 0)
    dds_delete(d.pp);
out_can:
  for (int k = 0; k < 2; k++)
    tb_stc_vehicle_release(&st.vehicle[k]);
  tb_can_close(&st.can);
  free(st.sample_storage);
  free(st.hist_ring);
  return tb_svc_sig_exit_code(&stop_sig, exit_code); /* 128 + signo after a stop signal */
}
