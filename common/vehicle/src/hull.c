/* SPDX-License-Identifier: Apache-2.0 */
/* The coupled hull: both sprockets drive one rigid body through the two tracks (tb/hull.h). */
#include "tb/hull.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/ode.h"
#include "check.h"

/* State layout. V and R are states for SHEAR; for RIGID they follow from ω_L, ω_R. */
enum { S, V, PSI, R, TH, Q, WL, WR, X, Y, EIN, EDIS, EPOT, N_STATES };

void tb_hull_params_default(struct tb_hull_params *p)
{
  memset(p, 0, sizeof(*p));
  tb_veh_params_default(&p->veh);
  p->traction = TB_HULL_TRACTION_SHEAR;
  p->adhesion_coeff = 0.8;
  p->shear_modulus_m = 0.025;
  p->speed_eps_m_s = 0.01;
}

double tb_hull_side_inertia_kgm2(const struct tb_hull_params *p)
{
  double r = p->veh.sprocket_radius_m;
  return 0.5 * (p->veh.equivalent_inertia_kgm2 - p->veh.mass_kg * r * r);
}

int tb_hull_params_validate(const struct tb_hull_params *p, char *msg, size_t len)
{
  if (!p)
    return TB_EINVAL;
  int ret;
  if ((ret = tb_veh_params_validate(&p->veh, msg, len)) < 0 ||
      (ret = tb_veh_check(msg, len, "slip_ratio (hull: slip is a result, give 0)",
                          p->veh.slip_ratio, 0, 0)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.traction", (double)p->traction, 0, 1)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.track_gauge_m", p->track_gauge_m, 0.5, 10)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.yaw_inertia_kgm2", p->yaw_inertia_kgm2, 1, 1e8)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.pitch_inertia_kgm2", p->pitch_inertia_kgm2, 1, 1e8)) <
          0 ||
      (ret = tb_veh_check(msg, len, "hull.pitch_stiffness_nm_rad", p->pitch_stiffness_nm_rad, 1,
                          1e10)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.pitch_damping_nms_rad", p->pitch_damping_nms_rad, 0,
                          1e9)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.adhesion_coeff", p->adhesion_coeff, 0.05, 2)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.shear_modulus_m", p->shear_modulus_m, 0.001, 0.5)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.lateral_coeff_max", p->lateral_coeff_max, 0, 2)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.rolling_speed_coeff_s_m", p->rolling_speed_coeff_s_m, 0,
                          0.1)) < 0 ||
      (ret = tb_veh_check(msg, len, "hull.speed_eps_m_s", p->speed_eps_m_s, 1e-4, 1)) < 0)
    return ret;
  double r = p->veh.sprocket_radius_m;
  double translation = p->veh.mass_kg * r * r;
  if (!(tb_hull_side_inertia_kgm2(p) > 1e-3 * translation)) {
    if (msg && len > 0)
      snprintf(msg, len,
               "equivalent_inertia_kgm2: %g is not above the hull's translation m R^2 = %g "
               "(the rest is the tracks' and wheels' inertia)",
               p->veh.equivalent_inertia_kgm2, translation);
    return TB_ERANGE;
  }
  return TB_OK;
}

double tb_hull_thrust_ratio(double slip, double contact_length_m, double shear_modulus_m)
{
  double x = fabs(slip) * contact_length_m / shear_modulus_m; /* j at the rear over K */
  double phi;
  if (x < 1e-6)
    phi = x * (0.5 - x / 6.0); /* 1 − (1 − e^−x)/x, series: cancellation below 1e-6 */
  else
    phi = 1.0 + expm1(-x) / x;
  return slip < 0.0 ? -phi : phi;
}

double tb_hull_lateral_coeff(const struct tb_hull_params *p, double radius_m)
{
  return p->lateral_coeff_max / (0.925 + 0.15 * fabs(radius_m) / p->track_gauge_m);
}

/* Everything the right-hand side and the outputs need at one state. */
struct forces {
  double v, r, vk[2], slip[2], thrust[2], normal[2], rolling[2];
  double turn, slope, air, gamma, grade, alpha[2], dv, dr, dq, road[2], diss;
};

static double air_force(const struct tb_veh_params *vp, double v)
{
  if (vp->road_load_model == TB_VEH_ROAD_COASTDOWN)
    return vp->coastdown_b_n_per_m_s * v + vp->coastdown_c_n_per_m2_s2 * v * fabs(v);
  return 0.5 * vp->air_density_kg_m3 * vp->drag_coefficient * vp->frontal_area_m2 * v * fabs(v);
}

static void forces_at(struct tb_hull *h, const double *y, struct forces *f)
{
  const struct tb_hull_params *p = &h->p;
  const struct tb_veh_params *vp = &p->veh;
  double rs = vp->sprocket_radius_m, b = p->track_gauge_m, m = vp->mass_kg;
  double g = vp->gravity_m_s2, eps = p->speed_eps_m_s, l = vp->contact_length_m;
  int rigid = p->traction == TB_HULL_TRACTION_RIGID;

  f->v = rigid ? 0.5 * rs * (y[WL] + y[WR]) : y[V];
  f->r = rigid ? rs * (y[WR] - y[WL]) / b : y[R];
  f->vk[0] = f->v - 0.5 * b * f->r;
  f->vk[1] = f->v + 0.5 * b * f->r;

  struct tb_veh_pose pose;
  tb_veh_profile_pose(h->profile, &h->contact, y[S], &h->hint, &pose);
  f->gamma = pose.gamma_rad;
  f->grade = pose.grade_rad;

  double th = y[TH];
  double w = m * g * cos(th);
  /* Lateral load transfer: the centripetal m v r at the centroid's height over the gauge;
   * the outer track (right in a left turn) carries more. A track never pulls the ground. */
  double dw = m * f->v * f->r * vp->centroid_height_m / b;
  dw = fmax(-0.5 * w, fmin(0.5 * w, dw));
  f->normal[0] = 0.5 * w - dw;
  f->normal[1] = 0.5 * w + dw;

  f->slope = m * g * sin(th);
  f->air = air_force(vp, f->v);
  f->diss = f->air * f->v;
  for (int k = 0; k < 2; k++) {
    double vk = f->vk[k];
    double coeff = vp->road_load_model == TB_VEH_ROAD_COASTDOWN
                       ? vp->coastdown_a_n / (m * g) /* A spread like f m g */
                       : vp->rolling_resistance_coeff + p->rolling_speed_coeff_s_m * fabs(vk);
    f->rolling[k] = coeff * f->normal[k] * tanh(vk / eps);
    f->diss += f->rolling[k] * vk;
    if (rigid) {
      f->slip[k] = 0.0;
      f->thrust[k] = 0.0;
    } else {
      double u = y[WL + k] * rs - vk; /* slip velocity of the track on the ground */
      double den = fmax(fmax(fabs(y[WL + k] * rs), fabs(vk)), eps);
      f->slip[k] = u / den;
      f->thrust[k] = p->adhesion_coeff * f->normal[k] *
                     tb_hull_thrust_ratio(f->slip[k], l, p->shear_modulus_m);
      f->diss += f->thrust[k] * u;
    }
  }

  /* Turning resistance M_r = μ_t W L / 4 against r, μ_t = μ_max / (0.925 + 0.15 ρ/B) with
   * ρ = |v|/|r|, written as μ_max r B / (0.925 |r| B + 0.15 |v|): μ_t sgn(r) is then smooth
   * through r = 0 on a straight run (μ_t → 0). At rest (v → 0) the sign of r would jump:
   * |v| becomes √(v² + ε²), which moves μ_t by ε²/(2v²) relative (3e-6 at 4 m/s). */
  double mu_t_sgn = p->lateral_coeff_max * f->r * b /
                    (0.925 * fabs(f->r) * b + 0.15 * sqrt(f->v * f->v + eps * eps));
  f->turn = mu_t_sgn * w * l / 4.0;
  f->diss += f->turn * f->r;

  /* Pitch: the hull's inclination follows the contact's geometric inclination. */
  f->dq = (p->pitch_stiffness_nm_rad * (f->gamma - th) - p->pitch_damping_nms_rad * y[Q]) /
          p->pitch_inertia_kgm2;

  double fx = -(f->rolling[0] + f->rolling[1] + f->slope + f->air); /* external, forwards */
  double mz = 0.5 * b * (f->rolling[0] - f->rolling[1]) - f->turn;  /* external, to the left */
  double js = h->j_side_kgm2;
  if (rigid) {
    /* Lagrange on (ω_L, ω_R) with v = R (ω_L + ω_R)/2, r = R (ω_R − ω_L)/B:
     * [a+c+J, a−c; a−c, a+c+J] α = Q, a = m R²/4, c = I_z R²/B². */
    double a = 0.25 * m * rs * rs, c = p->yaw_inertia_kgm2 * rs * rs / (b * b);
    double m11 = a + c + js, m12 = a - c;
    double ql = h->torque_nm[0] + 0.5 * rs * fx - rs / b * mz;
    double qr = h->torque_nm[1] + 0.5 * rs * fx + rs / b * mz;
    double det = m11 * m11 - m12 * m12;
    f->alpha[0] = (m11 * ql - m12 * qr) / det;
    f->alpha[1] = (m11 * qr - m12 * ql) / det;
    f->dv = 0.5 * rs * (f->alpha[0] + f->alpha[1]);
    f->dr = rs * (f->alpha[1] - f->alpha[0]) / b;
    for (int k = 0; k < 2; k++)
      f->road[k] = h->torque_nm[k] - js * f->alpha[k];
  } else {
    for (int k = 0; k < 2; k++) {
      f->road[k] = rs * f->thrust[k];
      f->alpha[k] = (h->torque_nm[k] - f->road[k]) / js;
    }
    f->dv = (fx + f->thrust[0] + f->thrust[1]) / m;
    f->dr = (mz + 0.5 * b * (f->thrust[1] - f->thrust[0])) / p->yaw_inertia_kgm2;
  }
}

static int rhs(double t_s, const double *y, double *ydot, void *user)
{
  (void)t_s;
  struct tb_hull *h = user;
  struct forces f;
  forces_at(h, y, &f);
  int rigid = h->p.traction == TB_HULL_TRACTION_RIGID;
  double th = y[TH];
  ydot[S] = f.v;
  ydot[V] = rigid ? 0.0 : f.dv;
  ydot[PSI] = f.r;
  ydot[R] = rigid ? 0.0 : f.dr;
  ydot[TH] = y[Q];
  ydot[Q] = f.dq;
  ydot[WL] = f.alpha[0];
  ydot[WR] = f.alpha[1];
  ydot[X] = f.v * cos(th) * cos(y[PSI]);
  ydot[Y] = f.v * cos(th) * sin(y[PSI]);
  ydot[EIN] = h->torque_nm[0] * y[WL] + h->torque_nm[1] * y[WR];
  ydot[EDIS] = f.diss;
  ydot[EPOT] = f.slope * f.v;
  for (int i = 0; i < N_STATES; i++)
    if (!isfinite(ydot[i]))
      return -1;
  return 0;
}

static void set_state(struct tb_hull *h, double s0_m, double speed0_m_s)
{
  memset(h->y, 0, sizeof(h->y));
  h->t_s = 0.0;
  h->hint = 0;
  h->y[S] = s0_m;
  h->y[V] = speed0_m_s;
  h->y[WL] = h->y[WR] = speed0_m_s / h->p.veh.sprocket_radius_m;
  struct tb_veh_pose pose;
  tb_veh_profile_pose(h->profile, &h->contact, s0_m, &h->hint, &pose);
  h->y[TH] = pose.gamma_rad;
}

int tb_hull_init(struct tb_hull *h, const struct tb_hull_params *p,
                 const struct tb_veh_profile *profile, double s0_m, double speed0_m_s, char *msg,
                 size_t len)
{
  if (!h || !p || !profile)
    return TB_EINVAL;
  memset(h, 0, sizeof(*h));
  int ret;
  if ((ret = tb_hull_params_validate(p, msg, len)) < 0 ||
      (ret = tb_veh_profile_check(profile, p->veh.contact_length_m, msg, len)) < 0 ||
      (ret = tb_veh_check(msg, len, "initial distance_m", s0_m, -1e9, 1e9)) < 0 ||
      (ret = tb_veh_check(msg, len, "initial speed_m_s", speed0_m_s, -1e3, 1e3)) < 0)
    return ret;
  h->p = *p;
  h->profile = profile;
  h->contact.length_m = p->veh.contact_length_m;
  h->contact.centroid_height_m = p->veh.centroid_height_m;
  h->contact.centroid_offset_m = p->veh.centroid_offset_m;
  h->j_side_kgm2 = tb_hull_side_inertia_kgm2(p);
  set_state(h, s0_m, speed0_m_s);
  /* DIRK (L-stable, one-step): the slip dynamics are stiff near rest (time constants down
   * to 10 µs) and the torques jump between steps, which a one-step method takes without a
   * restart. rtol 1e-9 keeps the symmetric rigid run within 1e-6 of the per-side model. */
  struct tb_ode_cfg cfg = {.n = N_STATES,
                           .rhs = rhs,
                           .user = h,
                           .method = TB_ODE_DIRK,
                           .rtol = 1e-9,
                           .atol = 1e-9,
                           .max_step_s = 0.0,
                           .max_steps = 20000};
  ret = tb_ode_create(&h->ode, &cfg, 0.0, h->y);
  if (ret < 0) {
    if (msg && len > 0)
      snprintf(msg, len, "hull model: cannot create the integrator: %s", tb_strerror(ret));
    return ret;
  }
  return TB_OK;
}

int tb_hull_reset(struct tb_hull *h, double s0_m, double speed0_m_s)
{
  if (!h || !h->ode || !isfinite(s0_m) || !isfinite(speed0_m_s))
    return TB_EINVAL;
  set_state(h, s0_m, speed0_m_s);
  h->torque_nm[0] = h->torque_nm[1] = 0.0;
  return tb_ode_reset(h->ode, 0.0, h->y);
}

void tb_hull_peek(struct tb_hull *h, struct tb_hull_out *out)
{
  struct forces f;
  const double *y = h->y;
  forces_at(h, y, &f);
  const struct tb_hull_params *p = &h->p;
  out->t_s = h->t_s;
  for (int k = 0; k < 2; k++) {
    out->omega_rad_s[k] = y[WL + k];
    out->alpha_rad_s2[k] = f.alpha[k];
    out->slip[k] = f.slip[k];
    out->thrust_n[k] = f.thrust[k];
    out->normal_n[k] = f.normal[k];
    out->rolling_n[k] = f.rolling[k];
    out->road_torque_nm[k] = f.road[k];
  }
  out->speed_m_s = f.v;
  out->yaw_rate_rad_s = f.r;
  out->heading_rad = y[PSI];
  out->x_m = y[X];
  out->y_m = y[Y];
  out->distance_m = y[S];
  out->grade_rad = f.grade;
  out->gamma_rad = f.gamma;
  out->pitch_rad = y[TH];
  out->pitch_rate_rad_s = y[Q];
  out->turn_moment_nm = f.turn;
  out->slope_n = f.slope;
  out->air_n = f.air;
  out->work_in_j = y[EIN];
  out->dissipated_j = y[EDIS];
  out->potential_j = y[EPOT];
  out->kinetic_j = 0.5 * p->veh.mass_kg * f.v * f.v + 0.5 * p->yaw_inertia_kgm2 * f.r * f.r +
                   0.5 * h->j_side_kgm2 * (y[WL] * y[WL] + y[WR] * y[WR]) +
                   0.5 * p->pitch_inertia_kgm2 * y[Q] * y[Q];
}

int tb_hull_step(struct tb_hull *h, double dt_s, double torque_left_nm, double torque_right_nm,
                 struct tb_hull_out *out)
{
  if (!h || !h->ode || !out || !(dt_s > 0.0 && dt_s <= 10.0) || !isfinite(torque_left_nm) ||
      !isfinite(torque_right_nm))
    return TB_EINVAL;
  h->torque_nm[0] = torque_left_nm;
  h->torque_nm[1] = torque_right_nm;
  double t_end = h->t_s + dt_s;
  double y[N_STATES];
  int ret = tb_ode_advance(h->ode, t_end, y);
  if (ret < 0)
    return ret;
  h->t_s = t_end;
  memcpy(h->y, y, sizeof(y));
  tb_hull_peek(h, out);
  return TB_OK;
}

void tb_hull_fini(struct tb_hull *h)
{
  if (!h)
    return;
  tb_ode_destroy(&h->ode);
}
