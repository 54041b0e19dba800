/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_ctl blocks against analytic step and frequency responses, and loop plumbing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/control.h"

#define A2 0.000743
#define A1 0.00726

static struct tb_ctl_tf motor_lag(void)
{
  struct tb_ctl_tf tf;
  const double num[1] = {1.0}, den[3] = {1.0, A1, A2};
  assert_int_equal(tb_ctl_tf_set(&tf, num, 1, den, 3), TB_OK);
  return tf;
}

/* Step response of 1/(a2 s² + a1 s + 1), underdamped. */
static double lag_step(double t)
{
  const double wn = 1.0 / sqrt(A2), z = A1 / (2.0 * sqrt(A2)), wd = wn * sqrt(1 - z * z);
  return 1.0 - exp(-z * wn * t) * (cos(wd * t) + z / sqrt(1 - z * z) * sin(wd * t));
}

static void test_zoh_step_is_exact(void **state)
{
  (void)state;
  const struct tb_ctl_tf tf = motor_lag();
  struct tb_ctl_dss d;
  for (double dt = 1e-3; dt < 0.02; dt *= 4) {
    assert_int_equal(tb_ctl_dss_init_zoh(&d, &tf, dt), TB_OK);
    for (int k = 0; k < 400; k++) {
      const double y = tb_ctl_dss_step(&d, 1.0);
      /* ZOH is exact for a step input; the only error is the matrix exponential's
       * (Taylor, ~1e-15) and rounding growing over 400 steps: 1e-10. */
      assert_true(fabs(y - lag_step(k * dt)) < 1e-10);
    }
  }
}

/* Steady-state amplitude and phase of a sampled block driven by sin(w k dt), by correlation
 * over whole periods after the transient has died out. */
static void sine_response(struct tb_ctl_dss *d, double w, double dt, double *mag, double *ph)
{
  const int per = (int)lround(2 * M_PI / (w * dt));
  const double wq = 2 * M_PI / (per * dt); /* exact period in samples */
  (void)w;
  double re = 0, im = 0;
  int k = 0;
  for (; k < 200 * per; k++)
    (void)tb_ctl_dss_step(d, sin(wq * k * dt));
  for (int j = 0; j < 20 * per; j++, k++) {
    const double y = tb_ctl_dss_step(d, sin(wq * k * dt));
    re += y * sin(wq * k * dt);
    im += y * cos(wq * k * dt);
  }
  re *= 2.0 / (20 * per);
  im *= 2.0 / (20 * per);
  *mag = hypot(re, im);
  *ph = atan2(im, re);
}

static void test_tustin_prewarp_matches_at_resonance(void **state)
{
  (void)state;
  const struct tb_ctl_tf tf = motor_lag();
  struct tb_ctl_dss d;
  const double dt = 2e-3;
  /* Choose w so that the period is a whole number of samples: 171 samples ≈ 18.37 rad/s·2. */
  const double w = 2 * M_PI / (171 * dt);
  assert_int_equal(tb_ctl_dss_init_tustin(&d, &tf, dt, w), TB_OK);
  double mag, ph, cmag, cph;
  sine_response(&d, w, dt, &mag, &ph);
  tb_ctl_tf_freq(&tf, w, &cmag, &cph);
  /* Pre-warped Tustin is exact at w; the correlation over 20 whole periods after 200
   * periods of settling (decay e^{-ζωn t} < 1e-30) leaves only rounding: 1e-6. */
  assert_true(fabs(mag / cmag - 1.0) < 1e-6);
  assert_true(fabs(ph - cph) < 1e-6);

  /* Plain Tustin (no pre-warp) at dt = 10 ms warps the frequency axis: at w the
   * discrete response is that of the continuous one at (2/dt) tan(w dt/2). */
  const double dt2 = 10e-3;
  const double w2 = 2 * M_PI / (20 * dt2);
  assert_int_equal(tb_ctl_dss_init_tustin(&d, &tf, dt2, 0.0), TB_OK);
  sine_response(&d, w2, dt2, &mag, &ph);
  tb_ctl_tf_freq(&tf, 2.0 / dt2 * tan(w2 * dt2 / 2.0), &cmag, &cph);
  assert_true(fabs(mag / cmag - 1.0) < 1e-6);
  tb_ctl_tf_freq(&tf, w2, &cmag, &cph);
  assert_true(fabs(mag / cmag - 1.0) > 1e-2); /* and differs from the unwarped value */
}

static void test_tustin_first_order_step(void **state)
{
  (void)state;
  /* 1/(tau s + 1) by Tustin is the trapezoidal rule on tau y' = u − y with u linear
   * between samples. For u[0] = 0, u[k >= 1] = 1 the continuous input is a ramp over the
   * first period, then 1; exact response for t >= dt:
   *   y = 1 − (tau/dt)(e^{−(t−dt)/tau} − e^{−t/tau}).
   * The largest error is the local error of the step across the kink, (dt/tau)²/12 = 1/1200
   * at dt/tau = 0.1; later errors decay with e^{−t/tau}. */
  struct tb_ctl_tf tf;
  const double tau = 0.01;
  assert_int_equal(tb_ctl_tf_binomial(&tf, 1, tau), TB_OK);
  struct tb_ctl_dss d;
  const double dt = 1e-3;
  assert_int_equal(tb_ctl_dss_init_tustin(&d, &tf, dt, 0.0), TB_OK);
  (void)tb_ctl_dss_step(&d, 0.0);
  double maxerr = 0;
  for (int k = 1; k < 200; k++) {
    const double y = tb_ctl_dss_step(&d, 1.0);
    const double t = k * dt;
    const double exact = 1.0 - (tau / dt) * (exp(-(t - dt) / tau) - exp(-t / tau));
    maxerr = fmax(maxerr, fabs(y - exact));
  }
  assert_true(maxerr < 1.0 / 1200.0);
  /* DC gain: s = 0 maps to z = 1 exactly. */
  for (int k = 0; k < 5000; k++)
    (void)tb_ctl_dss_step(&d, 1.0);
  assert_true(fabs(tb_ctl_dss_step(&d, 1.0) - 1.0) < 1e-12);
  /* reset puts the block at its steady state for the given input */
  tb_ctl_dss_reset(&d, 3.0);
  assert_true(fabs(tb_ctl_dss_step(&d, 3.0) - 3.0) < 1e-12);
}

static void test_binomial_and_series(void **state)
{
  (void)state;
  struct tb_ctl_tf q, g, p;
  for (unsigned n = 1; n <= 4; n++) {
    assert_int_equal(tb_ctl_tf_binomial(&q, n, 0.01), TB_OK);
    double mag, ph;
    tb_ctl_tf_freq(&q, 0.0, &mag, &ph);
    assert_true(fabs(mag - 1.0) < 1e-15);
    /* |1/(1 + j)^n| = 2^{-n/2}, phase −n π/4 (exact up to rounding). */
    tb_ctl_tf_freq(&q, 100.0, &mag, &ph);
    assert_true(fabs(mag - pow(2.0, -0.5 * n)) < 1e-12);
    assert_true(fabs(remainder(ph + n * M_PI / 4, 2 * M_PI)) < 1e-12);
  }
  g = motor_lag();
  assert_int_equal(tb_ctl_tf_binomial(&q, 2, 0.01), TB_OK);
  assert_int_equal(tb_ctl_tf_series(&p, &q, &g), TB_OK);
  assert_int_equal(p.n_den, 5);
  double m1, m2, m3, ph;
  tb_ctl_tf_freq(&p, 30.0, &m1, &ph);
  tb_ctl_tf_freq(&q, 30.0, &m2, &ph);
  tb_ctl_tf_freq(&g, 30.0, &m3, &ph);
  assert_true(fabs(m1 - m2 * m3) < 1e-12);
  assert_int_equal(tb_ctl_tf_binomial(&q, 6, 0.01), TB_OK);
  assert_int_equal(tb_ctl_tf_series(&p, &q, &g), TB_EINVAL); /* order 8 > 6 */
  assert_int_equal(tb_ctl_tf_binomial(&q, 0, 0.01), TB_EINVAL);
  assert_int_equal(tb_ctl_tf_binomial(&q, 2, -1.0), TB_EINVAL);
  const double num[3] = {1, 2, 3}, den[2] = {1, 1};
  assert_int_equal(tb_ctl_tf_set(&p, num, 3, den, 2), TB_EINVAL); /* improper */
  const double zero[2] = {0, 0};
  assert_int_equal(tb_ctl_tf_set(&p, num, 1, zero, 2), TB_EINVAL);
  struct tb_ctl_dss d;
  assert_int_equal(tb_ctl_dss_init_tustin(&d, &g, 1e-3, 4000.0), TB_EINVAL); /* > Nyquist */
  assert_int_equal(tb_ctl_dss_init_zoh(&d, &g, 0.0), TB_EINVAL);
}

static void test_pi_step_and_antiwindup(void **state)
{
  (void)state;
  struct tb_ctl_pi pi;
  const struct tb_ctl_pi_cfg cfg = {.kp = 2.0, .ki = 10.0, .u_min = -5.0, .u_max = 5.0};
  assert_int_equal(tb_ctl_pi_init(&pi, &cfg), TB_OK);
  const double dt = 1e-3, e = 0.1;
  int sat;
  /* u(t) = kp e + ki e t, backward Euler at t = (k+1) dt: exact for a constant error. */
  for (int k = 0; k < 100; k++) {
    const double u = tb_ctl_pi_step(&pi, e, dt, &sat);
    assert_true(fabs(u - (cfg.kp * e + cfg.ki * e * (k + 1) * dt)) < 1e-12);
    assert_int_equal(sat, 0);
  }
  /* Drive into the upper limit for a long time: the integrator stops at the point where
   * it reached the limit instead of winding up. */
  for (int k = 0; k < 100000; k++)
    (void)tb_ctl_pi_step(&pi, 1.0, dt, &sat);
  assert_int_equal(sat, 1);
  assert_true(pi.integ < cfg.u_max); /* without anti-windup it would be ~1000 */
  /* Reverse the error: the output leaves the limit in the very next step. */
  const double u = tb_ctl_pi_step(&pi, -1.0, dt, &sat);
  assert_true(u < cfg.u_max);
  assert_int_equal(sat, 0);
  /* Lower limit likewise. */
  for (int k = 0; k < 100000; k++)
    (void)tb_ctl_pi_step(&pi, -1.0, dt, &sat);
  assert_int_equal(sat, -1);
  assert_true(pi.integ > cfg.u_min);
  tb_ctl_pi_reset(&pi, 1.5);
  assert_true(fabs(tb_ctl_pi_step(&pi, 0.0, dt, &sat) - 1.5) < 1e-15);
  struct tb_ctl_pi_cfg badc = cfg;
  badc.u_min = 6.0;
  assert_int_equal(tb_ctl_pi_init(&pi, &badc), TB_EINVAL);
  badc = cfg;
  badc.ki = -1.0;
  assert_int_equal(tb_ctl_pi_init(&pi, &badc), TB_EINVAL);
}

static void test_rate_limiter(void **state)
{
  (void)state;
  struct tb_ctl_rate r;
  assert_int_equal(tb_ctl_rate_init(&r, 100.0, 0.0), TB_OK);
  int lim;
  const double dt = 1e-3;
  for (int k = 1; k <= 50; k++) {
    const double y = tb_ctl_rate_step(&r, 10.0, dt, &lim);
    assert_true(fabs(y - 0.1 * k) < 1e-12); /* slope 100/s exactly */
    assert_int_equal(lim, 1);
  }
  assert_true(fabs(tb_ctl_rate_step(&r, 5.05, dt, &lim) - 5.05) < 1e-12);
  assert_int_equal(lim, 0);
  assert_true(fabs(tb_ctl_rate_step(&r, -10.0, dt, &lim) - 4.95) < 1e-12);
  assert_int_equal(lim, 1);
  unsigned flags;
  assert_true(tb_ctl_torque_step(&r, 6.0, -1.0, 4.92, dt, &flags) == 4.92);
  assert_int_equal(flags, TB_CTL_SAT_HIGH | TB_CTL_SAT_RATE);
  assert_true(fabs(tb_ctl_torque_step(&r, 4.9, -1.0, 4.92, dt, &flags) - 4.9) < 1e-12);
  assert_int_equal(flags, 0);
  assert_int_equal(tb_ctl_rate_init(&r, 0.0, 0.0), TB_EINVAL);
}

static void test_2dof_bumpless_reset_and_errors(void **state)
{
  (void)state;
  for (int mode = 0; mode < 6; mode++) {
    struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(1e-3);
    cfg.dob_enable = mode % 2;
    cfg.ff = (enum tb_ctl_ff)(mode / 2);
    struct tb_ctl_2dof c;
    char msg[160];
    assert_int_equal(tb_ctl_2dof_init(&c, &cfg, msg, sizeof msg), TB_OK);
    tb_ctl_2dof_reset(&c, 20.0, -2520.0);
    const struct tb_ctl_2dof_in in = {.speed_target_rad_s = 20.0,
                                      .accel_target_rad_s2 = 0.0,
                                      .speed_rad_s = 20.0,
                                      .torque_drive_nm = 3000.0,
                                      .dt_s = 1e-3};
    struct tb_ctl_2dof_out out;
    for (int k = 0; k < 10; k++) {
      assert_int_equal(tb_ctl_2dof_step(&c, &in, &out), TB_OK);
      /* Steady inputs after a bumpless reset: the command does not move. Only rounding:
       * Q G_n⁻¹ has a high-frequency gain of ~3e6 N·m per rad/s, so its states are ~6e7
       * and cancel to 1e-16 relative: 1e-6 N·m. */
      assert_true(fabs(out.torque_cmd + 2520.0) < 1e-6);
      assert_int_equal(out.sat_flags, 0);
    }
    struct tb_ctl_2dof_in bad = in;
    bad.dt_s = 3e-3;
    assert_int_equal(tb_ctl_2dof_step(&c, &bad, &out), TB_EINVAL);
    bad = in;
    bad.speed_rad_s = NAN;
    assert_int_equal(tb_ctl_2dof_step(&c, &bad, &out), TB_EINVAL);
  }
  struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(1e-3);
  struct tb_ctl_2dof c;
  char msg[160];
  cfg.dob.q_order = 2;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "dob.q_order: 2"));
  cfg = tb_ctl_2dof_defaults(1e-3);
  cfg.dob.model.inertia_kgm2 = -3;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "model.inertia_kgm2: -3"));
  cfg = tb_ctl_2dof_defaults(1e-3);
  cfg.u_max = cfg.u_min;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "u_min"));
  cfg = tb_ctl_2dof_defaults(1e-3);
  cfg.dob.dt_s = 2e-3;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, msg, sizeof msg), TB_EINVAL);
  cfg = tb_ctl_2dof_defaults(1e-3);
  struct tb_ctl_inertia ci;
  assert_int_equal(tb_ctl_inertia_init(&ci, &cfg, 0.0, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "inertia_kgm2: 0"));
}

static void test_2dof_saturation_flags(void **state)
{
  (void)state;
  struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(1e-3);
  cfg.u_max = 100.0;
  cfg.u_min = -100.0;
  struct tb_ctl_2dof c;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, NULL, 0), TB_OK);
  tb_ctl_2dof_reset(&c, 0.0, 0.0);
  struct tb_ctl_2dof_in in = {.speed_target_rad_s = 10.0, .speed_rad_s = 0.0, .dt_s = 1e-3};
  struct tb_ctl_2dof_out out;
  double integ0 = c.pi.integ;
  for (int k = 0; k < 100; k++) {
    assert_int_equal(tb_ctl_2dof_step(&c, &in, &out), TB_OK);
    assert_true(out.torque_cmd <= 100.0);
  }
  assert_true(out.sat_flags & TB_CTL_SAT_HIGH);
  assert_true(fabs(c.pi.integ - integ0) < 1e-12); /* no wind-up while held at the limit */
}

static void test_inertia_simulation_matches_flywheel(void **state)
{
  (void)state;
  /* Paper §4.1: a flywheel of 2227.84 kg·m² driven by 3140.09 N·m. The station simulates
   * that inertia electrically on the bench (J 507, B 24, drive lag of eq. 39), which here
   * is the exact ZOH discretisation of eq. 39-41, split by superposition into the command
   * path G_n(s) and the driving-torque path J(s) (exact for piecewise-constant inputs). */
  const double dt = 1e-3, j_sim = 2227.84, torque = 3140.09;
  const struct tb_ctl_model m = tb_ctl_model_station();
  struct tb_ctl_tf gn, jt;
  assert_int_equal(tb_ctl_model_tf(&gn, &m), TB_OK);
  const double one = 1.0, mech[2] = {m.damping_nms, m.inertia_kgm2};
  assert_int_equal(tb_ctl_tf_set(&jt, &one, 1, mech, 2), TB_OK);
  struct tb_ctl_dss pu, pt;
  assert_int_equal(tb_ctl_dss_init_zoh(&pu, &gn, dt), TB_OK);
  assert_int_equal(tb_ctl_dss_init_zoh(&pt, &jt, dt), TB_OK);

  struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(dt);
  struct tb_ctl_inertia c;
  assert_int_equal(tb_ctl_inertia_init(&c, &cfg, j_sim, NULL, 0), TB_OK);
  tb_ctl_inertia_reset(&c, 0.0, 0.0, 0.0);
  double u = 0.0, w = 0.0, w2 = 0.0, w4 = 0.0;
  for (int k = 0; k <= 4000; k++) {
    w = tb_ctl_dss_step(&pu, u) + tb_ctl_dss_step(&pt, torque);
    if (k == 2000)
      w2 = w;
    if (k == 4000)
      w4 = w;
    struct tb_ctl_2dof_out out;
    assert_int_equal(tb_ctl_inertia_step(&c, w, torque, 0.0, dt, &out), TB_OK);
    u = out.torque_cmd;
  }
  /* Mean acceleration over 2-4 s against T/J: the loop's start-up transient has decayed
   * (slowest closed-loop mode ~0.1 s), so the deviation is far below the 0.19 % the paper
   * measured on its bench; allow 0.1 %. */
  const double alpha = (w4 - w2) / 2.0;
  assert_true(fabs(alpha / (torque / j_sim) - 1.0) < 1e-3);
  assert_true(fabs(c.speed_target_rad_s - w) < 0.01 * w); /* and it tracks the target */
}

/* Drive-lag compensation: the eq. 39 drive behind P(z) answers a command step like the
 * critically damped 1/(tau s + 1)² (analytic), where the bare drive overshoots by about
 * 66 % and rings for half a second. The drive is simulated exactly (ZOH) at dt; the
 * comparison allows for the half period of the hold. */
static void test_drive_comp_makes_the_drive_critically_damped(void **state)
{
  (void)state;
  const double dt = 1e-3, tau = 0.003;
  const struct tb_ctl_drive_comp_cfg cfg = {.drive_a2_s2 = A2, .drive_a1_s = A1, .tau_s = tau};
  struct tb_ctl_drive_comp dc;
  char msg[160];
  assert_int_equal(tb_ctl_drive_comp_init(&dc, &cfg, dt, msg, sizeof msg), TB_OK);
  struct tb_ctl_tf lag = motor_lag();
  struct tb_ctl_dss drive, bare;
  assert_int_equal(tb_ctl_dss_init_zoh(&drive, &lag, dt), TB_OK);
  assert_int_equal(tb_ctl_dss_init_zoh(&bare, &lag, dt), TB_OK);
  double worst = 0.0, peak = 0.0, peak_bare = 0.0, settle = 0.0, settle_bare = 0.0;
  for (int k = 0; k < 1000; k++) {
    const double t = (k + 1) * dt;
    (void)tb_ctl_dss_step(&drive, tb_ctl_drive_comp_step(&dc, 1.0));
    (void)tb_ctl_dss_step(&bare, 1.0);
    /* output after the step: torque at t = (k + 1) dt */
    const double y = tb_ctl_dss_output(&drive, 0.0); /* ZOH lag: no feedthrough */
    const double yb = tb_ctl_dss_output(&bare, 0.0);
    const double te = t - dt / 2.0;
    const double ideal = 1.0 - (1.0 + te / tau) * exp(-te / tau);
    worst = fmax(worst, fabs(y - ideal));
    peak = fmax(peak, y);
    peak_bare = fmax(peak_bare, yb);
    if (fabs(y - 1.0) > 0.01)
      settle = t;
    if (fabs(yb - 1.0) > 0.01)
      settle_bare = t;
  }
  print_message("drive comp: worst |y - ideal| %.4f, peak %.4f (bare %.3f), 1 %% settling %.1f ms "
                "(bare %.0f ms, analytic %.1f ms)\n",
                worst, peak, peak_bare, 1e3 * settle, 1e3 * settle_bare, 1e3 * 6.64 * tau);
  assert_true(worst < 0.07);    /* 5.8 %: Tustin at tau/dt = 3 against the exact lag */
  assert_true(peak < 1.01);     /* no overshoot beyond the 1 % band */
  assert_true(settle < 0.030);  /* analytic 6.64 tau = 19.9 ms plus the hold */
  assert_true(peak_bare > 1.5); /* the bare drive overshoots (damping 0.13) */
  assert_true(settle_bare > 0.3);
  /* Off (tau 0) passes the request through; a tau below dt/2 is refused by name. */
  const struct tb_ctl_drive_comp_cfg off = {.drive_a2_s2 = A2, .drive_a1_s = A1, .tau_s = 0.0};
  assert_int_equal(tb_ctl_drive_comp_init(&dc, &off, dt, msg, sizeof msg), TB_OK);
  assert_true(tb_ctl_drive_comp_step(&dc, 123.0) == 123.0);
  const struct tb_ctl_drive_comp_cfg fast = {.drive_a2_s2 = A2, .drive_a1_s = A1, .tau_s = 1e-4};
  assert_int_equal(tb_ctl_drive_comp_init(&dc, &fast, dt, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "drive_comp.tau_s"));
  /* The nominal lag through the compensation. */
  struct tb_ctl_model m = tb_ctl_model_station();
  tb_ctl_drive_comp_model(&cfg, &m);
  assert_true(fabs(m.motor_a2_s2 - tau * tau) < 1e-15 && fabs(m.motor_a1_s - 2 * tau) < 1e-15);
}

/* A step that P would send as a spike of 60x is held at the limit; the request P is advanced
 * with makes its output exactly the held value, and the drive still settles on the request
 * without overshoot (P's state stays consistent with what was sent). */
static void test_drive_comp_limited(void **state)
{
  (void)state;
  const double dt = 1e-3, lim = 5.0;
  const struct tb_ctl_drive_comp_cfg cfg = {.drive_a2_s2 = A2, .drive_a1_s = A1, .tau_s = 0.003};
  struct tb_ctl_drive_comp dc, ref;
  assert_int_equal(tb_ctl_drive_comp_init(&dc, &cfg, dt, NULL, 0), TB_OK);
  assert_int_equal(tb_ctl_drive_comp_init(&ref, &cfg, dt, NULL, 0), TB_OK);
  struct tb_ctl_tf lag = motor_lag();
  struct tb_ctl_dss drive;
  assert_int_equal(tb_ctl_dss_init_zoh(&drive, &lag, dt), TB_OK);
  int held = 0;
  double peak = 0.0, y = 0.0;
  for (int k = 0; k < 300; k++) {
    double ue;
    const double cmd = tb_ctl_drive_comp_step_limited(&dc, 1.0, -lim, lim, &ue);
    assert_true(cmd <= lim && cmd >= -lim);
    /* the same request sequence through an unlimited P gives the same output */
    assert_true(fabs(tb_ctl_drive_comp_step(&ref, ue) - cmd) < 1e-9);
    held += ue != 1.0;
    y = tb_ctl_dss_step(&drive, cmd);
    peak = fmax(peak, y);
  }
  y = tb_ctl_dss_output(&drive, 0.0);
  print_message("drive comp limited: %d periods held, peak %.4f, end %.6f\n", held, peak, y);
  assert_true(held >= 1 && held < 20);
  assert_true(peak < 1.02 && fabs(y - 1.0) < 1e-4); /* Tustin/ZOH mismatch rings a little */
}

/* The loop told of a held command: the DOB's record and the slew limiter take it. */
static void test_2dof_amend(void **state)
{
  (void)state;
  struct tb_ctl_2dof_cfg cfg = tb_ctl_2dof_defaults(1e-3);
  cfg.rate_max = INFINITY;
  struct tb_ctl_2dof c;
  assert_int_equal(tb_ctl_2dof_init(&c, &cfg, NULL, 0), TB_OK);
  tb_ctl_2dof_reset(&c, 10.0, 0.0);
  const struct tb_ctl_2dof_in in = {.speed_target_rad_s = 12.0, .speed_rad_s = 10.0, .dt_s = 1e-3};
  struct tb_ctl_2dof_out out;
  const double integ0 = c.pi.integ;
  assert_int_equal(tb_ctl_2dof_step(&c, &in, &out), TB_OK);
  assert_true(out.torque_cmd > 1000.0 && c.pi.integ > integ0);
  tb_ctl_2dof_amend(&c, 1000.0);
  assert_true(c.dob.u_hist[0] == 1000.0 && c.rate.y == 1000.0);
  assert_true(c.pi.integ == integ0); /* held below what the positive error asks: no wind-up */
}

/* DOB with a measured input: a driving-torque step that the meter sees exactly is taken
 * out of d̂ (d̂ stays near 0); without it d̂ converges to that torque (paper Fig. 11). An
 * unmeasured torque on top is still estimated. Plant: eq. 39 lag and eq. 40, exact ZOH. */
static double dob_run_filtered(int measured, double te_meas, double te_hidden, double filter_tau_s,
                               double *peak_after)
{
  const double dt = 1e-3;
  struct tb_ctl_dob_cfg cfg = {.model = tb_ctl_model_station(),
                               .q_order = 4,
                               .q_tau_s = 0.005,
                               .dt_s = dt,
                               .delay_samples = 1,
                               .measured_input = measured,
                               .speed_filter_tau_s = filter_tau_s};
  struct tb_ctl_dob dob;
  char msg[160];
  assert_int_equal(tb_ctl_dob_init(&dob, &cfg, msg, sizeof msg), TB_OK);
  tb_ctl_dob_reset_measured(&dob, 0.0, 0.0, 0.0);
  /* The speed the DOB gets: through F = 1/(tau s + 1)² as the 2-DOF loop does. */
  struct tb_ctl_dss f;
  struct tb_ctl_tf ftf;
  if (filter_tau_s > 0.0) {
    assert_int_equal(tb_ctl_tf_binomial(&ftf, 2, filter_tau_s), TB_OK);
    assert_int_equal(tb_ctl_dss_init_tustin(&f, &ftf, dt, 0.0), TB_OK);
  }
  /* bench: ω' = (T_m + T_e − B ω)/J by fine Euler substeps; T_m = 0 (u = 0, lag at rest) */
  double w = 0.0, d = 0.0;
  *peak_after = 0.0;
  for (int k = 0; k < 2000; k++) {
    const double wf = filter_tau_s > 0.0 ? tb_ctl_dss_step(&f, w) : w;
    d = tb_ctl_dob_estimate_measured(&dob, wf, te_meas);
    tb_ctl_dob_commit(&dob, 0.0);
    if (k >= 100)
      *peak_after = fmax(*peak_after, fabs(d));
    for (int i = 0; i < 100; i++)
      w += (te_meas + te_hidden - 24.0 * w) / 507.0 * (dt / 100.0);
  }
  return d;
}

static double dob_run(int measured, double te_meas, double te_hidden, double *peak_after)
{
  return dob_run_filtered(measured, te_meas, te_hidden, 0.0, peak_after);
}

static void test_dob_measured_input(void **state)
{
  (void)state;
  double peak;
  const double with = dob_run(1, 3000.0, 0.0, &peak);
  print_message("dob measured input: d̂ %.3f N·m (peak after 0.1 s %.3f) for a 3000 N·m step\n",
                with, peak);
  assert_true(fabs(with) < 3.0); /* 0.1 % of the measured step */
  assert_true(peak < 30.0);      /* 1 % after the first 100 ms */
  const double without = dob_run(0, 3000.0, 0.0, &peak);
  assert_true(fabs(without - 3000.0) < 3.0); /* the paper's DOB takes it all */
  const double hidden = dob_run(1, 3000.0, 500.0, &peak);
  assert_true(fabs(hidden - 500.0) < 3.0); /* only the unmeasured part */
}

/* The speed filter (issue 14): with the speed through F = 1/(3 ms s + 1)² and the DOB told
 * (its command and measured-input paths get F too) the estimate is as without a filter: a
 * metered 3000 N·m step leaves d̂ within 3 N·m, a hidden 500 N·m is found to within 3 N·m;
 * not told, the same filtered speed leaves a transient error that the told DOB does not
 * have (F's lag seen as a disturbance). A filter above 0.1 s, or below dt/4, is refused. */
static void test_dob_with_speed_filter(void **state)
{
  (void)state;
  double peak, peak_untold;
  const double with = dob_run_filtered(1, 3000.0, 0.0, 0.003, &peak);
  assert_true(fabs(with) < 3.0);
  assert_true(peak < 30.0);
  const double hidden = dob_run_filtered(1, 3000.0, 500.0, 0.003, &peak);
  assert_true(fabs(hidden - 500.0) < 3.0);
  /* Not told: the filtered speed into a DOB built without F. */
  const double dt = 1e-3;
  struct tb_ctl_dob_cfg cfg = {.model = tb_ctl_model_station(),
                               .q_order = 4,
                               .q_tau_s = 0.005,
                               .dt_s = dt,
                               .delay_samples = 1,
                               .measured_input = 1};
  struct tb_ctl_dob told, untold;
  char msg[160];
  assert_int_equal(tb_ctl_dob_init(&untold, &cfg, msg, sizeof msg), TB_OK);
  cfg.speed_filter_tau_s = 0.003;
  assert_int_equal(tb_ctl_dob_init(&told, &cfg, msg, sizeof msg), TB_OK);
  tb_ctl_dob_reset_measured(&told, 0.0, 0.0, 0.0);
  tb_ctl_dob_reset_measured(&untold, 0.0, 0.0, 0.0);
  struct tb_ctl_tf ftf;
  struct tb_ctl_dss f;
  assert_int_equal(tb_ctl_tf_binomial(&ftf, 2, 0.003), TB_OK);
  assert_int_equal(tb_ctl_dss_init_tustin(&f, &ftf, dt, 0.0), TB_OK);
  double w = 0.0;
  peak = peak_untold = 0.0;
  for (int k = 0; k < 500; k++) {
    const double wf = tb_ctl_dss_step(&f, w);
    peak = fmax(peak, fabs(tb_ctl_dob_estimate_measured(&told, wf, 3000.0)));
    peak_untold = fmax(peak_untold, fabs(tb_ctl_dob_estimate_measured(&untold, wf, 3000.0)));
    tb_ctl_dob_commit(&told, 0.0);
    tb_ctl_dob_commit(&untold, 0.0);
    for (int i = 0; i < 100; i++)
      w += (3000.0 - 24.0 * w) / 507.0 * (dt / 100.0);
  }
  print_message("dob with speed filter: peak |d̂| %.1f N·m told, %.1f N·m not told\n", peak,
                peak_untold);
  assert_true(peak_untold > 3.0 * peak);
  cfg.speed_filter_tau_s = 0.2;
  assert_int_equal(tb_ctl_dob_init(&told, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "speed_filter_tau_s"));
  /* The 2-DOF loop with the filter: bumpless at rest, a bad value named. */
  struct tb_ctl_2dof_cfg lc = tb_ctl_2dof_defaults(dt);
  lc.speed_filter_tau_s = 0.003;
  lc.torque_ff = 1;
  struct tb_ctl_2dof loop;
  assert_int_equal(tb_ctl_2dof_init(&loop, &lc, msg, sizeof msg), TB_OK);
  tb_ctl_2dof_reset_measured(&loop, 12.0, 1500.0, 3000.0);
  struct tb_ctl_2dof_out o;
  const struct tb_ctl_2dof_in in = {
      .speed_target_rad_s = 12.0, .speed_rad_s = 12.0, .torque_drive_nm = 3000.0, .dt_s = dt};
  for (int k = 0; k < 10; k++) {
    assert_int_equal(tb_ctl_2dof_step(&loop, &in, &o), TB_OK);
    assert_true(fabs(o.torque_cmd - 1500.0) < 1e-6);
  }
  lc.speed_filter_tau_s = 1e-5;
  assert_int_equal(tb_ctl_2dof_init(&loop, &lc, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "speed_filter_tau_s"));
}

/* The margins of a frequency response against an analytic loop: L(s) = 1/(s (s + 1)²) crosses
 * −180° at 1 rad/s with |L| = 1/2 (gain margin 20 log10 2 = 6.02 dB) and |L| = 1 at the root
 * of w (1 + w²) = 1, w = 0.6823 rad/s, where ∠L = −90° − 2 atan(w) (phase margin 21.4°).
 * Tolerances: the 4000-point grid's linear interpolation, well below 0.05 dB and 0.1°. */
static int analytic_resp(void *ctx, double w, double *re, double *im)
{
  (void)ctx;
  /* 1/(jw (1 + jw)²) */
  const double ar = 1.0 - w * w, ai = 2.0 * w; /* (1 + jw)² */
  const double dr = -w * ai, di = w * ar;      /* jw (1 + jw)² */
  const double m2 = dr * dr + di * di;
  *re = dr / m2;
  *im = -di / m2;
  return TB_OK;
}

static void test_margins_analytic(void **state)
{
  (void)state;
  struct tb_ctl_margins m;
  assert_int_equal(tb_ctl_margins_compute(analytic_resp, NULL, 0.01, 100.0, 4000, &m), TB_OK);
  const double wc = 0.6823278; /* w³ + w − 1 = 0 */
  const double pm = 180.0 - 90.0 - 2.0 * atan(wc) * 180.0 / M_PI;
  print_message("margins: GM %.3f dB at %.4f rad/s, PM %.3f deg at %.4f rad/s (analytic 6.021, "
                "%.3f at %.4f)\n",
                m.gain_margin_db, m.gain_crossover_rad_s, m.phase_margin_deg,
                m.phase_crossover_rad_s, pm, wc);
  assert_true(fabs(m.gain_margin_db - 20.0 * log10(2.0)) < 0.05);
  assert_true(fabs(m.gain_crossover_rad_s - 1.0) < 0.01);
  assert_true(fabs(m.phase_margin_deg - pm) < 0.1);
  assert_true(fabs(m.phase_crossover_rad_s - wc) < 0.01);
  assert_int_equal(tb_ctl_margins_compute(analytic_resp, NULL, 1.0, 1.0, 4000, &m), TB_EINVAL);
  assert_int_equal(tb_ctl_margins_compute(NULL, NULL, 0.1, 1.0, 4000, &m), TB_EINVAL);
}

/* The road-load loop's response on the simplest case it can be checked by hand: P control
 * (kp, no DOB, no feedforward) of a bare inertia J1 (no drive lag, nothing on the shaft),
 * so that L = kp/(J1 jω) times the two holds' (1 − e^{−jωT})/(jωT): crossover at kp/J1 =
 * 100 rad/s, phase margin 90° less the holds' ωT (5.73°) and their magnitude's shift of the
 * crossover (|hold| = sinc(ωT/2)): 84.27° within 0.2°. The sign is that of negative feedback
 * (L real and positive where the holds do not turn it). */
static void test_road_loop_response_by_hand(void **state)
{
  (void)state;
  struct tb_ctl_road_loop l = {.ctl = tb_ctl_2dof_defaults(1e-3), .vehicle_inertia_kgm2 = 1361.8};
  l.ctl.kp = 50700.0;
  l.ctl.ki = 0.0;
  l.ctl.dob_enable = 0;
  l.ctl.ff = TB_CTL_FF_NONE;
  l.ctl.torque_ff = 0;
  const struct tb_ctl_bench_plant p = {.gain = 1.0, .bench_inertia_kgm2 = 507.0};
  double re, im;
  assert_int_equal(tb_ctl_road_loop_response(&l, &p, 10.0, &re, &im), TB_OK);
  const double wt = 10.0 * 1e-3, sinc = sin(wt / 2) / (wt / 2);
  const double mag = 50700.0 / (507.0 * 10.0) * sinc * sinc, ph = -M_PI / 2 - wt;
  assert_true(fabs(re - mag * cos(ph)) < 1e-9 * mag && fabs(im - mag * sin(ph)) < 1e-9 * mag);
  struct tb_ctl_margins m;
  assert_int_equal(tb_ctl_road_loop_margins(&l, &p, &m), TB_OK);
  print_message("road loop, P on a bare inertia: PM %.2f deg at %.1f rad/s\n", m.phase_margin_deg,
                m.phase_crossover_rad_s);
  assert_true(fabs(m.phase_crossover_rad_s - 100.0) < 0.5);
  assert_true(fabs(m.phase_margin_deg - (90.0 - 0.1 * 180.0 / M_PI)) < 0.2);
  l.ctl.ff = TB_CTL_FF_SHAPED;
  assert_int_equal(tb_ctl_road_loop_response(&l, &p, 10.0, &re, &im), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_zoh_step_is_exact),
      cmocka_unit_test(test_tustin_prewarp_matches_at_resonance),
      cmocka_unit_test(test_tustin_first_order_step),
      cmocka_unit_test(test_binomial_and_series),
      cmocka_unit_test(test_pi_step_and_antiwindup),
      cmocka_unit_test(test_rate_limiter),
      cmocka_unit_test(test_2dof_bumpless_reset_and_errors),
      cmocka_unit_test(test_2dof_saturation_flags),
      cmocka_unit_test(test_inertia_simulation_matches_flywheel),
      cmocka_unit_test(test_drive_comp_makes_the_drive_critically_damped),
      cmocka_unit_test(test_dob_measured_input),
      cmocka_unit_test(test_dob_with_speed_filter),
      cmocka_unit_test(test_margins_analytic),
      cmocka_unit_test(test_road_loop_response_by_hand),
      cmocka_unit_test(test_drive_comp_limited),
      cmocka_unit_test(test_2dof_amend),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
