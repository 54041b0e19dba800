/* SPDX-License-Identifier: Apache-2.0 */
/* Benchmark: wall time of one tb_ctl_2dof_step (the station's per-cycle control cost). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "tb/control.h"

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void bench_2dof_step(void **state)
{
  (void)state;
  const struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(1e-3);
  struct tb_ctl_2dof c;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, NULL, 0), TB_OK);
  tb_ctl_2dof_reset(&c, 20.0, -2520.0);
  const long n = 2000000;
  double sink = 0.0;
  const double t0 = now_s();
  for (long k = 0; k < n; k++) {
    const struct tb_ctl_2dof_in in = {.speed_target_rad_s = 20.0 + 1e-3 * sin(1e-3 * (double)k),
                                      .accel_target_rad_s2 = 1e-3 * cos(1e-3 * (double)k),
                                      .speed_rad_s = 20.0,
                                      .torque_drive_nm = 3000.0,
                                      .dt_s = 1e-3};
    struct tb_ctl_2dof_out out;
    assert_int_equal(tb_ctl_2dof_step(&c, &in, &out), TB_OK);
    sink += out.torque_cmd;
  }
  const double dt = now_s() - t0;
  printf("bench tb_ctl_2dof_step: %.1f ns per step (%ld steps; budget at 5 kHz: 200000 ns)\n",
         1e9 * dt / (double)n, n);
  assert_true(isfinite(sink));
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(bench_2dof_step)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
