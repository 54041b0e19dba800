/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_an_lowpass_zero_phase against its analytic gain 1 / (1 + r^4),
 * r = tan(pi f dt) / tan(pi fc dt), and zero phase. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>

#include "tb/analysis.h"

#define N  20000
#define DT 1e-3

/* Amplitude and phase of y against a sine of f_hz, fitted over the middle half (the ends
 * carry the start-up of each pass). */
static void fit_sine(const double *y, double f_hz, double *amp, double *phase)
{
  double s = 0, c = 0;
  size_t m = 0;
  for (size_t i = N / 4; i < 3 * N / 4; i++, m++) {
    double w = 2 * M_PI * f_hz * (double)i * DT;
    s += y[i] * sin(w);
    c += y[i] * cos(w);
  }
  *amp = 2.0 * hypot(s, c) / (double)m;
  *phase = atan2(c, s);
}

static void check(double f_hz, double fc_hz, double tol_rel)
{
  static double x[N], y[N];
  for (size_t i = 0; i < N; i++)
    x[i] = sin(2 * M_PI * f_hz * (double)i * DT);
  tb_an_lowpass_zero_phase(x, y, N, fc_hz, DT);
  double r = tan(M_PI * f_hz * DT) / tan(M_PI * fc_hz * DT);
  double want = 1.0 / (1.0 + r * r * r * r), amp, phase;
  fit_sine(y, f_hz, &amp, &phase);
  assert_true(fabs(amp - want) <= tol_rel * want);
  assert_true(fabs(phase) < 1e-3); /* zero phase: forward and backward cancel */
}

/* Whole periods in the fit window; tolerances from the fit's leakage (1e-3 relative at
 * the pass band, 2 % in the stop band where the amplitude is 5.6e-5). */
static void test_pass_band(void **state)
{
  (void)state;
  check(2.0, 20.0, 1e-3);
}

static void test_cut_off(void **state)
{
  (void)state;
  check(20.0, 20.0, 1e-3); /* half the amplitude at fc (each pass -3 dB) */
}

static void test_stop_band(void **state)
{
  (void)state;
  check(200.0, 20.0, 0.02);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_pass_band),
      cmocka_unit_test(test_cut_off),
      cmocka_unit_test(test_stop_band),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
