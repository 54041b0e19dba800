/* SPDX-License-Identifier: Apache-2.0 */
/* The machine's baseline for the station benchmark: a bare clock_nanosleep loop at the
 * control rate, with the same real-time settings, printing wake-up latency quantiles. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "tb/rt.h"

int main(int argc, char **argv)
{
  double rate_hz = 1000.0, seconds = 10.0;
  int json = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--rate-hz") == 0 && i + 1 < argc)
      rate_hz = atof(argv[++i]);
    else if (strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
      seconds = atof(argv[++i]);
    else if (strcmp(argv[i], "--json") == 0)
      json = 1;
    else {
      fprintf(stderr, "usage: rt_baseline [--rate-hz HZ] [--seconds S] [--json]\n"
                      "A bare periodic loop (clock_nanosleep, TIMER_ABSTIME) with mlockall and\n"
                      "SCHED_FIFO 80 where permitted: the machine's own wake-up latency.\n");
      return strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (!(rate_hz >= 10 && rate_hz <= 20000 && seconds > 0)) {
    fprintf(stderr, "rt_baseline: --rate-hz 10..20000 and --seconds > 0\n");
    return 2;
  }
  char warn[512] = "";
  struct tb_rt_cfg cfg = {.lock_memory = true, .priority = 80, .cpu = -1};
  if (tb_rt_setup(&cfg, warn, sizeof warn) == TB_OK && warn[0])
    fprintf(stderr, "rt_baseline: warning: %s", warn);
  static struct tb_hist h;
  tb_hist_init(&h);
  struct tb_periodic p;
  if (tb_periodic_init(&p, (int64_t)(1e9 / rate_hz)) != TB_OK)
    return 1;
  struct rusage r0, r1;
  getrusage(RUSAGE_SELF, &r0);
  int64_t t0 = tb_mono_ns();
  uint64_t n = (uint64_t)(seconds * rate_hz);
  for (uint64_t k = 0; k < n; k++) {
    int64_t lat;
    int err = 0;
    if (tb_periodic_wait(&p, &lat, &err) != TB_OK) {
      fprintf(stderr, "rt_baseline: clock_nanosleep: %s\n", strerror(err));
      return 1;
    }
    tb_hist_add(&h, lat);
  }
  double wall = (double)(tb_mono_ns() - t0) * 1e-9;
  getrusage(RUSAGE_SELF, &r1);
  double cpu =
      (double)(r1.ru_utime.tv_sec - r0.ru_utime.tv_sec + r1.ru_stime.tv_sec - r0.ru_stime.tv_sec) +
      (double)(r1.ru_utime.tv_usec - r0.ru_utime.tv_usec + r1.ru_stime.tv_usec -
               r0.ru_stime.tv_usec) *
          1e-6;
  if (json)
    printf("{\"rate_hz\": %g, \"cycles\": %" PRIu64 ", \"overruns\": %" PRIu64
           ", \"latency_ns\": {\"p50\": %" PRId64 ", \"p99\": %" PRId64 ", \"p999\": %" PRId64
           ", \"max\": %" PRId64 "}, \"cpu_fraction\": %.4f}\n",
           rate_hz, p.cycles, p.overruns, tb_hist_quantile(&h, 0.5), tb_hist_quantile(&h, 0.99),
           tb_hist_quantile(&h, 0.999), h.max_ns, cpu / wall);
  else
    printf("baseline clock_nanosleep loop at %g Hz for %.1f s: wake-up latency p50 %.1f us, "
           "p99 %.1f us, p99.9 %.1f us, max %.1f us; %" PRIu64 " overruns; CPU %.2f %%\n",
           rate_hz, wall, 1e-3 * (double)tb_hist_quantile(&h, 0.5),
           1e-3 * (double)tb_hist_quantile(&h, 0.99), 1e-3 * (double)tb_hist_quantile(&h, 0.999),
           1e-3 * (double)h.max_ns, p.overruns, 100.0 * cpu / wall);
  return 0;
}
