/* SPDX-License-Identifier: Apache-2.0 */
/* Real-time set-up, periodic timer and latency histogram. */
#include "tb/rt.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

static void append(char *buf, size_t len, const char *fmt, ...)
{
  if (!buf || len == 0)
    return;
  size_t used = strnlen(buf, len);
  if (used >= len - 1)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf + used, len - used, fmt, ap);
  va_end(ap);
}

int tb_rt_setup(const struct tb_rt_cfg *cfg, char *warn, size_t warn_len)
{
  if (!cfg)
    return TB_EINVAL;
  if (warn && warn_len)
    warn[0] = '\0';
  long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  if (cfg->cpu < -1 || (cfg->cpu >= 0 && cfg->cpu >= ncpu))
    return TB_EINVAL;
  if (cfg->lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    append(warn, warn_len, "mlockall: %s (pages may be swapped out)\n", strerror(errno));
  if (cfg->priority > 0) {
    /* Clamp to the system's range, as chrony's SYS_Posix_SetScheduler does. */
    int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    struct sched_param sp = {.sched_priority = cfg->priority < lo   ? lo
                                               : cfg->priority > hi ? hi
                                                                    : cfg->priority};
    int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0)
      append(warn, warn_len, "SCHED_FIFO priority %d: %s (running time-shared)\n",
             sp.sched_priority, strerror(rc));
  }
  if (cfg->cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET((size_t)cfg->cpu, &set);
    int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc != 0)
      append(warn, warn_len, "CPU affinity %d: %s\n", cfg->cpu, strerror(rc));
  }
  return TB_OK;
}

/* Buckets: values below 128 ns one per ns; above, 64 buckets per octave (about 1.1 %). */
#define LINEAR     128
#define PER_OCTAVE 64

static size_t bucket_of(int64_t v)
{
  if (v < LINEAR)
    return (size_t)(v < 0 ? 0 : v);
  double b = LINEAR + PER_OCTAVE * log2((double)v / LINEAR);
  size_t i = (size_t)b;
  return i >= TB_HIST_BUCKETS ? TB_HIST_BUCKETS - 1 : i;
}

static int64_t bucket_upper(size_t i)
{
  if (i < LINEAR)
    return (int64_t)i;
  return (int64_t)ceil(LINEAR * exp2((double)(i + 1 - LINEAR) / PER_OCTAVE));
}

void tb_hist_init(struct tb_hist *h)
{
  memset(h, 0, sizeof *h);
  h->min_ns = INT64_MAX;
  h->max_ns = INT64_MIN;
}

void tb_hist_add(struct tb_hist *h, int64_t v)
{
  if (v < 0)
    v = 0;
  h->count++;
  h->sum_ns += (double)v;
  if (v < h->min_ns)
    h->min_ns = v;
  if (v > h->max_ns)
    h->max_ns = v;
  h->bucket[bucket_of(v)]++;
}

int64_t tb_hist_quantile(const struct tb_hist *h, double q)
{
  if (h->count == 0)
    return 0;
  if (q >= 1.0)
    return h->max_ns;
  uint64_t rank = (uint64_t)ceil(q * (double)h->count);
  if (rank == 0)
    rank = 1;
  uint64_t seen = 0;
  for (size_t i = 0; i < TB_HIST_BUCKETS; i++) {
    seen += h->bucket[i];
    if (seen >= rank) {
      int64_t up = bucket_upper(i);
      return up > h->max_ns ? h->max_ns : up;
    }
  }
  return h->max_ns;
}

double tb_hist_mean(const struct tb_hist *h)
{
  return h->count ? h->sum_ns / (double)h->count : 0.0;
}

void tb_timespec_add_ns(struct timespec *t, int64_t ns)
{
  int64_t total = (int64_t)t->tv_nsec + ns % 1000000000;
  t->tv_sec += (time_t)(ns / 1000000000);
  while (total >= 1000000000) {
    total -= 1000000000;
    t->tv_sec++;
  }
  while (total < 0) {
    total += 1000000000;
    t->tv_sec--;
  }
  t->tv_nsec = (long)total;
}

static int64_t ts_ns(const struct timespec *t)
{
  return (int64_t)t->tv_sec * 1000000000 + t->tv_nsec;
}

int64_t tb_mono_ns(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return ts_ns(&t);
}

int64_t tb_real_ns(void)
{
  struct timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  return ts_ns(&t);
}

int tb_periodic_init(struct tb_periodic *p, int64_t period_ns)
{
  if (!p || period_ns < 10000 || period_ns > 10000000000LL)
    return TB_EINVAL;
  memset(p, 0, sizeof *p);
  p->period_ns = period_ns;
  clock_gettime(CLOCK_MONOTONIC, &p->next);
  tb_timespec_add_ns(&p->next, period_ns);
  return TB_OK;
}

int tb_periodic_wait(struct tb_periodic *p, int64_t *latency_ns, int *err)
{
  int rc;
  do {
    rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &p->next, NULL);
  } while (rc == EINTR);
  if (rc != 0) {
    /* clock_nanosleep returns its error; it does not set errno. */
    if (err)
      *err = rc;
    return TB_EIO;
  }
  int64_t now = tb_mono_ns();
  int64_t lat = now - ts_ns(&p->next);
  if (latency_ns)
    *latency_ns = lat;
  p->cycles++;
  tb_timespec_add_ns(&p->next, p->period_ns);
  if (lat > p->period_ns) {
    int64_t missed = lat / p->period_ns;
    p->overruns += (uint64_t)missed;
    tb_timespec_add_ns(&p->next, missed * p->period_ns);
  }
  return TB_OK;
}
