/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an benchmark (label bench): cost per sample of the analyses on a long 5 kHz run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tb/analysis.h"

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
  /* 600 s at 5 kHz: speed ramps up and down every 20 s, with encoder noise */
  const size_t n = 3000001;
  double *t = malloc(n * sizeof *t), *w = malloc(n * sizeof *w), *a = malloc(n * sizeof *a),
         *tq = malloc(n * sizeof *tq), *rd = malloc(n * sizeof *rd), *d = malloc(n * sizeof *d);
  if (!t || !w || !a || !tq || !rd || !d)
    return 1;
  unsigned long long lcg = 1;
  for (size_t i = 0; i < n; i++) {
    t[i] = (double)i / 5000.0;
    double ph = fmod(t[i], 20.0);
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    w[i] = 5.0 + (ph < 10.0 ? 0.5 * ph : 5.0 - 0.5 * (ph - 10.0)) +
           1e-3 * ((double)(lcg >> 11) / 9007199254740992.0 - 0.5);
    a[i] = ph < 10.0 ? 0.5 : -0.5;
    tq[i] = 6000.0;
    rd[i] = 4204.0;
  }
  struct tb_an_series s = {.n = n,
                           .t_s = t,
                           .speed_rad_s = w,
                           .target_speed_rad_s = w,
                           .target_accel_rad_s2 = a,
                           .torque_meas_nm = tq,
                           .road_torque_nm = rd};
  double t0 = now_s();
  if (tb_an_derivative(t, w, n, 0.2, d) < 0)
    return 1;
  double t1 = now_s();
  struct tb_an_detect_cfg cfg = {.fit_window_s = 0.2, .min_accel = 0.05, .min_duration_s = 1.0};
  struct tb_an_window win[64];
  size_t count = 0;
  int ret = tb_an_detect_accel(t, w, n, &cfg, d, win, 64, &count);
  if (ret < 0 && ret != TB_ENOSPC)
    return 1;
  double t2 = now_s();
  struct tb_an_load l;
  if (tb_an_load_test(&s, 2723.6, (struct tb_an_window){0.0, 600.0}, &l) < 0)
    return 1;
  double t3 = now_s();
  struct tb_an_resp_cfg rc = {.tol_rel = 0.01,
                              .event_delta = 0.05,
                              .min_accel = 0.05,
                              .max_time_s = 0.5,
                              .hist_bin_s = 0.005};
  struct tb_an_resp r;
  uint32_t hist[20];
  if (tb_an_response_continuous(t, d, a, n, &rc, NULL, 0, hist, 20, &r) < 0)
    return 1;
  double t4 = now_s();
  const double ns = 1e9 / (double)n;
  printf("bench_analysis: %zu samples (600 s at 5 kHz)\n", n);
  printf("  derivative (0.2 s window)   %7.2f ns/sample  %7.1f ms\n", (t1 - t0) * ns,
         (t1 - t0) * 1e3);
  printf("  detect_accel (%zu bands)     %7.2f ns/sample  %7.1f ms\n", count, (t2 - t1) * ns,
         (t2 - t1) * 1e3);
  printf("  load_test (whole run)       %7.2f ns/sample  %7.1f ms\n", (t3 - t2) * ns,
         (t3 - t2) * 1e3);
  printf("  response_continuous (%zu ev) %7.2f ns/sample  %7.1f ms\n", r.events, (t4 - t3) * ns,
         (t4 - t3) * 1e3);
  free(t), free(w), free(a), free(tq), free(rd), free(d);
  return 0;
}
