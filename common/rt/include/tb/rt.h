/* SPDX-License-Identifier: Apache-2.0 */
/* tb_rt: real-time set-up (memory lock, SCHED_FIFO, affinity), a periodic timer with
 * wake-up latency and overrun accounting, and an allocation-free latency histogram. */
#ifndef TB_RT_H
#define TB_RT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <time.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- set-up of the calling thread (not cycle-safe) ----------------------------------- */

struct tb_rt_cfg {
  bool lock_memory; /**< mlockall(MCL_CURRENT | MCL_FUTURE) */
  int priority;     /**< SCHED_FIFO priority, clamped to the system's range; 0 = leave */
  int cpu;          /**< pin the thread to this CPU; -1 = leave */
};

/**
 * Apply cfg to the calling thread. What is not permitted (no CAP_SYS_NICE, rlimits) is
 * reported in warn (one line per item) and skipped: the caller carries on.
 * @return TB_OK (possibly with warnings) or TB_EINVAL (cpu out of range).
 */
TB_MUST_CHECK int tb_rt_setup(const struct tb_rt_cfg *cfg, char *warn, size_t warn_len);

/* ---- latency histogram (no allocation, cycle-safe) ----------------------------------- */

#define TB_HIST_BUCKETS 2048

/** Log-linear histogram of non-negative nanosecond values: exact below 128 ns, then
 * 64 buckets per octave (1.1 %) up to about 60 s; larger values land in the last bucket. */
struct tb_hist {
  uint64_t count;
  int64_t min_ns, max_ns;
  double sum_ns;
  uint64_t bucket[TB_HIST_BUCKETS];
};

void tb_hist_init(struct tb_hist *h);
/** Add one value (negative values count as 0). Cycle-safe. */
void tb_hist_add(struct tb_hist *h, int64_t value_ns);
/** Value at quantile q in 0..1 (upper edge of its bucket, max for q = 1). */
int64_t tb_hist_quantile(const struct tb_hist *h, double q);
double tb_hist_mean(const struct tb_hist *h);

/* ---- periodic timer (cycle-safe after init) ------------------------------------------ */

struct tb_periodic {
  int64_t period_ns;
  struct timespec next; /**< planned start of the next cycle, CLOCK_MONOTONIC */
  uint64_t cycles;
  uint64_t overruns; /**< cycles skipped because a wake-up came later than a period */
};

/** Start a timer whose first cycle begins one period from now. */
TB_MUST_CHECK int tb_periodic_init(struct tb_periodic *p, int64_t period_ns);

/**
 * Sleep until the next planned start (clock_nanosleep, TIMER_ABSTIME), then plan the one
 * after. A wake-up more than one period late skips the missed starts and counts them as
 * overruns, so the schedule stays phase-locked to the first start.
 * @param latency_ns wake-up time minus planned start (may be NULL)
 * @return TB_OK, or TB_EIO with the clock_nanosleep error in *err (may be NULL).
 */
TB_MUST_CHECK int tb_periodic_wait(struct tb_periodic *p, int64_t *latency_ns, int *err);

/** CLOCK_MONOTONIC and CLOCK_REALTIME now, in nanoseconds. Cycle-safe. */
int64_t tb_mono_ns(void);
int64_t tb_real_ns(void);

/** Add ns to a timespec, normalised. */
void tb_timespec_add_ns(struct timespec *t, int64_t ns);

#ifdef __cplusplus
}
#endif
#endif
