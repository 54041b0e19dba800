/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ctl_sim: sampled and continuous-time closed-loop reference simulations over tb_ode. */
#include "tb/ctl_sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/ode.h"

/* Paper eq. 42: Q(s) = 1.86e12 / ((s + 1.484)(s² + 5.4e4 s + 1.26e12)), realised as
 * K · p/(s + p) · wn²/(s² + 2 ζ wn s + wn²) for well-scaled states. */
#define PQ_P    1.484
#define PQ_WN2  1.26e12
#define PQ_2ZWN 5.4e4
#define PQ_K    (1.86e12 / (PQ_P * PQ_WN2))
/* Paper eq. 43: C(s) = (0.4 s + 1.48)/s; eq. 39 gain. */
#define PC_KP  0.4
#define PC_KI  1.48
#define P_GAIN 4798.0

struct tb_ctl_sim_cfg tb_ctl_sim_defaults(double rate_hz, uint64_t seed)
{
  struct tb_ctl_sim_cfg c;
  memset(&c, 0, sizeof c);
  c.duration_s = 20.0;
  c.plant = tb_ctl_model_station();
  c.vehicle_inertia_kgm2 = 3180.0;
  c.speed0_rad_s = 20.0;
  c.torque = (struct tb_sig_bandrand_cfg){.mean = 3000.0,
                                          .rms = 800.0,
                                          .f_min_hz = 0.05,
                                          .bandwidth_hz = 2.0,
                                          .n_sines = 64,
                                          .seed = seed,
                                          .fade_in_s = 0.5};
  c.noise_seed = seed ^ 0x5eedULL;
  c.ctl = tb_ctl_2dof_defaults(rate_hz > 0.0 ? 1.0 / rate_hz : 0.0);
  return c;
}

static int bad(char *msg, size_t len, const char *field, double v, const char *allowed)
{
  if (msg && len > 0)
    snprintf(msg, len, "%s: %g is outside the allowed range %s", field, v, allowed);
  return TB_EINVAL;
}

static int check_common(const struct tb_ctl_sim_cfg *cfg, char *msg, size_t len)
{
  if (!(cfg->duration_s > 0.0 && cfg->duration_s <= 3600.0))
    return bad(msg, len, "duration_s", cfg->duration_s, "(0, 3600]");
  if (!(cfg->plant.gain > 0.0 && cfg->plant.inertia_kgm2 > 0.0 && cfg->plant.damping_nms >= 0.0 &&
        cfg->plant.motor_a2_s2 > 0.0 && cfg->plant.motor_a1_s >= 0.0))
    return bad(msg, len, "plant.inertia_kgm2", cfg->plant.inertia_kgm2,
               "(0, inf) with gain > 0, damping >= 0, motor_a2_s2 > 0, motor_a1_s >= 0");
  if (!(cfg->vehicle_inertia_kgm2 > 0.0))
    return bad(msg, len, "vehicle_inertia_kgm2", cfg->vehicle_inertia_kgm2, "(0, inf)");
  if (!(cfg->speed0_rad_s > 0.0))
    return bad(msg, len, "speed0_rad_s", cfg->speed0_rad_s, "(0, inf)");
  if (!(cfg->torque.mean > 0.0))
    return bad(msg, len, "torque.mean", cfg->torque.mean, "(0, inf)");
  char sub[96];
  if (tb_sig_bandrand_validate(&cfg->torque, sub, sizeof sub) != TB_OK) {
    if (msg && len > 0)
      snprintf(msg, len, "torque.%s", sub);
    return TB_EINVAL;
  }
  if (!(cfg->noise_speed_rad_s >= 0.0))
    return bad(msg, len, "noise_speed_rad_s", cfg->noise_speed_rad_s, "[0, inf)");
  if (!(cfg->metric_start_s >= 0.0 && cfg->metric_start_s < cfg->duration_s))
    return bad(msg, len, "metric_start_s", cfg->metric_start_s, "[0, duration_s)");
  if (!(cfg->resp_t0_s >= 0.0 && cfg->resp_t0_s < cfg->duration_s))
    return bad(msg, len, "resp_t0_s", cfg->resp_t0_s, "[0, duration_s)");
  if (!(cfg->torque_ramp.t1_s >= cfg->torque_ramp.t0_s))
    return bad(msg, len, "torque_ramp.t1_s", cfg->torque_ramp.t1_s, "[t0_s, inf)");
  return TB_OK;
}

/* ---- metrics ------------------------------------------------------------------------ */

struct metrics {
  double t_start, resp_t0;
  double sum_e2, max_e, sum_w, sum_u, sum_u2;
  long n;
  double last_bad_t, first_good_t;
  int resp_seen;
};

static void metrics_add(struct metrics *m, const struct tb_ctl_sim_sample *s)
{
  if (m->resp_t0 > 0.0 && s->t_s >= m->resp_t0) {
    m->resp_seen = 1;
    if (fabs(s->accel_rad_s2 - s->accel_target_rad_s2) > 0.01 * fabs(s->accel_rad_s2))
      m->last_bad_t = s->t_s;
    else if (m->first_good_t < 0.0)
      m->first_good_t = s->t_s;
  }
  if (s->t_s < m->t_start)
    return;
  const double e = s->speed_target_rad_s - s->speed_rad_s;
  m->sum_e2 += e * e;
  m->max_e = fmax(m->max_e, fabs(e));
  m->sum_w += s->speed_target_rad_s;
  m->sum_u += s->cmd;
  m->sum_u2 += s->cmd * s->cmd;
  m->n++;
}

static void metrics_done(const struct metrics *m, double t_end, double dt,
                         struct tb_ctl_sim_result *r)
{
  const double n = m->n > 0 ? (double)m->n : 1.0;
  r->rms_error_rad_s = sqrt(m->sum_e2 / n);
  r->max_error_rad_s = m->max_e;
  r->mean_speed_rad_s = m->sum_w / n;
  const double mu = m->sum_u / n;
  r->cmd_rms = sqrt(fmax(0.0, m->sum_u2 / n - mu * mu));
  r->samples = m->n;
  r->response_time_s = -1.0;
  r->response_first_s =
      m->resp_seen && m->first_good_t >= 0.0 ? m->first_good_t - m->resp_t0 : -1.0;
  if (m->resp_seen) {
    if (m->last_bad_t < m->resp_t0)
      r->response_time_s = 0.0;
    else if (m->last_bad_t < t_end - 0.1) /* must have held for the last 0.1 s */
      r->response_time_s = m->last_bad_t - m->resp_t0 + dt;
  }
}

/* ---- plant shared by both simulations ------------------------------------------------ */

struct plant {
  const struct tb_ctl_sim_cfg *cfg;
  struct tb_sig_bandrand te;
  double u; /* command held on the drive */
};

static double drive_torque(const struct plant *p, double t)
{
  return tb_sig_bandrand_value(&p->te, t) + tb_sig_ramp_value(&p->cfg->torque_ramp, t);
}

static double load_torque(const struct plant *p, double t)
{
  return t >= p->cfg->load_step_t_s && p->cfg->load_step_nm != 0.0 ? p->cfg->load_step_nm : 0.0;
}

/* y = [ω, T_m, T_m'] */
static void plant_deriv(const struct plant *p, double t, const double *y, double u, double *yd)
{
  const struct tb_ctl_model *m = &p->cfg->plant;
  yd[0] = (y[1] + drive_torque(p, t) + load_torque(p, t) - m->damping_nms * y[0]) / m->inertia_kgm2;
  yd[1] = y[2];
  yd[2] = (m->gain * u - y[1] - m->motor_a1_s * y[2]) / m->motor_a2_s2;
}

static int sampled_rhs(double t, const double *y, double *yd, void *user)
{
  const struct plant *p = user;
  plant_deriv(p, t, y, p->u, yd);
  return 0;
}

int tb_ctl_sim_sampled(const struct tb_ctl_sim_cfg *cfg, struct tb_ctl_sim_result *res, char *msg,
                       size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!cfg || !res)
    return TB_EINVAL;
  int ret = check_common(cfg, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  if (cfg->plant_delay_samples > TB_CTL_DOB_MAX_DELAY)
    return bad(msg, msg_len, "plant_delay_samples", (double)cfg->plant_delay_samples, "[0, 8]");
  struct tb_ctl_2dof ctl;
  ret = tb_ctl_2dof_init(&ctl, &cfg->ctl, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  struct plant p = {.cfg = cfg};
  if (tb_sig_bandrand_init(&p.te, &cfg->torque) != TB_OK)
    return TB_EINVAL;
  struct tb_sig_rng rng;
  tb_sig_rng_seed(&rng, cfg->noise_seed);

  const struct tb_ctl_model *m = &cfg->plant;
  const double dt = cfg->ctl.dt_s;
  const double w0 = cfg->speed0_rad_s;
  const double c_road = cfg->torque.mean / w0;
  const double tm0 = m->damping_nms * w0 - drive_torque(&p, 0.0);
  const double u0 = tm0 / m->gain;
  double y[3] = {w0, tm0, 0.0};
  double delay_line[TB_CTL_DOB_MAX_DELAY + 1];
  for (unsigned i = 0; i <= TB_CTL_DOB_MAX_DELAY; i++)
    delay_line[i] = u0;
  tb_ctl_2dof_reset(&ctl, w0, u0);
  p.u = u0;

  const struct tb_ode_cfg oc = {.n = 3,
                                .rhs = sampled_rhs,
                                .user = &p,
                                .method = TB_ODE_BDF,
                                .rtol = 1e-8,
                                .atol = 1e-8,
                                .max_step_s = 0.0,
                                .max_steps = 100000};
  tb_ode *ode = NULL;
  ret = tb_ode_create(&ode, &oc, 0.0, y);
  if (ret != TB_OK)
    return ret;

  struct metrics mt = {.t_start = cfg->metric_start_s,
                       .resp_t0 = cfg->resp_t0_s,
                       .last_bad_t = -1.0,
                       .first_good_t = -1.0};
  double w_target = w0;
  long solver_steps = 0;
  const long n_steps = lround(cfg->duration_s / dt);
  for (long k = 0; k <= n_steps; k++) {
    const double t = (double)k * dt;
    const double te = drive_torque(&p, t);
    const double alpha_t = (te - c_road * w_target) / cfg->vehicle_inertia_kgm2;
    const double w_meas = y[0] + tb_sig_noise(&rng, cfg->noise_speed_rad_s);
    const struct tb_ctl_2dof_in in = {.speed_target_rad_s = w_target,
                                      .accel_target_rad_s2 = alpha_t,
                                      .speed_rad_s = w_meas,
                                      .torque_drive_nm = te,
                                      .dt_s = dt};
    struct tb_ctl_2dof_out out;
    ret = tb_ctl_2dof_step(&ctl, &in, &out);
    if (ret != TB_OK)
      goto destroy_ode;
    /* Transport delay: the drive applies the command from plant_delay_samples ago. */
    for (unsigned i = TB_CTL_DOB_MAX_DELAY; i > 0; i--)
      delay_line[i] = delay_line[i - 1];
    delay_line[0] = out.torque_cmd;
    double yd[3];
    plant_deriv(&p, t, y, p.u, yd);
    const struct tb_ctl_sim_sample s = {.t_s = t,
                                        .speed_target_rad_s = w_target,
                                        .speed_rad_s = y[0],
                                        .accel_target_rad_s2 = alpha_t,
                                        .accel_rad_s2 = yd[0],
                                        .torque_drive_nm = te,
                                        .torque_motor_nm = y[1],
                                        .cmd = out.torque_cmd,
                                        .dob_estimate = out.dob_estimate};
    metrics_add(&mt, &s);
    if (cfg->on_sample)
      cfg->on_sample(&s, cfg->user);
    if (k == n_steps)
      break;
    p.u = delay_line[cfg->plant_delay_samples];
    /* The station's vehicle model, integrated at the control rate (explicit Euler). */
    w_target += alpha_t * dt;
    /* The held command jumps at every sample: restart the integrator there so that BDF
     * does not carry its history across the discontinuity. */
    const long before = tb_ode_steps(ode);
    ret = tb_ode_reset(ode, t, y);
    if (ret == TB_OK)
      ret = tb_ode_advance(ode, (double)(k + 1) * dt, y);
    solver_steps += tb_ode_steps(ode) - (tb_ode_steps(ode) < before ? 0 : before);
    if (ret != TB_OK) {
      if (msg && msg_len > 0)
        snprintf(msg, msg_len, "solver failed at t = %g s", t);
      goto destroy_ode;
    }
  }
  metrics_done(&mt, (double)n_steps * dt, dt, res);
  res->solver_steps = solver_steps;
destroy_ode:
  tb_ode_destroy(&ode);
  return ret;
}

/* ---- continuous-time reference, paper Fig. 11 --------------------------------------- */

/* States: 0 ω, 1 T_m, 2 T_m', 3 ω_em, 4 PI integral of e,
 *         5..7 Q cascade on x_a (a, b, c = b'/wn), 8..10 Q cascade on T_ns (a, b, c).
 *
 * The paper's Q G_n⁻¹ has a high-frequency gain of ~1.5e8 V per rad/s (Q reaches
 * 1.1e6 rad/s and G_n⁻¹ grows as s³): realised literally, it multiplies the integrator's
 * local error by ~1e14 and CVODE stalls (h ~ 1e-8 s, millions of steps) with a command
 * made of numerical noise. The reference therefore evaluates the same transfer function
 * through an exact identity of the simulated plant (true lag = nominal lag; gain, J, B
 * may differ). With ω' = (T_m + T_e + T_ns − B ω)/J and lag_n T_m = gain u:
 *   G_n⁻¹ ω = [ (J_n/J)(gain u + lag_n(T_e + T_ns)) + (B_n − J_n B/J) lag_n ω ] / gain_n
 * so d̂ = Q (G_n⁻¹ ω − u) = Q x_a + [ (J_n/J) lag_n(Q T_ns) + (B_n − J_n B/J)(a2/J)(Q T_ns)' ] /
 * gain_n with x_a = (J_n gain/(J gain_n) − 1) u
 *          + [ (J_n/J) lag_n T_e + (B_n − J_n B/J)(a2 ω''_s + a1 ω' + ω) ] / gain_n,
 * ω''_s = (T_m' + T_e' − B ω')/J, T_e smooth (its derivatives are analytic) and T_ns the
 * non-smooth part (load step and torque ramp), whose derivatives are taken after Q. */
#define CT_N 11

struct ct {
  struct plant p;
  int dob;
  double c_road;
  double wn;
  struct tb_ctl_model nom; /* the paper's nominal G_n */
};

/* Q cascade derivatives for input v: a' = p(v − a), b' = wn c, c' = wn(K a − b) − 2ζ wn c. */
static void q_deriv(const struct ct *c, const double *q, double v, double *qd)
{
  const double wn = c->wn;
  qd[0] = PQ_P * (v - q[0]);
  qd[1] = wn * q[2];
  qd[2] = wn * (PQ_K * q[0] - q[1]) - PQ_2ZWN * q[2];
}

static double te_smooth(const struct ct *c, double t, double *d1, double *d2)
{
  const double h = 1e-6; /* central difference of the analytic rate: error ~1e-6 N·m/s² */
  *d1 = tb_sig_bandrand_rate(&c->p.te, t);
  *d2 = (tb_sig_bandrand_rate(&c->p.te, t + h) - tb_sig_bandrand_rate(&c->p.te, t - h)) / (2 * h);
  return tb_sig_bandrand_value(&c->p.te, t);
}

static double te_nonsmooth(const struct ct *c, double t)
{
  return tb_sig_ramp_value(&c->p.cfg->torque_ramp, t) + load_torque(&c->p, t);
}

/* Controller outputs from the state: u, d̂ and the input x_a of the first Q cascade. */
static void ct_control(const struct ct *c, double t, const double *y, double *u, double *dhat,
                       double *xa)
{
  const double e = y[3] - y[0];
  const double uc = PC_KP * e + PC_KI * y[4];
  *xa = 0.0;
  if (!c->dob) {
    *u = uc;
    *dhat = 0.0;
    return;
  }
  const struct tb_ctl_model *m = &c->p.cfg->plant, *n = &c->nom;
  const double wn = c->wn;
  const double rj = n->inertia_kgm2 / m->inertia_kgm2;
  const double db = n->damping_nms - rj * m->damping_nms;
  /* Output of the T_ns cascade and its first two derivatives. */
  const double *q = y + 8;
  const double b0 = q[1], b1 = wn * q[2];
  const double b2 = wn * (wn * (PQ_K * q[0] - q[1]) - PQ_2ZWN * q[2]);
  const double lag_b = n->motor_a2_s2 * b2 + n->motor_a1_s * b1 + b0;
  *dhat = y[6] + (rj * lag_b + db * n->motor_a2_s2 / m->inertia_kgm2 * b1) / n->gain;
  *u = uc - *dhat;
  double te1, te2;
  const double te = te_smooth(c, t, &te1, &te2);
  const double w1 = (y[1] + te + te_nonsmooth(c, t) - m->damping_nms * y[0]) / m->inertia_kgm2;
  const double w2s = (y[2] + te1 - m->damping_nms * w1) / m->inertia_kgm2;
  const double lag_te = n->motor_a2_s2 * te2 + n->motor_a1_s * te1 + te;
  *xa = (rj * m->gain / n->gain - 1.0) * *u +
        (rj * lag_te + db * (n->motor_a2_s2 * w2s + n->motor_a1_s * w1 + y[0])) / n->gain;
}

static int ct_rhs(double t, const double *y, double *yd, void *user)
{
  const struct ct *c = user;
  double u, dhat, xa;
  ct_control(c, t, y, &u, &dhat, &xa);
  plant_deriv(&c->p, t, y, u, yd);
  const double te = drive_torque(&c->p, t);
  yd[3] = (te - c->c_road * y[3]) / c->p.cfg->vehicle_inertia_kgm2;
  yd[4] = y[3] - y[0];
  if (c->dob) {
    q_deriv(c, y + 5, xa, yd + 5);
    q_deriv(c, y + 8, te_nonsmooth(c, t), yd + 8);
  } else {
    for (int i = 5; i < CT_N; i++)
      yd[i] = 0.0;
  }
  return 0;
}

int tb_ctl_sim_paper_ct(const struct tb_ctl_sim_cfg *cfg, int dob, double output_dt_s,
                        struct tb_ctl_sim_result *res, char *msg, size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!cfg || !res)
    return TB_EINVAL;
  int ret = check_common(cfg, msg, msg_len);
  if (ret != TB_OK)
    return ret;
  if (!(output_dt_s > 0.0 && output_dt_s <= cfg->duration_s))
    return bad(msg, msg_len, "output_dt_s", output_dt_s, "(0, duration_s]");
  struct ct c = {.p = {.cfg = cfg}, .dob = dob != 0, .wn = sqrt(PQ_WN2)};
  c.nom = tb_ctl_model_station();
  c.nom.gain = P_GAIN;
  if (tb_sig_bandrand_init(&c.p.te, &cfg->torque) != TB_OK)
    return TB_EINVAL;
  const struct tb_ctl_model *m = &cfg->plant;
  const double w0 = cfg->speed0_rad_s;
  c.c_road = cfg->torque.mean / w0;
  const double tm0 = m->damping_nms * w0 - drive_torque(&c.p, 0.0);
  const double u0 = tm0 / m->gain;
  double y[CT_N] = {w0, tm0, 0.0, w0, 0.0};
  y[4] = u0 / PC_KI; /* PI alone: u = u_c = 1.48 ∫e at e = 0 */
  if (c.dob) {
    /* Steady cascades (a = input, b = K · input, c = 0) for the steady T_ns and x_a, and
     * the PI integral that makes u = u0 (u_c = u0 + d̂). x_a depends on u, so repeat until
     * u = u0 with x_a evaluated at u0: two rounds suffice, a few more cost nothing. */
    y[8] = te_nonsmooth(&c, 0.0);
    y[9] = PQ_K * y[8];
    for (int it = 0; it < 5; it++) {
      double uu, dh, xa;
      ct_control(&c, 0.0, y, &uu, &dh, &xa);
      y[5] = xa;
      y[6] = PQ_K * xa;
      ct_control(&c, 0.0, y, &uu, &dh, &xa);
      y[4] = (u0 + dh) / PC_KI;
    }
  }

  const struct tb_ode_cfg oc = {.n = CT_N,
                                .rhs = ct_rhs,
                                .user = &c,
                                .method = TB_ODE_BDF,
                                .rtol = 1e-8,
                                .atol = 1e-10,
                                .max_step_s = 0.0,
                                .max_steps = 1000000};
  tb_ode *ode = NULL;
  ret = tb_ode_create(&ode, &oc, 0.0, y);
  if (ret != TB_OK)
    return ret;
  struct metrics mt = {.t_start = cfg->metric_start_s,
                       .resp_t0 = cfg->resp_t0_s,
                       .last_bad_t = -1.0,
                       .first_good_t = -1.0};
  const long n_out = lround(cfg->duration_s / output_dt_s);
  for (long k = 0; k <= n_out; k++) {
    const double t = (double)k * output_dt_s;
    if (k > 0) {
      ret = tb_ode_advance(ode, t, y);
      if (ret != TB_OK) {
        if (msg && msg_len > 0)
          snprintf(msg, msg_len, "solver failed before t = %g s", t);
        goto destroy_ode;
      }
    }
    double u, dhat, xa, yd[CT_N];
    ct_control(&c, t, y, &u, &dhat, &xa);
    (void)ct_rhs(t, y, yd, &c);
    const struct tb_ctl_sim_sample s = {.t_s = t,
                                        .speed_target_rad_s = y[3],
                                        .speed_rad_s = y[0],
                                        .accel_target_rad_s2 = yd[3],
                                        .accel_rad_s2 = yd[0],
                                        .torque_drive_nm = drive_torque(&c.p, t),
                                        .torque_motor_nm = y[1],
                                        .cmd = u,
                                        .dob_estimate = dhat};
    metrics_add(&mt, &s);
    if (cfg->on_sample)
      cfg->on_sample(&s, cfg->user);
  }
  metrics_done(&mt, (double)n_out * output_dt_s, output_dt_s, res);
  res->solver_steps = tb_ode_steps(ode);
destroy_ode:
  tb_ode_destroy(&ode);
  return ret;
}
