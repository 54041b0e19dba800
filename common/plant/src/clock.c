/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_clock: lock-step stepping and a SYNC phase-locked loop for real-time stepping. */
#include "tb/plant_clock.h"

#include <math.h>
#include <stddef.h>

#define LOCK_COUNT 8u

void tb_plant_clock_cfg_default(struct tb_plant_clock_cfg *cfg, enum tb_plant_clock_mode mode,
                                int64_t period_ns)
{
  if (cfg == NULL)
    return;
  cfg->mode = mode;
  cfg->period_ns = period_ns;
  cfg->phase_ns = 0;
  cfg->kp = 0.3;
  cfg->ki = 0.05;
  cfg->max_slew_ns = period_ns / 10 > 0 ? period_ns / 10 : 1;
  cfg->lock_ns = period_ns / 20 > 0 ? period_ns / 20 : 1;
}

int tb_plant_clock_init(struct tb_plant_clock *c, const struct tb_plant_clock_cfg *cfg)
{
  if (c == NULL || cfg == NULL)
    return TB_EINVAL;
  if (cfg->mode != TB_PLANT_CLOCK_LOCKSTEP && cfg->mode != TB_PLANT_CLOCK_REALTIME)
    return TB_EINVAL;
  if (cfg->period_ns < 10000 || cfg->period_ns > 1000000000)
    return TB_EINVAL;
  if (cfg->phase_ns < 0 || cfg->phase_ns >= cfg->period_ns)
    return TB_EINVAL;
  if (!(cfg->kp > 0.0 && cfg->kp <= 1.0) || !(cfg->ki >= 0.0 && cfg->ki <= cfg->kp))
    return TB_EINVAL;
  if (cfg->max_slew_ns <= 0 || cfg->lock_ns <= 0)
    return TB_EINVAL;
  *c = (struct tb_plant_clock){.cfg = *cfg};
  return TB_OK;
}

static double clampd(double v, double lo, double hi)
{
  return v < lo ? lo : (v > hi ? hi : v);
}

/* Wrap e into [-P/2, P/2). */
static int64_t wrap_half(int64_t e, int64_t p)
{
  int64_t r = e % p;
  if (r < 0)
    r += p;
  if (r >= p - p / 2)
    r -= p;
  return r;
}

int tb_plant_clock_on_sync(struct tb_plant_clock *c, int64_t sync_ns)
{
  if (c == NULL)
    return TB_EINVAL;
  c->syncs++;
  if (c->cfg.mode == TB_PLANT_CLOCK_LOCKSTEP)
    return 1;

  const int64_t p = c->cfg.period_ns;
  const int64_t target = sync_ns + c->cfg.phase_ns;
  if (!c->started) {
    c->started = true;
    c->next_tick_ns = target;
    c->next_frac_ns = 0.0;
    c->last_error_ns = 0;
    return 0;
  }
  const int64_t e = wrap_half(c->next_tick_ns - target, p);
  c->last_error_ns = e;
  const double slew = (double)c->cfg.max_slew_ns;
  double move = clampd(-c->cfg.kp * (double)e, -slew, slew);
  c->next_frac_ns += move;
  double whole = trunc(c->next_frac_ns);
  c->next_tick_ns += (int64_t)whole;
  c->next_frac_ns -= whole;
  /* Frequency term, limited to 1 % of the period (a crystal is within 0.01 %). */
  c->period_corr_ns =
      clampd(c->period_corr_ns + c->cfg.ki * (double)e, -0.01 * (double)p, 0.01 * (double)p);

  int64_t ae = e < 0 ? -e : e;
  if (ae <= c->cfg.lock_ns) {
    if (c->in_lock < LOCK_COUNT)
      c->in_lock++;
  } else {
    c->in_lock = 0;
  }
  bool was_locked = c->locked;
  c->locked = c->in_lock >= LOCK_COUNT;
  if (c->locked && was_locked && ae > c->max_error_locked_ns)
    c->max_error_locked_ns = ae;
  return 0;
}

int tb_plant_clock_next_ns(const struct tb_plant_clock *c, int64_t *next_ns)
{
  if (c == NULL || next_ns == NULL)
    return TB_EINVAL;
  if (c->cfg.mode != TB_PLANT_CLOCK_REALTIME || !c->started)
    return TB_EAGAIN;
  *next_ns = c->next_tick_ns;
  return TB_OK;
}

int tb_plant_clock_tick(struct tb_plant_clock *c, int64_t now_ns, uint64_t *overruns_out)
{
  if (c == NULL)
    return TB_EINVAL;
  uint64_t overruns = 0;
  if (c->cfg.mode == TB_PLANT_CLOCK_REALTIME) {
    if (!c->started)
      return TB_EAGAIN;
    const double period = (double)c->cfg.period_ns - c->period_corr_ns;
    do {
      c->next_frac_ns += period;
      double whole = trunc(c->next_frac_ns);
      c->next_tick_ns += (int64_t)whole;
      c->next_frac_ns -= whole;
      if (c->next_tick_ns <= now_ns)
        overruns++;
    } while (c->next_tick_ns <= now_ns);
  }
  c->ticks++;
  if (overruns_out != NULL)
    *overruns_out = overruns;
  return TB_OK;
}

double tb_plant_clock_sim_time_s(const struct tb_plant_clock *c)
{
  if (c == NULL)
    return 0.0;
  return (double)c->ticks * (double)c->cfg.period_ns * 1e-9;
}
