/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_cal against the paper's numbers (§4.1, §4.2, §5.1 Table 1) and analytic
 * phases (constant resistance: eq. 45-47 are then exact). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/calib.h"
#include "tb/calib_file.h"

#define N 20000
static double t_a[N], w_a[N], q_a[N];
static uint64_t rng = 0x2545F4914F6CDD1DULL;

static double gauss(void)
{
  double u1, u2;
  do {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    u1 = (double)(rng >> 11) * 0x1.0p-53;
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    u2 = (double)(rng >> 11) * 0x1.0p-53;
  } while (u1 <= 0.0);
  return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

/* A phase of J ω' = T − T_d (constant T_d) from w0, 1 kHz, with torque noise sd_nm and
 * speed noise sd_w. */
static struct tb_cal_series phase(double j, double torque, double td, double w0, double sd_nm,
                                  double sd_w, size_t n)
{
  double a = (torque - td) / j;
  for (size_t i = 0; i < n; i++) {
    t_a[i] = 1e-3 * (double)i;
    w_a[i] = w0 + a * t_a[i] + sd_w * gauss();
    q_a[i] = torque + sd_nm * gauss();
  }
  return (struct tb_cal_series){.n = n, .t_s = t_a, .speed_rad_s = w_a, .torque_nm = q_a};
}

/* Paper Fig. 16: 3140.09 N·m at 1.3 rad/s², 3674.7 N·m at 1.54 rad/s²: eq. 47 gives
 * 534.61 / 0.24 = 2227.54 (the paper prints 2229.94 from unrounded accelerations); Fig. 21
 * (basic inertia): 120 / 0.23 = 521.74 (paper 523.96, same rounding). */
static void test_eq47_paper_numbers(void **state)
{
  (void)state;
  struct tb_cal_phase p1 = {.accel_rad_s2 = 1.3, .torque_nm = 3140.09};
  struct tb_cal_phase p2 = {.accel_rad_s2 = 1.54, .torque_nm = 3674.7};
  struct tb_cal_inertia r;
  assert_int_equal(tb_cal_two_torque(&p1, &p2, TB_CAL_TIME_MEANS, 2227.84, &r), TB_OK);
  assert_true(fabs(r.inertia_kgm2 - 534.61 / 0.24) < 1e-9 * 2227.0); /* rounding only */
  assert_true(fabs(r.deviation - (534.61 / 0.24 / 2227.84 - 1.0)) < 1e-12);
  assert_true(fabs(r.resistance1_nm - r.resistance2_nm) < 1e-9); /* eq. 45 = eq. 46 */
  struct tb_cal_phase b1 = {.accel_rad_s2 = 1.79, .torque_nm = 1500};
  struct tb_cal_phase b2 = {.accel_rad_s2 = 2.02, .torque_nm = 1620};
  assert_int_equal(tb_cal_two_torque(&b1, &b2, TB_CAL_TIME_MEANS, NAN, &r), TB_OK);
  assert_true(fabs(r.inertia_kgm2 - 120.0 / 0.23) < 1e-9);
  assert_true(isnan(r.deviation));
  /* Errors: equal accelerations, no torque, bad reference. */
  assert_int_equal(tb_cal_two_torque(&b1, &b1, TB_CAL_TIME_MEANS, NAN, &r), TB_ERANGE);
  struct tb_cal_phase coast = {.accel_rad_s2 = -0.2, .torque_nm = NAN};
  assert_int_equal(tb_cal_two_torque(&b1, &coast, TB_CAL_TIME_MEANS, NAN, &r), TB_EINVAL);
  assert_int_equal(tb_cal_two_torque(&b1, &b2, TB_CAL_TIME_MEANS, -1.0, &r), TB_EINVAL);
  /* Speed means not computed (NAN): refused. */
  b1.accel_sw_rad_s2 = b1.torque_sw_nm = NAN;
  assert_int_equal(tb_cal_two_torque(&b1, &b2, TB_CAL_SPEED_MEANS, NAN, &r), TB_EINVAL);
  assert_int_equal(tb_cal_two_torque(NULL, &b2, TB_CAL_TIME_MEANS, NAN, &r), TB_EINVAL);
}

/* Two analytic phases of 2227.84 kg·m² with a steady 150 N·m resistance over 100..150 rpm,
 * with 5 N·m torque-meter noise and 1 mrad/s speed noise: J back within 0.1 % (each LSQ
 * slope has sd ~1.5e-5 rad/s², so J has sd ~0.01 % over Δα = 0.24; 0.1 % leaves room for
 * the noisy window edges, and is 5x tighter than the 0.5 %). */
static void test_two_torque_analytic(void **state)
{
  (void)state;
  const double j = 2227.84, td = 150.0, lo = 100.0 * M_PI / 30.0, hi = 150.0 * M_PI / 30.0;
  struct tb_cal_phase p1, p2;
  struct tb_cal_series s = phase(j, 3140.09, td, 0.0, 5.0, 1e-3, N);
  assert_int_equal(tb_cal_phase_fit(&s, lo, hi, false, NULL, &p1), TB_OK);
  /* LSQ slope noise: 1e-3 · sqrt(12 / (n T²)) ≈ 1.5e-5 rad/s² for ~3900 samples over 3.9 s */
  assert_true(fabs(p1.accel_rad_s2 - (3140.09 - td) / j) < 1e-4);
  assert_true(p1.t0_s > 0.0 && p1.t1_s > p1.t0_s && p1.n > 1000);
  s = phase(j, 3674.7, td, 0.0, 5.0, 1e-3, N);
  assert_int_equal(tb_cal_phase_fit(&s, lo, hi, false, NULL, &p2), TB_OK);
  struct tb_cal_inertia r;
  assert_int_equal(tb_cal_two_torque(&p1, &p2, TB_CAL_TIME_MEANS, j, &r), TB_OK);
  print_message("two-torque: J %.3f (%.4f %%), T_d %.2f N·m\n", r.inertia_kgm2, 100 * r.deviation,
                r.resistance1_nm);
  assert_true(fabs(r.deviation) < 1e-3);
  assert_true(fabs(r.resistance1_nm - td) < 2.0);
  /* A phase that never reaches the window, and a bad window. */
  s = phase(j, 3140.09, td, 0.0, 0.0, 0.0, 100);
  assert_int_equal(tb_cal_phase_fit(&s, lo, hi, false, NULL, &p1), TB_ENOENT);
  assert_int_equal(tb_cal_phase_fit(&s, hi, lo, false, NULL, &p1), TB_EINVAL);
  assert_int_equal(tb_cal_phase_fit(NULL, lo, hi, false, NULL, &p1), TB_EINVAL);
}

/* A viscous resistance B ω (ω(t) = (T/B)(1 − e^(−t B/J)), exact): over 150..200 rpm the
 * time means leave an error (the phases weight the speeds differently), the speed-weighted
 * means cancel R(ω) and give J within 0.05 % (the derivative's end effects and the
 * discrete sums; noise-free samples). */
static double t_b[N], w_b[N], q_b[N], scratch[N];
static void test_speed_means_cancel_viscous(void **state)
{
  (void)state;
  const double j = 523.96, b = 24.0, lo = 150.0 * M_PI / 30.0, hi = 200.0 * M_PI / 30.0;
  const double tq[2] = {755.0, 816.0};
  struct tb_cal_phase ph[2];
  for (int k = 0; k < 2; k++) {
    double *t = k ? t_b : t_a, *w = k ? w_b : w_a, *q = k ? q_b : q_a;
    for (size_t i = 0; i < N; i++) {
      t[i] = 2e-3 * (double)i; /* 40 s at 500 Hz */
      w[i] = tq[k] / b * (1.0 - exp(-t[i] * b / j));
      q[i] = tq[k]; /* the driving torque; J ω' = T − b ω */
    }
    struct tb_cal_series s = {.n = N, .t_s = t, .speed_rad_s = w, .torque_nm = q};
    assert_int_equal(tb_cal_phase_fit(&s, lo, hi, false, scratch, &ph[k]), TB_OK);
  }
  struct tb_cal_inertia rt, rs;
  assert_int_equal(tb_cal_two_torque(&ph[0], &ph[1], TB_CAL_TIME_MEANS, j, &rt), TB_OK);
  assert_int_equal(tb_cal_two_torque(&ph[0], &ph[1], TB_CAL_SPEED_MEANS, j, &rs), TB_OK);
  print_message("viscous: time means %.3f %%, speed means %.4f %%\n", 100 * rt.deviation,
                100 * rs.deviation);
  assert_true(fabs(rs.deviation) < 5e-4);
  assert_true(fabs(rt.deviation) > 5.0 * fabs(rs.deviation)); /* the case the option is for */
  /* Resistance at the window's mean speed: b · (lo + hi) / 2 (to 1 %). */
  assert_true(fabs(rs.resistance1_nm - b * 0.5 * (lo + hi)) < 0.01 * b * 0.5 * (lo + hi));
}

/* Coast down at a steady 0.23 rad/s² (paper §4.1: 0.24, 0.23, 0.23): three intervals agree
 * (spread from 1 mrad/s noise well under 5 %); a resistance that grows with speed (pure
 * viscous, ω' = −ω/τ from 20 to 5 rad/s) does not (decelerations differ ~2×). */
static void test_decel_check(void **state)
{
  (void)state;
  const double j = 2227.84;
  struct tb_cal_series s = phase(j, 0.0, 0.23 * j, 16.0, 0.0, 1e-3, N);
  struct tb_cal_decel d;
  assert_int_equal(tb_cal_decel_check(&s, 11.0, 15.5, 3, j, 0.05, &d), TB_OK);
  assert_int_equal(d.n_intervals, 3);
  for (size_t k = 0; k < 3; k++)
    assert_true(fabs(d.accel_rad_s2[k] + 0.23) < 2e-3);
  assert_true(d.steady);
  assert_true(fabs(d.resistance_nm - 0.23 * j) < 0.01 * 0.23 * j);
  for (size_t i = 0; i < N; i++) {
    t_a[i] = 1e-3 * (double)i;
    w_a[i] = 20.0 * exp(-t_a[i] / 8.0);
  }
  assert_int_equal(tb_cal_decel_check(&s, 6.0, 18.0, 3, j, 0.05, &d), TB_OK);
  assert_false(d.steady);
  assert_true(d.spread > 0.5);
  assert_int_equal(tb_cal_decel_check(&s, 6.0, 18.0, 9, j, 0.05, &d), TB_EINVAL);
  assert_int_equal(tb_cal_decel_check(&s, 6.0, 18.0, 3, 0.0, 0.05, &d), TB_EINVAL);
}

/* Table 1 (§5.1): a bench that simulates 2723.6/2703.05 = 0.76 % too much inertia around
 * 2700 kg·m² needs 2703.05 as input for the requested 2723.6 (exact up to rounding, 1e-9). */
static void test_table_correction(void **state)
{
  (void)state;
  struct tb_cal_table t;
  tb_cal_table_init(&t, "cal-test", 523.96);
  const double k = 2723.6 / 2703.05;
  assert_int_equal(tb_cal_table_add(&t, 3500.0, 3500.0 * k), TB_OK);
  assert_int_equal(tb_cal_table_add(&t, 2000.0, 2000.0 * k), TB_OK); /* inserted in front */
  assert_int_equal(t.n, 2);
  assert_true(t.pt[0].setpoint_kgm2 == 2000.0);
  double x = 0.0, y = 0.0;
  assert_int_equal(tb_cal_table_correct(&t, 2723.6, &x), TB_OK);
  assert_true(fabs(x - 2703.05) < 1e-9 * 2703.05);
  assert_int_equal(tb_cal_table_simulated(&t, x, &y), TB_OK);
  assert_true(fabs(y - 2723.6) < 1e-9 * 2723.6);
  double dev = 0.0;
  assert_int_equal(tb_cal_table_deviation(&t, 0, &dev), TB_OK);
  /* J_a deviation: (2000 k − J_ba) / (2000 − J_ba) − 1 */
  assert_true(fabs(dev - ((2000.0 * k - 523.96) / (2000.0 - 523.96) - 1.0)) < 1e-12);
  /* Outside the measured range, errors, ordering. */
  assert_int_equal(tb_cal_table_correct(&t, 100.0, &x), TB_ERANGE);
  assert_int_equal(tb_cal_table_correct(&t, 1e6, &x), TB_ERANGE);
  assert_int_equal(tb_cal_table_correct(&t, -1.0, &x), TB_EINVAL);
  assert_int_equal(tb_cal_table_add(&t, 2000.0, 2100.0), TB_EINVAL); /* duplicate */
  assert_int_equal(tb_cal_table_add(&t, 2500.0, 1900.0), TB_ERANGE); /* not monotone */
  assert_int_equal(tb_cal_table_add(&t, NAN, 1900.0), TB_EINVAL);
  assert_int_equal(tb_cal_table_deviation(&t, 5, &dev), TB_EINVAL);
  /* One point: its ratio is used everywhere. */
  struct tb_cal_table one;
  tb_cal_table_init(&one, "one", 0.0);
  assert_int_equal(tb_cal_table_correct(&one, 2723.6, &x), TB_EINVAL); /* empty */
  assert_int_equal(tb_cal_table_add(&one, 2703.05, 2723.6), TB_OK);
  assert_int_equal(tb_cal_table_correct(&one, 2723.6, &x), TB_OK);
  assert_true(fabs(x - 2703.05) < 1e-9);
  for (size_t i = 0; i < TB_CAL_TABLE_MAX - 1; i++)
    assert_int_equal(tb_cal_table_add(&one, 3000.0 + (double)i, 3100.0 + (double)i), TB_OK);
  assert_int_equal(tb_cal_table_add(&one, 9000.0, 9100.0), TB_ENOSPC);
}

static void test_table_file(void **state)
{
  (void)state;
  const char *good = "id: cal-1\nbasic_inertia_kgm2: 523.96\npoints:\n"
                     "  - {setpoint_kgm2: 1523.96, measured_kgm2: 1530.5}\n"
                     "  - {setpoint_kgm2: 10523.96, measured_kgm2: 10560.25}\n";
  struct tb_cal_table t, back;
  char err[256] = "";
  assert_int_equal(tb_cal_table_parse("cal.yaml", good, strlen(good), &t, err, sizeof err), TB_OK);
  assert_string_equal(t.id, "cal-1");
  assert_int_equal(t.n, 2);
  assert_true(t.pt[1].measured_kgm2 == 10560.25);
  FILE *f = tmpfile();
  assert_non_null(f);
  assert_int_equal(tb_cal_table_write(&t, f), TB_OK);
  rewind(f);
  static char buf[4096];
  size_t len = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  assert_int_equal(tb_cal_table_parse("back.yaml", buf, len, &back, err, sizeof err), TB_OK);
  assert_memory_equal(&t, &back, sizeof t); /* %.17g reads back bit for bit */

  struct {
    const char *text, *msg;
  } bad[] = {
      {"id: a\nbasic_inertia_kgm2: 1\npoints: [{setpoint_kgm2: 10, measured_kgm2: 10}]\nx: 1\n",
       "cal.yaml:4: x: unknown key"},
      {"id: a\nbasic_inertia_kgm2: -3\npoints: [{setpoint_kgm2: 10, measured_kgm2: 10}]\n",
       "cal.yaml:2: basic_inertia_kgm2: -3 is below 0"},
      {"id: a b\nbasic_inertia_kgm2: 1\npoints: [{setpoint_kgm2: 10, measured_kgm2: 10}]\n",
       "cal.yaml:1: id: 'a b' has a space"},
      {"id: a\nbasic_inertia_kgm2: 1\npoints:\n - {setpoint_kgm2: 10, measured_kgm2: 10}\n"
       " - {setpoint_kgm2: 20, measured_kgm2: 9}\n",
       "cal.yaml:5: points[1].measured_kgm2: 9 is not above the previous point's 10"},
      {"id: a\nbasic_inertia_kgm2: 100\npoints: [{setpoint_kgm2: 10, measured_kgm2: 10}]\n",
       "cal.yaml:3: points[0].setpoint_kgm2: 10 is not above basic_inertia_kgm2 100"},
      {"id: a\nbasic_inertia_kgm2: 1\npoints: []\n", "cal.yaml:3: points: "},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    err[0] = '\0';
    assert_true(
        tb_cal_table_parse("cal.yaml", bad[i].text, strlen(bad[i].text), &t, err, sizeof err) < 0);
    if (!strstr(err, bad[i].msg))
      print_error("case %zu: '%s' lacks '%s'\n", i, err, bad[i].msg);
    assert_non_null(strstr(err, bad[i].msg));
  }
  assert_true(tb_cal_table_load("/nonexistent/cal.yaml", &t, err, sizeof err) < 0);
  assert_true(err[0] != '\0');
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_eq47_paper_numbers),         cmocka_unit_test(test_two_torque_analytic),
      cmocka_unit_test(test_speed_means_cancel_viscous), cmocka_unit_test(test_decel_check),
      cmocka_unit_test(test_table_correction),           cmocka_unit_test(test_table_file),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
