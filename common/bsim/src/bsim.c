/* SPDX-License-Identifier: Apache-2.0 */
/* tb_bsim: plant, CiA 402 drive and sensor nodes per side, SYNC timing and bus faults. */
#include "tb/bsim.h"
#include "tb/can.h"

#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* How many periods without the reference side's SYNC before the real-time clock follows
 * the other side's SYNC instead. */
#define REF_SWITCH_PERIODS 5

struct out_item {
  struct can_frame f;
  int64_t release_ns; /* device time at which the frame may go */
};

struct bsim_side {
  struct tb_co_drive drive;
  struct tb_co_sensor sensor;
  bool sync_pending;    /* lock-step: SYNC taken, step not yet; real time: SYNC this period */
  bool seen_sync;       /* a SYNC has come on this side */
  bool owe_drive_tpdo;  /* the drive's TPDO1 of the SYNC goes out after the step */
  bool owe_sensor_tpdo; /* the sensor's likewise */
  bool bus_off;
  bool mark_due; /* lock-step: the step marker is still to go out */
  bool drive_fault_prev;
  int64_t last_sync_ns;
  struct out_item outbox[TB_BSIM_OUTBOX];
  size_t n_out;
  struct can_frame backlog[TB_BSIM_BACKLOG];
  uint64_t bl_head;  /* absolute index of the oldest held frame */
  size_t bl_n;       /* frames held */
  unsigned bl_syncs; /* SYNCs held: periods the station is ahead of the step */
  int64_t bl_rpdo;   /* absolute index of the drive RPDO1 held after it, -1 none */
  struct tb_bsim_side_stats st;
};

struct tb_bsim {
  struct tb_bsim_cfg cfg;
  tb_plant *plant;
  struct tb_plant_clock clock;
  struct tb_sig_rng rng;
  struct tb_plant_fault_state fs; /* faults active at the present time */
  struct tb_plant_inputs in;
  struct tb_plant_outputs out;
  struct bsim_side side[TB_PLANT_SIDES];
  uint64_t steps;
  uint64_t overruns;
  int ref_side;
  int64_t rt_dev_ns;   /* real time: latest device time handed out */
  bool driver_running; /* cfg.driver_with_run: a run is on, since plant time driver_t0_s */
  double driver_t0_s;
  double driver_held_s; /* script time held outside a run (0 before the first) */
  unsigned driver_runs; /* runs started: run k uses the bench's per-run speed trace k */
  bool ever_locked;
  uint64_t phase_syncs, phase_outliers;
  double sum_abs_phase_ns;
  int64_t max_abs_phase_ns;
};

static bool lockstep(const tb_bsim *s)
{
  return s->cfg.clock == TB_PLANT_CLOCK_LOCKSTEP;
}

/* Device time: simulated in lock-step, the caller's monotonic clock in real time, never
 * going back (a SYNC's kernel time stamp may be older than the last tick). */
static int64_t dev_time(tb_bsim *s, int64_t now_ns)
{
  if (lockstep(s))
    return s->cfg.epoch_ns + (int64_t)s->steps * s->cfg.period_ns;
  if (now_ns > s->rt_dev_ns)
    s->rt_dev_ns = now_ns;
  return s->rt_dev_ns;
}

static int fail(char *err, size_t len, int ret, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char *err, size_t len, int ret, const char *fmt, ...)
{
  if (err && len) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
  }
  return ret;
}

static int check_cfg(const struct tb_bsim_cfg *c, char *err, size_t len)
{
  if (!c->bus[0] && !c->bus[1])
    return fail(err, len, TB_EINVAL, "bus: none given (allowed: left, right or both)");
  if (c->drive_node < 1 || c->drive_node > TB_CO_NODE_ID_MAX)
    return fail(err, len, TB_EINVAL, "drive_node: %u (allowed 1..127)", c->drive_node);
  if (c->sensor_node < 1 || c->sensor_node > TB_CO_NODE_ID_MAX)
    return fail(err, len, TB_EINVAL, "sensor_node: %u (allowed 1..127)", c->sensor_node);
  if (c->sensor_node == c->drive_node)
    return fail(err, len, TB_EINVAL, "sensor_node: %u is the drive's node id (must differ)",
                c->sensor_node);
  if (c->period_ns < 10000 || c->period_ns > 1000000000)
    return fail(err, len, TB_EINVAL, "period_ns: %lld (allowed 10000..1000000000)",
                (long long)c->period_ns);
  if (c->clock != TB_PLANT_CLOCK_LOCKSTEP && c->clock != TB_PLANT_CLOCK_REALTIME)
    return fail(err, len, TB_EINVAL, "clock: %d (allowed lockstep or realtime)", (int)c->clock);
  if (c->phase_ns < 0 || c->phase_ns >= c->period_ns)
    return fail(err, len, TB_EINVAL, "phase_ns: %lld (allowed 0..%lld)", (long long)c->phase_ns,
                (long long)c->period_ns - 1);
  if (!(c->rated_torque_nm > 0.0 && c->rated_torque_nm <= 4e6))
    return fail(err, len, TB_EINVAL, "rated_torque_nm: %g (allowed above 0 up to 4e6)",
                c->rated_torque_nm);
  if (c->quick_stop_ramp_ns < 0)
    return fail(err, len, TB_EINVAL, "quick_stop_ramp_ns: %lld (allowed >= 0)",
                (long long)c->quick_stop_ramp_ns);
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (c->bus[i] && !c->plant.station[i].present)
      return fail(err, len, TB_EINVAL, "bus %s: the %s rig has no %s station",
                  i == 0 ? "left" : "right", tb_plant_rig_name(c->plant.rig),
                  i == 0 ? "left" : "right");
  return TB_OK;
}

int tb_bsim_create(tb_bsim **out, const struct tb_bsim_cfg *cfg, char *err, size_t errlen)
{
  if (!out || !cfg)
    return TB_EINVAL;
  *out = NULL;
  int ret = check_cfg(cfg, err, errlen);
  if (ret)
    return ret;
  tb_bsim *s = calloc(1, sizeof *s);
  if (!s)
    return fail(err, errlen, TB_ENOMEM, "out of memory");
  s->cfg = *cfg;
  s->cfg.plant.drive_fault_torque_off = false; /* the drive node's fault reaction owns it */
  s->ref_side = -1;
  tb_sig_rng_seed(&s->rng, cfg->seed ^ 0x62656e636873696dull); /* "benchsim" */

  struct tb_plant_clock_cfg cc;
  tb_plant_clock_cfg_default(&cc, cfg->clock, cfg->period_ns);
  cc.phase_ns = cfg->phase_ns;
  cc.lock_ns = cfg->period_ns / 10; /* "locked": 8 SYNCs in a row within a tenth of a period */
  ret = tb_plant_clock_init(&s->clock, &cc);
  if (ret) {
    fail(err, errlen, ret, "clock: bad configuration");
    goto err_free;
  }
  ret = tb_plant_create(&s->plant, &s->cfg.plant, &s->cfg.faults, err, errlen);
  if (ret)
    goto err_free;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    struct tb_co_drive_cfg dc = {.node_id = cfg->drive_node,
                                 .rated_torque_nm = cfg->rated_torque_nm,
                                 .quick_stop_ramp_ns = cfg->quick_stop_ramp_ns};
    struct tb_co_sensor_cfg sc = {.node_id = cfg->sensor_node};
    if (tb_co_drive_init(&s->side[i].drive, &dc) || tb_co_sensor_init(&s->side[i].sensor, &sc)) {
      ret = fail(err, errlen, TB_EINVAL, "devices: bad node configuration");
      goto err_plant;
    }
  }
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    s->side[i].bl_rpdo = -1;
  s->in.gear = (int)s->cfg.plant.vehicle.initial_gear;
  tb_plant_faults_eval(&s->cfg.faults, 0.0, &s->fs);
  *out = s;
  return TB_OK;

err_plant:
  tb_plant_destroy(&s->plant);
err_free:
  free(s);
  return ret;
}

void tb_bsim_destroy(tb_bsim **sp)
{
  if (!sp || !*sp)
    return;
  tb_bsim *s = *sp;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    tb_co_drive_fini(&s->side[i].drive);
    tb_co_sensor_fini(&s->side[i].sensor);
  }
  tb_plant_destroy(&s->plant);
  free(s);
  *sp = NULL;
}

/* The sensor node carries both the torque meter and the encoder: a fault addressed to
 * either (node=torque or node=encoder) applies to its frames. */
static void sensor_fault_view(const struct tb_plant_fault_state *in, int side,
                              struct tb_plant_fault_state *out)
{
  *out = *in;
  struct tb_plant_fault_side *v = &out->side[side];
  const struct tb_plant_fault_side *o = &in->side[side];
  v->drop_rate[TB_PLANT_NODE_TORQUE] =
      fmax(o->drop_rate[TB_PLANT_NODE_TORQUE], o->drop_rate[TB_PLANT_NODE_ENCODER]);
  v->delay_s[TB_PLANT_NODE_TORQUE] =
      fmax(o->delay_s[TB_PLANT_NODE_TORQUE], o->delay_s[TB_PLANT_NODE_ENCODER]);
  v->silent[TB_PLANT_NODE_TORQUE] =
      o->silent[TB_PLANT_NODE_TORQUE] || o->silent[TB_PLANT_NODE_ENCODER];
}

/* A device frame to the side's outbox, through the bus faults. */
static void push_frame(tb_bsim *s, int side, bool from_drive, const struct can_frame *f,
                       int64_t t_dev)
{
  struct bsim_side *b = &s->side[side];
  struct tb_plant_fault_state view;
  enum tb_plant_node node = from_drive ? TB_PLANT_NODE_DRIVE : TB_PLANT_NODE_TORQUE;
  const struct tb_plant_fault_state *st = &s->fs;
  if (!from_drive) {
    sensor_fault_view(&s->fs, side, &view);
    st = &view;
  }
  if (tb_plant_fault_drop_frame(st, side, node, &s->rng)) {
    b->st.dropped++;
    return;
  }
  double delay_s = tb_plant_fault_frame_delay_s(st, side, node);
  if (b->n_out == TB_BSIM_OUTBOX) {
    b->st.outbox_full++;
    return;
  }
  int64_t release = t_dev;
  if (delay_s > 0.0) {
    release += (int64_t)llround(delay_s * 1e9);
    b->st.delayed++;
  }
  b->outbox[b->n_out].f = *f;
  b->outbox[b->n_out].release_ns = release;
  b->n_out++;
}

/* Take the devices' queued frames. A TPDO1 in the queue was sampled at SYNC, before the
 * plant step: it is withheld and sent fresh after the step (the contract's timing). */
static void drain_devices(tb_bsim *s, int side, int64_t t_dev)
{
  struct bsim_side *b = &s->side[side];
  struct can_frame buf[TB_CO_TXQ_LEN];
  size_t n = 0;
  if (tb_co_drive_tick(&b->drive, t_dev, buf, TB_CO_TXQ_LEN, &n) == 0) {
    for (size_t i = 0; i < n; i++) {
      if ((buf[i].can_id & CAN_SFF_MASK) == TB_CO_COB_TPDO1 + s->cfg.drive_node)
        b->owe_drive_tpdo = true;
      else
        push_frame(s, side, true, &buf[i], t_dev);
    }
  }
  n = 0;
  if (tb_co_sensor_tick(&b->sensor, t_dev, buf, TB_CO_TXQ_LEN, &n) == 0) {
    for (size_t i = 0; i < n; i++) {
      if ((buf[i].can_id & CAN_SFF_MASK) == TB_CO_COB_TPDO1 + s->cfg.sensor_node)
        b->owe_sensor_tpdo = true;
      else
        push_frame(s, side, false, &buf[i], t_dev);
    }
  }
}

static void send_owed_tpdos(tb_bsim *s, int side, int64_t t_dev);

static void clock_sync(tb_bsim *s, int side, int64_t now_ns)
{
  struct bsim_side *b = &s->side[side];
  int ref = s->ref_side;
  bool follow = ref < 0 || ref == side ||
                now_ns - s->side[ref].last_sync_ns > REF_SWITCH_PERIODS * s->cfg.period_ns;
  b->last_sync_ns = now_ns;
  if (!follow)
    return;
  s->ref_side = side;
  if (tb_plant_clock_on_sync(&s->clock, now_ns) < 0) /* real time: returns 0 */
    assert(!"clock refused a SYNC");
  /* Phase statistics over every reference SYNC from the first lock on (outliers
   * included: the loop's "locked" flag drops on each one). */
  if (s->clock.locked)
    s->ever_locked = true;
  if (s->ever_locked) {
    int64_t e = s->clock.last_error_ns < 0 ? -s->clock.last_error_ns : s->clock.last_error_ns;
    s->phase_syncs++;
    s->sum_abs_phase_ns += (double)e;
    if (e > s->max_abs_phase_ns)
      s->max_abs_phase_ns = e;
    if (e > s->cfg.period_ns / 10)
      s->phase_outliers++;
  }
}

/* Hand one frame to a side's devices now. */
static int process_frame(tb_bsim *s, int side, const struct can_frame *f, int64_t now_ns)
{
  struct bsim_side *b = &s->side[side];
  bool sync = tb_co_sync_decode(f) == 0;
  int64_t t_dev = dev_time(s, now_ns);
  if (b->bus_off) {
    b->st.rx_bus_off++; /* a bus-off controller hears nothing */
  } else {
    /* Both only fail on NULL arguments; malformed frames are counted inside. */
    if (tb_co_drive_process_rx(&b->drive, f, t_dev) ||
        tb_co_sensor_process_rx(&b->sensor, f, t_dev))
      return TB_EINVAL;
    drain_devices(s, side, t_dev);
  }
  if (!sync)
    return 0;
  b->st.syncs++;
  b->seen_sync = true;
  if (!lockstep(s)) {
    if (b->sync_pending)
      b->st.extra_syncs++;
    clock_sync(s, side, now_ns);
    /* The side the clock does not follow has its SYNC at any phase of the step period;
     * waiting for the next step would hand it, when its SYNC came just after a step, last
     * period's values again at its next cycle (5-7 % of its cycles). Its sensor and drive
     * answer at once instead, with the last step's values, as real nodes that sample at
     * SYNC would. */
    if (s->ref_side != side && s->steps > 0) {
      send_owed_tpdos(s, side, t_dev);
      b->st.answered_at_sync++;
    }
  }
  b->sync_pending = true;
  return 1;
}

int tb_bsim_rx(tb_bsim *s, int side, const struct can_frame *f, int64_t now_ns)
{
  if (!s || !f || side < 0 || side >= TB_PLANT_SIDES || !s->cfg.bus[side])
    return TB_EINVAL;
  struct bsim_side *b = &s->side[side];
  b->st.rx_frames++;
  if (f->can_id & CAN_ERR_FLAG)
    return 0;
  if (lockstep(s) && b->sync_pending) {
    /* The station went on before its TPDOs came (its own timeout). Its SYNCs are held,
     * each answered in turn as the other side catches up, up to TB_BSIM_AHEAD_MAX
     * periods ahead. A SYNC beyond that is ignored (it gets no TPDOs, which the station
     * sees as missing), and an RPDO1 that follows no held SYNC replaces the held one (the
     * drive takes only the last one before a SYNC anyway). So the backlog stays bounded
     * however long the other side takes. */
    bool sync = tb_co_sync_decode(f) == 0;
    if (sync && (b->bl_syncs >= TB_BSIM_AHEAD_MAX || b->bl_n == TB_BSIM_BACKLOG)) {
      b->st.syncs_ignored++;
      return 0;
    }
    if ((f->can_id & CAN_SFF_MASK) == TB_CO_COB_RPDO1 + s->cfg.drive_node && b->bl_rpdo >= 0) {
      b->backlog[(uint64_t)b->bl_rpdo % TB_BSIM_BACKLOG] = *f;
      b->st.rpdo_replaced++;
      return 0;
    }
    if (b->bl_n == TB_BSIM_BACKLOG) {
      b->st.backlog_full++;
      return 0;
    }
    uint64_t at = b->bl_head + b->bl_n;
    b->backlog[at % TB_BSIM_BACKLOG] = *f;
    b->bl_n++;
    if (sync) {
      b->bl_syncs++;
      b->bl_rpdo = -1; /* RPDOs from now on belong to the period after this SYNC */
    } else if ((f->can_id & CAN_SFF_MASK) == TB_CO_COB_RPDO1 + s->cfg.drive_node) {
      b->bl_rpdo = (int64_t)at;
    }
    return 0;
  }
  return process_frame(s, side, f, now_ns);
}

bool tb_bsim_step_due(const tb_bsim *s)
{
  if (!s || !lockstep(s))
    return false;
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (s->cfg.bus[i] && !s->side[i].sync_pending)
      return false;
  return true;
}

int tb_bsim_next_tick_ns(const tb_bsim *s, int64_t *next_ns)
{
  if (!s || !next_ns)
    return TB_EINVAL;
  return tb_plant_clock_next_ns(&s->clock, next_ns);
}

static void send_owed_tpdos(tb_bsim *s, int side, int64_t t_dev)
{
  struct bsim_side *b = &s->side[side];
  struct can_frame f;
  if (b->owe_drive_tpdo) {
    /* The same three objects the drive's own TPDO1 maps, as they are after the step. */
    struct tb_co_drive_tpdo p = {.statusword = tb_co_drive_statusword(&b->drive),
                                 .torque_actual_pm = b->drive.torque_actual_pm,
                                 .velocity_actual = b->drive.velocity_actual};
    if (tb_co_drive_tpdo_encode(&f, s->cfg.drive_node, &p) == 0)
      push_frame(s, side, true, &f, t_dev);
    b->owe_drive_tpdo = false;
  }
  if (b->owe_sensor_tpdo) {
    struct tb_co_sensor_tpdo p = {.shaft_torque = b->sensor.shaft_torque,
                                  .shaft_speed = b->sensor.shaft_speed};
    if (tb_co_sensor_tpdo_encode(&f, s->cfg.sensor_node, &p) == 0)
      push_frame(s, side, false, &f, t_dev);
    b->owe_sensor_tpdo = false;
  }
}

int tb_bsim_step(tb_bsim *s, int64_t now_ns)
{
  if (!s)
    return TB_EINVAL;
  const double t0_s = tb_plant_time(s->plant);
  int64_t t_dev = dev_time(s, now_ns);

  /* Faults at the period start: a drive fault starts the drive's fault reaction. */
  tb_plant_faults_eval(&s->cfg.faults, t0_s, &s->fs);
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    struct bsim_side *b = &s->side[i];
    if (!s->cfg.bus[i])
      continue;
    const struct tb_plant_fault_side *fsd = &s->fs.side[i];
    b->bus_off = fsd->bus_off;
    if (fsd->drive_fault && !b->drive_fault_prev) {
      uint16_t code = fsd->emcy_code ? fsd->emcy_code : TB_CO_EMCY_GENERIC;
      if (tb_co_drive_raise_fault(&b->drive, code, 0, t_dev) == 0)
        b->st.drive_faults++;
      drain_devices(s, i, t_dev); /* the EMCY goes out before the TPDOs */
    }
    b->drive_fault_prev = fsd->drive_fault;
  }

  /* The drives' commands, held over the period (CST; CSV is not simulated: no torque). */
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    s->in.motor_cmd_nm[i] = 0.0;
    s->in.drive_enabled[i] = false;
    if (!s->cfg.bus[i])
      continue;
    struct tb_co_drive_output o;
    tb_co_drive_output(&s->side[i].drive, t_dev, &o);
    s->in.drive_enabled[i] = o.torque_on;
    if (o.mode == TB_CO402_MODE_CST)
      s->in.motor_cmd_nm[i] = o.torque_nm;
  }
  s->in.script_clock = s->cfg.driver_with_run;
  s->in.script_run = s->driver_runs > 0 ? s->driver_runs - 1 : 0;
  s->in.script_time_s =
      s->driver_running ? tb_plant_time(s->plant) - s->driver_t0_s : s->driver_held_s;
  int ret = tb_plant_step(s->plant, (double)s->cfg.period_ns * 1e-9, &s->in, &s->out);
  if (ret)
    return ret;
  uint64_t ov = 0;
  if (tb_plant_clock_tick(&s->clock, now_ns, &ov) != TB_OK)
    ov = 0; /* TB_EAGAIN: real time before the first SYNC (a step the caller forced) */
  s->overruns += ov;
  s->steps++;
  t_dev = dev_time(s, now_ns);
  tb_plant_faults_eval(&s->cfg.faults, tb_plant_time(s->plant), &s->fs);

  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    struct bsim_side *b = &s->side[i];
    if (!s->cfg.bus[i])
      continue;
    b->bus_off = s->fs.side[i].bus_off;
    const struct tb_plant_truth *tr = &s->out.truth[i];
    const struct tb_plant_reading *rd = &s->out.reading[i];
    double ratio = s->cfg.plant.station[i].reducer_ratio;
    /* Drive: motor-shaft torque and speed; meter/encoder: sprocket-side shaft. */
    if (tb_co_drive_set_actual(&b->drive, tr->motor_torque_nm, tr->bench_speed_rad_s * ratio))
      b->st.range_clamped++;
    if (tb_co_sensor_set_actual(&b->sensor, rd->torque_nm, rd->speed_rad_s))
      b->st.range_clamped++;
    if (!lockstep(s) && b->seen_sync && !b->sync_pending)
      b->st.steps_no_sync++;
    b->sync_pending = false;
    send_owed_tpdos(s, i, t_dev);
    drain_devices(s, i, t_dev); /* heartbeats due at the new time */
    b->mark_due = lockstep(s);  /* behind this step's frames (tb_bsim_poll_tx) */
  }

  /* Lock-step: the frames that came after each side's SYNC, up to its next SYNC. */
  if (lockstep(s)) {
    for (int i = 0; i < TB_PLANT_SIDES; i++) {
      struct bsim_side *b = &s->side[i];
      while (b->bl_n > 0 && !b->sync_pending) {
        struct can_frame f = b->backlog[b->bl_head % TB_BSIM_BACKLOG];
        if ((int64_t)b->bl_head == b->bl_rpdo)
          b->bl_rpdo = -1;
        b->bl_head++;
        b->bl_n--;
        if (tb_co_sync_decode(&f) == 0)
          b->bl_syncs--;
        (void)process_frame(s, i, &f, now_ns);
      }
    }
  }
  return TB_OK;
}

int tb_bsim_tick(tb_bsim *s, int64_t now_ns)
{
  if (!s)
    return TB_EINVAL;
  if (lockstep(s))
    return TB_OK;
  int64_t t_dev = dev_time(s, now_ns);
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (s->cfg.bus[i] && !s->side[i].bus_off)
      drain_devices(s, i, t_dev);
  return TB_OK;
}

int tb_bsim_poll_tx(tb_bsim *s, int side, int64_t now_ns, struct can_frame *out, size_t max,
                    size_t *n)
{
  if (!s || !n || (!out && max) || side < 0 || side >= TB_PLANT_SIDES)
    return TB_EINVAL;
  struct bsim_side *b = &s->side[side];
  int64_t t = dev_time(s, now_ns);
  size_t k = 0, keep = 0;
  for (size_t i = 0; i < b->n_out; i++) {
    if (k < max && b->outbox[i].release_ns <= t)
      out[k++] = b->outbox[i].f;
    else
      b->outbox[keep++] = b->outbox[i];
  }
  b->n_out = keep;
  b->st.tx_frames += k; /* device frames; the marker is not counted */
  /* Lock-step: the step marker after the step's frames (not a device's frame: no bus
   * fault applies to it; a delayed frame still in the outbox belongs to a later step). */
  if (b->mark_due && k < max) {
    struct can_frame m = {.can_id = TB_CAN_LOCKSTEP_MARK_ID, .len = 8};
    for (int j = 0; j < 8; j++)
      m.data[j] = (uint8_t)(s->steps >> (8 * j));
    out[k++] = m;
    b->mark_due = false;
  }
  *n = k;
  return TB_OK;
}

bool tb_bsim_bus_off(const tb_bsim *s, int side)
{
  return s && side >= 0 && side < TB_PLANT_SIDES && s->side[side].bus_off;
}

const struct tb_plant_outputs *tb_bsim_outputs(const tb_bsim *s)
{
  return &s->out;
}

const struct tb_plant_inputs *tb_bsim_inputs(const tb_bsim *s)
{
  return &s->in;
}

void tb_bsim_stats(const tb_bsim *s, struct tb_bsim_stats *st)
{
  memset(st, 0, sizeof *st);
  st->steps = s->steps;
  st->sim_time_s = tb_plant_time(s->plant);
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    st->side[i] = s->side[i].st;
  st->overruns = s->overruns;
  st->phase_error_ns = s->clock.last_error_ns;
  st->max_phase_error_ns = s->max_abs_phase_ns;
  st->locked = s->clock.locked;
  st->ref_side = s->ref_side;
  st->phase_syncs = s->phase_syncs;
  st->mean_abs_phase_error_ns = s->phase_syncs ? s->sum_abs_phase_ns / (double)s->phase_syncs : 0.0;
  st->phase_outliers = s->phase_outliers;
  st->faults_active = s->fs.n_active;
}

const struct tb_co_drive *tb_bsim_drive(const tb_bsim *s, int side)
{
  return &s->side[side].drive;
}

const struct tb_bsim_cfg *tb_bsim_config(const tb_bsim *s)
{
  return &s->cfg;
}

void tb_bsim_driver_run(tb_bsim *s, bool running)
{
  if (running && !s->driver_running) {
    s->driver_t0_s = tb_plant_time(s->plant);
    s->driver_runs++;
  } else if (!running && s->driver_running)
    /* A throttle driver holds on (no downshift at speed when the stop comes); a speed
     * driver goes back to its trace's start (rest) rather than fight the stop. */
    s->driver_held_s = s->cfg.plant.vehicle.driver == TB_PLANT_DRIVER_SPEED
                           ? 0.0
                           : tb_plant_time(s->plant) - s->driver_t0_s;
  s->driver_running = running;
}
