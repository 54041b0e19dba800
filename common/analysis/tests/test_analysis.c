/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an tests: every analysis against analytic data and against the paper's numbers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include "tb/analysis.h"

#define N_MAX 200000
static double T[N_MAX], W[N_MAX], V[N_MAX], TQ[N_MAX], RD[N_MAX], TGT[N_MAX], SCR[N_MAX];

/* Deterministic uniform noise in [-1, 1] (a 64-bit LCG), so failures reproduce. */
static uint64_t lcg = 12345;
static double noise(void)
{
  lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg >> 11) / (double)(1ULL << 52) - 1.0;
}

static size_t fill_time(double t0, double dt, size_t n)
{
  for (size_t i = 0; i < n; i++)
    T[i] = t0 + dt * (double)i;
  return n;
}

static void test_lsq_line(void **state)
{
  (void)state;
  size_t n = fill_time(1000.0, 1e-3, 5001); /* far from 0: centred sums keep the digits */
  for (size_t i = 0; i < n; i++)
    W[i] = 3.0 + 0.538 * (T[i] - 1000.0);
  struct tb_an_line fit;
  assert_int_equal(tb_an_lsq_line(T, W, 0, n, &fit), TB_OK);
  /* exact data: only rounding, 1e-9 is ~1e6 ulp of margin */
  assert_true(fabs(fit.slope - 0.538) < 1e-9);
  assert_true(fabs(fit.intercept - (3.0 + 0.538 * 2.5)) < 1e-9);
  assert_true(fit.rms_resid < 1e-9);
  assert_int_equal(fit.n, n);
  /* errors: fewer than two points, all x equal, NULL */
  assert_int_equal(tb_an_lsq_line(T, W, 3, 4, &fit), TB_EINVAL);
  double same[3] = {1, 1, 1};
  assert_int_equal(tb_an_lsq_line(same, W, 0, 3, &fit), TB_EINVAL);
  assert_int_equal(tb_an_lsq_line(NULL, W, 0, 3, &fit), TB_EINVAL);
}

static void test_windows(void **state)
{
  (void)state;
  size_t n = fill_time(0.0, 1e-3, 10001), i0, i1;
  assert_int_equal(tb_an_window_index(T, n, (struct tb_an_window){2.0, 3.0}, &i0, &i1), TB_OK);
  /* t = i·1e-3 is not exact in binary, so the ends may fall one sample either way */
  assert_true(i0 >= 1999 && i0 <= 2001);
  assert_true(i1 >= 3000 && i1 <= 3002);
  assert_true(T[i0] >= 2.0 && T[i1 - 1] <= 3.0);
  assert_int_equal(tb_an_window_index(T, n, (struct tb_an_window){20.0, 30.0}, &i0, &i1),
                   TB_ENOENT);
  assert_int_equal(tb_an_window_index(T, n, (struct tb_an_window){3.0, 2.0}, &i0, &i1), TB_EINVAL);
  /* distance d = 2 t: 10 m .. 12 m is 5 s .. 6 s */
  for (size_t i = 0; i < n; i++)
    V[i] = 2.0 * T[i];
  struct tb_an_window w;
  assert_int_equal(tb_an_window_by_distance(T, V, n, 10.0, 12.0, &w), TB_OK);
  assert_true(fabs(w.t0_s - 5.0) <= 1e-3 + 1e-12 && fabs(w.t1_s - 6.0) <= 1e-3 + 1e-12);
  assert_int_equal(tb_an_window_by_distance(T, V, n, 100.0, 120.0, &w), TB_ENOENT);
  assert_int_equal(tb_an_window_by_distance(T, V, n, 12.0, 10.0, &w), TB_EINVAL);
  /* a rise from 3 to 7 of y = 2 t after 1 s, and again from 10 s: 1.5 .. 3.5 s, 10 .. 10 s
   * does not exist (y only rises), so the second search finds nothing */
  assert_int_equal(tb_an_window_by_rise(T, V, n, 0.0, 3.0, 7.0, &w), TB_OK);
  assert_true(fabs(w.t0_s - 1.5) <= 1e-3 + 1e-12 && fabs(w.t1_s - 3.5) <= 1e-3 + 1e-12);
  assert_int_equal(tb_an_window_by_rise(T, V, n, 5.0, 3.0, 7.0, &w), TB_ENOENT);
  assert_int_equal(tb_an_window_by_rise(T, V, n, 0.0, 7.0, 3.0, &w), TB_EINVAL);
}

static void test_derivative(void **state)
{
  (void)state;
  /* y = ½ a t² + b t: the centred LSQ slope of a quadratic is its exact derivative a t + b
   * (the t² term is even about the centre), wherever the window is whole. */
  size_t n = fill_time(0.0, 1e-3, 20001);
  const double a = 0.4, b = 2.0, win = 0.1;
  for (size_t i = 0; i < n; i++)
    W[i] = 0.5 * a * T[i] * T[i] + b * T[i];
  assert_int_equal(tb_an_derivative(T, W, n, win, SCR), TB_OK);
  double worst = 0.0;
  for (size_t i = 100; i < n - 100; i++)
    worst = fmax(worst, fabs(SCR[i] - (a * T[i] + b)));
  /* rounding in running sums over 20 s, rebased every 0.8 s: 1e-7 rad/s² is far below
   * what any analysis here resolves, and far above the ~1e-10 observed */
  assert_true(worst < 1e-7);
  /* a long run at a large offset: 1000 s at 1 kHz of 100 + 0.3 t */
  n = fill_time(5000.0, 1e-3, N_MAX);
  for (size_t i = 0; i < n; i++)
    W[i] = 100.0 + 0.3 * (T[i] - 5000.0);
  assert_int_equal(tb_an_derivative(T, W, n, 0.2, SCR), TB_OK);
  worst = 0.0;
  for (size_t i = 0; i < n; i++)
    worst = fmax(worst, fabs(SCR[i] - 0.3));
  assert_true(worst < 1e-6); /* same reason; the ends (cut windows) are exact for a line */
  /* a window narrower than the step falls back to the neighbours' difference */
  assert_int_equal(tb_an_derivative(T, W, 10, 1e-6, SCR), TB_OK);
  assert_true(fabs(SCR[5] - 0.3) < 1e-6);
  assert_int_equal(tb_an_derivative(T, W, 1, 0.1, SCR), TB_EINVAL);
  assert_int_equal(tb_an_derivative(T, W, n, 0.0, SCR), TB_EINVAL);
}

/* Speed of Table 2 row: v_min for 2 s, a ramp to v_max in t_acc, v_max for 2 s. */
static size_t band_run(double vmin_kmh, double vmax_kmh, double t_acc, double k_rad_s_per_kmh,
                       double dt)
{
  size_t n = (size_t)((4.0 + t_acc) / dt) + 1;
  fill_time(0.0, dt, n);
  for (size_t i = 0; i < n; i++) {
    double t = T[i], v = vmin_kmh;
    if (t > 2.0 + t_acc)
      v = vmax_kmh;
    else if (t > 2.0)
      v = vmin_kmh + (vmax_kmh - vmin_kmh) * (t - 2.0) / t_acc;
    W[i] = v * k_rad_s_per_kmh;
  }
  return n;
}

static void test_bands_table2(void **state)
{
  (void)state;
  /* paper Table 2: min km/h, max km/h, time s, average m/s² */
  static const double rows[6][4] = {{3.32, 9.08, 5.15, 0.31},   {4.65, 13.52, 5.93, 0.41},
                                    {5.85, 20.21, 6.84, 0.58},  {7.10, 28.92, 9.00, 0.67},
                                    {7.84, 40.99, 15.26, 0.61}, {5.46, 58.85, 34.85, 0.43}};
  const double R = 0.318, slip = 0.05, k = 1.0 / (3.6 * R * (1.0 - slip));
  for (int r = 0; r < 6; r++) {
    size_t n = band_run(rows[r][0], rows[r][1], rows[r][2], k, 1e-3);
    struct tb_an_detect_cfg cfg = {.fit_window_s = 0.4, .min_accel = 0.05, .min_duration_s = 1.0};
    struct tb_an_window w[4];
    size_t count;
    assert_int_equal(tb_an_detect_accel(T, W, n, &cfg, SCR, w, 4, &count), TB_OK);
    assert_int_equal(count, 1);
    /* the a/2 crossing of the centred slope is the ramp's corner; the level is the mean of
     * the upper slopes, a hair under the plateau, and the crossing is interpolated:
     * 2 ms covers both (observed < 0.5 ms) */
    assert_true(fabs(w[0].t0_s - 2.0) < 2e-3);
    assert_true(fabs(w[0].t1_s - (2.0 + rows[r][2])) < 2e-3);
    struct tb_an_series s = {.n = n, .t_s = T, .speed_rad_s = W};
    struct tb_an_band b;
    assert_int_equal(tb_an_band(&s, R, slip, w[0], &b), TB_OK);
    /* the window ends within 2 ms of the corners, so v_min/v_max are within a 2 ms ramp
     * step of the paper's values (< 0.005 km/h here), which the paper rounds to 0.01 */
    assert_true(fabs(b.min_speed_kmh - rows[r][0]) < 0.006);
    assert_true(fabs(b.max_speed_kmh - rows[r][1]) < 0.006);
    assert_true(fabs(b.accel_time_s - rows[r][2]) < 0.005);
    /* the paper rounds the average to 0.01 m/s², but its rows 2 and 5 are 0.0055 and
     * 0.0066 m/s² off (v_max − v_min) / t of their own speeds and times: 0.008 */
    assert_true(fabs(b.avg_accel_m_s2 - rows[r][3]) < 0.008);
    const double exact = (rows[r][1] - rows[r][0]) / 3.6 / rows[r][2];
    assert_true(fabs(b.avg_accel_m_s2 - exact) < 1e-3 * exact); /* window error ~ 4e-4 */
    assert_true(fabs(b.lsq_accel_m_s2 - exact) < 1e-3 * exact);
  }
  struct tb_an_series s = {.n = 10, .t_s = T, .speed_rad_s = W};
  struct tb_an_band b;
  assert_int_equal(tb_an_band(&s, 0.0, 0.05, (struct tb_an_window){0, 1}, &b), TB_EINVAL);
  assert_int_equal(tb_an_band(&s, 0.3, 1.0, (struct tb_an_window){0, 1}, &b), TB_EINVAL);
}

static void test_detect_two_ramps_steady(void **state)
{
  (void)state;
  /* flat 2 s, 0.5 rad/s² for 5 s, flat 3 s, 1.0 rad/s² for 4 s, flat 2 s */
  size_t n = fill_time(0.0, 1e-3, 16001);
  for (size_t i = 0; i < n; i++) {
    double t = T[i], v = 1.0;
    v += 0.5 * fmin(fmax(t - 2.0, 0.0), 5.0);
    v += 1.0 * fmin(fmax(t - 10.0, 0.0), 4.0);
    W[i] = v + 1e-4 * noise(); /* encoder noise */
  }
  struct tb_an_detect_cfg cfg = {.fit_window_s = 0.4, .min_accel = 0.1, .min_duration_s = 0.5};
  struct tb_an_window w[2];
  size_t count;
  assert_int_equal(tb_an_detect_accel(T, W, n, &cfg, SCR, w, 2, &count), TB_OK);
  assert_int_equal(count, 2);
  /* corners within 3 ms (2 ms as above plus the noise on the slope, 1e-4·sqrt(12/(1000·0.4³))
   * = 1.4e-3 rad/s², moving the a/2 crossing by ~1 ms) */
  assert_true(fabs(w[0].t0_s - 2.0) < 3e-3 && fabs(w[0].t1_s - 7.0) < 3e-3);
  assert_true(fabs(w[1].t0_s - 10.0) < 3e-3 && fabs(w[1].t1_s - 14.0) < 3e-3);
  /* steady part: the slope is within 2 % of the level only where the 0.4 s window is almost
   * all inside the ramp, so the window shrinks by at most h = 0.2 s at each end */
  cfg.steady_tol_rel = 0.02;
  assert_int_equal(tb_an_detect_accel(T, W, n, &cfg, SCR, w, 2, &count), TB_OK);
  assert_int_equal(count, 2);
  assert_true(w[0].t0_s > 2.0 && w[0].t0_s < 2.2 && w[0].t1_s < 7.0 && w[0].t1_s > 6.8);
  assert_true(w[1].t0_s > 10.0 && w[1].t0_s < 10.2 && w[1].t1_s < 14.0 && w[1].t1_s > 13.8);
  /* a buffer too small: the first fits, the count says two */
  assert_int_equal(tb_an_detect_accel(T, W, n, &cfg, SCR, w, 1, &count), TB_ENOSPC);
  assert_int_equal(count, 2);
  cfg.min_accel = 0.0;
  assert_int_equal(tb_an_detect_accel(T, W, n, &cfg, SCR, w, 2, &count), TB_EINVAL);
}

/* A load-test run: α constant, road torque constant, measured torque constant. */
static size_t load_run(double alpha, double road_nm, double meas_nm, double noise_rad_s)
{
  size_t n = fill_time(0.0, 1e-3, 10001);
  for (size_t i = 0; i < n; i++) {
    W[i] = 5.0 + alpha * T[i] + noise_rad_s * noise();
    RD[i] = road_nm;
    TQ[i] = meas_nm;
  }
  return n;
}

static void test_load_test_paper(void **state)
{
  (void)state;
  const double J = 2723.6;
  /* §5.2: the paper's J α = 1724.03 Nm is 2723.6 × 0.633 (it prints α rounded to 0.63);
   * T = 4204 + 1724.03 = 5928.03 Nm against 5957.2 Nm measured, 0.49 % */
  size_t n = load_run(1724.03 / J, 4204.0, 5957.2, 0.01);
  struct tb_an_series s = {
      .n = n, .t_s = T, .speed_rad_s = W, .torque_meas_nm = TQ, .road_torque_nm = RD};
  struct tb_an_load r;
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){2.0, 7.0}, &r), TB_OK);
  /* uniform noise of ±0.01 rad/s (σ = 0.0058) over 5 s at 1 kHz: α is Δω/Δt between edge
   * fits over 250 samples each, σ = 2·√2·0.0058/(√250·5) = 2.1e-4 rad/s² (the LSQ slope
   * has 0.0058·sqrt(12/(5000·25)) = 5.7e-5): 1e-3 is ~5σ; × J that is 2.7 Nm */
  assert_true(fabs(r.accel_rad_s2 - 0.633) < 1e-3);
  assert_true(fabs(r.accel_lsq_rad_s2 - 0.633) < 5e-4);
  assert_true(fabs(r.theoretical_torque_nm - 5928.03) < 3.0);
  assert_true(fabs(r.measured_torque_nm - 5957.2) < 1e-9);
  assert_true(fabs(r.deviation - 0.0049) < 0.0005); /* paper: 0.49 %, printed to 0.01 % */
  assert_int_equal(r.n, 5001);

  /* Table 1, after correction: J 2723.6, α 0.538, 5669.29 Nm against 5654.23 Nm, 0.27 % */
  n = load_run(0.538, 4204.0, 5654.23, 0.0);
  s.n = n;
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){0.0, 10.0}, &r), TB_OK);
  assert_true(fabs(r.theoretical_torque_nm - 5669.29) < 0.011); /* paper rounds to 0.01 Nm */
  assert_true(fabs(r.deviation - 0.0027) < 0.00005);            /* paper prints 0.27 % */
  assert_true(fabs(r.inertia_torque_nm - J * 0.538) < 1e-6);

  /* per side: a 60 % left share of J_e and road with the same relative error */
  for (size_t i = 0; i < n; i++)
    RD[i] = 0.6 * 4204.0, TQ[i] = 0.6 * 5654.23;
  assert_int_equal(tb_an_load_test(&s, 0.6 * J, (struct tb_an_window){0.0, 10.0}, &r), TB_OK);
  assert_true(fabs(r.theoretical_torque_nm - 0.6 * 5669.29) < 0.011);
  assert_true(fabs(r.deviation - 0.0027) < 0.00005);

  /* errors */
  assert_int_equal(tb_an_load_test(&s, 0.0, (struct tb_an_window){0.0, 10.0}, &r), TB_EINVAL);
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){20.0, 30.0}, &r), TB_ENOENT);
  s.road_torque_nm = NULL;
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){0.0, 10.0}, &r), TB_EINVAL);
  /* T_th = 0: no relative deviation */
  n = load_run(0.0, 0.0, 1.0, 0.0);
  s.road_torque_nm = RD;
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){0.0, 10.0}, &r), TB_ERANGE);
}

/* A bench that is exact (eq. 6 holds in every cycle: T_meas = J α + T_road) while α is not
 * uniform in the window: α falls from 0.86 to 0.70 rad/s² over 4 s along a parabola, as in
 * the §5.2 scenario's real-time runs. The torques are means over the window, so the right α
 * is the window's mean; the LSQ slope weights the middle (6 u (T − u) / T³) and reads the
 * curvature as a load error. */
static void test_load_test_curved_alpha(void **state)
{
  (void)state;
  const double J = 2723.6, road = 4204.0, a0 = 0.86, c = 0.01, t0 = 9.0, len = 4.0;
  size_t n = fill_time(7.0, 1e-3, 8001); /* 7..15 s: the window 9..13 s inside */
  for (size_t i = 0; i < n; i++) {
    const double u = T[i] - t0;
    /* α(u) = a0 − c u², ω = 14 + a0 u − c u³/3 */
    W[i] = 14.0 + a0 * u - c * u * u * u / 3.0;
    RD[i] = road;
    TQ[i] = J * (a0 - c * u * u) + road;
  }
  struct tb_an_series s = {
      .n = n, .t_s = T, .speed_rad_s = W, .torque_meas_nm = TQ, .road_torque_nm = RD};
  struct tb_an_load r;
  assert_int_equal(tb_an_load_test(&s, J, (struct tb_an_window){t0, t0 + len}, &r), TB_OK);
  assert_int_equal(r.n, 4001);
  /* ᾱ = a0 − c T²/3 = 0.806667 for the cubic speed. A line through the last h = 0.2 s
   * (200 samples), read at its end, is off by −(α'/2)·h²/6, and α' is −2 c T there and 0 at
   * the start: ᾱ comes out c h²/6 = 6.7e-5 rad/s² high (8e-5 of it); 1e-4 bounds that */
  const double mean_alpha = a0 - c * len * len / 3.0;
  assert_true(fabs(r.accel_rad_s2 - mean_alpha) < 1e-4);
  /* the LSQ slope is the weighted mean a0 − 0.3 c T² = 0.812, 0.7 % above ᾱ (on the 1 ms
   * grid 4e-6 lower: 1e-5) */
  assert_true(fabs(r.accel_lsq_rad_s2 - (a0 - 0.3 * c * len * len)) < 1e-5);
  /* the deviation left is J·6.7e-5 = 0.18 Nm of 6400 Nm (and 1/4000 of the curvature term
   * from the sample grid), below 5e-5; with the LSQ slope it is J·0.0053 / 6400 = 0.23 % */
  assert_true(r.deviation < 5e-5);
  const double t_lsq = J * r.accel_lsq_rad_s2 + r.road_torque_nm;
  assert_true(fabs(r.measured_torque_nm - t_lsq) / t_lsq > 2e-3);
  assert_true(fabs(r.measured_torque_nm - r.theoretical_torque_nm) < 0.3);
}

static void test_slope_test_paper(void **state)
{
  (void)state;
  /* five 2 s areas whose road torques average 11 528 Nm (§5.3), measured 45 Nm higher:
   * 11 573 Nm, 0.39 %. Constant speed, so J α = 0. */
  size_t n = fill_time(0.0, 1e-3, 20001);
  struct tb_an_window w[5];
  for (size_t i = 0; i < n; i++) {
    int area = (int)(T[i] / 4.0);
    double road = 11528.0 + 1000.0 * (area - 2);
    W[i] = 8.0;
    RD[i] = road;
    TQ[i] = road + 45.0;
  }
  for (int k = 0; k < 5; k++)
    w[k] = (struct tb_an_window){4.0 * k + 1.0, 4.0 * k + 3.0};
  struct tb_an_series s = {
      .n = n, .t_s = T, .speed_rad_s = W, .torque_meas_nm = TQ, .road_torque_nm = RD};
  struct tb_an_slope per[5], tot;
  assert_int_equal(tb_an_slope_test(&s, 2723.6, w, 5, per, &tot), TB_OK);
  /* exact data, rounding only */
  assert_true(fabs(tot.road_torque_nm - 11528.0) < 1e-6);
  assert_true(fabs(tot.measured_torque_nm - 11573.0) < 1e-6);
  assert_true(fabs(tot.deviation - 45.0 / 11528.0) < 1e-10);
  assert_true(fabs(tot.deviation - 0.0039) < 0.00005); /* paper prints 0.39 % */
  assert_true(fabs(tot.duration_s - 10.0) < 1e-9);
  for (int k = 0; k < 5; k++) {
    assert_true(fabs(per[k].road_torque_nm - (11528.0 + 1000.0 * (k - 2))) < 1e-6);
    assert_true(fabs(per[k].inertia_torque_nm) < 1e-6);
  }
  /* with an acceleration the inertia-corrected error sees J α, the paper form does not */
  for (size_t i = 0; i < n; i++)
    W[i] = 8.0 + 0.01 * T[i];
  assert_int_equal(tb_an_slope_test(&s, 2723.6, w, 5, per, &tot), TB_OK);
  assert_true(fabs(per[2].inertia_torque_nm - 27.236) < 1e-6);
  assert_true(fabs(per[2].deviation_inertia - (45.0 - 27.236) / (11528.0 + 27.236)) < 1e-9);
  assert_true(fabs(tot.inertia_torque_nm - 27.236) < 1e-6);
  assert_true(fabs(tot.deviation_inertia - (45.0 - 27.236) / (11528.0 + 27.236)) < 1e-9);
  assert_true(fabs(tot.deviation - 45.0 / 11528.0) < 1e-10); /* the paper form ignores J α */
  w[4] = (struct tb_an_window){100.0, 101.0};
  assert_int_equal(tb_an_slope_test(&s, 2723.6, w, 5, per, &tot), TB_ENOENT);
  assert_int_equal(tb_an_slope_test(&s, 2723.6, w, 0, per, &tot), TB_EINVAL);
}

static void test_gear_shift(void **state)
{
  (void)state;
  /* target ramps; the measured speed lags by E·exp(−(t − ts)/τ) km/h after a shift at ts:
   * max error E at ts, |e| <= tol from ts + τ ln(E / tol) on */
  const double R = 0.318, slip = 0.05, k = 1.0 / (3.6 * R * (1.0 - slip));
  const double E = 1.8, tau = 0.2, tol = 0.1, ts = 3.0;
  size_t n = fill_time(0.0, 1e-3, 6001);
  for (size_t i = 0; i < n; i++) {
    TGT[i] = (10.0 + 1.0 * T[i]) * k;
    double e = T[i] >= ts ? E * exp(-(T[i] - ts) / tau) : 0.0;
    W[i] = TGT[i] - e * k;
    V[i] = T[i] < ts ? 0.5 : (T[i] < ts + 0.2 ? -1.0 : 0.5); /* α_t: a shift at 3 s */
  }
  struct tb_an_series s = {.n = n, .t_s = T, .speed_rad_s = W, .target_speed_rad_s = TGT};
  struct tb_an_shift r;
  assert_int_equal(tb_an_gear_shift(&s, R, slip, ts, 6.0, tol, &r), TB_OK);
  assert_true(fabs(r.max_error_kmh - E) < 1e-9);
  assert_true(fabs(r.t_max_error_s - ts) < 1e-3 + 1e-9);
  /* first sample after the last one above tol: within one 1 ms step */
  assert_true(fabs(r.converge_time_s - tau * log(E / tol)) <= 1e-3 + 1e-9);
  assert_true(r.converged);
  /* a window that ends before convergence */
  assert_int_equal(tb_an_gear_shift(&s, R, slip, ts, ts + 0.3, tol, &r), TB_OK);
  assert_false(r.converged);
  /* never above tol */
  assert_int_equal(tb_an_gear_shift(&s, R, slip, 0.0, 2.0, tol, &r), TB_OK);
  assert_true(r.converged && r.converge_time_s == 0.0);
  assert_int_equal(tb_an_gear_shift(&s, R, slip, ts, 6.0, 0.0, &r), TB_EINVAL);

  double t_sh[2];
  size_t count;
  assert_int_equal(tb_an_detect_shifts(T, V, n, 0.2, 0.5, 0.5, t_sh, 2, &count), TB_OK);
  assert_int_equal(count, 1);
  assert_true(fabs(t_sh[0] - ts) <= 1e-3);
  assert_int_equal(tb_an_detect_shifts(T, V, n, 0.2, 0.0, 0.5, t_sh, 2, &count), TB_EINVAL);
}

static void test_step_response(void **state)
{
  (void)state;
  /* measured acceleration after a target step at ts: dead time 2 ms, then first order
   * toward A with τ chosen so that it is within 5 % of A 72 ms after the step (§4.4:
   * step at 20.950 s, stable at 21.022 s). 10 kHz sampling. */
  const double ts = 20.950, A = 1.2, dead = 0.002, band = 0.05;
  const double tau = (0.072 - dead) / log(1.0 / band);
  size_t n = fill_time(20.8, 1e-4, 20001);
  for (size_t i = 0; i < n; i++) {
    TGT[i] = T[i] >= ts - 5e-5 ? 10.0 : 0.0; /* target speed, the step */
    double x = T[i] - ts - dead;
    W[i] = x > 0.0 ? A * (1.0 - exp(-x / tau)) : 0.0;
  }
  double t_step, size;
  assert_int_equal(tb_an_find_step(T, TGT, n, &t_step, &size), TB_OK);
  assert_true(fabs(t_step - ts) < 1e-4 && size == 10.0);
  double fin;
  assert_int_equal(tb_an_tail_mean(T, W, n, 0.05, &fin), TB_OK);
  assert_true(fabs(fin - A) < 1e-9 * A); /* the tail starts 45 τ after the step */
  double settle, respond;
  assert_int_equal(tb_an_settling_time(T, W, n, t_step, fin, band, 0.0, &settle, &respond), TB_OK);
  /* the first sample at or after 72 ms: within one 0.1 ms step */
  assert_true(settle >= 0.072 - 1e-9 && settle <= 0.072 + 1e-4 + 1e-9);
  /* starts to respond when it has moved by the band: dead + τ ln(1 / (1 − band)) */
  const double t_resp = dead + tau * log(1.0 / (1.0 - band));
  assert_true(fabs(respond - t_resp) <= 1e-4 + 1e-9);
  /* 40 CFR 1066.245: ±10 % of the final value: dead + τ ln 10 */
  assert_int_equal(tb_an_settling_time(T, W, n, t_step, fin, 0.10, 0.0, &settle, NULL), TB_OK);
  assert_true(fabs(settle - (dead + tau * log(10.0))) <= 1e-4 + 1e-9);
  /* a run that ends before settling, a zero band, a step after the end */
  assert_int_equal(tb_an_settling_time(T, W, 1550, t_step, fin, 0.01, 0.0, &settle, NULL),
                   TB_ETIMEDOUT);
  assert_int_equal(tb_an_settling_time(T, W, n, t_step, 0.0, 0.1, 0.0, &settle, NULL), TB_ERANGE);
  assert_int_equal(tb_an_settling_time(T, W, n, 99.0, fin, 0.1, 0.0, &settle, NULL), TB_ENOENT);
}

static void test_response_continuous(void **state)
{
  (void)state;
  /* α_t steps every 0.2 s through these levels; α_r follows with a first-order lag τc.
   * Approaching from below (Δ > 0) the 1 % rule holds from x = τc ln(1.01 Δ / (0.01 α));
   * from above from τc ln(0.99 |Δ| / (0.01 α)) (α the new level). */
  static const double lv[] = {1.0, 1.5, 0.8, 1.2, 2.0, 0.6, 1.1, 1.6};
  const size_t nl = sizeof lv / sizeof lv[0];
  const double tc = 0.005, dt = 1e-4;
  size_t n = fill_time(0.0, dt, (size_t)(0.2 * (double)nl / dt));
  double ar = lv[0];
  for (size_t i = 0; i < n; i++) {
    size_t k = (size_t)((T[i] + 0.5 * dt) / 0.2);
    TGT[i] = lv[k < nl ? k : nl - 1];
    if (i > 0) /* exact discretisation of the lag */
      ar = TGT[i] + (ar - TGT[i]) * exp(-dt / tc);
    W[i] = ar;
  }
  /* the lag at i uses the new target from sample i, so α_r(t0) has already moved one step */
  double expect_sum = 0.0, expect_max = 0.0;
  for (size_t k = 1; k < nl; k++) {
    double d = lv[k] - lv[k - 1];
    double x = tc * log((d > 0 ? 1.01 : 0.99) * fabs(d) / (0.01 * lv[k]));
    expect_sum += x;
    expect_max = fmax(expect_max, x);
  }
  struct tb_an_resp_cfg cfg = {.tol_rel = 0.01,
                               .event_delta = 0.05,
                               .min_accel = 0.1,
                               .max_time_s = 0.15,
                               .hist_bin_s = 0.005};
  struct tb_an_resp_event ev[16];
  uint32_t hist[10];
  struct tb_an_resp r;
  assert_int_equal(tb_an_response_continuous(T, W, TGT, n, &cfg, ev, 16, hist, 10, &r), TB_OK);
  for (size_t k = 1; k < nl; k++) {
    /* each event: where the target stepped, with the new level, at its analytic time */
    double d = lv[k] - lv[k - 1];
    double x = tc * log((d > 0 ? 1.01 : 0.99) * fabs(d) / (0.01 * lv[k]));
    assert_true(fabs(ev[k - 1].t0_s - 0.2 * (double)k) <= dt + 1e-9);
    assert_true(ev[k - 1].target_rad_s2 == lv[k]);
    assert_true(fabs(ev[k - 1].response_s - x) <= 1e-4 + 1e-9);
  }
  assert_int_equal(r.events, nl - 1);
  assert_int_equal(r.unresolved, 0);
  /* each time is the first sample past the analytic crossing: within one 0.1 ms step */
  assert_true(fabs(r.mean_s - expect_sum / (double)(nl - 1)) <= 1e-4 + 1e-9);
  assert_true(fabs(r.max_s - expect_max) <= 1e-4 + 1e-9);
  uint32_t total = 0;
  for (int b = 0; b < 10; b++)
    total += hist[b];
  assert_int_equal(total, nl - 1);
  /* all times are 10..25 ms: bins 2..4 */
  assert_int_equal(hist[0] + hist[1], 0);
  assert_int_equal(r.superseded, 0);
  assert_int_equal(r.truncated, 0);
  /* the data ends 2 ms after the last step: that event is truncated, not unresolved */
  assert_int_equal(tb_an_response_continuous(T, W, TGT, (size_t)(0.2 * (double)(nl - 1) / dt) + 20,
                                             &cfg, ev, 16, NULL, 0, &r),
                   TB_OK);
  assert_int_equal(r.events, nl - 1);
  assert_int_equal(r.truncated, 1);
  assert_int_equal(r.unresolved, 0);
  assert_true(ev[nl - 2].truncated && isnan(ev[nl - 2].response_s));
  /* a peak: α_t rises to 1.0 for 1 ms and falls back to 0.5 while α_r, lagging by τc,
   * is still far below: that event is superseded and the fall is an event of its own */
  for (size_t i = 0; i < n; i++) {
    TGT[i] = T[i] < 0.1 ? 0.5 : (T[i] < 0.101 ? 1.0 : 0.5);
    ar = i == 0 ? 0.5 : TGT[i] + (ar - TGT[i]) * exp(-dt / tc);
    W[i] = ar;
  }
  assert_int_equal(tb_an_response_continuous(T, W, TGT, n, &cfg, ev, 16, NULL, 0, &r), TB_OK);
  assert_int_equal(r.events, 2);
  assert_int_equal(r.superseded, 1);
  assert_true(ev[0].superseded && isnan(ev[0].response_s));
  assert_true(fabs(ev[1].t0_s - 0.101) <= dt + 1e-9 && ev[1].target_rad_s2 == 0.5);
  /* the second: α_r, a little above 0.5, crosses back within the tolerance at once */
  assert_int_equal(r.unresolved, 0);
  for (size_t i = 0; i < n; i++) { /* the steps again */
    size_t k = (size_t)((T[i] + 0.5 * dt) / 0.2);
    TGT[i] = lv[k < nl ? k : nl - 1];
    ar = i == 0 ? lv[0] : TGT[i] + (ar - TGT[i]) * exp(-dt / tc);
    W[i] = ar;
  }
  /* a lag far too slow for max_time: all unresolved */
  cfg.max_time_s = 0.001;
  assert_int_equal(tb_an_response_continuous(T, W, TGT, n, &cfg, NULL, 0, NULL, 0, &r), TB_OK);
  assert_int_equal(r.unresolved, nl - 1);
  assert_true(isnan(r.mean_s));
  cfg.tol_rel = 0.0;
  assert_int_equal(tb_an_response_continuous(T, W, TGT, n, &cfg, NULL, 0, NULL, 0, &r), TB_EINVAL);
}

static void test_tracking_and_sampling(void **state)
{
  (void)state;
  /* e = 0.3 sin(2π t) over 10 whole periods at 1 kHz: rms 0.3/√2, max 0.3, mean 0 */
  size_t n = fill_time(0.0, 1e-3, 10000);
  for (size_t i = 0; i < n; i++) {
    TGT[i] = 5.0;
    W[i] = 5.0 - 0.3 * sin(2.0 * M_PI * T[i]);
  }
  struct tb_an_series s = {.n = n, .t_s = T, .speed_rad_s = W, .target_speed_rad_s = TGT};
  struct tb_an_tracking tr;
  assert_int_equal(tb_an_tracking(&s, 0, n, &tr), TB_OK);
  /* equally spaced samples over whole periods sum sin² to exactly N/2: rounding only */
  assert_true(fabs(tr.rms_rad_s - 0.3 / sqrt(2.0)) < 1e-9);
  assert_true(fabs(tr.max_abs_rad_s - 0.3) < 1e-9);
  assert_true(fabs(tr.mean_rad_s) < 1e-9);
  assert_int_equal(tb_an_tracking(&s, 5, 5, &tr), TB_ENOENT);

  static uint64_t seq[1000];
  static int64_t tns[1000];
  for (size_t i = 0; i < 1000; i++) {
    seq[i] = i < 500 ? i : i + 3;                     /* one gap of 3 */
    tns[i] = (int64_t)(i < 500 ? i : i + 3) * 200000; /* 5 kHz */
  }
  tns[700] = tns[699]; /* one time that does not advance */
  struct tb_an_sampling sm;
  assert_int_equal(tb_an_sampling(seq, tns, 1000, 5000.0, &sm), TB_OK);
  assert_int_equal(sm.seq_gaps, 1);
  assert_int_equal(sm.seq_missing, 3);
  assert_int_equal(sm.seq_disorder, 0);
  assert_int_equal(sm.time_disorder, 1);
  assert_true(fabs(sm.duration_s - 1002 * 200e-6) < 1e-12);
  assert_true(fabs(sm.expected - 1003.0) < 1e-6); /* 1000 present + 3 missing */
  assert_true(fabs(sm.max_interval_s - 4 * 200e-6) < 1e-12);
  seq[10] = 9;
  assert_int_equal(tb_an_sampling(seq, tns, 1000, 5000.0, &sm), TB_OK);
  assert_int_equal(sm.seq_disorder, 1);
  assert_int_equal(tb_an_sampling(seq, tns, 1000, 0.0, &sm), TB_EINVAL);
  double m;
  assert_int_equal(tb_an_mean(W, 3, 3, &m), TB_ENOENT);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_lsq_line),
      cmocka_unit_test(test_windows),
      cmocka_unit_test(test_derivative),
      cmocka_unit_test(test_bands_table2),
      cmocka_unit_test(test_detect_two_ramps_steady),
      cmocka_unit_test(test_load_test_paper),
      cmocka_unit_test(test_load_test_curved_alpha),
      cmocka_unit_test(test_slope_test_paper),
      cmocka_unit_test(test_gear_shift),
      cmocka_unit_test(test_step_response),
      cmocka_unit_test(test_response_continuous),
      cmocka_unit_test(test_tracking_and_sampling),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
