/* SPDX-License-Identifier: Apache-2.0 */
/* Vehicle dynamics J_e dω/dt = T_e - T(γ(s)) - T_w(v) (paper eq. 6), integrated with tb_ode. */
#include "tb/vehicle.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/ode.h"
#include "check.h"

static double sgn(double v)
{
  return (v > 0.0) - (v < 0.0);
}

static double speed_of(const struct tb_veh_model *m, double omega)
{
  return omega * m->p.sprocket_radius_m * (1.0 - m->p.slip_ratio); /* eq. (9) */
}

/* Road load of this instance at state y, with the rolling resistance acting against the
 * direction frozen for the step (m->dir), so that the right-hand side is smooth in ω. */
static void load_at(struct tb_veh_model *m, const double *y, struct tb_veh_pose *pose,
                    struct tb_veh_road_load *rl)
{
  tb_veh_profile_pose(m->profile, &m->contact, y[0], &m->hint, pose);
  tb_veh_road_load(&m->p, pose->gamma_rad, speed_of(m, y[1]), rl);
  rl->rolling_nm = m->dir * tb_veh_rolling_limit_nm(&m->p, pose->gamma_rad);
  rl->slope_nm *= m->share;
  rl->rolling_nm *= m->share;
  rl->air_nm *= m->share;
  rl->total_nm = rl->slope_nm + rl->rolling_nm + rl->air_nm;
}

static int rhs(double t_s, const double *y, double *ydot, void *user)
{
  (void)t_s;
  struct tb_veh_model *m = user;
  struct tb_veh_pose pose;
  struct tb_veh_road_load rl;
  load_at(m, y, &pose, &rl);
  ydot[0] = speed_of(m, y[1]);
  ydot[1] = (m->torque_nm - rl.total_nm) / (m->share * m->p.equivalent_inertia_kgm2);
  return isfinite(ydot[1]) ? 0 : -1;
}

int tb_veh_model_init(struct tb_veh_model *m, const struct tb_veh_params *p,
                      const struct tb_veh_profile *profile, double share, double s0_m,
                      double omega0_rad_s, char *msg, size_t len)
{
  if (!m || !p || !profile)
    return TB_EINVAL;
  memset(m, 0, sizeof(*m));
  int ret;
  if ((ret = tb_veh_params_validate(p, msg, len)) < 0 ||
      (ret = tb_veh_profile_check(profile, p->contact_length_m, msg, len)) < 0 ||
      (ret = tb_veh_check(msg, len, "share", share, 1e-3, 1)) < 0 ||
      (ret = tb_veh_check(msg, len, "initial distance_m", s0_m, -1e9, 1e9)) < 0 ||
      (ret = tb_veh_check(msg, len, "initial omega_rad_s", omega0_rad_s, -1e4, 1e4)) < 0)
    return ret;
  m->p = *p;
  m->profile = profile;
  m->contact.length_m = p->contact_length_m;
  m->contact.centroid_height_m = p->centroid_height_m;
  m->contact.centroid_offset_m = p->centroid_offset_m;
  m->share = share;
  m->y[0] = s0_m;
  m->y[1] = omega0_rad_s;
  m->dir = sgn(omega0_rad_s);
  /* Adams: the problem is not stiff. Tolerances: 1e-10 relative keeps the integration
   * error far below anything a bench measures; atol 1e-9 (m, rad/s) near rest. */
  struct tb_ode_cfg cfg = {.n = 2,
                           .rhs = rhs,
                           .user = m,
                           .method = TB_ODE_ADAMS,
                           .rtol = 1e-10,
                           .atol = 1e-9,
                           .max_step_s = 0.0,
                           .max_steps = 20000};
  ret = tb_ode_create(&m->ode, &cfg, 0.0, m->y);
  if (ret < 0) {
    if (msg && len > 0)
      snprintf(msg, len, "vehicle model: cannot create the integrator: %s", tb_strerror(ret));
    return ret;
  }
  return TB_OK;
}

int tb_veh_model_reset(struct tb_veh_model *m, double s0_m, double omega0_rad_s)
{
  if (!m || !m->ode || !isfinite(s0_m) || !isfinite(omega0_rad_s))
    return TB_EINVAL;
  m->t_s = 0.0;
  m->y[0] = s0_m;
  m->y[1] = omega0_rad_s;
  m->dir = sgn(omega0_rad_s);
  m->at_rest = 0;
  m->hint = 0;
  return tb_ode_reset(m->ode, 0.0, m->y);
}

static void fill_out(struct tb_veh_model *m, struct tb_veh_out *out)
{
  struct tb_veh_pose pose;
  struct tb_veh_road_load rl;
  load_at(m, m->y, &pose, &rl);
  out->t_s = m->t_s;
  out->omega_rad_s = m->y[1];
  out->speed_m_s = speed_of(m, m->y[1]);
  out->distance_m = m->y[0];
  out->grade_rad = pose.grade_rad;
  out->gamma_rad = pose.gamma_rad;
  out->slope_nm = rl.slope_nm;
  out->air_nm = rl.air_nm;
  out->at_rest = m->at_rest;
  if (m->at_rest) {
    /* Static friction takes whatever the slope and the drive leave, up to its limit; any
     * excess is the acceleration with which the next step breaks away. */
    double net = m->torque_nm - rl.slope_nm - rl.air_nm;
    double limit = m->share * tb_veh_rolling_limit_nm(&m->p, pose.gamma_rad);
    out->rolling_nm = fmax(-limit, fmin(limit, net));
    out->alpha_rad_s2 = (net - out->rolling_nm) / (m->share * m->p.equivalent_inertia_kgm2);
  } else {
    out->rolling_nm = rl.rolling_nm;
    out->alpha_rad_s2 = (m->torque_nm - rl.total_nm) / (m->share * m->p.equivalent_inertia_kgm2);
  }
  out->road_nm = out->slope_nm + out->rolling_nm + out->air_nm;
}

int tb_veh_model_step(struct tb_veh_model *m, double dt_s, double torque_in_nm,
                      struct tb_veh_out *out)
{
  if (!m || !m->ode || !out || !(dt_s > 0.0 && dt_s <= 10.0) || !isfinite(torque_in_nm))
    return TB_EINVAL;
  m->torque_nm = torque_in_nm;
  double t_end = m->t_s + dt_s;
  int restart = 0;

  if (m->y[1] == 0.0) {
    /* At rest: does the drive overcome static friction (slope included)? */
    struct tb_veh_pose pose;
    struct tb_veh_road_load rl;
    m->dir = 0.0;
    load_at(m, m->y, &pose, &rl);
    double net = torque_in_nm - rl.slope_nm - rl.air_nm;
    double limit = m->share * tb_veh_rolling_limit_nm(&m->p, pose.gamma_rad);
    if (fabs(net) <= limit) {
      m->at_rest = 1;
      m->t_s = t_end;
      fill_out(m, out);
      return TB_OK;
    }
    m->dir = sgn(net);
    restart = 1;
  }
  if (m->at_rest || restart) {
    /* The state was held or clamped outside the integrator: restart it there. */
    m->at_rest = 0;
    int ret = tb_ode_reset(m->ode, m->t_s, m->y);
    if (ret < 0)
      return ret;
  }

  double y[2];
  int ret = tb_ode_advance(m->ode, t_end, y);
  if (ret < 0)
    return ret;
  m->t_s = t_end;
  m->y[0] = y[0];
  if (sgn(y[1]) != m->dir) {
    /* ω reached zero within the step: rolling resistance stops the vehicle, it does not
     * push it backwards. The distance keeps the integrator's value (its error is below
     * the travel of one step at the stopping speed). Next step decides on breakaway. */
    m->y[1] = 0.0;
    m->at_rest = 1;
  } else {
    m->y[1] = y[1];
  }
  fill_out(m, out);
  return TB_OK;
}

void tb_veh_model_fini(struct tb_veh_model *m)
{
  if (!m)
    return;
  tb_ode_destroy(&m->ode);
}
