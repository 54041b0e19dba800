/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_sig: PRNG statistics and determinism, step/ramp values, band-limited random. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/signal.h"

static void test_rng_deterministic(void **state)
{
  (void)state;
  struct tb_sig_rng a, b, c;
  tb_sig_rng_seed(&a, 42);
  tb_sig_rng_seed(&b, 42);
  tb_sig_rng_seed(&c, 43);
  int differ = 0;
  for (int i = 0; i < 1000; i++) {
    uint64_t x = tb_sig_rng_u64(&a);
    assert_true(x == tb_sig_rng_u64(&b));
    differ += x != tb_sig_rng_u64(&c);
  }
  assert_true(differ > 990);
  /* Seed 0 must not give the all-zero state (which would output zeros forever). */
  tb_sig_rng_seed(&a, 0);
  assert_true(tb_sig_rng_u64(&a) != 0 || tb_sig_rng_u64(&a) != 0);
}

static void test_rng_uniform_and_gauss_moments(void **state)
{
  (void)state;
  struct tb_sig_rng r;
  tb_sig_rng_seed(&r, 7);
  const int n = 1000000;
  double su = 0, sg = 0, sg2 = 0, sn2 = 0;
  double umin = 1, umax = 0;
  for (int i = 0; i < n; i++) {
    double u = tb_sig_rng_uniform(&r);
    umin = fmin(umin, u);
    umax = fmax(umax, u);
    su += u;
    double g = tb_sig_rng_gauss(&r);
    sg += g;
    sg2 += g * g;
    double e = tb_sig_noise(&r, 0.25);
    sn2 += e * e;
  }
  assert_true(umin >= 0.0 && umax < 1.0);
  /* Mean of n uniforms: sigma = 0.2887/sqrt(n) = 2.9e-4; allow 5 sigma. */
  assert_true(fabs(su / n - 0.5) < 1.5e-3);
  /* Gaussian mean: sigma 1e-3, 5 sigma; variance estimate: sigma sqrt(2/n) = 1.4e-3, 5 sigma. */
  assert_true(fabs(sg / n) < 5e-3);
  assert_true(fabs(sg2 / n - 1.0) < 7e-3);
  /* Noise with stddev 0.25: variance 0.0625, relative 5-sigma band as above. */
  assert_true(fabs(sn2 / n / 0.0625 - 1.0) < 7e-3);
}

static void test_step_and_ramp(void **state)
{
  (void)state;
  const struct tb_sig_step_cfg st = {.t0_s = 1.0, .before = -2.0, .after = 3.0};
  assert_true(tb_sig_step_value(&st, 0.999) == -2.0);
  assert_true(tb_sig_step_value(&st, 1.0) == 3.0);
  assert_true(tb_sig_step_value(&st, 5.0) == 3.0);
  const struct tb_sig_ramp_cfg rp = {.t0_s = 1.0, .t1_s = 3.0, .v0 = 10.0, .v1 = 20.0};
  assert_true(tb_sig_ramp_value(&rp, 0.0) == 10.0);
  assert_true(tb_sig_ramp_value(&rp, 1.0) == 10.0);
  assert_true(fabs(tb_sig_ramp_value(&rp, 2.5) - 17.5) < 1e-12); /* rounding only */
  assert_true(tb_sig_ramp_value(&rp, 3.0) == 20.0);
  assert_true(tb_sig_ramp_value(&rp, 9.0) == 20.0);
  const struct tb_sig_ramp_cfg jump = {.t0_s = 1.0, .t1_s = 1.0, .v0 = 0.0, .v1 = 1.0};
  assert_true(tb_sig_ramp_value(&jump, 0.5) == 0.0);
  assert_true(tb_sig_ramp_value(&jump, 1.0) == 1.0);
}

static struct tb_sig_bandrand_cfg torque_cfg(uint64_t seed)
{
  return (struct tb_sig_bandrand_cfg){.mean = 3000.0,
                                      .rms = 800.0,
                                      .f_min_hz = 0.05,
                                      .bandwidth_hz = 2.0,
                                      .n_sines = 64,
                                      .seed = seed,
                                      .fade_in_s = 0.0};
}

static void test_bandrand_mean_and_rms(void **state)
{
  (void)state;
  for (uint64_t seed = 1; seed <= 3; seed++) {
    struct tb_sig_bandrand s;
    const struct tb_sig_bandrand_cfg cfg = torque_cfg(seed);
    assert_int_equal(tb_sig_bandrand_init(&s, &cfg), TB_OK);
    const double dt = 0.05, t_end = 4000.0;
    double sum = 0, sum2 = 0;
    long n = 0;
    for (double t = 0; t < t_end; t += dt, n++) {
      double x = tb_sig_bandrand_value(&s, t);
      sum += x;
      sum2 += (x - cfg.mean) * (x - cfg.mean);
    }
    /* Over a finite window the cross terms of sines with nearly equal random frequencies
     * do not average out; with 64 sines in 2 Hz over 4000 s they leave a few percent. */
    assert_true(fabs(sum / (double)n - cfg.mean) < 0.03 * cfg.rms);
    assert_true(fabs(sqrt(sum2 / (double)n) / cfg.rms - 1.0) < 0.06);
  }
}

static void test_bandrand_is_band_limited(void **state)
{
  (void)state;
  struct tb_sig_bandrand s;
  const struct tb_sig_bandrand_cfg cfg = torque_cfg(9);
  assert_int_equal(tb_sig_bandrand_init(&s, &cfg), TB_OK);
  /* Project onto sin/cos at frequencies inside and outside the band, over 200 s (resolution
   * 0.005 Hz), sampled at 50 Hz with a Hann window. Outside the band (>= 2.5 Hz, i.e. many
   * bins from the edge) the Hann leakage is below 1e-4 of the in-band peak. */
  const double dt = 0.02, T = 200.0;
  const int n = (int)(T / dt);
  double peak_in = 0.0, peak_out = 0.0;
  for (int j = 0; j < 120; j++) {
    const double f = 0.05 * (double)j + 0.0125;
    double re = 0, im = 0;
    for (int i = 0; i < n; i++) {
      const double t = i * dt;
      const double w = 0.5 - 0.5 * cos(2 * M_PI * i / n);
      const double x = (tb_sig_bandrand_value(&s, t) - cfg.mean) * w;
      re += x * cos(2 * M_PI * f * t);
      im += x * sin(2 * M_PI * f * t);
    }
    const double mag = hypot(re, im);
    if (f <= cfg.bandwidth_hz)
      peak_in = fmax(peak_in, mag);
    else if (f >= 2.5)
      peak_out = fmax(peak_out, mag);
  }
  assert_true(peak_in > 0.0);
  assert_true(peak_out < 1e-4 * peak_in);
}

static void test_bandrand_rate_and_fade(void **state)
{
  (void)state;
  struct tb_sig_bandrand s;
  struct tb_sig_bandrand_cfg cfg = torque_cfg(5);
  cfg.fade_in_s = 0.5;
  assert_int_equal(tb_sig_bandrand_init(&s, &cfg), TB_OK);
  assert_true(tb_sig_bandrand_value(&s, 0.0) == cfg.mean);
  assert_true(tb_sig_bandrand_rate(&s, 0.0) == 0.0);
  /* Central difference with h = 1e-5 s: truncation ~ h² x''' ≈ 1e-10·(2π·2)³·800·8 ≈ 1e-3,
   * rounding ~ 1e-16·3000/1e-5 = 3e-8; tolerance 1e-2 N·m/s. */
  for (double t = 0.1; t < 10.0; t += 0.37) {
    const double h = 1e-5;
    const double fd =
        (tb_sig_bandrand_value(&s, t + h) - tb_sig_bandrand_value(&s, t - h)) / (2 * h);
    assert_true(fabs(fd - tb_sig_bandrand_rate(&s, t)) < 1e-2);
  }
}

static void test_bandrand_deterministic_and_validate(void **state)
{
  (void)state;
  struct tb_sig_bandrand a, b;
  struct tb_sig_bandrand_cfg cfg = torque_cfg(11);
  assert_int_equal(tb_sig_bandrand_init(&a, &cfg), TB_OK);
  assert_int_equal(tb_sig_bandrand_init(&b, &cfg), TB_OK);
  for (double t = 0; t < 5; t += 0.1)
    assert_true(tb_sig_bandrand_value(&a, t) == tb_sig_bandrand_value(&b, t));

  char msg[128];
  cfg.bandwidth_hz = -1.0;
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "bandwidth_hz: -1"));
  assert_int_equal(tb_sig_bandrand_init(&a, &cfg), TB_EINVAL);
  cfg = torque_cfg(1);
  cfg.n_sines = 0;
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "n_sines"));
  cfg = torque_cfg(1);
  cfg.rms = NAN;
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_EINVAL);
  cfg = torque_cfg(1);
  cfg.f_min_hz = 3.0;
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_EINVAL);
  cfg = torque_cfg(1);
  cfg.fade_in_s = -1.0;
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_EINVAL);
  assert_int_equal(tb_sig_bandrand_validate(NULL, msg, sizeof msg), TB_EINVAL);
  assert_int_equal(tb_sig_bandrand_init(NULL, &cfg), TB_EINVAL);
  cfg = torque_cfg(1);
  assert_int_equal(tb_sig_bandrand_validate(&cfg, msg, sizeof msg), TB_OK);
  assert_string_equal(msg, "");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rng_deterministic),
      cmocka_unit_test(test_rng_uniform_and_gauss_moments),
      cmocka_unit_test(test_step_and_ramp),
      cmocka_unit_test(test_bandrand_mean_and_rms),
      cmocka_unit_test(test_bandrand_is_band_limited),
      cmocka_unit_test(test_bandrand_rate_and_fade),
      cmocka_unit_test(test_bandrand_deterministic_and_validate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
