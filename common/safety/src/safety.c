/* SPDX-License-Identifier: Apache-2.0 */
/* Safety monitor of a load station: limit checks with debounce, plausibility of the
 * sensors, communication faults, overruns; every finding latches a graded action. */
#include "tb/safety.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define OVERRUN_SLOTS (sizeof(((struct tb_safety *)0)->overrun_t) / sizeof(double))

void tb_safety_limits_default(struct tb_safety_limits *lim, double rated_speed_rad_s,
                              double rated_torque_nm)
{
  *lim = (struct tb_safety_limits){
      .warn_speed_rad_s = 1.0 * rated_speed_rad_s,
      .max_speed_rad_s = 1.1 * rated_speed_rad_s,
      .trip_speed_rad_s = 1.2 * rated_speed_rad_s,
      .max_torque_nm = 1.5 * rated_torque_nm,
      .trip_torque_nm = 2.0 * rated_torque_nm,
      .tracking_warn_rad_s = 0.02 * rated_speed_rad_s,
      .tracking_max_rad_s = 0.05 * rated_speed_rad_s,
      .tracking_hold_s = 0.5,
      .max_accel_rad_s2 = 200.0,
      .plausibility_window_s = 0.02,
      .max_torque_rate_nm_s = 500.0 * rated_torque_nm, /* half the rated torque per ms */
      .stuck_hold_s = 0.2,
      .stuck_speed_change_rad_s = 0.5,
      .debounce_cycles = 3,
      .overrun_stop_count = 10,
      .overrun_window_s = 1.0,
  };
}

int tb_safety_limits_check(const struct tb_safety_limits *l, char *why, unsigned why_len)
{
  const char *bad = NULL;
  if (!l)
    bad = "limits: missing";
  else if (!(l->warn_speed_rad_s > 0.0))
    bad = "warn_speed_rad_s: must be > 0";
  else if (!(l->max_speed_rad_s >= l->warn_speed_rad_s))
    bad = "max_speed_rad_s: must be >= warn_speed_rad_s";
  else if (!(l->trip_speed_rad_s >= l->max_speed_rad_s))
    bad = "trip_speed_rad_s: must be >= max_speed_rad_s";
  else if (!(l->max_torque_nm > 0.0))
    bad = "max_torque_nm: must be > 0";
  else if (!(l->trip_torque_nm >= l->max_torque_nm))
    bad = "trip_torque_nm: must be >= max_torque_nm";
  else if (!(l->tracking_warn_rad_s > 0.0))
    bad = "tracking_warn_rad_s: must be > 0";
  else if (!(l->tracking_max_rad_s >= l->tracking_warn_rad_s))
    bad = "tracking_max_rad_s: must be >= tracking_warn_rad_s";
  else if (!(l->tracking_hold_s >= 0.0))
    bad = "tracking_hold_s: must be >= 0";
  else if (!(l->max_accel_rad_s2 > 0.0))
    bad = "max_accel_rad_s2: must be > 0";
  else if (!(l->plausibility_window_s > 0.0 && l->plausibility_window_s <= 0.1))
    bad = "plausibility_window_s: must be in (0, 0.1] s";
  else if (!(l->max_torque_rate_nm_s > 0.0))
    bad = "max_torque_rate_nm_s: must be > 0";
  else if (!(l->stuck_hold_s > 0.0))
    bad = "stuck_hold_s: must be > 0";
  else if (!(l->stuck_speed_change_rad_s > 0.0))
    bad = "stuck_speed_change_rad_s: must be > 0";
  else if (l->overrun_stop_count < 1 || l->overrun_stop_count > OVERRUN_SLOTS)
    bad = "overrun_stop_count: must be in 1..64";
  else if (!(l->overrun_window_s > 0.0))
    bad = "overrun_window_s: must be > 0";
  if (bad && why && why_len)
    snprintf(why, why_len, "%s", bad);
  return bad ? TB_EINVAL : TB_OK;
}

int tb_safety_init(struct tb_safety *s, const struct tb_safety_limits *lim)
{
  if (!s || tb_safety_limits_check(lim, NULL, 0) != TB_OK)
    return TB_EINVAL;
  memset(s, 0, sizeof *s);
  s->lim = *lim;
  return TB_OK;
}

void tb_safety_reset(struct tb_safety *s)
{
  struct tb_safety_limits lim = s->lim;
  memset(s, 0, sizeof *s);
  s->lim = lim;
}

static void raise_alarm(struct tb_safety *s, struct tb_safety_result *out, enum tb_safety_alarm a,
                        enum tb_safety_action act)
{
  if (act > s->latched[a]) {
    s->latched[a] = act;
    out->raised_mask |= 1u << a;
  }
}

/* Count an over-limit condition; true once it has held debounce_cycles cycles. */
static bool debounced(uint32_t *n, bool over, uint32_t need)
{
  *n = over ? *n + 1 : 0;
  return *n >= need;
}

static void check_overruns(struct tb_safety *s, const struct tb_safety_input *in,
                           struct tb_safety_result *out)
{
  for (uint32_t k = 0; k < in->new_overruns; k++) {
    s->overrun_t[s->overrun_head] = s->t_s;
    s->overrun_head = (s->overrun_head + 1) % OVERRUN_SLOTS;
    if (s->overrun_n < OVERRUN_SLOTS)
      s->overrun_n++;
  }
  if (in->new_overruns == 0)
    return;
  uint32_t recent = 0;
  for (uint32_t k = 0; k < s->overrun_n; k++)
    if (s->t_s - s->overrun_t[k] <= s->lim.overrun_window_s)
      recent++;
  raise_alarm(s, out, TB_ALARM_CYCLE_OVERRUN,
              recent >= s->lim.overrun_stop_count ? TB_SAFETY_CONTROLLED_STOP : TB_SAFETY_WARN);
}

static void check_plausibility(struct tb_safety *s, const struct tb_safety_input *in,
                               struct tb_safety_result *out)
{
  const struct tb_safety_limits *l = &s->lim;
  if (in->sensor_missing) {
    s->have_prev = false;
    s->speed_hist_n = 0;
    return;
  }
  if (!isfinite(in->speed_rad_s) || !isfinite(in->torque_nm)) {
    /* Nothing to control with: stop the drive now. */
    raise_alarm(s, out, TB_ALARM_SENSOR_IMPLAUSIBLE, TB_SAFETY_ESTOP);
    s->have_prev = false;
    s->speed_hist_n = 0;
    return;
  }
  /* The speed window: n periods back (the first reading fills it). A jump shows at once,
   * since the change over the window is compared with what max_accel allows over the
   * whole window; the angle noise of a realistic encoder (docs/control.md) does not. */
  double window_s = l->plausibility_window_s;
  uint32_t n = in->dt_s > 0.0 ? (uint32_t)lround(window_s / in->dt_s) : 1u;
  if (n < 1u)
    n = 1u;
  if (n > TB_SAFETY_SPEED_WINDOW_MAX - 1u)
    n = TB_SAFETY_SPEED_WINDOW_MAX - 1u;
  if (s->speed_hist_n == 0) {
    for (uint32_t i = 0; i < TB_SAFETY_SPEED_WINDOW_MAX; i++)
      s->speed_hist[i] = in->speed_rad_s;
    s->speed_hist_n = TB_SAFETY_SPEED_WINDOW_MAX;
  }
  const double speed_back =
      s->speed_hist[(s->speed_hist_head + TB_SAFETY_SPEED_WINDOW_MAX - (n - 1u)) %
                    TB_SAFETY_SPEED_WINDOW_MAX];
  s->speed_hist_head = (s->speed_hist_head + 1u) % TB_SAFETY_SPEED_WINDOW_MAX;
  s->speed_hist[s->speed_hist_head] = in->speed_rad_s;
  if (s->have_prev) {
    double dspeed = fabs(in->speed_rad_s - speed_back);
    double dtorque = fabs(in->torque_nm - s->prev_torque);
    if (dspeed > l->max_accel_rad_s2 * (double)n * in->dt_s ||
        dtorque > l->max_torque_rate_nm_s * in->dt_s)
      raise_alarm(s, out, TB_ALARM_SENSOR_IMPLAUSIBLE, TB_SAFETY_CONTROLLED_STOP);
    /* A torque meter with noise never repeats a reading bit for bit for long; a frozen
     * node does. A noiseless encoder does repeat itself at rest or at a constant speed, so
     * it is stuck only when its reading stays while the speed it should follow moves.
     * Only while running, since a bench at rest may read exactly zero. */
    if (in->running && in->speed_rad_s == s->prev_speed) {
      s->speed_same_s += in->dt_s;
    } else {
      s->speed_same_s = 0.0;
      s->speed_same_target = in->target_speed_rad_s;
    }
    s->torque_same_s =
        in->running && in->torque_nm == s->prev_torque ? s->torque_same_s + in->dt_s : 0.0;
    bool speed_stuck =
        s->speed_same_s >= l->stuck_hold_s && isfinite(in->target_speed_rad_s) &&
        fabs(in->target_speed_rad_s - s->speed_same_target) > l->stuck_speed_change_rad_s;
    if (in->running && (speed_stuck || s->torque_same_s >= l->stuck_hold_s))
      raise_alarm(s, out, TB_ALARM_SENSOR_IMPLAUSIBLE, TB_SAFETY_CONTROLLED_STOP);
  }
  if (!s->have_prev)
    s->speed_same_target = in->target_speed_rad_s;
  s->prev_speed = in->speed_rad_s;
  s->prev_torque = in->torque_nm;
  s->have_prev = true;
}

void tb_safety_step(struct tb_safety *s, const struct tb_safety_input *in,
                    struct tb_safety_result *out)
{
  const struct tb_safety_limits *l = &s->lim;
  out->raised_mask = 0;
  s->t_s += in->dt_s;

  if (in->drive_fault)
    raise_alarm(s, out, TB_ALARM_DRIVE_FAULT, TB_SAFETY_ESTOP);
  if (in->heartbeat_lost)
    raise_alarm(s, out, TB_ALARM_HEARTBEAT_LOST, TB_SAFETY_ESTOP);
  if (in->bus_off)
    raise_alarm(s, out, TB_ALARM_BUS_OFF, TB_SAFETY_ESTOP);
  if (in->running && !in->master_alive)
    raise_alarm(s, out, TB_ALARM_MASTER_LOST, TB_SAFETY_CONTROLLED_STOP);
  if (in->new_ring_overflows)
    raise_alarm(s, out, TB_ALARM_RING_OVERFLOW, TB_SAFETY_WARN);
  if (in->stop_overdue)
    raise_alarm(s, out, TB_ALARM_STOP_TIMEOUT, TB_SAFETY_ESTOP);
  check_overruns(s, in, out);
  check_plausibility(s, in, out);

  if (isfinite(in->speed_rad_s)) {
    double w = fabs(in->speed_rad_s);
    bool over = debounced(&s->over_speed_n, w > l->warn_speed_rad_s, l->debounce_cycles);
    if (over)
      raise_alarm(s, out, TB_ALARM_OVERSPEED,
                  w > l->trip_speed_rad_s  ? TB_SAFETY_ESTOP
                  : w > l->max_speed_rad_s ? TB_SAFETY_CONTROLLED_STOP
                                           : TB_SAFETY_WARN);
  }
  if (isfinite(in->torque_nm)) {
    double t = fabs(in->torque_nm);
    if (debounced(&s->over_torque_n, t > l->max_torque_nm, l->debounce_cycles))
      raise_alarm(s, out, TB_ALARM_OVERTORQUE,
                  t > l->trip_torque_nm ? TB_SAFETY_ESTOP : TB_SAFETY_CONTROLLED_STOP);
  }
  if (in->running && isfinite(in->speed_rad_s) && isfinite(in->target_speed_rad_s)) {
    double e = fabs(in->target_speed_rad_s - in->speed_rad_s);
    s->tracking_over_s = e > l->tracking_max_rad_s ? s->tracking_over_s + in->dt_s : 0.0;
    if (s->tracking_over_s > l->tracking_hold_s)
      raise_alarm(s, out, TB_ALARM_TRACKING_ERROR, TB_SAFETY_CONTROLLED_STOP);
    else if (e > l->tracking_warn_rad_s)
      raise_alarm(s, out, TB_ALARM_TRACKING_ERROR, TB_SAFETY_WARN);
  } else {
    s->tracking_over_s = 0.0;
  }

  enum tb_safety_action act = TB_SAFETY_NONE;
  for (int a = 0; a < TB_ALARM_COUNT; a++)
    if (s->latched[a] > act)
      act = s->latched[a];
  out->action = act;
}

enum tb_safety_action tb_safety_alarm_action(const struct tb_safety *s, enum tb_safety_alarm alarm)
{
  return (unsigned)alarm < TB_ALARM_COUNT ? s->latched[alarm] : TB_SAFETY_NONE;
}

const char *tb_safety_alarm_name(enum tb_safety_alarm alarm)
{
  static const char *const names[TB_ALARM_COUNT] = {"none",
                                                    "parameters rejected",
                                                    "overspeed",
                                                    "overtorque",
                                                    "tracking error",
                                                    "implausible sensor",
                                                    "drive fault",
                                                    "heartbeat lost",
                                                    "CAN bus-off",
                                                    "cycle overrun",
                                                    "master lost",
                                                    "sample ring overflow",
                                                    "controlled stop overdue",
                                                    "record lost"};
  return (unsigned)alarm < TB_ALARM_COUNT ? names[alarm] : "unknown";
}
