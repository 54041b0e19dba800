/* SPDX-License-Identifier: Apache-2.0 */
/* The station's control thread: one fixed-rate cycle of CAN receive, commands, the core
 * (safety, model, controller), CANopen transmit (RPDO + SYNC) and the sample record.
 * Nothing here allocates, takes a contended lock, logs or calls DDS. */
#include <errno.h>
#include <sys/resource.h>
#include <unistd.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "station.h"

#define CMDS_MAX                 16
#define LOCKSTEP_WAIT_NS         2000000000LL
#define LOCKSTEP_MISSING_WAIT_NS 10000000LL

/* Calls whose failure the cycle cannot act on at once are counted with the cycle's own
 * (tb_stc_cycle.call_errors, in the snapshot and the progress line); the safety monitor acts
 * on their consequences. */
#define CHECK(st, expr)                                                                            \
  do {                                                                                             \
    if ((expr) < 0)                                                                                \
      (st)->cyc.call_errors++;                                                                     \
  } while (0)

static void snapshot_begin(struct station *st)
{
  atomic_fetch_add_explicit(&st->snap_seq, 1, memory_order_acq_rel);
  atomic_thread_fence(memory_order_release);
}

static void snapshot_end(struct station *st)
{
  atomic_thread_fence(memory_order_release);
  atomic_fetch_add_explicit(&st->snap_seq, 1, memory_order_acq_rel);
}

void station_snapshot_read(struct station *st, struct station_snapshot *out)
{
  for (;;) {
    uint32_t a = atomic_load_explicit(&st->snap_seq, memory_order_acquire);
    if (a & 1u)
      continue;
    atomic_thread_fence(memory_order_acquire);
    memcpy(out, &st->snap, sizeof *out);
    atomic_thread_fence(memory_order_acquire);
    if (atomic_load_explicit(&st->snap_seq, memory_order_acquire) == a)
      return;
  }
}

int station_control_setup(struct station *st, char *err, size_t len)
{
  const struct station_config *c = &st->cfg;
  double load = 0.0;
  if (tb_co_bus_load(c->rate_hz, c->bitrate_bps, c->master_hb_ms * 1e-3, &load) != TB_OK ||
      load > TB_CO_BUS_LOAD_MAX) {
    snprintf(err, len,
             "control_rate_hz: %g Hz needs %.1f %% of the %g bit/s CAN bus (allowed up to %.0f "
             "%%; see docs/can.md)",
             c->rate_hz, 100.0 * load, c->bitrate_bps, 100.0 * TB_CO_BUS_LOAD_MAX);
    return TB_ERANGE;
  }
  double dt = 1.0 / c->rate_hz;
  struct tb_stc_cfg sc;
  tb_stc_settings_apply(&c->core, dt, &sc);
  char why[200] = "";
  int ret = tb_stc_init(&st->core, &sc, why, sizeof why);
  if (ret != TB_OK) {
    snprintf(err, len, "station configuration: %s", why);
    return ret;
  }
  struct tb_co_master_cfg mc = {
      .master_node_id = c->master_node,
      .drive_node_id = c->drive_node,
      .sensor_node_id = c->sensor_node,
      .sync_period_ns = (int64_t)llround(1e9 * dt),
      .master_hb_ms = c->master_hb_ms,
      .drive_hb_ms = c->drive_hb_ms,
      .sensor_hb_ms = c->sensor_hb_ms,
      .drive_hb_timeout_ms = c->hb_timeout_ms,
      .sensor_hb_timeout_ms = c->hb_timeout_ms,
      .drive_master_timeout_ms = c->hb_timeout_ms,
      .sdo_timeout_ns = 100000000,
      .sdo_retries = 3,
      .boot_timeout_ns = 5000000000LL,
      .rated_torque_nm = c->rated_torque_nm,
      .gear_ratio = c->gear_ratio,
      .mode = TB_CO402_MODE_CST,
      .bitrate_bps = c->bitrate_bps,
  };
  ret = tb_co_master_init(&st->co, &mc, why, sizeof why);
  if (ret != TB_OK) {
    snprintf(err, len, "CANopen master: %s", why);
    return ret;
  }
  ret = tb_stc_cycle_init(&st->cyc, &st->core, &st->co, dt);
  if (ret != TB_OK) {
    snprintf(err, len, "station cycle: %s", tb_strerror(ret));
    return ret;
  }
  char canerr[200] = "";
  struct tb_can_opts opts = {.bitrate_bps = (uint32_t)c->bitrate_bps,
                             .rx_queue_frames = 4096,
                             .errbuf = canerr,
                             .errbuf_len = sizeof canerr};
  ret = tb_can_open(&st->can, c->can_spec[c->side], &opts);
  if (ret != TB_OK) {
    snprintf(err, len, "CAN bus '%s': %s", c->can_spec[c->side],
             canerr[0] ? canerr : tb_strerror(ret));
    return ret;
  }
  /* Two seconds of samples between the control and the writer thread. */
  size_t cap = 1;
  while ((double)cap < 2.0 * c->rate_hz)
    cap <<= 1;
  st->sample_storage = calloc(cap, sizeof *st->sample_storage);
  if (!st->sample_storage ||
      tb_ring_init(&st->sample_ring, st->sample_storage, cap, sizeof(struct station_record)) ||
      tb_ring_init(&st->cmd_ring, st->cmd_storage, 16, sizeof(struct station_cmd))) {
    snprintf(err, len, "out of memory for the sample ring");
    return TB_ENOMEM;
  }
  return TB_OK;
}

/* A command from the main thread in the cycle's form (the vehicle slot as a pointer). */
static void to_cycle_command(struct station *st, const struct station_cmd *in,
                             struct tb_stc_command *out)
{
  static const enum tb_stc_cmd_kind kinds[] = {
      [CMD_CONFIGURE] = TB_STC_CMD_CONFIGURE, [CMD_REJECT] = TB_STC_CMD_REJECT,
      [CMD_START] = TB_STC_CMD_START,         [CMD_STOP] = TB_STC_CMD_STOP,
      [CMD_ESTOP] = TB_STC_CMD_ESTOP,         [CMD_RESET] = TB_STC_CMD_RESET};
  *out =
      (struct tb_stc_command){.kind = kinds[in->kind],
                              .command_seq = in->command_seq,
                              .vehicle = in->kind == CMD_CONFIGURE ? &st->vehicle[in->slot] : NULL,
                              .mode = in->mode,
                              .torque_nm = in->torque_nm,
                              .inertia_kgm2 = in->inertia_kgm2};
  memcpy(out->run_id, in->run_id, sizeof out->run_id);
  memcpy(out->text, in->text, sizeof out->text);
}

/* One received frame: a lock-step step marker is counted (pacing), the rest is the cycle's. */
static void take_frame(struct station *st, const struct tb_can_rx *rx, int64_t t_co,
                       uint64_t *marks)
{
  if (rx->flags & TB_CAN_RX_ERROR)
    return;
  if (tb_can_lockstep_mark(&rx->frame, NULL))
    (*marks)++;
  else
    tb_stc_cycle_rx(&st->cyc, &rx->frame, t_co);
}

/* Lock-step: after a SYNC, wait for the simulator's step marker, which comes behind
 * everything that step produced: whether both TPDOs came is then known by station time
 * (docs/lockstep.md). Without a marker (no simulator, both ends bus-off) the wait ends after
 * wait_ns of real time, or as soon as both TPDOs are in. */
static bool await_step(struct station *st, int64_t t_co, int64_t wait_ns, uint64_t *marks)
{
  struct tb_co_master_status ms;
  const uint64_t marks0 = *marks;
  int64_t deadline = tb_mono_ns() + wait_ns;
  for (;;) {
    tb_co_master_status(&st->co, &ms);
    bool both = ms.drive_pdo_t_ns == t_co && ms.sensor_pdo_t_ns == t_co;
    if (*marks > marks0)
      return both;
    if (both && *marks == 0)
      return true; /* a bench without markers (the frames are all there is) */
    if (atomic_load(&st->stop))
      return false;
    int64_t left = deadline - tb_mono_ns();
    if (left <= 0)
      return false;
    if (tb_can_wait(st->can, left > 100000000 ? 100000000 : left) != TB_OK)
      continue;
    struct tb_can_rx rx;
    while (tb_can_recv(st->can, &rx) == TB_OK)
      take_frame(st, &rx, t_co, marks);
  }
}

/* Lock-step pacing: hold before the next SYNC cycle until tb-master grants it. The writer is
 * told to flush (the master counts the samples before it grants more), and the snapshot says
 * where the station holds. Before any master the station holds (no time passes, so the first
 * run starts from the same state on any machine); once its master is gone it runs on freely,
 * so that its master-lost reaction and the drive's disable play out. */
static void await_grant(struct station *st, uint64_t ls_cycle)
{
  if (ls_cycle < atomic_load(&st->grant_until))
    return;
  snapshot_begin(st);
  st->snap.lockstep_held = true;
  st->snap.lockstep_cycle = ls_cycle;
  st->snap.bus_running = true; /* a hold comes only with the bus running */
  snapshot_end(st);
  atomic_store(&st->hold_mark, ls_cycle + 1);
  sem_post(&st->writer_sem);
  while (ls_cycle >= atomic_load(&st->grant_until) && !atomic_load(&st->stop)) {
    if (atomic_load(&st->master_seen) && !atomic_load(&st->master_alive))
      break;
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_nsec += 50000000;
    if (until.tv_nsec >= 1000000000) {
      until.tv_sec++;
      until.tv_nsec -= 1000000000;
    }
    (void)sem_timedwait(&st->grant_sem, &until);
  }
  atomic_store(&st->hold_mark, 0);
  snapshot_begin(st);
  st->snap.lockstep_held = false;
  snapshot_end(st);
}

/* The control thread's own state between cycles: pacing, statistics, lock-step waits. */
struct ctl_loop {
  int64_t period_ns;
  struct tb_periodic per;
  struct tb_hist lat_hist, cyc_hist;
  int64_t t0, t_co, lat;
  uint64_t cycles, last_overruns, last_ring_overflows, lockstep_timeouts;
  /* Lock-step wait for the TPDOs: 2 s, and 10 ms while they keep missing (a silent node),
   * so that a lost node is found after its heartbeat timeout in cycles, not 2 s a cycle.
   * Until the first answer the wait stays 2 s: the simulator waits for the other station. */
  int64_t tpdo_wait_ns;
  bool tpdos_seen;
  uint32_t cycle_max;
  bool bus_off;
  struct tb_can_stats can_stats;
  uint64_t ls_cycle, run_samples, marks;
};

/* Real-time set-up of this thread; what is not permitted is a warning, not an error.
 * In lock-step the thread keeps the normal priority: its speed is bound by wake-ups,
 * and at nice 10 two busy loops beside it slowed a run to 0.1x of real time (with
 * pacing no DDS delay can change a lock-step verdict; docs/lockstep.md).
 * (Printing here is before the first cycle.) @return false when the timer fails. */
static bool loop_setup(struct station *st, struct ctl_loop *L)
{
  const struct station_config *c = &st->cfg;
  *L = (struct ctl_loop){.period_ns = (int64_t)llround(1e9 / c->rate_hz),
                         .tpdo_wait_ns = LOCKSTEP_WAIT_NS};
  tb_hist_init(&L->lat_hist);
  tb_hist_init(&L->cyc_hist);
  char warn[512] = "";
  if (tb_rt_setup(&c->rt, warn, sizeof warn) != TB_OK)
    fprintf(stderr, "tb-station %s: realtime.cpu %d does not exist; not pinned\n", c->side_name,
            c->rt.cpu);
  else if (warn[0] && !c->quiet)
    fprintf(stderr, "tb-station %s: warning: %s", c->side_name, warn);
  if (tb_periodic_init(&L->per, L->period_ns) != TB_OK)
    return false;
  L->t0 = tb_mono_ns();
  return true;
}

/* The cycle's sample into the ring for the writer thread. Lock-step has no deadline: wait
 * for the writer rather than lose a sample. In real time a full ring is counted and alarmed
 * (the cycle never waits). */
static void push_sample(struct station *st, struct ctl_loop *L, const struct tb_stc_out *out,
                        int64_t wake, int64_t wake_real, uint32_t cycle_ns)
{
  struct station_record r = {.s = out->sample,
                             .t_mono_ns = wake,
                             .t_real_ns = wake_real,
                             .cycle_time_ns = cycle_ns,
                             .wakeup_latency_ns = (int32_t)L->lat};
  memcpy(r.run_id, st->cyc.run_id, sizeof r.run_id);
  L->run_samples = out->sample.seq + 1;
  while (st->cfg.clock == CLOCK_LOCKSTEP &&
         tb_ring_count(&st->sample_ring) >= st->sample_ring.capacity && !atomic_load(&st->stop)) {
    struct timespec pause = {.tv_sec = 0, .tv_nsec = 100000};
    nanosleep(&pause, NULL);
  }
  CHECK(st, tb_ring_push(&st->sample_ring, &r));
}

/* Statistics of this cycle and the snapshot the main thread publishes as status. */
static void update_snapshot(struct station *st, struct ctl_loop *L, const struct tb_stc_out *out,
                            const struct tb_co_master_status *ms, uint32_t cycle_ns, uint64_t ovf)
{
  L->cycles++;
  tb_hist_add(&L->lat_hist, L->lat);
  tb_hist_add(&L->cyc_hist, cycle_ns);
  if (cycle_ns > L->cycle_max)
    L->cycle_max = cycle_ns;
  if (L->cycles % 100 == 0) {
    CHECK(st, tb_can_stats(st->can, &L->can_stats));
    L->bus_off = L->bus_off || L->can_stats.bus_off;
  }
  snapshot_begin(st);
  struct station_snapshot *s = &st->snap;
  s->state = out->state;
  s->mode = st->core.mode;
  s->command_seq = st->cyc.command_taken;
  memcpy(s->run_id, st->cyc.run_id, sizeof s->run_id);
  copy_text(s->message, sizeof s->message, st->core.msg);
  for (int a = 0; a < TB_ALARM_COUNT; a++) {
    s->alarm_action[a] = tb_safety_alarm_action(&st->core.safety, (enum tb_safety_alarm)a);
    s->alarm_t_real_ns[a] = st->cyc.alarm_stamp_ns[a];
  }
  s->call_errors = st->cyc.call_errors;
  s->bus_running = ms->phase == TB_CO_MASTER_RUNNING;
  s->setpoint_rejected = st->core.setpoint_rejected;
  s->cycles = L->cycles;
  s->overruns = L->per.overruns;
  if (L->cycles % 100 == 0) {
    s->latency_p99_ns = tb_hist_quantile(&L->lat_hist, 0.99);
    s->latency_max_ns = L->lat_hist.max_ns;
    s->can = L->can_stats;
  }
  s->cycle_time_max_ns = L->cycle_max;
  s->ring_overflows = ovf;
  s->lockstep_timeouts = L->lockstep_timeouts;
  s->lockstep_cycle =
      L->ls_cycle + (ms->phase == TB_CO_MASTER_RUNNING && st->cfg.clock == CLOCK_LOCKSTEP);
  s->run_samples = L->run_samples;
  for (int k = 0; k < 2; k++)
    s->vehicle_slot_in_use[k] = st->core.veh == &st->vehicle[k];
  snapshot_end(st);
}

/* Lock-step: the bench simulator answers each SYNC with both TPDOs; wait for them. */
static void lockstep_after_cycle(struct station *st, struct ctl_loop *L,
                                 const struct tb_co_master_status *ms)
{
  if (ms->phase != TB_CO_MASTER_RUNNING) {
    if (tb_can_wait(st->can, 1000000) == TB_EIO) /* start-up: SDO answers, at most 1 ms */
      st->cyc.call_errors++;
    return;
  }
  L->ls_cycle++;
  uint64_t marks0 = L->marks;
  if (await_step(st, L->t_co, L->tpdo_wait_ns, &L->marks)) {
    L->tpdo_wait_ns = LOCKSTEP_WAIT_NS;
    L->tpdos_seen = true;
  } else {
    L->lockstep_timeouts++;
    /* The marker said the step is complete without them (dropped, a silent node): the
     * simulator is there, keep the long wait. Nothing at all came: a silent bus, found
     * after its heartbeat timeout in cycles, not 2 s a cycle. */
    L->tpdo_wait_ns =
        L->marks > marks0 || !L->tpdos_seen ? LOCKSTEP_WAIT_NS : LOCKSTEP_MISSING_WAIT_NS;
  }
}

/* One control cycle: the bus, the commands, tb_stc_cycle_step, the frames, the sample and
 * the snapshot. @return false when the real-time timer failed (the thread ends). */
static bool run_cycle(struct station *st, struct ctl_loop *L, struct tb_stc_command *cmds)
{
  const struct station_config *c = &st->cfg;
  if (c->clock == CLOCK_REALTIME_MODE) {
    int err = 0;
    if (tb_periodic_wait(&L->per, &L->lat, &err) != TB_OK)
      return false;
    L->t_co = tb_mono_ns() - L->t0;
  } else {
    L->t_co += L->period_ns;
    L->lat = 0;
  }
  const int64_t wake = tb_mono_ns(), wake_real = tb_real_ns();

  /* 1. Everything the bus brought since the last cycle. */
  struct tb_can_rx rx;
  while (tb_can_recv(st->can, &rx) == TB_OK)
    take_frame(st, &rx, L->t_co, &L->marks);
  /* 2. Commands from the main thread, between two cycles. */
  struct station_cmd cmd;
  size_t n_cmds = 0;
  while (n_cmds < CMDS_MAX && tb_ring_pop(&st->cmd_ring, &cmd) == TB_OK)
    to_cycle_command(st, &cmd, &cmds[n_cmds++]);

  /* 3. The cycle: bus status, commands, safety, state machine, model, controller, frames. */
  uint64_t ovf = tb_ring_overflows(&st->sample_ring);
  struct tb_stc_cycle_in cin = {.master_alive =
                                    atomic_load_explicit(&st->master_alive, memory_order_relaxed),
                                .bus_off = L->bus_off,
                                .new_overruns = (uint32_t)(L->per.overruns - L->last_overruns),
                                .new_ring_overflows = (uint32_t)(ovf - L->last_ring_overflows)};
  L->last_overruns = L->per.overruns;
  L->last_ring_overflows = ovf;
  struct tb_stc_cycle_out cout;
  (void)tb_stc_cycle_step(&st->cyc, L->t_co, wake_real, &cin, cmds, n_cmds, &cout);
  if (tb_can_send_batch(st->can, cout.frames, cout.n_frames, NULL) == TB_EBUSOFF)
    L->bus_off = true;

  /* 4. The sample, for the writer thread; 5. statistics and the snapshot. */
  const uint32_t cycle_ns = (uint32_t)(tb_mono_ns() - wake);
  if (cout.core.record)
    push_sample(st, L, &cout.core, wake, wake_real, cycle_ns);
  update_snapshot(st, L, &cout.core, &cout.co, cycle_ns, ovf);
  if (c->clock == CLOCK_LOCKSTEP)
    lockstep_after_cycle(st, L, &cout.co);
  return true;
}

void *station_control_thread(void *arg)
{
  struct station *st = arg;
  const struct station_config *c = &st->cfg;
  struct ctl_loop loop;
  struct ctl_loop *L = &loop;
  if (!loop_setup(st, L))
    return NULL;
  struct tb_stc_command cmds[CMDS_MAX];
  const bool paced = c->clock == CLOCK_LOCKSTEP && c->lockstep_paced;

  while (!atomic_load_explicit(&st->stop, memory_order_relaxed)) {
    if (paced) {
      struct tb_co_master_status ms0;
      tb_co_master_status(&st->co, &ms0);
      if (ms0.phase == TB_CO_MASTER_RUNNING)
        await_grant(st, L->ls_cycle);
      if (atomic_load_explicit(&st->stop, memory_order_relaxed))
        break;
    }
    if (!run_cycle(st, L, cmds))
      break;
    if (c->duration_s > 0 && (double)L->t_co * 1e-9 >= c->duration_s)
      break;
  }

  /* Leave the drive safe: zero torque and disabled, then stop the bus. */
  struct tb_stc_cycle_out cout;
  for (int k = 0; k < 4; k++) {
    L->t_co += L->period_ns;
    tb_stc_cycle_wind_down(&st->cyc, L->t_co, k == 3, &cout);
    CHECK(st, tb_can_send_batch(st->can, cout.frames, cout.n_frames, NULL));
  }
  snapshot_begin(st);
  st->snap.finished = true;
  snapshot_end(st);
  atomic_store(&st->stop, true);
  return NULL;
}
