/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the coupled hull against the per-side model and analytic solutions. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/hull.h"
#include "tb/vehicle.h"
#include "near.h"

#define DEG (M_PI / 180.0)
#define DT  1e-3

static struct tb_veh_profile profile;

static void one_grade(double grade_rad)
{
  struct tb_veh_segment seg = {1e5, grade_rad};
  assert_int_equal(tb_veh_profile_init(&profile, &seg, 1, NULL, 0), TB_OK);
}

/* The 30 t vehicle of deploy/vehicles/tracked-30t-hull.yaml (the paper's m, J_e, R, f; the
 * hull's geometry chosen there). */
static void hull_30t(struct tb_hull_params *p, enum tb_hull_traction traction)
{
  tb_hull_params_default(p);
  p->veh.mass_kg = 30000;
  p->veh.sprocket_radius_m = 0.2857;
  p->veh.equivalent_inertia_kgm2 = 2723.6;
  p->veh.rolling_resistance_coeff = 0.05;
  p->veh.contact_length_m = 4.0;
  p->veh.centroid_height_m = 1.1;
  p->veh.centroid_offset_m = 0.1;
  p->traction = traction;
  p->track_gauge_m = 2.55;
  p->yaw_inertia_kgm2 = 131225;
  p->pitch_inertia_kgm2 = 117725;
  p->pitch_stiffness_nm_rad = 117725 * 4 * M_PI * M_PI;                          /* 1 Hz */
  p->pitch_damping_nms_rad = 2 * 0.4 * sqrt(117725 * p->pitch_stiffness_nm_rad); /* ζ 0.4 */
  p->adhesion_coeff = 0.8;
  p->shear_modulus_m = 0.025;
  p->lateral_coeff_max = 0.5;
}

static void init(struct tb_hull *h, const struct tb_hull_params *p, double s0, double v0)
{
  char msg[200] = "";
  int ret = tb_hull_init(h, p, &profile, s0, v0, msg, sizeof(msg));
  if (ret != TB_OK)
    print_error("init: %s\n", msg);
  assert_int_equal(ret, TB_OK);
}

static struct tb_hull_out run(struct tb_hull *h, int n, double tl, double tr)
{
  struct tb_hull_out out;
  memset(&out, 0, sizeof(out));
  for (int i = 0; i < n; i++)
    assert_int_equal(tb_hull_step(h, DT, tl, tr, &out), TB_OK);
  return out;
}

static void per_side_params(const struct tb_hull_params *hp, struct tb_veh_params *p)
{
  *p = hp->veh;
}

/* Equal torques, no slip (RIGID), straight: the hull is the paper's J_e dω/dt = T_e − T_road
 * (both sides together). Against tb_veh_model (share 1, the sum of the torques) on the flat
 * and on a constant 8° grade, 10 s at 1 kHz from 2 m/s; 1e-6 relative is issue 16's bound
 * (both integrators run at rtol ≤ 1e-9). */
static void test_rigid_straight_equals_per_side(void **state)
{
  (void)state;
  for (int g = 0; g < 2; g++) {
    double grade = g ? 8 * DEG : 0.0;
    double torque = g ? 12000.0 : 2964.015; /* per side; 2 × 2964.015 = the paper's §5.2 */
    one_grade(grade);
    struct tb_hull_params hp;
    hull_30t(&hp, TB_HULL_TRACTION_RIGID);
    struct tb_hull h;
    init(&h, &hp, 0.0, 2.0);
    struct tb_veh_params vp;
    per_side_params(&hp, &vp);
    struct tb_veh_model m;
    char msg[160];
    assert_int_equal(tb_veh_model_init(&m, &vp, &profile, 1.0, 0.0, 2.0 / 0.2857, msg, sizeof msg),
                     TB_OK);
    struct tb_hull_out ho;
    struct tb_veh_out mo;
    double worst = 0.0;
    for (int i = 0; i < 10000; i++) {
      assert_int_equal(tb_hull_step(&h, DT, torque, torque, &ho), TB_OK);
      assert_int_equal(tb_veh_model_step(&m, DT, 2 * torque, &mo), TB_OK);
      for (int k = 0; k < 2; k++)
        worst = fmax(worst, fabs(ho.omega_rad_s[k] - mo.omega_rad_s) / fabs(mo.omega_rad_s));
      worst = fmax(worst, fabs(ho.distance_m - mo.distance_m) / fmax(1.0, fabs(mo.distance_m)));
    }
    assert_true(worst < 1e-6);
    assert_near(ho.alpha_rad_s2[0], mo.alpha_rad_s2, 1e-6 * fabs(mo.alpha_rad_s2) + 1e-9);
    assert_near(ho.road_torque_nm[0] + ho.road_torque_nm[1],
                mo.road_nm + (2723.6 - 2 * tb_hull_side_inertia_kgm2(&hp)) * mo.alpha_rad_s2, 1e-3);
    assert_near(ho.yaw_rate_rad_s, 0.0, 0.0);
    assert_near(ho.pitch_rad, grade, 1e-12);
    print_message("  rigid straight, grade %.0f deg: worst relative difference %.2e\n", grade / DEG,
                  worst);
    tb_veh_model_fini(&m);
    tb_hull_fini(&h);
  }
}

/* The Janosi-Hanamoto thrust ratio against its closed form and its limits. */
static void test_thrust_ratio(void **state)
{
  (void)state;
  double l = 4.0, k = 0.025;
  assert_near(tb_hull_thrust_ratio(0.0, l, k), 0.0, 0.0);
  for (double i = 1e-4; i < 2.0; i *= 1.7) {
    double x = i * l / k;
    double want = 1.0 - (1.0 - exp(-x)) / x;
    assert_near(tb_hull_thrust_ratio(i, l, k), want, 1e-12);
    assert_near(tb_hull_thrust_ratio(-i, l, k), -want, 1e-12);
  }
  /* Small slip: φ ≈ i L / (2K) (linear region), to second order. */
  assert_near(tb_hull_thrust_ratio(1e-8, l, k), 1e-8 * l / (2 * k), 1e-12);
  assert_true(tb_hull_thrust_ratio(10.0, l, k) < 1.0);
  assert_true(tb_hull_thrust_ratio(10.0, l, k) > 0.999);
}

/* Inverse of the thrust ratio by bisection (the test's own, on the closed form). */
static double slip_for(double ratio, double l, double k)
{
  double lo = 0.0, hi = 50.0, s = ratio < 0 ? -1.0 : 1.0;
  ratio = fabs(ratio);
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi), x = mid * l / k;
    if (1.0 - (1.0 - exp(-x)) / x < ratio)
      lo = mid;
    else
      hi = mid;
  }
  return s * 0.5 * (lo + hi);
}

/*
 * The analytic steady turn (the test's own solution, not the model's code): no acceleration,
 * so each track's ground force is T_k / R, and
 *   longitudinal:  (T_L + T_R)/R = Σ (f_0 + f_1 |v_k|) W_k,        v_k = v ∓ r B/2
 *   yaw:           (B/2)(T_R − T_L)/R − (B/2)(F_fR − F_fL) = μ_t(ρ) m g L / 4
 * with W_k = m g/2 ∓ m v r h_c/B and μ_t = μ_max/(0.925 + 0.15 ρ/B), ρ = v/r. Solved by
 * Newton with a difference Jacobian.
 */
struct turn {
  double v, r;
};

static void turn_residual(const struct tb_hull_params *p, double tl, double tr, double v, double r,
                          double res[2])
{
  double m = p->veh.mass_kg, g = p->veh.gravity_m_s2, b = p->track_gauge_m;
  double rs = p->veh.sprocket_radius_m, h = p->veh.centroid_height_m, l = p->veh.contact_length_m;
  double f0 = p->veh.rolling_resistance_coeff, f1 = p->rolling_speed_coeff_s_m;
  double vl = v - 0.5 * b * r, vr = v + 0.5 * b * r;
  double wl = 0.5 * m * g - m * v * r * h / b, wr = 0.5 * m * g + m * v * r * h / b;
  double fl = (f0 + f1 * fabs(vl)) * wl * (vl > 0 ? 1 : -1);
  double fr = (f0 + f1 * fabs(vr)) * wr * (vr > 0 ? 1 : -1);
  double mu_t = p->lateral_coeff_max / (0.925 + 0.15 * (v / r) / b);
  res[0] = (tl + tr) / rs - fl - fr;
  res[1] = 0.5 * b * (tr - tl) / rs - 0.5 * b * (fr - fl) - mu_t * m * g * l / 4.0;
}

static struct turn steady_turn(const struct tb_hull_params *p, double tl, double tr, struct turn x)
{
  for (int it = 0; it < 100; it++) {
    double f[2], fv[2], fr[2];
    double dv = 1e-7 * fmax(1.0, x.v), dr = 1e-9;
    turn_residual(p, tl, tr, x.v, x.r, f);
    turn_residual(p, tl, tr, x.v + dv, x.r, fv);
    turn_residual(p, tl, tr, x.v, x.r + dr, fr);
    double a = (fv[0] - f[0]) / dv, bb = (fr[0] - f[0]) / dr;
    double c = (fv[1] - f[1]) / dv, d = (fr[1] - f[1]) / dr;
    double det = a * d - bb * c;
    x.v -= (d * f[0] - bb * f[1]) / det;
    x.r -= (-c * f[0] + a * f[1]) / det;
  }
  return x;
}

/*
 * Steady turns at three radii. RIGID: the path's radius measured from the plan positions
 * (half the largest distance across one full circle) equals the kinematic radius from the
 * sprocket speed difference, (B/2)(ω_R + ω_L)/(ω_R − ω_L), within 0.5 % (the path is sampled
 * at 1 kHz and the diameter found among the samples: ≤ 0.1 % of a circle of 10..50 m); and
 * speed and yaw rate equal the analytic steady turn within 2 % (issue 16), in fact 1e-4.
 * SHEAR: the same ground forces, so the same (v, r); the sprockets run faster by the slip
 * that F_k = μ W_k φ(i_k) needs: ω_k within 1e-3 of the analytic value.
 */
static void test_steady_turns(void **state)
{
  (void)state;
  one_grade(0.0);
  const double split[] = {6000.0, 11000.0, 18000.0}; /* T_R − T_L, N·m */
  for (int tr_i = 0; tr_i < 2; tr_i++) {
    for (size_t c = 0; c < sizeof(split) / sizeof(split[0]); c++) {
      struct tb_hull_params hp;
      hull_30t(&hp, tr_i ? TB_HULL_TRACTION_SHEAR : TB_HULL_TRACTION_RIGID);
      hp.rolling_speed_coeff_s_m = 0.004; /* gives a steady speed under constant torque */
      double mean = 0.5 * 0.2857 * 30000 * 9.81 * (0.05 + 0.004 * 4.0); /* ~4 m/s */
      double tl = mean - 0.5 * split[c], tr = mean + 0.5 * split[c];
      struct turn want = steady_turn(&hp, tl, tr, (struct turn){4.0, 0.2});
      struct tb_hull h;
      init(&h, &hp, 0.0, want.v);
      struct tb_hull_out out = run(&h, 60000, tl, tr); /* 60 s: settled (time constant ~5 s) */
      double rho_want = want.v / want.r;
      assert_near(out.speed_m_s, want.v, 1e-4 * want.v);
      assert_near(out.yaw_rate_rad_s, want.r, 1e-4 * want.r);
      /* One full circle from here: the diameter among the sampled plan positions. */
      int n = (int)(2 * M_PI / out.yaw_rate_rad_s / DT) + 2;
      double x0 = out.x_m, y0 = out.y_m, diam = 0.0;
      for (int i = 0; i < n; i++) {
        struct tb_hull_out o;
        assert_int_equal(tb_hull_step(&h, DT, tl, tr, &o), TB_OK);
        diam = fmax(diam, hypot(o.x_m - x0, o.y_m - y0));
        out = o;
      }
      double rho_path = 0.5 * diam;
      double wl = out.omega_rad_s[0], wr = out.omega_rad_s[1];
      double rho_kin = 0.5 * hp.track_gauge_m * (wr + wl) / (wr - wl);
      assert_near(rho_path, rho_want, 5e-3 * rho_want);
      if (!tr_i) {
        assert_near(rho_path, rho_kin, 5e-3 * rho_kin);
      } else {
        /* Each track's slip from its ground force, and ω R from v_k and the slip. */
        for (int k = 0; k < 2; k++) {
          double fk = (k ? tr : tl) / 0.2857;
          double i = slip_for(fk / (0.8 * out.normal_n[k]), 4.0, 0.025);
          double vk = want.v + (k ? 0.5 : -0.5) * hp.track_gauge_m * want.r;
          double w = i >= 0 ? vk / (1 - i) / 0.2857 : vk * (1 + i) / 0.2857;
          assert_near(out.slip[k], i, 1e-4);
          assert_near(out.omega_rad_s[k], w, 1e-3);
        }
        /* Slip widens the turn beyond the kinematic radius of the sprocket speeds. */
        assert_true(rho_path > rho_kin);
      }
      print_message("  %s, T_R - T_L %4.0f N m: v %.4f m/s, r %.5f rad/s, radius %.3f m "
                    "(analytic %.3f, path %.3f, sprocket kinematics %.3f)\n",
                    tr_i ? "shear" : "rigid", split[c], out.speed_m_s, out.yaw_rate_rad_s,
                    out.speed_m_s / out.yaw_rate_rad_s, rho_want, rho_path, rho_kin);
      tb_hull_fini(&h);
    }
  }
}

/*
 * Traction limit: a 45 t vehicle on a 30° climb (f 0.05) needs a traction coefficient of
 * (sin 30° + f cos 30°)/cos 30° = 0.627. With μ 0.6 and any torque it stalls: the sprockets
 * spin (slip → 1) and the hull, which climbed at 1 m/s, stands (the thrust, < μ W cos θ,
 * exceeds the slope force by less than rolling resistance holds). With μ 0.45 the thrust is
 * below the slope force and it slides back: g (sin θ + f cos θ − μ φ(1) cos θ) decelerates it,
 * then it slides back at g (sin θ − f cos θ − μ φ(1) cos θ), within 2 % (φ moves a little about
 * i = 1 and the friction's sign is smoothed through the reversal). With μ 0.8 and the torque that
 * holds it, it climbs at a steady speed with the slip that F = μ W φ(i) gives.
 */
static void test_climb_traction_limit(void **state)
{
  (void)state;
  one_grade(30 * DEG);
  struct tb_hull_params hp;
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  hp.veh.mass_kg = 45000;
  hp.veh.equivalent_inertia_kgm2 = 45000 * 0.2857 * 0.2857 + 400.0;
  double g = 9.81, c = cos(30 * DEG), s = sin(30 * DEG);
  double need = (s + 0.05 * c) / c;
  assert_near(need, 0.627, 1e-3);
  double huge = 0.2857 * 45000 * g; /* per side: thrust for 2 g, far beyond adhesion */
  struct tb_hull h;
  struct tb_hull_out out;

  hp.adhesion_coeff = 0.6;
  init(&h, &hp, 0.0, 1.0);
  out = run(&h, 6000, huge, huge);
  print_message("  mu 0.6: v %.4f m/s after 6 s (from +1), sprockets %.0f rad/s, slip %.3f\n",
                out.speed_m_s, out.omega_rad_s[0], out.slip[0]);
  assert_true(fabs(out.speed_m_s) < 0.01);
  assert_true(out.slip[0] > 0.99 && out.slip[1] > 0.99);
  assert_true(out.thrust_n[0] + out.thrust_n[1] < 0.6 * 45000 * g * c);
  tb_hull_fini(&h);

  hp.adhesion_coeff = 0.45;
  init(&h, &hp, 0.0, 1.0);
  out = run(&h, 6000, huge, huge);
  /* Thrust at full slip (i ≈ 1): μ W φ(1); rolling resistance against the motion: first
   * uphill (decelerating), then downhill once it slides back (holding back). */
  double mu_eff = 0.45 * tb_hull_thrust_ratio(1.0, 4.0, 0.025);
  double a_up = g * (s + 0.05 * c - mu_eff * c), a_back = g * (s - 0.05 * c - mu_eff * c);
  double v_want = -a_back * (6.0 - 1.0 / a_up);
  print_message("  mu 0.45: v %.3f m/s after 6 s (analytic %.3f), sprockets %.0f rad/s\n",
                out.speed_m_s, v_want, out.omega_rad_s[0]);
  assert_near(out.speed_m_s, v_want, 0.02 * fabs(v_want));
  assert_true(out.omega_rad_s[0] > 0.0 && out.omega_rad_s[1] > 0.0);
  tb_hull_fini(&h);

  hp.adhesion_coeff = 0.8;
  init(&h, &hp, 0.0, 2.0);
  double hold = 0.5 * 0.2857 * 45000 * g * (s + 0.05 * c);
  out = run(&h, 5000, hold, hold);
  double i_want = slip_for(need / 0.8, 4.0, 0.025);
  /* The slip builds up within a few ms, in which the hull loses a few mm/s; then it holds. */
  double v1 = out.speed_m_s;
  assert_true(v1 > 1.95 && v1 < 2.0);
  out = run(&h, 5000, hold, hold);
  assert_near(out.speed_m_s, v1, 1e-6);
  assert_near(out.slip[0], i_want, 1e-4);
  assert_near(out.slip[1], i_want, 1e-4);
  print_message("  mu 0.8: climbs at %.4f m/s with slip %.4f (analytic %.4f)\n", out.speed_m_s,
                out.slip[0], i_want);
  tb_hull_fini(&h);
}

/*
 * Pitch over the crest of a 20° climb onto the flat. The geometric inclination jumps by 20°
 * at the tipping point (in one step); the hull's pitch does not: its largest change in one
 * 1 ms step stays below 0.2° (the step response's largest rate, Δ ω_n ≈ 2 rad/s, is 0.1° per
 * step). After the tip θ is the step response of I_y θ'' + c θ' + k θ
 * = k γ with γ = 0 from θ = 20° at rest: θ = Δ e^(−ζ ω_n t)(cos ω_d t + ζ/√(1−ζ²) sin ω_d t),
 * within 2e-4 rad (the tip lies inside a step; its time is interpolated from s).
 */
static void test_pitch_over_crest(void **state)
{
  (void)state;
  struct tb_veh_segment seg[] = {{200.0, 20 * DEG}, {1000.0, 0.0}};
  assert_int_equal(tb_veh_profile_init(&profile, seg, 2, NULL, 0), TB_OK);
  struct tb_hull_params hp;
  hull_30t(&hp, TB_HULL_TRACTION_RIGID);
  struct tb_hull h;
  init(&h, &hp, 150.0, 3.0);
  double hold = 0.5 * 0.2857 * 30000 * 9.81 * (sin(20 * DEG) + 0.05 * cos(20 * DEG));
  /* Tipping: rear end a ≤ x_c − h_c tan θ before the crest (docs/vehicle.md). */
  double s_tip = 200.0 + 2.0 - (2.0 + 0.1 - 1.1 * tan(20 * DEG));
  double iy = hp.pitch_inertia_kgm2, k = hp.pitch_stiffness_nm_rad, cth = hp.pitch_damping_nms_rad;
  double wn = sqrt(k / iy), zeta = cth / (2 * sqrt(k * iy)), wd = wn * sqrt(1 - zeta * zeta);
  struct tb_hull_out prev, out;
  tb_hull_peek(&h, &prev);
  double t_tip = -1.0, worst_step = 0.0, worst_gamma_step = 0.0, worst_err = 0.0;
  for (int i = 0; i < 25000; i++) {
    assert_int_equal(tb_hull_step(&h, DT, hold, hold, &out), TB_OK);
    worst_step = fmax(worst_step, fabs(out.pitch_rad - prev.pitch_rad));
    worst_gamma_step = fmax(worst_gamma_step, fabs(out.gamma_rad - prev.gamma_rad));
    if (t_tip < 0 && out.distance_m >= s_tip)
      t_tip = prev.t_s + DT * (s_tip - prev.distance_m) / (out.distance_m - prev.distance_m);
    if (t_tip >= 0 && out.t_s > t_tip + DT) {
      double t = out.t_s - t_tip;
      double want = 20 * DEG * exp(-zeta * wn * t) *
                    (cos(wd * t) + zeta / sqrt(1 - zeta * zeta) * sin(wd * t));
      worst_err = fmax(worst_err, fabs(out.pitch_rad - want));
    }
    prev = out;
  }
  assert_true(t_tip > 0.0);
  assert_near(worst_gamma_step, 20 * DEG, 1e-9); /* the geometry does step */
  assert_true(worst_step < 0.2 * DEG);
  assert_true(worst_err < 2e-4);
  assert_near(out.pitch_rad, 0.0, 1e-6);
  print_message("  crest 20 -> 0 deg: largest pitch change in 1 ms %.4f deg (geometry %.1f deg), "
                "worst error against the step response %.2e rad\n",
                worst_step / DEG, worst_gamma_step / DEG, worst_err);
  tb_hull_fini(&h);
}

/*
 * Energy balance over a steering manoeuvre with slip (a lane change: the torque split
 * swings one way and back, then a pivot-like hard turn, then straight): the work of the
 * sprockets equals the kinetic energy gained plus the potential plus the dissipated (slip,
 * rolling, air, turning) within 0.1 % (issue 16); the kinetic energy is the test's own sum
 * ½ m v² + ½ I_z r² + ½ J_s (ω_L² + ω_R²) + ½ I_y q² from the outputs.
 */
static void test_energy_balance_steering(void **state)
{
  (void)state;
  one_grade(0.0);
  struct tb_hull_params hp;
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  hp.rolling_speed_coeff_s_m = 0.002;
  hp.veh.drag_coefficient = 1.0;
  hp.veh.frontal_area_m2 = 6.5;
  struct tb_hull h;
  init(&h, &hp, 0.0, 1.0);
  double js = tb_hull_side_inertia_kgm2(&hp);
  struct tb_hull_out out;
  tb_hull_peek(&h, &out);
  double ke0 =
      0.5 * 30000 * out.speed_m_s * out.speed_m_s + js * out.omega_rad_s[0] * out.omega_rad_s[0];
  double psi_max = 0.0;
  for (int i = 0; i < 30000; i++) {
    double t = i * DT, mean = 5000.0, d = 0.0;
    if (t < 10.0)
      d = 2500.0 * sin(2 * M_PI * t / 10.0); /* lane change */
    else if (t < 20.0)
      d = 9000.0; /* hard turn */
    assert_int_equal(tb_hull_step(&h, DT, mean - 0.5 * d, mean + 0.5 * d, &out), TB_OK);
    psi_max = fmax(psi_max, fabs(out.heading_rad));
  }
  double ke =
      0.5 * 30000 * out.speed_m_s * out.speed_m_s +
      0.5 * hp.yaw_inertia_kgm2 * out.yaw_rate_rad_s * out.yaw_rate_rad_s +
      0.5 * js *
          (out.omega_rad_s[0] * out.omega_rad_s[0] + out.omega_rad_s[1] * out.omega_rad_s[1]) +
      0.5 * hp.pitch_inertia_kgm2 * out.pitch_rate_rad_s * out.pitch_rate_rad_s;
  assert_near(ke, out.kinetic_j, 1e-9 * ke);
  double balance = out.work_in_j - (ke - ke0) - out.potential_j - out.dissipated_j;
  print_message("  work %.1f kJ, kinetic +%.1f kJ, dissipated %.1f kJ, imbalance %.2e relative, "
                "heading swept %.1f deg\n",
                out.work_in_j / 1e3, (ke - ke0) / 1e3, out.dissipated_j / 1e3,
                balance / out.work_in_j, psi_max / DEG);
  assert_true(out.work_in_j > 1e5);
  assert_true(psi_max > 1.0); /* it did turn */
  assert_true(fabs(balance) < 1e-3 * out.work_in_j);
  tb_hull_fini(&h);
}

/* The same inputs give the same hull bit for bit: two stations stepping their own copy with
 * both torques agree exactly (the lock-step design of docs/vehicle.md). */
static void test_two_copies_agree(void **state)
{
  (void)state;
  struct tb_veh_segment seg[] = {{50.0, 0.0}, {40.0, 12 * DEG}, {40.0, 0.0}, {500.0, -8 * DEG}};
  assert_int_equal(tb_veh_profile_init(&profile, seg, 4, NULL, 0), TB_OK);
  struct tb_hull_params hp;
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  struct tb_hull a, b;
  init(&a, &hp, 0.0, 0.0);
  init(&b, &hp, 0.0, 0.0);
  struct tb_hull_out oa, ob;
  for (int i = 0; i < 20000; i++) {
    double tl = 9000.0 + 3000.0 * sin(i * 1e-3), tr = 9500.0;
    assert_int_equal(tb_hull_step(&a, DT, tl, tr, &oa), TB_OK);
    assert_int_equal(tb_hull_step(&b, DT, tl, tr, &ob), TB_OK);
    assert_memory_equal(&oa, &ob, sizeof(oa));
  }
  assert_true(oa.distance_m > 130.0);
  tb_hull_fini(&a);
  tb_hull_fini(&b);
}

static void test_errors(void **state)
{
  (void)state;
  one_grade(0.0);
  struct tb_hull_params hp;
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  char msg[200];
  hp.track_gauge_m = 0.1;
  assert_int_equal(tb_hull_params_validate(&hp, msg, sizeof msg), TB_ERANGE);
  assert_string_equal(msg, "hull.track_gauge_m: 0.1 is below 0.5 (allowed 0.5..10)");
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  hp.veh.equivalent_inertia_kgm2 = 2000.0; /* below m R² = 2448.7 */
  assert_int_equal(tb_hull_params_validate(&hp, msg, sizeof msg), TB_ERANGE);
  assert_non_null(strstr(msg, "equivalent_inertia_kgm2: 2000"));
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  hp.veh.slip_ratio = 0.1;
  assert_int_equal(tb_hull_params_validate(&hp, msg, sizeof msg), TB_ERANGE);
  hull_30t(&hp, TB_HULL_TRACTION_SHEAR);
  struct tb_hull h;
  assert_int_equal(tb_hull_init(&h, NULL, &profile, 0, 0, msg, sizeof msg), TB_EINVAL);
  init(&h, &hp, 0.0, 0.0);
  struct tb_hull_out out;
  assert_int_equal(tb_hull_step(&h, 0.0, 1, 1, &out), TB_EINVAL);
  assert_int_equal(tb_hull_step(&h, DT, NAN, 1, &out), TB_EINVAL);
  /* At rest with no torque it stays at rest (the regularised friction holds it). */
  out = run(&h, 1000, 0.0, 0.0);
  assert_near(out.speed_m_s, 0.0, 1e-12);
  assert_int_equal(tb_hull_reset(&h, 5.0, 1.0), TB_OK);
  tb_hull_peek(&h, &out);
  assert_near(out.distance_m, 5.0, 0.0);
  assert_near(out.omega_rad_s[1], 1.0 / 0.2857, 1e-12);
  tb_hull_fini(&h);
  tb_hull_fini(&h);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_thrust_ratio),
      cmocka_unit_test(test_rigid_straight_equals_per_side),
      cmocka_unit_test(test_steady_turns),
      cmocka_unit_test(test_climb_traction_limit),
      cmocka_unit_test(test_pitch_over_crest),
      cmocka_unit_test(test_energy_balance_steering),
      cmocka_unit_test(test_two_copies_agree),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
