/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_cal_rig: the flywheel rig opens READY with an empty record, a torque-mode
 * station accelerates it on simulated time, the overrides reach the plant, and bad benches,
 * arguments and sides are refused with a message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/calib_rig.h"

static char bench[512], vehicle_bench[512];

static void test_flywheel_torque_mode(void **state)
{
  (void)state;
  static struct tb_cal_rig r;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  char err[320] = "";
  assert_int_equal(tb_cal_rig_open(&r, bench, 1000.0, &st, NULL, 3000, err, sizeof err), TB_OK);
  assert_true(r.active[0]);
  assert_true(r.dt_s == 1e-3);
  assert_int_equal(r.core[0].sm.state, TB_ST_READY);
  assert_int_equal(r.rec[0].n, 0);
  /* 400 kg m^2 of plates through 1:2.36 (flywheel.yaml). */
  assert_true(fabs(tb_plant_load_inertia_kgm2(&r.pcfg) - 2227.84) < 1e-9);
  assert_int_equal(tb_cal_rig_start(&r, 0, TB_STC_TORQUE, 3000.0, 0.0, err, sizeof err), TB_OK);
  for (int k = 0; k < 2000; k++)
    assert_int_equal(tb_cal_rig_step(&r, err, sizeof err), TB_OK);
  const struct tb_cal_rig_rec *rc = &r.rec[0];
  assert_int_equal(rc->n, 2000);
  /* One sample per period of simulated time. */
  for (size_t i = 1; i < rc->n; i++)
    assert_true(fabs(rc->t_s[i] - rc->t_s[i - 1] - 1e-3) < 1e-12);
  /* It speeds up, and the command has reached the set point through the slew limit. */
  assert_true(tb_cal_rig_speed(&r, 0) > 0.5);
  assert_true(rc->speed_rad_s[rc->n - 1] > rc->speed_rad_s[rc->n / 2]);
  assert_true(fabs(rc->torque_cmd_nm[rc->n - 1]) > 0.0);
  tb_cal_rig_set_torque(&r, 0, 0.0);
  assert_true(r.core[0].torque_setpoint_nm == 0.0);
  tb_cal_rig_close(&r);
}

static void test_overrides(void **state)
{
  (void)state;
  static struct tb_cal_rig r;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  char err[320] = "";
  struct tb_cal_rig_overrides ov = {.plate_kgm2 = 250.0, .gear_ratio = 6.48};
  assert_int_equal(tb_cal_rig_open(&r, bench, 1000.0, &st, &ov, 10, err, sizeof err), TB_OK);
  assert_true(fabs(tb_plant_load_inertia_kgm2(&r.pcfg) - 250.0 * 6.48 * 6.48) < 1e-9);
  /* A record stops at its capacity. */
  assert_int_equal(tb_cal_rig_start(&r, 0, TB_STC_TORQUE, 1000.0, 0.0, err, sizeof err), TB_OK);
  for (int k = 0; k < 20; k++)
    assert_int_equal(tb_cal_rig_step(&r, err, sizeof err), TB_OK);
  assert_int_equal(r.rec[0].n, 10);
  tb_cal_rig_close(&r);
}

static void test_refusals(void **state)
{
  (void)state;
  static struct tb_cal_rig r;
  struct tb_stc_settings st;
  tb_stc_settings_default(&st);
  char err[320] = "";
  assert_int_equal(tb_cal_rig_open(&r, vehicle_bench, 1000.0, &st, NULL, 10, err, sizeof err),
                   TB_EINVAL);
  assert_non_null(strstr(err, "rig: vehicle is not a calibration rig"));
  assert_int_equal(tb_cal_rig_open(&r, bench, 0.0, &st, NULL, 10, err, sizeof err), TB_EINVAL);
  assert_int_equal(tb_cal_rig_open(&r, NULL, 1000.0, &st, NULL, 10, err, sizeof err), TB_EINVAL);
  assert_int_equal(tb_cal_rig_open(&r, "/nonexistent/bench.yaml", 1000.0, &st, NULL, 10, err,
                                   sizeof err) == TB_OK,
                   0);
  assert_non_null(strstr(err, "/nonexistent/bench.yaml"));
  /* The flywheel rig has no powered station on the right. */
  assert_int_equal(tb_cal_rig_open(&r, bench, 1000.0, &st, NULL, 10, err, sizeof err), TB_OK);
  assert_false(r.active[1]);
  assert_int_equal(tb_cal_rig_start(&r, 1, TB_STC_TORQUE, 100.0, 0.0, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "the right side has no powered station"));
  tb_cal_rig_close(&r);
}

int main(int argc, char **argv)
{
  const char *src = argc > 1 ? argv[1] : getenv("TB_SOURCE_DIR");
  if (!src)
    src = ".";
  snprintf(bench, sizeof bench, "%s/deploy/benches/flywheel.yaml", src);
  snprintf(vehicle_bench, sizeof vehicle_bench, "%s/deploy/benches/vehicle.yaml", src);
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_flywheel_torque_mode),
      cmocka_unit_test(test_overrides),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
