/* SPDX-License-Identifier: Apache-2.0 */
/* Closed-loop tests on CVODE: step-load rejection, random torque under the paper's Δ(s), delay,
 * noise. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/control.h"
#include "tb/ctl_sim.h"

#define MAX_SAMPLES 8001

struct trace {
  long n;
  double t[MAX_SAMPLES], e[MAX_SAMPLES], u[MAX_SAMPLES];
};

static void record(const struct tb_ctl_sim_sample *s, void *user)
{
  struct trace *tr = user;
  if (tr->n < MAX_SAMPLES) {
    tr->t[tr->n] = s->t_s;
    tr->e[tr->n] = s->speed_target_rad_s - s->speed_rad_s;
    tr->u[tr->n] = s->cmd;
    tr->n++;
  }
}

static struct trace tr_a, tr_b;

static void run(struct tb_ctl_sim_cfg *c, struct tb_ctl_sim_result *r)
{
  char msg[160];
  const int ret = tb_ctl_sim_sampled(c, r, msg, sizeof msg);
  if (ret != TB_OK)
    print_error("sim: %s (%s)\n", msg, tb_strerror(ret));
  assert_int_equal(ret, TB_OK);
}

static double max_abs_after(const struct trace *tr, double t0)
{
  double m = 0.0;
  for (long i = 0; i < tr->n; i++)
    if (tr->t[i] >= t0)
      m = fmax(m, fabs(tr->e[i]));
  return m;
}

/* A 1000 N·m load step the vehicle model does not know, at constant driving torque. */
static struct tb_ctl_sim_cfg step_cfg(int dob, double ki)
{
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 1);
  c.ctl.kp = ki == 0.0 ? TB_CTL_PAPER_KP : c.ctl.kp;
  c.duration_s = 3.0;
  c.torque.rms = 0.0;
  c.load_step_nm = -1000.0;
  c.load_step_t_s = 0.5;
  c.ctl.dob_enable = dob;
  c.ctl.ki = ki;
  c.ctl.ff = TB_CTL_FF_NONE;
  return c;
}

static void test_dob_removes_step_load(void **state)
{
  (void)state;
  struct tb_ctl_sim_result r;
  const struct tb_ctl_2dof_cfg d = tb_ctl_2dof_defaults(1e-3);
  const double J = 507.0, B = 24.0, TL = 1000.0, kp = TB_CTL_PAPER_KP;

  /* Outer loop P only (ki = 0), no DOB: the error settles at T_L/(kp + B) (static balance
   * of eq. 40 with u = u0 + kp e), kp of the paper's C. 2.5 s after the step the mode
   * e^{−t (kp+B)/J} (0.26 s) is below 1e-4 of it; tolerance 0.5 %. */
  struct tb_ctl_sim_cfg c = step_cfg(0, 0.0);
  memset(&tr_a, 0, sizeof tr_a);
  c.on_sample = record;
  c.user = &tr_a;
  run(&c, &r);
  const double e_ss = TL / (kp + B);
  assert_true(fabs(tr_a.e[tr_a.n - 1] / e_ss - 1.0) < 5e-3);
  assert_true(max_abs_after(&tr_a, 2.0) > 0.99 * e_ss); /* it does not go to zero */

  /* Same P-only loop with the DOB: (1 − Q) passes the step only for about n·tau = 20 ms,
   * so the speed dips by at most T_L n tau / J = 0.039 rad/s (less, as the outer loop
   * already acts during the dip), then the 0.26 s outer mode returns it to zero: from
   * 1.5 s after the step the error is below 1e-3 rad/s (0.039·e^{−1.5/0.26} ≈ 1.2e-4,
   * plus margin), 500 times less than without. */
  c = step_cfg(1, 0.0);
  memset(&tr_b, 0, sizeof tr_b);
  c.on_sample = record;
  c.user = &tr_b;
  run(&c, &r);
  const double dip = TL * d.dob.q_order * d.dob.q_tau_s / J;
  assert_true(r.max_error_rad_s < dip);
  assert_true(r.max_error_rad_s > 0.4 * dip);
  assert_true(max_abs_after(&tr_b, 2.0) < 1e-3);

  /* Against the paper's PI alone the 2-DOF loop cuts the peak deviation about 9x; assert 5x. */
  struct tb_ctl_sim_result r_pi, r_dob;
  c = step_cfg(0, TB_CTL_PAPER_KI);
  c.ctl.kp = TB_CTL_PAPER_KP;
  run(&c, &r_pi);
  c = step_cfg(1, d.ki);
  run(&c, &r_dob);
  print_message("load step peak: PI alone %.4f, 2-DOF %.4f rad/s\n", r_pi.max_error_rad_s,
                r_dob.max_error_rad_s);
  assert_true(r_dob.max_error_rad_s < r_pi.max_error_rad_s / 5.0);
}

/* Paper Δ(s): motor gain ±30 %, bench inertia ±10 %, friction 0.4-2x; all 8 corners and
 * the nominal plant. */
static void test_random_torque_robust(void **state)
{
  (void)state;
  const double gains[2] = {0.7, 1.3}, inertias[2] = {0.9, 1.1}, frictions[2] = {0.4, 2.0};
  for (int k = -1; k < 8; k++) {
    struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 7);
    c.duration_s = 6.0;
    if (k >= 0) {
      c.plant.gain *= gains[k & 1];
      c.plant.inertia_kgm2 *= inertias[(k >> 1) & 1];
      c.plant.damping_nms *= frictions[(k >> 2) & 1];
    }
    struct tb_ctl_sim_result r2, r1;
    run(&c, &r2);
    c.ctl.dob_enable = 0;
    c.ctl.ff = TB_CTL_FF_NONE;
    c.ctl.kp = TB_CTL_PAPER_KP;
    c.ctl.ki = TB_CTL_PAPER_KI;
    run(&c, &r1);
    print_message("plant %d: PI %.4f rad/s, 2-DOF %.4f rad/s (%.3f %% of %.1f)\n", k,
                  r1.rms_error_rad_s, r2.rms_error_rad_s,
                  100.0 * r2.rms_error_rad_s / r2.mean_speed_rad_s, r2.mean_speed_rad_s);
    /* The acceptance limits, no tolerance: they are inequalities. */
    assert_true(r2.rms_error_rad_s <= r1.rms_error_rad_s / 3.0);
    assert_true(r2.rms_error_rad_s <= 0.01 * r2.mean_speed_rad_s);
    /* The project's own goal (0.2 %) is reported by tb-ctlsim and docs/control.md, not
     * asserted here: the weakest corner (gain −30 %) sits right at it. */
  }
}

static void test_delay_and_noise_tolerated(void **state)
{
  (void)state;
  /* One sample of unmodelled CAN delay and 2 mrad/s RMS noise on the measured speed, on
   * the worst-case corner for delay (gain +30 %, inertia −10 %: highest loop gain). */
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 3);
  c.duration_s = 6.0;
  c.plant.gain *= 1.3;
  c.plant.inertia_kgm2 *= 0.9;
  c.plant_delay_samples = 1;
  c.noise_speed_rad_s = 0.002;
  struct tb_ctl_sim_result r;
  run(&c, &r);
  assert_true(r.rms_error_rad_s <= 0.005 * r.mean_speed_rad_s);
  assert_true(r.max_error_rad_s <= 0.02 * r.mean_speed_rad_s);
}

/* RMS of the command difference between a noisy and a noise-free run (same torque). */
static double cmd_noise(double q_tau_s)
{
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 5);
  c.duration_s = 2.0;
  c.ctl.dob.q_tau_s = q_tau_s;
  /* The paper's structure (its C, its nominal model) so that only Q changes; the tuned
   * default loop's numbers are printed by tb-ctlsim. */
  c.ctl.kp = TB_CTL_PAPER_KP;
  c.ctl.ki = TB_CTL_PAPER_KI;
  c.ctl.dob.model = tb_ctl_model_station();
  struct tb_ctl_sim_result r;
  memset(&tr_a, 0, sizeof tr_a);
  memset(&tr_b, 0, sizeof tr_b);
  c.on_sample = record;
  c.user = &tr_a;
  run(&c, &r);
  c.noise_speed_rad_s = 0.001;
  c.user = &tr_b;
  run(&c, &r);
  double s = 0.0;
  for (long i = 0; i < tr_a.n; i++)
    s += (tr_a.u[i] - tr_b.u[i]) * (tr_a.u[i] - tr_b.u[i]);
  return sqrt(s / (double)tr_a.n);
}

static void test_q_bandwidth_sets_command_noise(void **state)
{
  (void)state;
  /* The DOB's Q G_n⁻¹ rises as s³ up to 1/tau: halving tau multiplies the white-noise
   * gain by roughly 2^2.5 (4th-order Q: |Q G_n⁻¹| ∝ s³/(1 + (tau s)²)² ...). Assert
   * only the direction and a factor of at least 2 per halving. */
  const double n10 = cmd_noise(0.010), n5 = cmd_noise(0.005), n25 = cmd_noise(0.0025);
  print_message("command noise per 1 mrad/s speed noise: tau 10 ms %.1f, 5 ms %.1f, "
                "2.5 ms %.1f N·m\n",
                n10, n5, n25);
  assert_true(n5 > 2.0 * n10);
  assert_true(n25 > 2.0 * n5);
}

static void test_paper_ct_reference(void **state)
{
  (void)state;
  /* The paper's continuous loop with PI alone must agree with the sampled PI alone at
   * 1 kHz (same C, same plant; the 1 ms sampling and hold shift the error by well under
   * 2 %). Its 2-DOF with the paper's Q (dominant pole 1.484 rad/s) is better than PI
   * alone, if only slightly. */
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 1);
  c.duration_s = 6.0;
  struct tb_ctl_sim_result s1, c1, c2;
  c.ctl.dob_enable = 0;
  c.ctl.ff = TB_CTL_FF_NONE;
  c.ctl.kp = TB_CTL_PAPER_KP;
  c.ctl.ki = TB_CTL_PAPER_KI;
  run(&c, &s1);
  c.plant.gain = 4798.0;
  char msg[160];
  assert_int_equal(tb_ctl_sim_paper_ct(&c, 0, 1e-3, &c1, msg, sizeof msg), TB_OK);
  assert_int_equal(tb_ctl_sim_paper_ct(&c, 1, 1e-3, &c2, msg, sizeof msg), TB_OK);
  print_message("CT PI %.4f, CT PI+DOB(paper Q) %.4f, sampled PI %.4f rad/s\n", c1.rms_error_rad_s,
                c2.rms_error_rad_s, s1.rms_error_rad_s);
  assert_true(fabs(c1.rms_error_rad_s / s1.rms_error_rad_s - 1.0) < 0.02);
  assert_true(c2.rms_error_rad_s < c1.rms_error_rad_s);
}

static void test_bad_config(void **state)
{
  (void)state;
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(1000.0, 1);
  struct tb_ctl_sim_result r;
  char msg[160];
  c.duration_s = -1.0;
  assert_int_equal(tb_ctl_sim_sampled(&c, &r, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "duration_s: -1"));
  c = tb_ctl_sim_defaults(1000.0, 1);
  c.torque.bandwidth_hz = 0.0;
  assert_int_equal(tb_ctl_sim_sampled(&c, &r, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "torque.bandwidth_hz"));
  c = tb_ctl_sim_defaults(1000.0, 1);
  c.plant_delay_samples = 9;
  assert_int_equal(tb_ctl_sim_sampled(&c, &r, msg, sizeof msg), TB_EINVAL);
  c = tb_ctl_sim_defaults(0.0, 1);
  assert_int_equal(tb_ctl_sim_sampled(&c, &r, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "dt_s"));
  c = tb_ctl_sim_defaults(1000.0, 1);
  assert_int_equal(tb_ctl_sim_paper_ct(&c, 1, 0.0, &r, msg, sizeof msg), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_dob_removes_step_load),
      cmocka_unit_test(test_random_torque_robust),
      cmocka_unit_test(test_delay_and_noise_tolerated),
      cmocka_unit_test(test_q_bandwidth_sets_command_noise),
      cmocka_unit_test(test_paper_ct_reference),
      cmocka_unit_test(test_bad_config),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
