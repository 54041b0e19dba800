/* SPDX-License-Identifier: Apache-2.0 */
/* One load station's cycle: safety first, then the state machine, then the mode's control
 * law (paper §3 speed tracking, or the calibration modes), then the sample record. */
#include "tb/station_core.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void tb_stc_cfg_default(struct tb_stc_cfg *cfg, double dt_s, double rated_speed_rad_s,
                        double rated_torque_nm)
{
  memset(cfg, 0, sizeof *cfg);
  cfg->dt_s = dt_s;
  cfg->ctl = tb_ctl_2dof_defaults(dt_s);
  cfg->ctl.u_min = -rated_torque_nm;
  cfg->ctl.u_max = rated_torque_nm;
  tb_safety_limits_default(&cfg->limits, rated_speed_rad_s, rated_torque_nm);
  cfg->stop_decel_rad_s2 = 2.0;
  cfg->stop_torque_rate_nm_s = 2.0 * rated_torque_nm;
  cfg->stop_speed_eps_rad_s = 0.05;
  cfg->stop_margin_s = 2.0;
  cfg->torque_mode_rate_nm_s = 5.0 * rated_torque_nm;
  /* The inertia mode's tested range: the simulated rig's calibration table (1000..30000
   * kg·m², docs/calibration.md) with a margin; the loop is marginal below ~1000. */
  cfg->inertia_min_kgm2 = 500.0;
  cfg->inertia_max_kgm2 = 40000.0;
  cfg->physical_inertia_kgm2 = 0.0;
  /* The paper's drive (eq. 39) compensated to a 3 ms critically damped lag, and the
   * measured driving torque fed forward with an 8 ms lead (docs/control.md). */
  const struct tb_ctl_model m = tb_ctl_model_station();
  cfg->drive_comp = (struct tb_ctl_drive_comp_cfg){
      .drive_a2_s2 = m.motor_a2_s2, .drive_a1_s = m.motor_a1_s, .tau_s = 0.003};
  cfg->ctl.dob.q_tau_s = 0.003; /* with the compensated drive (docs/control.md) */
  cfg->ctl.torque_ff = 1;
  cfg->ctl.torque_ff_lead_s = 0.008;
  cfg->ctl.torque_ff_lead_pole_s = 0.002;
  cfg->road_torque_ff_lead_s = 0.0;
}

static int fail(char *msg, size_t len, const char *text)
{
  if (msg && len)
    snprintf(msg, len, "%s", text);
  return TB_EINVAL;
}

int tb_stc_init(struct tb_stc *c, const struct tb_stc_cfg *cfg, char *msg, size_t len)
{
  if (!c || !cfg)
    return TB_EINVAL;
  if (!(cfg->dt_s > 0.0 && cfg->dt_s <= 0.1))
    return fail(msg, len, "dt_s: must be in (0, 0.1] s");
  if (!(cfg->stop_decel_rad_s2 > 0.0))
    return fail(msg, len, "stop_decel_rad_s2: must be > 0");
  if (!(cfg->stop_torque_rate_nm_s > 0.0))
    return fail(msg, len, "stop_torque_rate_nm_s: must be > 0");
  if (!(cfg->stop_speed_eps_rad_s > 0.0))
    return fail(msg, len, "stop_speed_eps_rad_s: must be > 0");
  if (!(cfg->stop_margin_s > 0.0))
    return fail(msg, len, "stop_margin_s: must be > 0");
  if (!(cfg->torque_mode_rate_nm_s > 0.0))
    return fail(msg, len, "torque_mode_rate_nm_s: must be > 0");
  if (!(cfg->physical_inertia_kgm2 >= 0.0))
    return fail(msg, len, "physical_inertia_kgm2: must be >= 0");
  memset(c, 0, sizeof *c);
  c->stop_elapsed_s = -1.0;
  c->cfg = *cfg;
  c->cfg.ctl.dt_s = cfg->dt_s;
  c->cfg.ctl.dob.dt_s = cfg->dt_s;
  int ret = tb_ctl_drive_comp_init(&c->drive_comp, &cfg->drive_comp, cfg->dt_s, msg, len);
  if (ret != TB_OK)
    return ret;
  /* Through the compensation the loop sees the compensated lag: the DOB's model. */
  tb_ctl_drive_comp_model(&cfg->drive_comp, &c->cfg.ctl.dob.model);
  if (!(cfg->road_torque_ff_lead_s >= 0.0 && cfg->road_torque_ff_lead_s <= 0.1))
    return fail(msg, len, "road_torque_ff_lead_s: must be in [0, 0.1] s");
  /* The road-load loop: its own lead (see road_torque_ff_lead_s). */
  struct tb_ctl_2dof_cfg road = c->cfg.ctl;
  road.torque_ff_lead_s = cfg->road_torque_ff_lead_s;
  if (road.torque_ff_lead_s > 0.0 && road.torque_ff_lead_pole_s > road.torque_ff_lead_s)
    road.torque_ff_lead_pole_s = 0.0; /* lead/8 */
  ret = tb_ctl_2dof_init(&c->loop, &road, msg, len);
  if (ret == TB_OK)
    ret = tb_ctl_inertia_init(&c->inertia, &c->cfg.ctl, 1000.0, msg, len);
  if (ret == TB_OK)
    ret = tb_ctl_rate_init(&c->torque_rate, cfg->torque_mode_rate_nm_s, 0.0);
  if (ret == TB_OK) {
    char why[128] = "";
    ret = tb_safety_limits_check(&cfg->limits, why, sizeof why);
    if (ret != TB_OK && msg && len)
      snprintf(msg, len, "limits.%s", why);
  }
  if (ret == TB_OK)
    ret = tb_safety_init(&c->safety, &cfg->limits);
  if (ret != TB_OK)
    return ret;
  tb_st_init(&c->sm);
  return TB_OK;
}

int tb_stc_vehicle_prepare(struct tb_stc_vehicle *v, const struct tb_stc_cfg *cfg,
                           const struct tb_veh_params *p, const struct tb_veh_profile *profile,
                           double share, char *msg, size_t len)
{
  if (!v || !cfg || !p || !profile)
    return TB_EINVAL;
  memset(v, 0, sizeof *v);
  v->params = *p;
  v->profile = *profile;
  v->share = share;
  /* The vehicle's own parts that turn on this shaft (its sprocket, ...) are physically
   * present: the model simulates only the rest of this side's share of J_e. */
  if (cfg->physical_inertia_kgm2 > 0.0 && share > 0.0) {
    double j = p->equivalent_inertia_kgm2 - cfg->physical_inertia_kgm2 / share;
    if (!(j > 0.0)) {
      if (msg && len)
        snprintf(msg, len,
                 "vehicle_params.equivalent_inertia_kgm2: %g is not above the physical "
                 "inertia %g kg·m² on this shaft (share %g)",
                 p->equivalent_inertia_kgm2, cfg->physical_inertia_kgm2, share);
      return TB_ERANGE;
    }
    v->params.equivalent_inertia_kgm2 = j;
  }
  int ret = tb_veh_model_init(&v->model, &v->params, &v->profile, share, 0.0, 0.0, msg, len);
  v->ready = ret == TB_OK;
  return ret;
}

int tb_stc_vehicle_prepare_flat(struct tb_stc_vehicle *v, const struct tb_stc_cfg *cfg, char *msg,
                                size_t len)
{
  struct tb_veh_params vp;
  tb_veh_params_default(&vp);
  vp.mass_kg = 30000.0; /* the paper's 30 t vehicle (§5.1); its motion is never simulated */
  vp.sprocket_radius_m = 0.2857;
  vp.equivalent_inertia_kgm2 = 2723.6;
  vp.rolling_resistance_coeff = 0.05;
  vp.contact_length_m = 4.0;
  vp.centroid_height_m = 1.0;
  struct tb_veh_profile prof;
  struct tb_veh_segment flat = {.length_m = 1e6, .grade_rad = 0.0};
  int ret = tb_veh_profile_init(&prof, &flat, 1, NULL, 0);
  if (ret != TB_OK)
    return ret;
  return tb_stc_vehicle_prepare(v, cfg, &vp, &prof, 0.5, msg, len);
}

int tb_stc_vehicle_prepare_hull(struct tb_stc_vehicle *v, const struct tb_stc_cfg *cfg,
                                const struct tb_hull_params *p,
                                const struct tb_veh_profile *profile, int side, char *msg,
                                size_t len)
{
  if (!v || !cfg || !p || !profile || (side != 0 && side != 1))
    return TB_EINVAL;
  memset(v, 0, sizeof *v);
  struct tb_hull_params hp = *p;
  /* Each sprocket's own parts are physically on its shaft: J_e loses them twice. */
  hp.veh.equivalent_inertia_kgm2 -= 2.0 * cfg->physical_inertia_kgm2;
  v->params = hp.veh;
  v->profile = *profile;
  v->share = 0.5;
  v->kind = TB_VEH_HULL;
  v->side = side;
  int ret = tb_hull_init(&v->hull, &hp, &v->profile, 0.0, 0.0, msg, len);
  v->ready = ret == TB_OK;
  return ret;
}

void tb_stc_vehicle_release(struct tb_stc_vehicle *v)
{
  if (v && v->ready) {
    if (v->kind == TB_VEH_HULL)
      tb_hull_fini(&v->hull);
    else
      tb_veh_model_fini(&v->model);
    v->ready = false;
  }
}

const struct tb_stc_vehicle *tb_stc_vehicle_in_force(const struct tb_stc *c)
{
  return c->veh;
}

/* Apply an event; *act is TB_ACT_NONE when refused. The drive stays enabled from an
 * enable action until a disable or quick-stop action. */
static int handle(struct tb_stc *c, enum tb_st_event ev, enum tb_st_action *act)
{
  int ret = tb_st_handle(&c->sm, ev, act);
  if (*act == TB_ACT_ENABLE_DRIVE)
    c->want_enable = true;
  else if (*act == TB_ACT_DISABLE_DRIVE || *act == TB_ACT_QUICK_STOP)
    c->want_enable = false;
  return ret;
}

int tb_stc_cmd_configure(struct tb_stc *c, struct tb_stc_vehicle *v)
{
  if (!c || !v || !v->ready)
    return TB_EINVAL;
  enum tb_st_action act;
  int ret = handle(c, TB_EV_CONFIGURE_OK, &act);
  if (ret == TB_OK) {
    c->veh = v;
    c->msg[0] = '\0';
    c->setpoint_rejected = false;
  }
  return ret;
}

int tb_stc_cmd_reject(struct tb_stc *c, const char *why)
{
  enum tb_st_action act;
  int ret = handle(c, TB_EV_CONFIGURE_REJECTED, &act);
  if (ret == TB_OK) {
    c->veh = NULL;
    snprintf(c->msg, sizeof c->msg, "%s", why ? why : "parameters rejected");
  }
  return ret;
}

int tb_stc_cmd_start(struct tb_stc *c, enum tb_stc_mode mode, double torque_nm, double inertia_kgm2,
                     double speed_rad_s)
{
  if ((unsigned)mode > TB_STC_INERTIA || !isfinite(speed_rad_s))
    return TB_EINVAL;
  if (mode == TB_STC_ROAD_LOAD && !c->veh)
    return TB_ESTATE;
  if (mode == TB_STC_INERTIA && !(inertia_kgm2 > 0.0))
    return TB_EINVAL;
  if (mode == TB_STC_TORQUE && !isfinite(torque_nm))
    return TB_EINVAL;
  /* Set points within the station's limits (issue: a 1e12 N·m start drove both motors to
   * their limit; an inertia of 1e-300 or 1e300 tripped overspeed or overtorque). */
  c->setpoint_rejected = false;
  if (mode == TB_STC_TORQUE && fabs(torque_nm) > c->cfg.ctl.u_max) {
    snprintf(c->msg, sizeof c->msg,
             "start refused: torque_setpoint_nm: %g is outside -%g..%g (limits.command_torque_nm)",
             torque_nm, c->cfg.ctl.u_max, c->cfg.ctl.u_max);
    c->setpoint_rejected = true;
    return TB_ERANGE;
  }
  if (mode == TB_STC_INERTIA &&
      (inertia_kgm2 < c->cfg.inertia_min_kgm2 || inertia_kgm2 > c->cfg.inertia_max_kgm2)) {
    snprintf(c->msg, sizeof c->msg,
             "start refused: inertia_setpoint_kgm2: %g is outside %g..%g (limits.inertia_min_kgm2"
             "..inertia_max_kgm2)",
             inertia_kgm2, c->cfg.inertia_min_kgm2, c->cfg.inertia_max_kgm2);
    c->setpoint_rejected = true;
    return TB_ERANGE;
  }
  if (c->sensor_missing) {
    snprintf(c->msg, sizeof c->msg, "no sensor reading yet: the run cannot start");
    return TB_ESTATE;
  }
  enum tb_st_action act;
  int ret = handle(c, TB_EV_START, &act);
  if (ret != TB_OK || act != TB_ACT_START_CONTROL)
    return ret;
  /* Bumpless start at the measured speed with the command held so far (zero). */
  c->mode = mode;
  c->torque_setpoint_nm = torque_nm;
  c->inertia_setpoint_kgm2 = inertia_kgm2;
  c->seq = 0;
  c->stop_torque_phase = false;
  c->target_speed_rad_s = speed_rad_s;
  c->target_accel_rad_s2 = 0.0;
  memset(&c->vout, 0, sizeof c->vout);
  tb_ctl_2dof_reset_measured(&c->loop, speed_rad_s, c->last_cmd_nm, c->last_torque_nm);
  c->inertia.inertia_kgm2 = mode == TB_STC_INERTIA ? inertia_kgm2 : c->inertia.inertia_kgm2;
  tb_ctl_inertia_reset(&c->inertia, speed_rad_s, c->last_cmd_nm, c->last_torque_nm);
  if (tb_ctl_rate_init(&c->torque_rate, c->cfg.torque_mode_rate_nm_s, c->last_cmd_nm) != TB_OK)
    return TB_EINVAL;
  tb_ctl_drive_comp_reset(&c->drive_comp, c->last_cmd_nm);
  c->hull_fresh = mode == TB_STC_ROAD_LOAD && c->veh->kind == TB_VEH_HULL;
  if (mode == TB_STC_ROAD_LOAD && c->hull_fresh) {
    c->vout.omega_rad_s = speed_rad_s; /* until the first running cycle resets the hull */
  } else if (mode == TB_STC_ROAD_LOAD) {
    ret = tb_veh_model_reset(&c->veh->model, 0.0, speed_rad_s);
    if (ret != TB_OK)
      return ret;
    c->vout.distance_m = 0.0;
    c->vout.omega_rad_s = speed_rad_s;
  }
  return TB_OK;
}

int tb_stc_cmd_stop(struct tb_stc *c)
{
  enum tb_st_action act;
  return handle(c, TB_EV_STOP, &act);
}

int tb_stc_cmd_estop(struct tb_stc *c)
{
  enum tb_st_action act;
  return handle(c, TB_EV_ESTOP, &act);
}

int tb_stc_cmd_reset(struct tb_stc *c, const struct tb_stc_in *now)
{
  if (now && (now->drive_fault || now->heartbeat_lost || now->bus_off))
    return TB_ESTATE; /* a cause is still present */
  enum tb_st_action act;
  int ret = handle(c, TB_EV_RESET, &act);
  if (ret == TB_OK) {
    tb_safety_reset(&c->safety);
    c->veh = NULL;
    c->msg[0] = '\0';
  }
  return ret;
}

static double toward(double x, double goal, double step)
{
  if (x < goal)
    return x + step > goal ? goal : x + step;
  return x - step < goal ? goal : x - step;
}

/* The loop that runs in this mode: the inertia mode has its own (inside tb_ctl_inertia), and
 * its controlled stop must go on with it, not with an idle one (a bump at the stop). */
static struct tb_ctl_2dof *active_loop(struct tb_stc *c)
{
  return c->mode == TB_STC_INERTIA ? &c->inertia.loop : &c->loop;
}

/* One step of the 2-DOF loop towards (target, accel) with this cycle's measurements. */
static int track(struct tb_stc *c, const struct tb_stc_in *in, double target_rad_s,
                 double accel_rad_s2, struct tb_ctl_2dof_out *lo)
{
  struct tb_ctl_2dof_in li = {.speed_target_rad_s = target_rad_s,
                              .accel_target_rad_s2 = accel_rad_s2,
                              .speed_rad_s = in->speed_rad_s,
                              .torque_drive_nm = in->torque_nm,
                              .dt_s = in->dt_s};
  return tb_ctl_2dof_step(active_loop(c), &li, lo);
}

/* Controlled stop: ramp the target speed to zero and track it, then ramp the torque out. */
static int stopping(struct tb_stc *c, const struct tb_stc_in *in, double *u, double *dob)
{
  const struct tb_stc_cfg *k = &c->cfg;
  bool tracking = c->mode == TB_STC_ROAD_LOAD || c->mode == TB_STC_INERTIA;
  if (tracking && !c->stop_torque_phase) {
    double w = c->target_speed_rad_s;
    double next = toward(w, 0.0, k->stop_decel_rad_s2 * in->dt_s);
    c->target_accel_rad_s2 = (next - w) / in->dt_s;
    struct tb_ctl_2dof_out lo;
    int ret = track(c, in, w, c->target_accel_rad_s2, &lo);
    if (ret != TB_OK)
      return ret;
    c->target_speed_rad_s = next;
    *u = lo.torque_cmd;
    *dob = lo.dob_estimate;
    if (next == 0.0 && fabs(in->speed_rad_s) < k->stop_speed_eps_rad_s)
      c->stop_torque_phase = true;
    return TB_OK;
  }
  c->target_accel_rad_s2 = 0.0;
  *u = toward(c->last_cmd_nm, 0.0, k->stop_torque_rate_nm_s * in->dt_s);
  *dob = 0.0;
  return TB_OK;
}

/* The coupled hull, one cycle: both stations step their copy with both sides' torques of
 * the previous cycle (own_*: this side's), so that the copies stay one hull; this side's
 * sprocket speed is the target. A missing peer value stops the run: a hull driven by one
 * measured torque and a guess would load the vehicle with a made-up road. */
static int hull_cycle(struct tb_stc *c, const struct tb_stc_in *in, double own_torque_nm,
                      double own_speed_rad_s)
{
  struct tb_stc_vehicle *v = c->veh;
  if (!in->peer_valid) {
    enum tb_st_action act;
    (void)handle(c, TB_EV_FAULT_STOP, &act);
    snprintf(c->msg, sizeof c->msg,
             "hull: the other station's torque of cycle %llu is missing: controlled stop",
             (unsigned long long)c->seq);
    return TB_OK;
  }
  double t[2], w[2];
  t[v->side] = own_torque_nm;
  t[1 - v->side] = in->peer_torque_nm;
  w[v->side] = own_speed_rad_s;
  w[1 - v->side] = in->peer_speed_rad_s;
  int ret;
  if (c->hull_fresh) {
    /* From the pair's mean speed, straight and unslipped: the same state on both sides. */
    c->hull_fresh = false;
    ret = tb_hull_reset(&v->hull, 0.0, 0.5 * (w[0] + w[1]) * v->params.sprocket_radius_m);
    if (ret != TB_OK)
      return ret;
  }
  struct tb_hull_out ho;
  ret = tb_hull_step(&v->hull, in->dt_s, t[0], t[1], &ho);
  if (ret != TB_OK)
    return ret;
  struct tb_veh_out *o = &c->vout;
  o->t_s = ho.t_s;
  o->omega_rad_s = ho.omega_rad_s[v->side];
  o->alpha_rad_s2 = ho.alpha_rad_s2[v->side];
  o->speed_m_s = ho.speed_m_s;
  o->distance_m = ho.distance_m;
  o->grade_rad = ho.grade_rad;
  o->gamma_rad = ho.pitch_rad; /* the hull's inclination */
  o->slope_nm = 0.5 * ho.slope_n * v->params.sprocket_radius_m;
  o->air_nm = 0.5 * ho.air_n * v->params.sprocket_radius_m;
  o->rolling_nm = ho.rolling_n[v->side] * v->params.sprocket_radius_m;
  o->road_nm = ho.road_torque_nm[v->side];
  o->at_rest = 0;
  return TB_OK;
}

static int running(struct tb_stc *c, const struct tb_stc_in *in, double own_torque_nm,
                   double own_speed_rad_s, double *u, double *dob)
{
  struct tb_ctl_2dof_out lo = {0};
  int ret = TB_OK;
  unsigned sat = 0;
  switch (c->mode) {
  case TB_STC_ROAD_LOAD: {
    /* Track ω_em(k), the model state aligned with this cycle's measurement, then advance
     * the model over the period with this cycle's measured driving torque (eq. 6). */
    ret = track(c, in, c->target_speed_rad_s, c->target_accel_rad_s2, &lo);
    if (ret != TB_OK)
      return ret;
    if (c->veh->kind == TB_VEH_HULL)
      ret = hull_cycle(c, in, own_torque_nm, own_speed_rad_s);
    else
      ret = tb_veh_model_step(&c->veh->model, in->dt_s, in->torque_nm, &c->vout);
    if (ret != TB_OK)
      return ret;
    c->target_speed_rad_s = c->vout.omega_rad_s;
    c->target_accel_rad_s2 = c->vout.alpha_rad_s2;
    *u = lo.torque_cmd;
    *dob = lo.dob_estimate;
    return TB_OK;
  }
  case TB_STC_INERTIA:
    c->target_speed_rad_s = c->inertia.speed_target_rad_s;
    ret = tb_ctl_inertia_step(&c->inertia, in->speed_rad_s, in->torque_nm, 0.0, in->dt_s, &lo);
    if (ret != TB_OK)
      return ret;
    c->target_accel_rad_s2 = in->torque_nm / c->inertia.inertia_kgm2;
    *u = lo.torque_cmd;
    *dob = lo.dob_estimate;
    return TB_OK;
  case TB_STC_TORQUE:
    c->target_speed_rad_s = in->speed_rad_s;
    *u = tb_ctl_torque_step(&c->torque_rate, c->torque_setpoint_nm, c->cfg.ctl.u_min,
                            c->cfg.ctl.u_max, in->dt_s, &sat);
    *dob = 0.0;
    return TB_OK;
  case TB_STC_OFF:
    c->target_speed_rad_s = in->speed_rad_s;
    *u = 0.0;
    *dob = 0.0;
    return TB_OK;
  }
  return TB_EINVAL;
}

int tb_stc_step(struct tb_stc *c, const struct tb_stc_in *in, struct tb_stc_out *out)
{
  memset(out, 0, sizeof *out);
  enum tb_st_action act = TB_ACT_NONE;
  /* A cycle that starts running or stopping is recorded, even if it ends in a stop. */
  const bool was_active = c->sm.state == TB_ST_RUNNING || c->sm.state == TB_ST_STOPPING;

  const double own_torque_nm = c->last_torque_nm, own_speed_rad_s = c->last_speed_rad_s;
  c->last_torque_nm = in->torque_nm;
  c->last_speed_rad_s = in->speed_rad_s;
  c->sensor_missing = in->sensor_missing;
  /* 1. Safety: every check, every cycle, whatever the state. */
  struct tb_safety_input si = {.dt_s = in->dt_s,
                               .speed_rad_s = in->speed_rad_s,
                               .torque_nm = in->torque_nm,
                               .target_speed_rad_s = c->target_speed_rad_s,
                               .running = c->sm.state == TB_ST_RUNNING,
                               .drive_fault = in->drive_fault,
                               .heartbeat_lost = in->heartbeat_lost,
                               .bus_off = in->bus_off,
                               .master_alive = in->master_alive,
                               .new_overruns = in->new_overruns,
                               .new_ring_overflows = in->new_ring_overflows,
                               .sensor_missing = in->sensor_missing,
                               .stop_overdue = c->sm.state == TB_ST_STOPPING &&
                                               c->stop_elapsed_s > c->stop_budget_s};
  struct tb_safety_result sr;
  tb_safety_step(&c->safety, &si, &sr);
  out->raised_alarms = sr.raised_mask;
  if (sr.action == TB_SAFETY_ESTOP && c->sm.state != TB_ST_ESTOP)
    (void)handle(c, TB_EV_ESTOP, &act);
  else if (sr.action == TB_SAFETY_CONTROLLED_STOP && c->sm.state != TB_ST_FAULT &&
           c->sm.state != TB_ST_ESTOP)
    (void)handle(c, TB_EV_FAULT_STOP, &act);

  /* 2. The drive's own state. */
  if (c->sm.state == TB_ST_CONFIGURED && c->want_enable && in->drive_enabled)
    (void)handle(c, TB_EV_DRIVE_ENABLED, &act);
  else if ((c->sm.state == TB_ST_READY || c->sm.state == TB_ST_RUNNING ||
            c->sm.state == TB_ST_STOPPING) &&
           !in->drive_enabled)
    (void)handle(c, TB_EV_DRIVE_DISABLED, &act);

  /* 3. The control law of the state. The sample keeps the target and model state this
   * cycle's command was computed for (ω_em(k), aligned with the measurement). */
  double u = 0.0, dob = 0.0;
  const double target_k = c->target_speed_rad_s, accel_k = c->target_accel_rad_s2;
  const struct tb_veh_out vout_k = c->vout;
  int ret = TB_OK;
  switch (c->sm.state) {
  case TB_ST_RUNNING: ret = running(c, in, own_torque_nm, own_speed_rad_s, &u, &dob); break;
  case TB_ST_STOPPING:
    if (c->stop_elapsed_s < 0.0) {
      /* The stop's time budget, from where it starts. */
      c->stop_elapsed_s = 0.0;
      c->stop_budget_s =
          fmax(fabs(c->target_speed_rad_s), fabs(in->speed_rad_s)) / c->cfg.stop_decel_rad_s2 +
          fabs(c->last_cmd_nm) / c->cfg.stop_torque_rate_nm_s + c->cfg.stop_margin_s;
    }
    c->stop_elapsed_s += in->dt_s;
    ret = stopping(c, in, &u, &dob);
    if (ret == TB_OK && c->stop_torque_phase && u == 0.0)
      (void)handle(c, TB_EV_STOP_DONE, &act);
    if (ret == TB_OK && (c->mode == TB_STC_TORQUE || c->mode == TB_STC_OFF) && u == 0.0)
      (void)handle(c, TB_EV_STOP_DONE, &act);
    break;
  default:
    c->target_speed_rad_s = in->speed_rad_s;
    c->target_accel_rad_s2 = 0.0;
    break;
  }
  if (c->sm.state != TB_ST_STOPPING)
    c->stop_elapsed_s = -1.0;
  if (ret != TB_OK) {
    /* The model or the loop failed: nothing safe to command but a quick stop. */
    (void)handle(c, TB_EV_ESTOP, &act);
    snprintf(c->msg, sizeof c->msg, "control cycle failed: %s", tb_strerror(ret));
    u = 0.0;
  }
  /* 4. The drive command: the request through the drive-lag compensation, held within
   * the command limits; zero (and the compensation at rest) outside running/stopping. */
  double u_drive = 0.0;
  if (c->sm.state != TB_ST_RUNNING && c->sm.state != TB_ST_STOPPING) {
    u = 0.0;
    tb_ctl_drive_comp_reset(&c->drive_comp, 0.0);
  } else {
    double u_eff = u;
    u_drive = tb_ctl_drive_comp_step_limited(&c->drive_comp, u, c->cfg.ctl.u_min, c->cfg.ctl.u_max,
                                             &u_eff);
    /* A held command: the loop (DOB, slew limit, PI) learns what was applied. */
    const bool tracking = c->mode == TB_STC_ROAD_LOAD || c->mode == TB_STC_INERTIA;
    if (u_eff != u && tracking && !(c->sm.state == TB_ST_STOPPING && c->stop_torque_phase))
      tb_ctl_2dof_amend(active_loop(c), u_eff);
    if (u_eff != u && c->mode == TB_STC_TORQUE)
      c->torque_rate.y = u_eff;
    u = u_eff;
  }
  c->last_cmd_nm = u;

  /* 5. What the drive must do. */
  if (c->sm.state == TB_ST_ESTOP)
    out->drive = TB_STC_DRIVE_QUICK_STOP;
  else
    out->drive = c->want_enable ? TB_STC_DRIVE_ENABLE : TB_STC_DRIVE_DISABLE;
  out->torque_cmd_nm = u_drive;
  out->state = c->sm.state;
  out->record = was_active;
  struct tb_stc_sample *s = &out->sample;
  s->seq = c->seq;
  s->torque_meas_nm = in->torque_nm;
  s->speed_meas_rad_s = in->speed_rad_s;
  s->target_speed_rad_s = was_active ? target_k : c->target_speed_rad_s;
  s->target_accel_rad_s2 = was_active ? accel_k : c->target_accel_rad_s2;
  s->torque_cmd_nm = u_drive;
  s->dob_estimate_nm = dob;
  s->distance_m = vout_k.distance_m;
  s->grade_rad = vout_k.grade_rad;
  s->inclination_rad = vout_k.gamma_rad;
  s->road_torque_nm = vout_k.road_nm;
  if (out->record)
    c->seq++;
  return ret;
}
