/* SPDX-License-Identifier: Apache-2.0 */
/* Stability margins of the station's road-load loop: its frequency response broken at the
 * drive's input, and the gain and phase margins of a frequency response (tb/control.h). */
#include <complex.h>
#include <math.h>

#include "tb/control.h"

static double complex binomial_at(unsigned order, double tau_s, double complex s)
{
  double complex d = 1.0;
  for (unsigned i = 0; i < order; i++)
    d *= tau_s * s + 1.0;
  return 1.0 / d;
}

/* The bench behind the drive: ω1 (bench side), ω2 (sprocket side, the encoder's) and the
 * metered shaft torque T_e per unit command, continuous time (docs/control.md):
 *   J1 s ω1 = T_m + T_e − B1 ω1,  J2 s ω2 = −T_e − B2 ω2,  T_e = (k/s + c)(ω2 − ω1). */
static void plant_at(const struct tb_ctl_bench_plant *p, double complex s, double complex *w2,
                     double complex *te)
{
  const double complex m = p->gain / (p->a2_s2 * s * s + p->a1_s * s + 1.0);
  const double complex z1 = p->bench_inertia_kgm2 * s + p->bench_damping_nms;
  const double complex z2 = p->load_inertia_kgm2 * s + p->load_damping_nms;
  double complex zl, ratio;
  if (p->shaft_stiffness_nm_rad > 0.0) {
    const double complex k = p->shaft_stiffness_nm_rad / s + p->shaft_damping_nms_rad;
    zl = k * z2 / (z2 + k);
    ratio = k / (z2 + k);
  } else {
    zl = z2;
    ratio = 1.0;
  }
  const double complex w1 = m / (z1 + zl);
  *w2 = w1 * ratio;
  *te = -zl * w1;
}

int tb_ctl_road_loop_response(const struct tb_ctl_road_loop *loop,
                              const struct tb_ctl_bench_plant *plant, double w_rad_s, double *re,
                              double *im)
{
  if (!loop || !plant || !re || !im || !(loop->vehicle_inertia_kgm2 > 0.0))
    return TB_EINVAL;
  const struct tb_ctl_2dof_cfg *c = &loop->ctl;
  const double T = c->dt_s;
  if (!(T > 0.0) || !(w_rad_s > 0.0 && w_rad_s < M_PI / T) || c->ff == TB_CTL_FF_SHAPED)
    return TB_EINVAL;
  const double complex z = cexp(I * w_rad_s * T);
  const double complex sw = (2.0 / T) * (z - 1.0) / (z + 1.0); /* Tustin */
  const double complex s = I * w_rad_s;
  const double complex hold = (1.0 - 1.0 / z) / (I * w_rad_s * T);

  double complex w2, te;
  plant_at(plant, s, &w2, &te);
  const double complex p_w = w2 * hold * hold; /* encoder speed: a difference of angles */
  const double complex p_t = te * hold;        /* the meter: sampled and held */

  const struct tb_ctl_model *m = &c->dob.model;
  const double complex f =
      c->speed_filter_tau_s > 0.0 ? binomial_at(2, c->speed_filter_tau_s, sw) : 1.0;
  const double complex pi = c->kp + c->ki * T / (1.0 - 1.0 / z); /* backward Euler */
  const double complex q = binomial_at(c->dob.q_order, c->dob.q_tau_s, sw);
  const double complex lag_n = m->motor_a2_s2 * sw * sw + m->motor_a1_s * sw + 1.0;
  const double complex qginv = q * lag_n * (m->inertia_kgm2 * sw + m->damping_nms) / m->gain;
  /* The vehicle model: ω_em[k] = ω_em[k−1] + T (T_e[k−1] − T_road)/J_e, α_em[k] = T_e[k−1]/J_e. */
  const double complex w_em = T / (z - 1.0) / loop->vehicle_inertia_kgm2;
  const double complex a_em = 1.0 / z / loop->vehicle_inertia_kgm2;
  double complex lead = 1.0;
  if (c->torque_ff && c->torque_ff_lead_s > 0.0) {
    const double pole =
        c->torque_ff_lead_pole_s > 0.0 ? c->torque_ff_lead_pole_s : c->torque_ff_lead_s / 8.0;
    lead = (1.0 + c->torque_ff_lead_s * sw) / (1.0 + pole * sw);
  }
  /* u = A_w ω_meas + A_t T_meas (+ Q F z⁻¹ u with the DOB). */
  double complex a_w = -pi * f, a_t = pi * w_em, den = 1.0;
  if (c->ff == TB_CTL_FF_ACCEL)
    a_t += (m->inertia_kgm2 * a_em + m->damping_nms * w_em) / m->gain;
  if (c->torque_ff)
    a_t -= lead / m->gain;
  if (c->dob_enable) {
    a_w -= qginv * f;
    if (c->torque_ff)
      a_t += q * lag_n * f / m->gain;
    den = 1.0 - q * f / z; /* delay_samples 1 */
    for (unsigned i = 1; i < c->dob.delay_samples; i++)
      den = 1.0 - (1.0 - den) / z;
  }
  double complex comp = 1.0;
  if (loop->comp.tau_s > 0.0) {
    const double tc = loop->comp.tau_s;
    comp = (loop->comp.drive_a2_s2 * sw * sw + loop->comp.drive_a1_s * sw + 1.0) /
           ((tc * sw + 1.0) * (tc * sw + 1.0));
  }
  const double complex l = -comp * (a_w * p_w + a_t * p_t) / den;
  *re = creal(l);
  *im = cimag(l);
  return TB_OK;
}

int tb_ctl_margins_compute(int (*resp)(void *ctx, double w_rad_s, double *re, double *im),
                           void *ctx, double w_min_rad_s, double w_max_rad_s, unsigned n,
                           struct tb_ctl_margins *out)
{
  if (!resp || !out || n < 16 || !(w_min_rad_s > 0.0 && w_max_rad_s > w_min_rad_s))
    return TB_EINVAL;
  *out = (struct tb_ctl_margins){.phase_margin_deg = INFINITY,
                                 .phase_crossover_rad_s = NAN,
                                 .gain_margin_db = INFINITY,
                                 .gain_crossover_rad_s = NAN};
  double pre = 0.0, pim = 0.0, pw = 0.0;
  const double ratio = log(w_max_rad_s / w_min_rad_s);
  for (unsigned i = 0; i < n; i++) {
    const double w = w_min_rad_s * exp(ratio * (double)i / (double)(n - 1));
    double re, im;
    if (resp(ctx, w, &re, &im) != TB_OK || !isfinite(re) || !isfinite(im))
      return TB_EINVAL;
    if (i > 0) {
      const double ma = hypot(pre, pim), mb = hypot(re, im);
      if ((ma - 1.0) * (mb - 1.0) <= 0.0 && ma != mb) {
        /* |L| = 1 between the two: interpolate the point, its angle from −1. */
        const double t = (1.0 - ma) / (mb - ma);
        const double x = pre + t * (re - pre), y = pim + t * (im - pim);
        const double pm = 180.0 - fabs(atan2(y, x)) * 180.0 / M_PI;
        if (pm < out->phase_margin_deg) {
          out->phase_margin_deg = pm;
          out->phase_crossover_rad_s = pw + t * (w - pw);
        }
      }
      if (pim * im <= 0.0 && pim != im) {
        const double t = pim / (pim - im);
        const double x = pre + t * (re - pre);
        if (x < 0.0) {
          const double gm = fabs(20.0 * log10(-x));
          if (gm < out->gain_margin_db) {
            out->gain_margin_db = gm;
            out->gain_crossover_rad_s = pw + t * (w - pw);
          }
        }
      }
    }
    pre = re, pim = im, pw = w;
  }
  return TB_OK;
}

struct road_ctx {
  const struct tb_ctl_road_loop *loop;
  const struct tb_ctl_bench_plant *plant;
};

static int road_resp(void *ctx, double w, double *re, double *im)
{
  const struct road_ctx *r = ctx;
  return tb_ctl_road_loop_response(r->loop, r->plant, w, re, im);
}

int tb_ctl_road_loop_margins(const struct tb_ctl_road_loop *loop,
                             const struct tb_ctl_bench_plant *plant, struct tb_ctl_margins *out)
{
  if (!loop || !plant || !(loop->ctl.dt_s > 0.0))
    return TB_EINVAL;
  struct road_ctx r = {loop, plant};
  return tb_ctl_margins_compute(road_resp, &r, 0.05, 0.999 * M_PI / loop->ctl.dt_s, 4000, out);
}
