/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_clock: when the bench simulator steps, lock-step or phase-locked to SYNC, I/O-free. */
#ifndef TB_PLANT_CLOCK_H
#define TB_PLANT_CLOCK_H

#include <stdbool.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Lock-step: every SYNC the station sends is answered by exactly one plant step of one
 * control period of simulated time, as fast as the CPU allows; simulated time is
 * ticks * period, never wall time, so two runs are identical.
 *
 * Real time: the plant steps on its own periodic timer (the service sleeps with
 * clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until tb_plant_clock_next_ns()), and a
 * second-order phase-locked loop keeps each tick at phase_ns after the station's SYNC:
 * on every SYNC the phase error e (tick time minus SYNC + phase, wrapped to half a period)
 * moves the next tick by -kp e and the period by -ki e (integral), both clamped.
 * Times are CLOCK_MONOTONIC nanoseconds given by the caller, so tests run on made-up time.
 */

enum tb_plant_clock_mode { TB_PLANT_CLOCK_LOCKSTEP, TB_PLANT_CLOCK_REALTIME };

struct tb_plant_clock_cfg {
  enum tb_plant_clock_mode mode;
  int64_t period_ns;   /**< control period, 10 us .. 1 s */
  int64_t phase_ns;    /**< tick this long after SYNC, 0 <= phase < period */
  double kp;           /**< phase gain per SYNC, 0 < kp <= 1 (0.3 is a good default) */
  double ki;           /**< frequency gain per SYNC, 0 <= ki <= kp (0.05) */
  int64_t max_slew_ns; /**< largest phase correction per SYNC, > 0 (period / 10) */
  int64_t lock_ns;     /**< |error| at or below this for 8 SYNCs in a row is "locked", > 0 */
};

struct tb_plant_clock {
  struct tb_plant_clock_cfg cfg;
  bool started;                /**< a first SYNC has been seen (real time) */
  int64_t next_tick_ns;        /**< absolute time of the next tick (real time) */
  double period_corr_ns;       /**< integral term: period = period_ns - period_corr_ns */
  double next_frac_ns;         /**< sub-nanosecond remainder of the tick schedule */
  uint64_t ticks;              /**< steps taken */
  uint64_t syncs;              /**< SYNCs seen */
  int64_t last_error_ns;       /**< phase error at the last SYNC */
  int64_t max_error_locked_ns; /**< largest |error| seen while locked */
  unsigned in_lock;            /**< consecutive SYNCs within lock_ns */
  bool locked;
};

/** Defaults for a period: kp 0.3, ki 0.05, slew period/10, lock 5 % of the period. */
void tb_plant_clock_cfg_default(struct tb_plant_clock_cfg *cfg, enum tb_plant_clock_mode mode,
                                int64_t period_ns);

/** Check cfg and start the clock. Cycle-safe. @return TB_OK or TB_EINVAL. */
TB_MUST_CHECK int tb_plant_clock_init(struct tb_plant_clock *c,
                                      const struct tb_plant_clock_cfg *cfg);

/**
 * A SYNC was received at sync_ns. Lock-step: returns 1 (take one step now). Real time:
 * updates the loop and returns 0 (steps come from the timer). Cycle-safe.
 * @return steps to take now (0 or 1), or TB_EINVAL.
 */
TB_MUST_CHECK int tb_plant_clock_on_sync(struct tb_plant_clock *c, int64_t sync_ns);

/**
 * Real time: absolute time of the next tick. TB_EAGAIN before the first SYNC (the service
 * then waits for SYNC) and in lock-step mode. Cycle-safe.
 */
TB_MUST_CHECK int tb_plant_clock_next_ns(const struct tb_plant_clock *c, int64_t *next_ns);

/**
 * Count one step. Real time: call when woken at (or after) the next tick with the time
 * now; the schedule moves on by one period, and whole periods missed are skipped and
 * counted. Lock-step: call once per step; now_ns is ignored. Cycle-safe.
 * @param overruns_out periods skipped because the wake-up was late (may be NULL)
 * @return TB_OK, TB_EINVAL, TB_EAGAIN (real time before the first SYNC)
 */
TB_MUST_CHECK int tb_plant_clock_tick(struct tb_plant_clock *c, int64_t now_ns,
                                      uint64_t *overruns_out);

/** Simulated time of the plant: ticks * period, in seconds. Cycle-safe. */
double tb_plant_clock_sim_time_s(const struct tb_plant_clock *c);

#ifdef __cplusplus
}
#endif
#endif
