/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_calib_procs: the standard-flywheel procedure finds the rig's true inertia
 * (paper §4.1), follows a plate override, and a bad bench is refused with its path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/calib_procs.h"

#define RPM (2.0 * M_PI / 60.0)

static char bench[512];

static struct tb_cal_proc_cfg standard_cfg(const struct tb_stc_settings *st)
{
  /* tb-calib standard's defaults: the paper's torques and speed window (150-200 rpm). */
  return (struct tb_cal_proc_cfg){.kind = TB_CAL_PROC_STANDARD,
                                  .bench = bench,
                                  .rate_hz = 1000.0,
                                  .station = st,
                                  .w_lo_rad_s = 150 * RPM,
                                  .w_hi_rad_s = 200 * RPM,
                                  .torque1_nm = 3140.09,
                                  .torque2_nm = 3674.7,
                                  .reference_kgm2 = NAN,
                                  .coast = true,
                                  .decel_tol_rel = 0.1,
                                  .max_time_s = 300,
                                  .plate_kgm2 = NAN,
                                  .gear_ratio = NAN,
                                  .means = TB_CAL_SPEED_MEANS,
                                  .aba = true};
}

/* 400 kg m^2 of plates through 1:2.36 (flywheel.yaml): J = 2227.84 kg m^2. The rig's true
 * value is the plant's; the measurement comes only from the recorded speed and measured
 * torque (with flywheel.yaml's meter noise), so it can miss: within 0.05 % (tb-calib
 * reaches -0.0002 %; the paper's own figure is 0.19 %). */
static void test_standard_finds_true_inertia(void **state)
{
  (void)state;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  struct tb_cal_proc_cfg c = standard_cfg(&st);
  struct tb_cal_proc_result res;
  char err[512] = "";
  assert_int_equal(tb_cal_proc_two_torque(&c, &res, err, sizeof err), TB_OK);
  assert_true(fabs(res.true_kgm2 - 2227.84) < 1e-6);
  assert_true(fabs(res.j.inertia_kgm2 / res.true_kgm2 - 1.0) < 5e-4);
  /* both phases accelerate, the second faster (T2 > T1) */
  assert_true(res.p2.accel_rad_s2 > res.p1.accel_rad_s2 && res.p1.accel_rad_s2 > 0.0);
  assert_true(res.decel_done);
}

/* A plate override changes the true value by ratio^2 and the measurement follows it. */
static void test_override_followed(void **state)
{
  (void)state;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  struct tb_cal_proc_cfg c = standard_cfg(&st);
  c.plate_kgm2 = 750.0;
  c.coast = false;
  struct tb_cal_proc_result res;
  char err[512] = "";
  assert_int_equal(tb_cal_proc_two_torque(&c, &res, err, sizeof err), TB_OK);
  assert_true(fabs(res.true_kgm2 - 750.0 * 2.36 * 2.36) < 1e-6);
  assert_true(fabs(res.j.inertia_kgm2 / res.true_kgm2 - 1.0) < 5e-4);
}

static void test_refusals(void **state)
{
  (void)state;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  struct tb_cal_proc_cfg c = standard_cfg(&st);
  struct tb_cal_proc_result res;
  char err[512] = "";
  c.bench = "/nonexistent/bench.yaml";
  assert_int_not_equal(tb_cal_proc_two_torque(&c, &res, err, sizeof err), TB_OK);
  assert_non_null(strstr(err, "/nonexistent/bench.yaml"));
}

int main(int argc, char **argv)
{
  const char *src = argc > 1 ? argv[1] : getenv("TB_SOURCE_DIR");
  if (!src)
    src = ".";
  snprintf(bench, sizeof bench, "%s/deploy/benches/flywheel.yaml", src);
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_standard_finds_true_inertia),
      cmocka_unit_test(test_override_followed),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
