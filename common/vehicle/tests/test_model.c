/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the vehicle model against analytic solutions, static friction and sharing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/vehicle.h"
#include "near.h"

#define DEG (M_PI / 180.0)

static struct tb_veh_profile profile;

static void paper_params(struct tb_veh_params *p)
{
  tb_veh_params_default(p);
  p->mass_kg = 30000;
  p->sprocket_radius_m = 0.2857;
  p->equivalent_inertia_kgm2 = 2723.6;
  p->slip_ratio = 0.1; /* exercises v = ω R (1 - δ) */
  p->rolling_resistance_coeff = 0.05;
  p->contact_length_m = 4.0;
  p->centroid_height_m = 1.0;
}

static void one_grade(double grade_rad)
{
  struct tb_veh_segment seg = {1000.0, grade_rad};
  char msg[128];
  assert_int_equal(tb_veh_profile_init(&profile, &seg, 1, msg, sizeof(msg)), TB_OK);
}

static void init(struct tb_veh_model *m, const struct tb_veh_params *p, double share, double omega0)
{
  char msg[160] = "";
  int ret = tb_veh_model_init(m, p, &profile, share, 0.0, omega0, msg, sizeof(msg));
  if (ret != TB_OK)
    print_error("init: %s\n", msg);
  assert_int_equal(ret, TB_OK);
}

/* Runs n steps of dt with constant torque, returns the last output. */
static struct tb_veh_out run(struct tb_veh_model *m, int n, double dt, double torque)
{
  struct tb_veh_out out;
  memset(&out, 0, sizeof(out));
  for (int i = 0; i < n; i++)
    assert_int_equal(tb_veh_model_step(m, dt, torque, &out), TB_OK);
  return out;
}

/* Constant torque with rolling resistance on a flat road: ω = ω0 + α t,
 * α = (T_e - R m g f)/J_e, s = R (1-δ)(ω0 t + α t²/2). With T_e = 5928.03 Nm this is the
 * paper's §5.2 case: α = 0.63297 rad/s². Tolerances 1e-7: CVODE runs at rtol 1e-10 over
 * 10 000 steps; the solution is a polynomial Adams integrates almost exactly. */
static void test_constant_torque_flat(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(0.0);
  init(&m, &p, 1.0, 5.0);
  double t = 10.0;
  struct tb_veh_out out = run(&m, 10000, 1e-3, 5928.03);
  double alpha = (5928.03 - 0.2857 * 30000 * 9.81 * 0.05) / 2723.6;
  assert_near(alpha, 0.633, 1e-4);
  assert_near(out.t_s, t, 1e-9);
  assert_near(out.omega_rad_s, 5.0 + alpha * t, 1e-7);
  assert_near(out.alpha_rad_s2, alpha, 1e-9);
  assert_near(out.distance_m, 0.2857 * 0.9 * (5.0 * t + 0.5 * alpha * t * t), 1e-6);
  assert_near(out.speed_m_s, out.omega_rad_s * 0.2857 * 0.9, 1e-12);
  assert_near(out.road_nm, 4204.0, 0.5); /* the paper's road moment */
  assert_near(out.rolling_nm, out.road_nm, 1e-9);
  assert_int_equal(out.at_rest, 0);
  tb_veh_model_fini(&m);
}

/* Constant 10° grade: α = (T_e - R m g (sin θ + f cos θ))/J_e. */
static void test_constant_grade(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(10 * DEG);
  init(&m, &p, 1.0, 2.0);
  double w = 0.2857 * 30000 * 9.81;
  double alpha = (20000.0 - w * (sin(10 * DEG) + 0.05 * cos(10 * DEG))) / 2723.6;
  struct tb_veh_out out = run(&m, 5000, 1e-3, 20000.0);
  assert_near(out.omega_rad_s, 2.0 + alpha * 5.0, 1e-7);
  assert_near(out.gamma_rad, 10 * DEG, 1e-12);
  assert_near(out.grade_rad, 10 * DEG, 1e-12);
  assert_near(out.slope_nm, w * sin(10 * DEG), 1e-9);
  tb_veh_model_fini(&m);
}

/* Air drag alone (f = 0, flat): J dω/dt = T - k ω², k = R ½ ρ C_D A (R (1-δ))², from
 * rest: ω(t) = sqrt(T/k) tanh(t sqrt(T k)/J). J = 100 kg·m² gives a time constant of
 * about 5 s; after 10 s (10 000 steps) 1e-7 relative is CVODE's rtol with margin. */
static void test_air_drag_tanh(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  p.rolling_resistance_coeff = 0.0;
  p.equivalent_inertia_kgm2 = 100.0;
  p.drag_coefficient = 1.0;
  p.frontal_area_m2 = 6.0;
  one_grade(0.0);
  init(&m, &p, 1.0, 0.0);
  double rv = 0.2857 * 0.9;
  double k = 0.2857 * 0.5 * 1.2258 * 6.0 * rv * rv;
  double torque = 5000.0;
  double w_inf = sqrt(torque / k);
  for (int sec = 1; sec <= 10; sec++) {
    struct tb_veh_out out = run(&m, 1000, 1e-3, torque);
    double want = w_inf * tanh(sec * sqrt(torque * k) / 100.0);
    assert_near(out.omega_rad_s, want, 1e-7 * want);
  }
  tb_veh_model_fini(&m);
}

/* A moving vehicle that coasts (T = 0) on the flat stops at t = ω0 J/(R m g f) and stays:
 * rolling resistance does not push it back. The distance is ω0² J R (1-δ)/(2 R m g f); it
 * is off by at most the travel within one 1 ms step at the stopping speed (< 1e-6 m). */
static void test_coast_to_stop(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(0.0);
  init(&m, &p, 1.0, 2.0);
  double tf = 0.2857 * 30000 * 9.81 * 0.05;
  struct tb_veh_out out = run(&m, 3000, 1e-3, 0.0);
  assert_true(out.omega_rad_s == 0.0);
  assert_int_equal(out.at_rest, 1);
  assert_near(out.alpha_rad_s2, 0.0, 0.0);
  assert_near(out.distance_m, 4.0 * 2723.6 * 0.2857 * 0.9 / (2 * tf), 1e-5);
  assert_near(out.road_nm, 0.0, 1e-9); /* at rest with no drive, no load */
  tb_veh_model_fini(&m);
}

/* At rest on 2° with f = 0.05 (tan 2° < f): static friction holds it; it takes the slope
 * force (rolling_nm = -T_s), the vehicle does not move. Breakaway needs
 * |T - T_s| > R m g f cos γ. */
static void test_held_on_slope_and_breakaway(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(2 * DEG);
  init(&m, &p, 1.0, 0.0);
  double w = 0.2857 * 30000 * 9.81;
  struct tb_veh_out out = run(&m, 2000, 1e-3, 0.0);
  assert_true(out.omega_rad_s == 0.0);
  assert_true(out.distance_m == 0.0);
  assert_int_equal(out.at_rest, 1);
  assert_near(out.rolling_nm, -w * sin(2 * DEG), 1e-9);
  /* Just below the breakaway torque forwards: still held. */
  double t_break = w * (sin(2 * DEG) + 0.05 * cos(2 * DEG));
  out = run(&m, 100, 1e-3, t_break - 1.0);
  assert_true(out.omega_rad_s == 0.0);
  /* Just above: it moves forwards with α = 1 Nm/J. */
  out = run(&m, 1000, 1e-3, t_break + 1.0);
  assert_near(out.omega_rad_s, 1.0 / 2723.6, 1e-9);
  tb_veh_model_fini(&m);
}

/* On 10° with f = 0.05 the slope wins: from rest with no drive it rolls back,
 * α = -R m g (sin θ - f cos θ)/J, ω and s negative. */
static void test_rolls_back(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(10 * DEG);
  init(&m, &p, 1.0, 0.0);
  double w = 0.2857 * 30000 * 9.81;
  double a = -w * (sin(10 * DEG) - 0.05 * cos(10 * DEG)) / 2723.6;
  struct tb_veh_out out = run(&m, 2000, 1e-3, 0.0);
  assert_near(out.omega_rad_s, 2.0 * a, 1e-8);
  assert_near(out.distance_m, 0.2857 * 0.9 * 0.5 * a * 4.0, 1e-8);
  assert_true(out.rolling_nm < 0.0); /* rolling resistance against the backward motion */
  tb_veh_model_fini(&m);
}

/* Coasting uphill: decelerates with (sin θ + f cos θ), stops, rolls back with
 * (sin θ - f cos θ). The stop is taken at the end of the step in which ω crosses 0, so
 * the backward speed lags by at most one step: tolerance a2·dt. */
static void test_uphill_reversal(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  one_grade(10 * DEG);
  init(&m, &p, 1.0, 3.0);
  double w = 0.2857 * 30000 * 9.81;
  double a1 = w * (sin(10 * DEG) + 0.05 * cos(10 * DEG)) / 2723.6;
  double a2 = w * (sin(10 * DEG) - 0.05 * cos(10 * DEG)) / 2723.6;
  double t_stop = 3.0 / a1;
  struct tb_veh_out out = run(&m, 5000, 1e-3, 0.0);
  assert_near(out.omega_rad_s, -a2 * (5.0 - t_stop), a2 * 1e-3 + 1e-9);
  tb_veh_model_fini(&m);
}

/* Two instances with shares 0.4 and 0.6, each driven by its share of the torque, follow
 * the whole vehicle exactly (the equation divides through by the share). */
static void test_share(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model whole, left, right;
  paper_params(&p);
  p.drag_coefficient = 1.0;
  p.frontal_area_m2 = 6.0;
  one_grade(5 * DEG);
  init(&whole, &p, 1.0, 1.0);
  init(&left, &p, 0.4, 1.0);
  init(&right, &p, 0.6, 1.0);
  struct tb_veh_out ow, ol, orr;
  for (int i = 0; i < 2000; i++) {
    double t = 15000.0 + 5000.0 * sin(i * 1e-3);
    assert_int_equal(tb_veh_model_step(&whole, 1e-3, t, &ow), TB_OK);
    assert_int_equal(tb_veh_model_step(&left, 1e-3, 0.4 * t, &ol), TB_OK);
    assert_int_equal(tb_veh_model_step(&right, 1e-3, 0.6 * t, &orr), TB_OK);
  }
  /* 1e-5 rad/s (2e-6 relative): the three integrators take different internal steps, and
   * each carries a global error of up to about steps·rtol·ω ≈ 2000·1e-10·6 ≈ 1e-6. A
   * wrong share would be off by percent. The road torques follow ω (dT_w/dω ≈ 4 Nm·s). */
  assert_near(ol.omega_rad_s, ow.omega_rad_s, 1e-5);
  assert_near(orr.omega_rad_s, ow.omega_rad_s, 1e-5);
  assert_near(ol.road_nm + orr.road_nm, ow.road_nm, 1e-3);
  assert_near(ol.road_nm, 0.4 * ow.road_nm, 1e-3);
  tb_veh_model_fini(&whole);
  tb_veh_model_fini(&left);
  tb_veh_model_fini(&right);
}

/* Over a profile with sags and crests (the §5.3 shape) the integrator keeps going through
 * the tipping discontinuities, and energy balances: with f = 0 and no drag,
 * ∫T_e ω dt = ΔE_kin + ∫T_s ω dt = ΔE_kin + m g ∫ sin γ ds / (1-δ) (the sprocket turns
 * 1/(1-δ) times further than the hull moves). 1e-4 relative: the trapezoid sums over
 * 1 ms steps, and the two tipping steps. */
static void test_profile_energy(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  paper_params(&p);
  p.rolling_resistance_coeff = 0.0;
  struct tb_veh_segment seg[] = {{20, 0},         {15, 4 * DEG},  {15, 12 * DEG},
                                 {15, 20 * DEG},  {15, 0},        {15, -20 * DEG},
                                 {15, -10 * DEG}, {15, -2 * DEG}, {100, 0}};
  char msg[128];
  assert_int_equal(tb_veh_profile_init(&profile, seg, 9, msg, sizeof(msg)), TB_OK);
  init(&m, &p, 1.0, 8.0);
  double torque = 30000.0;
  double work = 0, pot = 0;
  struct tb_veh_out prev, out;
  memset(&prev, 0, sizeof(prev));
  prev.omega_rad_s = 8.0;
  int tipped = 0;
  for (int i = 0; i < 40000 && prev.distance_m < 150.0; i++) {
    assert_int_equal(tb_veh_model_step(&m, 1e-3, torque, &out), TB_OK);
    work += torque * 0.5 * (out.omega_rad_s + prev.omega_rad_s) * 1e-3;
    pot += 30000 * 9.81 * 0.5 * (sin(out.gamma_rad) + sin(prev.gamma_rad)) *
           (out.distance_m - prev.distance_m) / 0.9;
    if (fabs(out.gamma_rad - prev.gamma_rad) > 0.05)
      tipped++;
    prev = out;
  }
  assert_true(prev.distance_m >= 150.0);
  assert_int_equal(tipped, 2);
  double ekin = 0.5 * 2723.6 * (prev.omega_rad_s * prev.omega_rad_s - 64.0);
  assert_near(work, ekin + pot, 1e-4 * work);
  tb_veh_model_fini(&m);
}

static void test_errors(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_model m;
  struct tb_veh_out out;
  char msg[160];
  paper_params(&p);
  one_grade(0.0);
  assert_int_equal(tb_veh_model_init(&m, &p, &profile, 0.0, 0, 0, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "share: 0 is below 0.001 (allowed 0.001..1)");
  p.equivalent_inertia_kgm2 = -1;
  assert_int_equal(tb_veh_model_init(&m, &p, &profile, 1.0, 0, 0, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "equivalent_inertia_kgm2: -1 is below 1 (allowed 1..1e+06)");
  paper_params(&p);
  init(&m, &p, 1.0, 0.0);
  assert_int_equal(tb_veh_model_step(&m, 0.0, 1.0, &out), TB_EINVAL);
  assert_int_equal(tb_veh_model_step(&m, 1e-3, NAN, &out), TB_EINVAL);
  assert_int_equal(tb_veh_model_step(&m, 1e-3, 1e5, &out), TB_OK);
  assert_true(out.omega_rad_s > 0.0);
  assert_int_equal(tb_veh_model_reset(&m, 5.0, 0.0), TB_OK);
  assert_int_equal(tb_veh_model_step(&m, 1e-3, 0.0, &out), TB_OK);
  assert_near(out.distance_m, 5.0, 0.0);
  assert_near(out.t_s, 1e-3, 1e-15);
  tb_veh_model_fini(&m);
  tb_veh_model_fini(&m); /* twice is harmless */
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_constant_torque_flat),
      cmocka_unit_test(test_constant_grade),
      cmocka_unit_test(test_air_drag_tanh),
      cmocka_unit_test(test_coast_to_stop),
      cmocka_unit_test(test_held_on_slope_and_breakaway),
      cmocka_unit_test(test_rolls_back),
      cmocka_unit_test(test_uphill_reversal),
      cmocka_unit_test(test_share),
      cmocka_unit_test(test_profile_energy),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
