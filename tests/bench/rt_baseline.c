/* SPDX-License-Identifier: Apache-2.0 */
/* The machine's baseline for the real-time tests and the station benchmark: a bare
 * clock_nanosleep loop at the control rate, with the same real-time settings, printing
 * wake-up latency quantiles, late wake-ups and overruns. */
#include <inttypes.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "tb/cli.h"
#include "tb/rt.h"

#define PROG      "rt_baseline"
#define MAX_RATE  20000
#define N_LATE    4
#define WINDOW_NS 1000000000LL

/* Wake-ups later than these fractions of the period are counted (1 = an overrun). */
static const double late_frac[N_LATE] = {0.1, 0.25, 0.5, 1.0};
static const char *const late_name[N_LATE] = {"0.1", "0.25", "0.5", "1"};

static volatile sig_atomic_t stop_signal;

static void on_stop(int signo)
{
  stop_signal = signo;
}

/* Overruns within the last second: a queue of (wake-up time, missed periods) for the
 * wake-ups that missed any. Each wake-up plans the next start after itself, so one second
 * holds at most rate + 1 wake-ups: the queue never fills. No allocation. */
struct burst {
  struct {
    int64_t t_ns;
    uint32_t n;
  } ev[MAX_RATE + 2];
  size_t head, len;
  uint64_t sum, max;
};

static void burst_add(struct burst *b, int64_t now_ns, uint64_t missed)
{
  const size_t cap = sizeof b->ev / sizeof b->ev[0];
  while (b->len > 0 && b->ev[b->head].t_ns <= now_ns - WINDOW_NS) {
    b->sum -= b->ev[b->head].n;
    b->head = (b->head + 1) % cap;
    b->len--;
  }
  if (missed == 0)
    return;
  if (b->len == cap) { /* cannot happen (above); drop the oldest rather than overflow */
    b->sum -= b->ev[b->head].n;
    b->head = (b->head + 1) % cap;
    b->len--;
  }
  size_t tail = (b->head + b->len) % cap;
  b->ev[tail].t_ns = now_ns;
  b->ev[tail].n = (uint32_t)(missed > UINT32_MAX ? UINT32_MAX : missed);
  b->len++;
  b->sum += b->ev[tail].n;
  if (b->sum > b->max)
    b->max = b->sum;
}

static int usage(FILE *f, int code)
{
  fprintf(f,
          "usage: " PROG " [--rate-hz HZ] [--seconds S] [--priority P] [--json]\n"
          "A bare periodic loop (clock_nanosleep, TIMER_ABSTIME) with mlockall and SCHED_FIFO\n"
          "where permitted: the machine's own wake-up latency at the rate.\n"
          "  --rate-hz HZ   loop rate, 10..%d (1000)\n"
          "  --seconds S    how long; SIGTERM or SIGINT ends it earlier with the figures\n"
          "                 so far (10)\n"
          "  --priority P   SCHED_FIFO priority 1..99, 0 = normal scheduling (80, as tb-station)\n"
          "  --json         one JSON object on stdout\n"
          "Figures: wake-up latency (wake-up minus planned start) p50/p99/p99.9/max; overruns\n"
          "(period starts missed because a wake-up came more than a period late) in all and\n"
          "in the worst second; wake-ups later than 0.1, 0.25, 0.5 and 1 period; CPU use.\n"
          "Exit status: 0 with figures, 1 on a clock error, 2 on bad usage.\n",
          MAX_RATE);
  return code;
}

int main(int argc, char **argv)
{
  double rate_hz = 1000.0, seconds = 10.0;
  long priority = 80;
  int json = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--rate-hz") == 0 && i + 1 < argc) {
      if (tb_cli_double(PROG, a, argv[++i], 10, MAX_RATE, &rate_hz))
        return 2;
    } else if (strcmp(a, "--seconds") == 0 && i + 1 < argc) {
      if (tb_cli_double(PROG, a, argv[++i], 0.001, 1e6, &seconds))
        return 2;
    } else if (strcmp(a, "--priority") == 0 && i + 1 < argc) {
      if (tb_cli_long(PROG, a, argv[++i], 0, 99, &priority))
        return 2;
    } else if (strcmp(a, "--json") == 0) {
      json = 1;
    } else if (strcmp(a, "--help") == 0) {
      return usage(stdout, 0);
    } else {
      fprintf(stderr, PROG ": unknown option or missing value: %s\n", a);
      return usage(stderr, 2);
    }
  }

  /* A handler that only sets a flag: clock_nanosleep returns EINTR, tb_periodic_wait
   * sleeps on to the planned start, and the loop ends after that cycle. */
  struct sigaction sa = {.sa_handler = on_stop};
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);

  char warn[512] = "";
  struct tb_rt_cfg cfg = {.lock_memory = true, .priority = (int)priority, .cpu = -1};
  if (tb_rt_setup(&cfg, warn, sizeof warn) == TB_OK && warn[0])
    fprintf(stderr, PROG ": warning: %s", warn);
  static struct tb_hist h;
  static struct burst burst;
  tb_hist_init(&h);
  int64_t period_ns = (int64_t)(1e9 / rate_hz);
  int64_t late_ns[N_LATE];
  uint64_t late[N_LATE] = {0};
  for (int j = 0; j < N_LATE; j++)
    late_ns[j] = (int64_t)(late_frac[j] * (double)period_ns);
  struct tb_periodic p;
  if (tb_periodic_init(&p, period_ns) != TB_OK)
    return 1;
  struct rusage r0, r1;
  getrusage(RUSAGE_SELF, &r0);
  int64_t t0 = tb_mono_ns();
  uint64_t n = (uint64_t)(seconds * rate_hz);
  if (n == 0)
    n = 1;
  for (uint64_t k = 0; k < n && !stop_signal; k++) {
    int64_t lat;
    int err = 0;
    uint64_t over0 = p.overruns;
    if (tb_periodic_wait(&p, &lat, &err) != TB_OK) {
      fprintf(stderr, PROG ": clock_nanosleep: %s\n", strerror(err));
      return 1;
    }
    tb_hist_add(&h, lat);
    for (int j = 0; j < N_LATE; j++)
      late[j] += lat > late_ns[j];
    burst_add(&burst, tb_mono_ns(), p.overruns - over0);
  }
  double wall = (double)(tb_mono_ns() - t0) * 1e-9;
  getrusage(RUSAGE_SELF, &r1);
  double cpu =
      (double)(r1.ru_utime.tv_sec - r0.ru_utime.tv_sec + r1.ru_stime.tv_sec - r0.ru_stime.tv_sec) +
      (double)(r1.ru_utime.tv_usec - r0.ru_utime.tv_usec + r1.ru_stime.tv_usec -
               r0.ru_stime.tv_usec) *
          1e-6;
  /* What the loop ran with, from the kernel (tb_rt_setup carries on where not permitted). */
  struct sched_param sp = {0};
  int fifo = sched_getscheduler(0) == SCHED_FIFO && sched_getparam(0, &sp) == 0;
  const char *sched = fifo ? "SCHED_FIFO" : "normal";
  if (json) {
    printf("{\"rate_hz\": %g, \"period_ns\": %" PRId64 ", \"seconds\": %.3f, \"cycles\": %" PRIu64
           ", \"overruns\": %" PRIu64 ", \"overruns_max_1s\": %" PRIu64 ", \"late\": {",
           rate_hz, period_ns, wall, p.cycles, p.overruns, burst.max);
    for (int j = 0; j < N_LATE; j++)
      printf("%s\"%s\": %" PRIu64, j ? ", " : "", late_name[j], late[j]);
    printf("}, \"latency_ns\": {\"p50\": %" PRId64 ", \"p99\": %" PRId64 ", \"p999\": %" PRId64
           ", \"max\": %" PRId64 "}, \"cpu_fraction\": %.4f, \"scheduling\": \"%s\", "
           "\"priority\": %ld, \"stopped_by\": \"%s\"}\n",
           tb_hist_quantile(&h, 0.5), tb_hist_quantile(&h, 0.99), tb_hist_quantile(&h, 0.999),
           h.max_ns, cpu / wall, sched, fifo ? (long)sp.sched_priority : 0L,
           stop_signal == SIGTERM  ? "SIGTERM"
           : stop_signal == SIGINT ? "SIGINT"
                                   : "time");
  } else {
    printf("baseline clock_nanosleep loop at %g Hz (%s) for %.1f s: wake-up latency p50 %.1f us, "
           "p99 %.1f us, p99.9 %.1f us, max %.1f us; %" PRIu64 " overruns (worst second %" PRIu64
           "); %" PRIu64 " wake-ups later than half a period; CPU %.2f %%\n",
           rate_hz, sched, wall, 1e-3 * (double)tb_hist_quantile(&h, 0.5),
           1e-3 * (double)tb_hist_quantile(&h, 0.99), 1e-3 * (double)tb_hist_quantile(&h, 0.999),
           1e-3 * (double)h.max_ns, p.overruns, burst.max, late[2], 100.0 * cpu / wall);
  }
  return 0;
}
