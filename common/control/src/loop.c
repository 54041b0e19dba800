/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ctl loop: nominal model, disturbance observer, 2-DOF speed loop and calibration modes. */
#include "tb/control.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

struct tb_ctl_model tb_ctl_model_station(void)
{
  /* Paper eq. 39 (torque lag, unity DC gain for a torque-commanded drive) and eq. 40. */
  return (struct tb_ctl_model){.motor_a2_s2 = 0.000743,
                               .motor_a1_s = 0.00726,
                               .gain = 1.0,
                               .inertia_kgm2 = 507.0,
                               .damping_nms = 24.0};
}

static int bad(char *msg, size_t len, const char *field, double v, const char *allowed)
{
  if (msg && len > 0)
    snprintf(msg, len, "%s: %g is outside the allowed range %s", field, v, allowed);
  return TB_EINVAL;
}

static int model_check(const struct tb_ctl_model *m, char *msg, size_t len)
{
  if (!(m->motor_a2_s2 >= 0.0 && m->motor_a2_s2 < 1e3))
    return bad(msg, len, "model.motor_a2_s2", m->motor_a2_s2, "[0, 1e3)");
  if (!(m->motor_a1_s >= 0.0 && m->motor_a1_s < 1e3))
    return bad(msg, len, "model.motor_a1_s", m->motor_a1_s, "[0, 1e3)");
  if (!(m->gain > 0.0 && m->gain < 1e9))
    return bad(msg, len, "model.gain", m->gain, "(0, 1e9)");
  if (!(m->inertia_kgm2 > 0.0 && m->inertia_kgm2 < 1e9))
    return bad(msg, len, "model.inertia_kgm2", m->inertia_kgm2, "(0, 1e9)");
  if (!(m->damping_nms >= 0.0 && m->damping_nms < 1e9))
    return bad(msg, len, "model.damping_nms", m->damping_nms, "[0, 1e9)");
  return TB_OK;
}

static unsigned motor_degree(const struct tb_ctl_model *m)
{
  return m->motor_a2_s2 > 0.0 ? 2u : m->motor_a1_s > 0.0 ? 1u : 0u;
}

int tb_ctl_model_tf(struct tb_ctl_tf *tf, const struct tb_ctl_model *m)
{
  if (!tf || !m || model_check(m, NULL, 0) != TB_OK)
    return TB_EINVAL;
  /* G_n = gain / ((a2 s² + a1 s + 1)(J s + B)), eq. 41. */
  const double lag[3] = {1.0, m->motor_a1_s, m->motor_a2_s2};
  const double mech[2] = {m->damping_nms, m->inertia_kgm2};
  double den[4] = {0};
  for (unsigned i = 0; i < 3; i++)
    for (unsigned j = 0; j < 2; j++)
      den[i + j] += lag[i] * mech[j];
  return tb_ctl_tf_set(tf, &m->gain, 1, den, 4);
}

int tb_ctl_dob_init(struct tb_ctl_dob *dob, const struct tb_ctl_dob_cfg *cfg, char *msg,
                    size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!dob || !cfg) {
    if (msg && msg_len > 0)
      snprintf(msg, msg_len, "dob: no configuration");
    return TB_EINVAL;
  }
  int ret = model_check(&cfg->model, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  const unsigned rel = motor_degree(&cfg->model) + 1;
  if (cfg->q_order < rel || cfg->q_order > TB_CTL_MAX_ORDER)
    return bad(msg, msg_len, "dob.q_order", (double)cfg->q_order,
               rel == 3 ? "[3, 6] (relative degree of G_n is 3)" : "[relative degree of G_n, 6]");
  if (!(cfg->dt_s > 0.0 && cfg->dt_s <= 0.1))
    return bad(msg, msg_len, "dob.dt_s", cfg->dt_s, "(0, 0.1]");
  if (!(cfg->q_tau_s >= cfg->dt_s / 4.0 && cfg->q_tau_s <= 10.0))
    return bad(msg, msg_len, "dob.q_tau_s", cfg->q_tau_s, "[dt_s/4, 10]");
  if (cfg->delay_samples < 1 || cfg->delay_samples > TB_CTL_DOB_MAX_DELAY)
    return bad(msg, msg_len, "dob.delay_samples", (double)cfg->delay_samples, "[1, 8]");
  if (!(cfg->speed_filter_tau_s == 0.0 ||
        (cfg->speed_filter_tau_s >= cfg->dt_s / 4.0 && cfg->speed_filter_tau_s <= 0.1)))
    return bad(msg, msg_len, "dob.speed_filter_tau_s", cfg->speed_filter_tau_s,
               "0 or [dt_s/4, 0.1]");

  const struct tb_ctl_model *m = &cfg->model;
  struct tb_ctl_tf q, qginv;
  const double lag[3] = {1.0, m->motor_a1_s, m->motor_a2_s2};
  const double mech[2] = {m->damping_nms, m->inertia_kgm2};
  double num[4] = {0};
  for (unsigned i = 0; i < 3; i++)
    for (unsigned j = 0; j < 2; j++)
      num[i + j] += lag[i] * mech[j] / m->gain;
  /* G_n⁻¹ on its own is improper; it is only ever used as the product Q G_n⁻¹, which is
   * proper because q_order >= the relative degree. Build the product directly. */
  if (tb_ctl_tf_binomial(&q, cfg->q_order, cfg->q_tau_s) != TB_OK)
    return bad(msg, msg_len, "dob.q_tau_s", cfg->q_tau_s, "(0, 10]");
  ret = tb_ctl_tf_set(&qginv, num, 4, q.den, q.n_den);
  if (ret != TB_OK)
    return bad(msg, msg_len, "dob.q_order", (double)cfg->q_order, "Q G_n^-1 must be proper");
  memset(dob, 0, sizeof *dob);
  dob->cfg = *cfg;
  /* With a speed filter F on ω, the command and measured-input paths get F as well:
   * d̂ = Q G_n⁻¹ F ω − Q F u − Q F lag⁻¹ T_e cancels for the nominal plant as before. */
  struct tb_ctl_tf qf = q;
  if (cfg->speed_filter_tau_s > 0.0) {
    struct tb_ctl_tf f;
    if (tb_ctl_tf_binomial(&f, 2, cfg->speed_filter_tau_s) != TB_OK ||
        tb_ctl_tf_series(&qf, &q, &f) != TB_OK)
      return bad(msg, msg_len, "dob.q_order", (double)cfg->q_order,
                 "[3, 4] with a speed filter (Q·F of order 6 at most)");
  }
  if (tb_ctl_dss_init_tustin(&dob->q_ginv, &qginv, cfg->dt_s, 0.0) != TB_OK ||
      tb_ctl_dss_init_tustin(&dob->q, &qf, cfg->dt_s, 0.0) != TB_OK)
    return bad(msg, msg_len, "dob.dt_s", cfg->dt_s, "a period Tustin can discretise Q with");
  if (cfg->measured_input) {
    /* A torque T_e at the shaft is G_n⁻¹·J(s)⁻¹... i.e. T_e/(lag·gain) at the command. */
    const double lnum[3] = {1.0 / m->gain, m->motor_a1_s / m->gain, m->motor_a2_s2 / m->gain};
    struct tb_ctl_tf ql;
    if (tb_ctl_tf_set(&ql, lnum, 3, qf.den, qf.n_den) != TB_OK ||
        tb_ctl_dss_init_tustin(&dob->q_laginv, &ql, cfg->dt_s, 0.0) != TB_OK)
      return bad(msg, msg_len, "dob.q_order", (double)cfg->q_order, "Q lag^-1 must be proper");
  }
  return TB_OK;
}

double tb_ctl_dob_estimate(struct tb_ctl_dob *dob, double speed_rad_s)
{
  const double a = tb_ctl_dss_step(&dob->q_ginv, speed_rad_s);
  const double b = tb_ctl_dss_step(&dob->q, dob->u_hist[dob->cfg.delay_samples - 1]);
  dob->estimate = a - b;
  return dob->estimate;
}

double tb_ctl_dob_estimate_measured(struct tb_ctl_dob *dob, double speed_rad_s, double torque_in_nm)
{
  double d = tb_ctl_dob_estimate(dob, speed_rad_s);
  if (dob->cfg.measured_input)
    d -= tb_ctl_dss_step(&dob->q_laginv, torque_in_nm);
  dob->estimate = d;
  return d;
}

void tb_ctl_dob_commit(struct tb_ctl_dob *dob, double u)
{
  for (unsigned i = TB_CTL_DOB_MAX_DELAY - 1; i > 0; i--)
    dob->u_hist[i] = dob->u_hist[i - 1];
  dob->u_hist[0] = u;
}

void tb_ctl_dob_reset(struct tb_ctl_dob *dob, double speed_rad_s, double u)
{
  tb_ctl_dss_reset(&dob->q_ginv, speed_rad_s);
  tb_ctl_dss_reset(&dob->q, u);
  for (unsigned i = 0; i < TB_CTL_DOB_MAX_DELAY; i++)
    dob->u_hist[i] = u;
  dob->estimate = dob->cfg.model.damping_nms / dob->cfg.model.gain * speed_rad_s - u;
}

void tb_ctl_dob_reset_measured(struct tb_ctl_dob *dob, double speed_rad_s, double u,
                               double torque_in_nm)
{
  tb_ctl_dob_reset(dob, speed_rad_s, u);
  if (dob->cfg.measured_input) {
    tb_ctl_dss_reset(&dob->q_laginv, torque_in_nm);
    dob->estimate -= torque_in_nm / dob->cfg.model.gain;
  }
}

struct tb_ctl_2dof_cfg tb_ctl_2dof_defaults(double dt_s)
{
  struct tb_ctl_2dof_cfg c;
  memset(&c, 0, sizeof c);
  c.dt_s = dt_s;
  /* Tuned for the torque drive (docs/control.md): about 4x the paper's C of eq. 43 scaled
   * to torque, possible because the DOB's nominal model damps the drive's resonance. */
  c.kp = 8000.0;
  c.ki = 30000.0;
  c.u_min = -20000.0;
  c.u_max = 20000.0;
  c.rate_max = 1e6;
  c.dob_enable = 1;
  c.dob.model = tb_ctl_model_station();
  /* Nominal torque lag with the paper's natural frequency (1/sqrt(a2) = 36.7 rad/s) but
   * damping 0.7 instead of 0.13: the DOB then makes the drive behave like this well-damped
   * lag below its bandwidth, i.e. it also damps the resonance actively. */
  c.dob.model.motor_a1_s = 2.0 * 0.7 * sqrt(c.dob.model.motor_a2_s2);
  c.dob.q_order = 4;
  c.dob.q_tau_s = 0.005;
  c.dob.dt_s = dt_s;
  c.dob.delay_samples = 1;
  /* Plain J_n α + B_n ω feedforward: with the DOB on, shaping it through the inverted
   * lag gains nothing (tb-ctlsim compares both). */
  c.ff = TB_CTL_FF_ACCEL;
  c.ff_tau_s = 0.005;
  return c;
}

int tb_ctl_2dof_init(struct tb_ctl_2dof *c, const struct tb_ctl_2dof_cfg *cfg, char *msg,
                     size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!c || !cfg) {
    if (msg && msg_len > 0)
      snprintf(msg, msg_len, "2dof: no configuration");
    return TB_EINVAL;
  }
  if (!(cfg->dt_s > 0.0 && cfg->dt_s <= 0.1))
    return bad(msg, msg_len, "dt_s", cfg->dt_s, "(0, 0.1]");
  if (!(cfg->kp >= 0.0 && cfg->kp < 1e12))
    return bad(msg, msg_len, "kp", cfg->kp, "[0, 1e12)");
  if (!(cfg->ki >= 0.0 && cfg->ki < 1e12))
    return bad(msg, msg_len, "ki", cfg->ki, "[0, 1e12)");
  if (isnan(cfg->u_min) || !(cfg->u_min < cfg->u_max))
    return bad(msg, msg_len, "u_min", cfg->u_min, "(-inf, u_max)");
  if (!(cfg->rate_max > 0.0))
    return bad(msg, msg_len, "rate_max", cfg->rate_max, "(0, inf]");
  if (cfg->ff != TB_CTL_FF_NONE && cfg->ff != TB_CTL_FF_ACCEL && cfg->ff != TB_CTL_FF_SHAPED)
    return bad(msg, msg_len, "ff", (double)cfg->ff, "{0 none, 1 accel, 2 shaped}");
  if (cfg->ff == TB_CTL_FF_SHAPED && !(cfg->ff_tau_s >= cfg->dt_s / 4.0 && cfg->ff_tau_s <= 10.0))
    return bad(msg, msg_len, "ff_tau_s", cfg->ff_tau_s, "[dt_s/4, 10]");
  if (cfg->dob.dt_s != cfg->dt_s)
    return bad(msg, msg_len, "dob.dt_s", cfg->dob.dt_s, "equal to dt_s");
  if (cfg->torque_ff != 0 && cfg->torque_ff != 1)
    return bad(msg, msg_len, "torque_ff", (double)cfg->torque_ff, "{0, 1}");
  if (cfg->torque_ff && !cfg->dob_enable)
    return bad(msg, msg_len, "torque_ff", (double)cfg->torque_ff, "0 with the DOB off");
  if (!(cfg->torque_ff_lead_s >= 0.0 && cfg->torque_ff_lead_s <= 0.1))
    return bad(msg, msg_len, "torque_ff_lead_s", cfg->torque_ff_lead_s, "[0, 0.1]");
  const double pole =
      cfg->torque_ff_lead_pole_s > 0.0 ? cfg->torque_ff_lead_pole_s : cfg->torque_ff_lead_s / 8.0;
  if (cfg->torque_ff_lead_s > 0.0 && !(pole >= cfg->dt_s / 4.0 && pole <= cfg->torque_ff_lead_s))
    return bad(msg, msg_len, "torque_ff_lead_pole_s", pole, "[dt_s/4, torque_ff_lead_s]");
  if (!(cfg->speed_filter_tau_s == 0.0 ||
        (cfg->speed_filter_tau_s >= cfg->dt_s / 4.0 && cfg->speed_filter_tau_s <= 0.1)))
    return bad(msg, msg_len, "speed_filter_tau_s", cfg->speed_filter_tau_s, "0 or [dt_s/4, 0.1]");
  memset(c, 0, sizeof *c);
  c->cfg = *cfg;
  c->cfg.dob.measured_input = cfg->torque_ff;
  c->cfg.dob.speed_filter_tau_s = cfg->speed_filter_tau_s;
  if (cfg->speed_filter_tau_s > 0.0) {
    struct tb_ctl_tf f;
    if (tb_ctl_tf_binomial(&f, 2, cfg->speed_filter_tau_s) != TB_OK ||
        tb_ctl_dss_init_tustin(&c->speed_filter, &f, cfg->dt_s, 0.0) != TB_OK)
      return bad(msg, msg_len, "speed_filter_tau_s", cfg->speed_filter_tau_s,
                 "a value Tustin can discretise");
  }
  if (cfg->torque_ff && cfg->torque_ff_lead_s > 0.0) {
    const double num[2] = {1.0, cfg->torque_ff_lead_s};
    const double den[2] = {1.0, pole};
    struct tb_ctl_tf lead;
    if (tb_ctl_tf_set(&lead, num, 2, den, 2) != TB_OK ||
        tb_ctl_dss_init_tustin(&c->ff_lead, &lead, cfg->dt_s, 0.0) != TB_OK)
      return bad(msg, msg_len, "torque_ff_lead_s", cfg->torque_ff_lead_s,
                 "a value Tustin can discretise");
  }
  /* The DOB and the feedforward need the nominal model even when the DOB is off. */
  int ret = tb_ctl_dob_init(&c->dob, &c->cfg.dob, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  const struct tb_ctl_pi_cfg pic = {
      .kp = cfg->kp, .ki = cfg->ki, .u_min = -INFINITY, .u_max = INFINITY};
  if (tb_ctl_pi_init(&c->pi, &pic) != TB_OK)
    return bad(msg, msg_len, "kp", cfg->kp, "[0, 1e12)");
  if (tb_ctl_rate_init(&c->rate, cfg->rate_max, 0.0) != TB_OK)
    return bad(msg, msg_len, "rate_max", cfg->rate_max, "(0, inf]");
  if (cfg->ff == TB_CTL_FF_SHAPED) {
    /* Q_ff · (motor lag)⁻¹ / gain, Q_ff binomial of the lag's degree (at least 1). */
    const struct tb_ctl_model *m = &cfg->dob.model;
    unsigned deg = motor_degree(m);
    struct tb_ctl_tf qff, shape;
    if (tb_ctl_tf_binomial(&qff, deg > 0 ? deg : 1, cfg->ff_tau_s) != TB_OK)
      return bad(msg, msg_len, "ff_tau_s", cfg->ff_tau_s, "(0, 10]");
    const double lag[3] = {1.0 / m->gain, m->motor_a1_s / m->gain, m->motor_a2_s2 / m->gain};
    if (tb_ctl_tf_set(&shape, lag, 3, qff.den, qff.n_den) != TB_OK ||
        tb_ctl_dss_init_tustin(&c->ff_shape, &shape, cfg->dt_s, 0.0) != TB_OK)
      return bad(msg, msg_len, "ff_tau_s", cfg->ff_tau_s, "a value Tustin can discretise");
  }
  tb_ctl_2dof_reset(c, 0.0, 0.0);
  return TB_OK;
}

static double ff_input(const struct tb_ctl_2dof *c, double speed, double accel)
{
  return c->cfg.dob.model.inertia_kgm2 * accel + c->cfg.dob.model.damping_nms * speed;
}

void tb_ctl_2dof_reset(struct tb_ctl_2dof *c, double speed_rad_s, double u_cmd)
{
  tb_ctl_2dof_reset_measured(c, speed_rad_s, u_cmd, 0.0);
}

void tb_ctl_2dof_reset_measured(struct tb_ctl_2dof *c, double speed_rad_s, double u_cmd,
                                double torque_drive_nm)
{
  const double g = c->cfg.dob.model.gain;
  const double v = ff_input(c, speed_rad_s, 0.0);
  double uff = 0.0;
  if (c->cfg.ff == TB_CTL_FF_ACCEL)
    uff = v / g;
  else if (c->cfg.ff == TB_CTL_FF_SHAPED) {
    tb_ctl_dss_reset(&c->ff_shape, v);
    uff = v / g;
  }
  if (c->cfg.torque_ff) {
    uff -= torque_drive_nm / g;
    if (c->cfg.torque_ff_lead_s > 0.0)
      tb_ctl_dss_reset(&c->ff_lead, torque_drive_nm);
  }
  if (c->cfg.speed_filter_tau_s > 0.0)
    tb_ctl_dss_reset(&c->speed_filter, speed_rad_s);
  double dhat = 0.0;
  if (c->cfg.dob_enable) {
    tb_ctl_dob_reset_measured(&c->dob, speed_rad_s, u_cmd, torque_drive_nm);
    dhat = c->dob.estimate;
  }
  /* At rest u = u_pi + u_ff − d̂ must equal u_cmd. */
  tb_ctl_pi_reset(&c->pi, u_cmd - uff + dhat);
  c->rate.y = u_cmd;
}

int tb_ctl_2dof_step(struct tb_ctl_2dof *c, const struct tb_ctl_2dof_in *in,
                     struct tb_ctl_2dof_out *out)
{
  if (!c || !in || !out || !isfinite(in->speed_target_rad_s) ||
      !isfinite(in->accel_target_rad_s2) || !isfinite(in->speed_rad_s) ||
      !isfinite(in->torque_drive_nm) || !(in->dt_s >= 0.5 * c->cfg.dt_s) ||
      !(in->dt_s <= 1.5 * c->cfg.dt_s))
    return TB_EINVAL;
  const double w = c->cfg.speed_filter_tau_s > 0.0
                       ? tb_ctl_dss_step(&c->speed_filter, in->speed_rad_s)
                       : in->speed_rad_s;
  const double e = in->speed_target_rad_s - w;
  const double integ_before = c->pi.integ;
  const double upi = tb_ctl_pi_step(&c->pi, e, in->dt_s, NULL);

  const double v = ff_input(c, in->speed_target_rad_s, in->accel_target_rad_s2);
  double uff = 0.0;
  if (c->cfg.ff == TB_CTL_FF_ACCEL)
    uff = v / c->cfg.dob.model.gain;
  else if (c->cfg.ff == TB_CTL_FF_SHAPED)
    uff = tb_ctl_dss_step(&c->ff_shape, v);

  if (c->cfg.torque_ff) {
    double te = in->torque_drive_nm;
    if (c->cfg.torque_ff_lead_s > 0.0)
      te = tb_ctl_dss_step(&c->ff_lead, te);
    uff -= te / c->cfg.dob.model.gain;
  }
  const double dhat =
      c->cfg.dob_enable ? tb_ctl_dob_estimate_measured(&c->dob, w, in->torque_drive_nm) : 0.0;
  double u = upi + uff - dhat;
  unsigned flags = 0;
  int limited = 0;
  u = tb_ctl_rate_step(&c->rate, u, in->dt_s, &limited);
  if (limited)
    flags |= TB_CTL_SAT_RATE;
  if (u > c->cfg.u_max) {
    u = c->cfg.u_max;
    flags |= TB_CTL_SAT_HIGH;
  } else if (u < c->cfg.u_min) {
    u = c->cfg.u_min;
    flags |= TB_CTL_SAT_LOW;
  }
  c->rate.y = u;
  /* Anti-windup: undo this period's integration if the command is held against the
   * direction the error pushes it. */
  const double want = upi + uff - dhat;
  if ((u < want && e > 0.0) || (u > want && e < 0.0))
    c->pi.integ = integ_before;
  if (c->cfg.dob_enable)
    tb_ctl_dob_commit(&c->dob, u);
  c->last_u = u;
  c->last_e = e;
  c->integ_before = integ_before;

  out->torque_cmd = u;
  out->dob_estimate = dhat;
  out->pi_out = upi;
  out->ff_out = uff;
  out->sat_flags = flags;
  return TB_OK;
}

void tb_ctl_2dof_amend(struct tb_ctl_2dof *c, double u_applied)
{
  if (u_applied == c->last_u)
    return;
  if (c->cfg.dob_enable)
    c->dob.u_hist[0] = u_applied;
  c->rate.y = u_applied;
  if ((u_applied < c->last_u && c->last_e > 0.0) || (u_applied > c->last_u && c->last_e < 0.0))
    c->pi.integ = c->integ_before;
  c->last_u = u_applied;
}

int tb_ctl_inertia_init(struct tb_ctl_inertia *c, const struct tb_ctl_2dof_cfg *cfg,
                        double inertia_kgm2, char *msg, size_t msg_len)
{
  if (!c)
    return TB_EINVAL;
  if (!(inertia_kgm2 > 0.0 && inertia_kgm2 < 1e9))
    return bad(msg, msg_len, "inertia_kgm2", inertia_kgm2, "(0, 1e9)");
  int ret = tb_ctl_2dof_init(&c->loop, cfg, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  c->inertia_kgm2 = inertia_kgm2;
  c->speed_target_rad_s = 0.0;
  return TB_OK;
}

void tb_ctl_inertia_reset(struct tb_ctl_inertia *c, double speed_rad_s, double u_cmd,
                          double torque_drive_nm)
{
  tb_ctl_2dof_reset_measured(&c->loop, speed_rad_s, u_cmd, torque_drive_nm);
  c->speed_target_rad_s = speed_rad_s;
}

int tb_ctl_inertia_step(struct tb_ctl_inertia *c, double speed_rad_s, double torque_drive_nm,
                        double torque_offset_nm, double dt_s, struct tb_ctl_2dof_out *out)
{
  if (!c || !isfinite(torque_offset_nm))
    return TB_EINVAL;
  const double accel = (torque_drive_nm - torque_offset_nm) / c->inertia_kgm2;
  const struct tb_ctl_2dof_in in = {.speed_target_rad_s = c->speed_target_rad_s,
                                    .accel_target_rad_s2 = accel,
                                    .speed_rad_s = speed_rad_s,
                                    .torque_drive_nm = torque_drive_nm,
                                    .dt_s = dt_s};
  int ret = tb_ctl_2dof_step(&c->loop, &in, out);
  if (ret != TB_OK)
    return ret;
  c->speed_target_rad_s += accel * dt_s;
  return TB_OK;
}

double tb_ctl_torque_step(struct tb_ctl_rate *r, double request, double u_min, double u_max,
                          double dt_s, unsigned *sat_flags)
{
  unsigned flags = 0;
  int limited = 0;
  double u = tb_ctl_rate_step(r, request, dt_s, &limited);
  if (limited)
    flags |= TB_CTL_SAT_RATE;
  if (u > u_max) {
    u = u_max;
    flags |= TB_CTL_SAT_HIGH;
  } else if (u < u_min) {
    u = u_min;
    flags |= TB_CTL_SAT_LOW;
  }
  r->y = u;
  if (sat_flags)
    *sat_flags = flags;
  return u;
}
