/* SPDX-License-Identifier: Apache-2.0 */
/* tb-calib procedures: the stages of Fig. 15 (T1 up through r1..r2, brake back, T2 up,
 * coast down) and the response tests of §4.4 on the in-process rig. */
#include "tb/calib_procs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/calib_rig.h"

enum { LEFT = 0, RIGHT = 1 };

/* Run until cond(speed) holds or the time limit passes. */
static int run_until(struct tb_cal_rig *r, int side, double speed_rad_s, bool above, double max_s,
                     char *err, size_t err_len)
{
  size_t steps = (size_t)(max_s / r->dt_s);
  for (size_t k = 0; k < steps; k++) {
    double w = tb_cal_rig_speed(r, side);
    if (above ? w >= speed_rad_s : w <= speed_rad_s)
      return TB_OK;
    int ret = tb_cal_rig_step(r, err, err_len);
    if (ret != TB_OK)
      return ret;
  }
  snprintf(err, err_len,
           "speed %.3f rad/s did not get %s %.3f rad/s within %g s (torque too "
           "small for the window?)",
           tb_cal_rig_speed(r, side), above ? "above" : "below", speed_rad_s, max_s);
  return TB_ETIMEDOUT;
}

/* The next stage: brake at -T1 back below the window, then drive torque_nm up through it;
 * [*i0, *i1) is the rise. */
static int next_stage(struct tb_cal_rig *r, int side, const struct tb_cal_proc_cfg *c,
                      double margin, double torque_nm, size_t *i0, size_t *i1, char *err,
                      size_t err_len)
{
  tb_cal_rig_set_torque(r, LEFT, -fabs(c->torque1_nm));
  int ret = run_until(r, side, c->w_lo_rad_s - margin, false, c->max_time_s, err, err_len);
  if (ret != TB_OK)
    return ret;
  tb_cal_rig_set_torque(r, LEFT, torque_nm);
  *i0 = r->rec[side].n;
  ret = run_until(r, side, c->w_hi_rad_s + margin, true, c->max_time_s, err, err_len);
  *i1 = r->rec[side].n;
  return ret;
}

/* The phase [i0, i1) of side's record, with the torque into the calibrated inertia. */
static int fit(const struct tb_cal_rig_rec *rc, const double *torque_into, size_t i0, size_t i1,
               double lo, double hi, bool decel, double *scratch, struct tb_cal_phase *out)
{
  struct tb_cal_series s = {.n = i1 - i0,
                            .t_s = rc->t_s + i0,
                            .speed_rad_s = rc->speed_rad_s + i0,
                            .torque_nm = torque_into ? torque_into + i0 : NULL};
  return tb_cal_phase_fit(&s, lo, hi, decel, scratch, out);
}

/* The mean of two fits of one stage (the T1 runs before and after T2): every mean
 * field averaged, so that a resistance drifting linearly in time cancels between them. */
static struct tb_cal_phase phase_mean(const struct tb_cal_phase *a, const struct tb_cal_phase *b)
{
  struct tb_cal_phase m = *a;
  m.accel_rad_s2 = 0.5 * (a->accel_rad_s2 + b->accel_rad_s2);
  m.torque_nm = 0.5 * (a->torque_nm + b->torque_nm);
  m.accel_sw_rad_s2 = 0.5 * (a->accel_sw_rad_s2 + b->accel_sw_rad_s2);
  m.torque_sw_nm = 0.5 * (a->torque_sw_nm + b->torque_sw_nm);
  m.t1_s = b->t1_s;
  m.rms_resid_rad_s = fmax(a->rms_resid_rad_s, b->rms_resid_rad_s);
  m.n = a->n + b->n;
  return m;
}

int tb_cal_proc_two_torque(const struct tb_cal_proc_cfg *c, struct tb_cal_proc_result *res,
                           char *err, size_t err_len)
{
  memset(res, 0, sizeof *res);
  double span = c->w_hi_rad_s - c->w_lo_rad_s;
  double margin = fmax(1.0, 0.3 * span);
  size_t cap = (size_t)(4.0 * c->max_time_s * c->rate_hz) + 16;
  struct tb_cal_rig r;
  struct tb_cal_rig_overrides ov = {c->plate_kgm2, c->gear_ratio};
  int ret = tb_cal_rig_open(&r, c->bench, c->rate_hz, c->station, &ov, cap, err, err_len);
  if (ret != TB_OK)
    return ret;
  res->true_kgm2 = tb_plant_load_inertia_kgm2(&r.pcfg);
  /* Where J_s is measured: the flywheel box behind the left meter (torque into it is minus
   * the meter, docs/plant.md), or the right end of the back-to-back shaft (its meter is the
   * torque from the driving end). */
  int side = c->kind == TB_CAL_PROC_STANDARD ? LEFT : RIGHT;
  double sign = c->kind == TB_CAL_PROC_STANDARD ? -1.0 : 1.0;
  if (c->kind != TB_CAL_PROC_STANDARD && r.pcfg.rig != TB_PLANT_RIG_BACK_TO_BACK) {
    snprintf(err, err_len, "%s: the %s calibration needs rig: back-to-back", c->bench,
             c->kind == TB_CAL_PROC_BASIC ? "basic-inertia" : "electrical-inertia");
    ret = TB_EINVAL;
    goto out_rig;
  }
  if (c->kind == TB_CAL_PROC_STANDARD && r.pcfg.rig != TB_PLANT_RIG_FLYWHEEL) {
    snprintf(err, err_len, "%s: the standard-inertia calibration needs rig: flywheel", c->bench);
    ret = TB_EINVAL;
    goto out_rig;
  }
  if (c->kind == TB_CAL_PROC_BASIC && r.active[RIGHT]) {
    snprintf(err, err_len,
             "%s: stations.right.powered must be false for the basic inertia "
             "(the calibrated end is powered off, Fig. 20)",
             c->bench);
    ret = TB_EINVAL;
    goto out_rig;
  }
  if (c->kind == TB_CAL_PROC_ELECTRICAL && !r.active[RIGHT]) {
    snprintf(err, err_len, "%s: the right station must be powered to simulate an inertia",
             c->bench);
    ret = TB_EINVAL;
    goto out_rig;
  }
  if ((ret = tb_cal_rig_start(&r, LEFT, TB_STC_TORQUE, c->torque1_nm, 0.0, err, err_len)) != TB_OK)
    goto out_rig;
  if (c->kind == TB_CAL_PROC_ELECTRICAL &&
      (ret = tb_cal_rig_start(&r, RIGHT, TB_STC_INERTIA, 0.0, c->inertia_setpoint_kgm2, err,
                              err_len)) != TB_OK)
    goto out_rig;
  const struct tb_cal_rig_rec *rc = &r.rec[side];
  size_t a0 = rc->n;
  if ((ret = run_until(&r, side, c->w_hi_rad_s + margin, true, c->max_time_s, err, err_len)))
    goto out_rig;
  size_t a1 = rc->n, b0, b1, d0 = 0, d1 = 0;
  if ((ret = next_stage(&r, side, c, margin, c->torque2_nm, &b0, &b1, err, err_len)))
    goto out_rig;
  if (c->aba && (ret = next_stage(&r, side, c, margin, c->torque1_nm, &d0, &d1, err, err_len)))
    goto out_rig;
  size_t c0 = rc->n, c1 = c0;
  if (c->coast) {
    tb_cal_rig_set_torque(&r, LEFT, 0.0);
    if ((ret =
             run_until(&r, side, c->w_lo_rad_s - 0.2 * margin, false, c->max_time_s, err, err_len)))
      goto out_rig;
    c1 = rc->n;
  }
  res->sim_time_s = rc->n ? rc->t_s[rc->n - 1] : 0.0;
  double *tq = malloc((rc->n ? rc->n : 1) * sizeof *tq);
  double *scratch = malloc((rc->n ? rc->n : 1) * sizeof *scratch);
  if (!tq || !scratch) {
    free(tq);
    free(scratch);
    ret = TB_ENOMEM;
    snprintf(err, err_len, "out of memory");
    goto out_rig;
  }
  for (size_t i = 0; i < rc->n; i++)
    tq[i] = sign * rc->torque_meas_nm[i];
  ret = fit(rc, tq, a0, a1, c->w_lo_rad_s, c->w_hi_rad_s, false, scratch, &res->p1a);
  if (ret == TB_OK)
    ret = fit(rc, tq, b0, b1, c->w_lo_rad_s, c->w_hi_rad_s, false, scratch, &res->p2);
  res->p1 = res->p1a;
  if (ret == TB_OK && c->aba) {
    ret = fit(rc, tq, d0, d1, c->w_lo_rad_s, c->w_hi_rad_s, false, scratch, &res->p1b);
    res->p1 = phase_mean(&res->p1a, &res->p1b);
  }
  if (ret == TB_OK)
    ret = tb_cal_two_torque(&res->p1, &res->p2, TB_CAL_TIME_MEANS, c->reference_kgm2, &res->j_time);
  if (ret == TB_OK)
    ret = tb_cal_two_torque(&res->p1, &res->p2, c->means, c->reference_kgm2, &res->j);
  if (ret == TB_OK && c->coast) {
    struct tb_cal_series cs = {
        .n = c1 - c0, .t_s = rc->t_s + c0, .speed_rad_s = rc->speed_rad_s + c0};
    ret = tb_cal_decel_check(&cs, c->w_lo_rad_s, c->w_hi_rad_s, 3, res->j.inertia_kgm2,
                             c->decel_tol_rel, &res->decel);
    res->decel_done = ret == TB_OK;
  }
  if (ret != TB_OK)
    snprintf(err, err_len, "analysis of the recorded phases: %s", tb_strerror(ret));
  free(tq);
  free(scratch);
out_rig:
  tb_cal_rig_close(&r);
  return ret;
}

/* A seeded piecewise-constant load spectrum (xorshift64, uniform levels). */
static double spectrum_level(uint64_t *x, double lo, double hi)
{
  *x ^= *x << 13;
  *x ^= *x >> 7;
  *x ^= *x << 17;
  return lo + (hi - lo) * (double)(*x >> 11) * 0x1.0p-53;
}

int tb_cal_proc_response(const struct tb_cal_resp_cfg *c, struct tb_cal_resp_result *res, char *err,
                         size_t err_len)
{
  memset(res, 0, sizeof *res);
  const double settle_s = 3.0, after_s = 1.5;
  size_t cap = (size_t)((settle_s + after_s + c->spectrum_duration_s + 2.0) * c->rate_hz) + 16;
  struct tb_cal_rig r;
  int ret = tb_cal_rig_open(&r, c->bench, c->rate_hz, c->station, NULL, cap, err, err_len);
  if (ret != TB_OK)
    return ret;
  double *ar = NULL;
  if (r.pcfg.rig != TB_PLANT_RIG_BACK_TO_BACK || !r.active[RIGHT] || !r.active[LEFT]) {
    snprintf(err, err_len, "%s: the response test needs rig: back-to-back with both ends powered",
             c->bench);
    ret = TB_EINVAL;
    goto out_rig;
  }
  if ((ret = tb_cal_rig_start(&r, LEFT, TB_STC_TORQUE, c->torque1_nm, 0.0, err, err_len)) !=
          TB_OK ||
      (ret = tb_cal_rig_start(&r, RIGHT, TB_STC_INERTIA, 0.0, c->inertia_setpoint_kgm2, err,
                              err_len)) != TB_OK)
    goto out_rig;
  const struct tb_cal_rig_rec *rc = &r.rec[RIGHT];
  /* Step test: steady acceleration under T1, then T2 (§4.4, Fig. 25). */
  for (size_t k = 0; k < (size_t)(settle_s * c->rate_hz) && ret == TB_OK; k++)
    ret = tb_cal_rig_step(&r, err, err_len);
  size_t s0 = rc->n;
  tb_cal_rig_set_torque(&r, LEFT, c->torque2_nm);
  for (size_t k = 0; k < (size_t)(after_s * c->rate_hz) && ret == TB_OK; k++)
    ret = tb_cal_rig_step(&r, err, err_len);
  size_t s1 = rc->n;
  /* Continuous test: the load spectrum. */
  uint64_t x = c->seed ? c->seed : 1;
  size_t hold = (size_t)fmax(1.0, c->spectrum_hold_s * c->rate_hz);
  for (size_t k = 0; k < (size_t)(c->spectrum_duration_s * c->rate_hz) && ret == TB_OK; k++) {
    if (k % hold == 0)
      tb_cal_rig_set_torque(&r, LEFT, spectrum_level(&x, c->spectrum_lo_nm, c->spectrum_hi_nm));
    ret = tb_cal_rig_step(&r, err, err_len);
  }
  size_t s2 = rc->n;
  if (ret != TB_OK)
    goto out_rig;
  ar = malloc(rc->n * sizeof *ar);
  if (!ar) {
    ret = TB_ENOMEM;
    snprintf(err, err_len, "out of memory");
    goto out_rig;
  }
  if ((ret = tb_an_derivative(rc->t_s, rc->speed_rad_s, rc->n, c->fit_window_s, ar)) != TB_OK)
    goto out_an;
  /* Step: from the set-point change; the final value is the mean over the last 0.5 s. */
  size_t ns = s1 - s0;
  const double *ts = rc->t_s + s0, *ars = ar + s0, *ats = rc->target_accel_rad_s2 + s0;
  res->step_t_s = ts[0];
  if ((ret = tb_an_tail_mean(rc->t_s, ar, s0, 0.4, &res->step_accel_before)) ||
      (ret = tb_an_tail_mean(ts, ars, ns, 0.5, &res->step_accel_after)))
    goto out_an;
  res->settle_cfr_ret = tb_an_settling_time(ts, ars, ns, ts[0], res->step_accel_after, 0.1, 0.0,
                                            &res->settle_cfr_s, &res->respond_s);
  double *e = malloc(ns * sizeof *e);
  if (!e) {
    ret = TB_ENOMEM;
    goto out_an;
  }
  for (size_t i = 0; i < ns; i++)
    e[i] = ars[i] - ats[i];
  double band = 0.1 * fabs(res->step_accel_after - res->step_accel_before);
  double unused;
  res->settle_track_ret =
      tb_an_settling_time(ts, e, ns, ts[0], 0.0, 0.0, band, &res->settle_track_s, &unused);
  free(e);
  /* Continuous. */
  size_t nc = s2 - s1;
  ret = tb_an_response_continuous(rc->t_s + s1, ar + s1, rc->target_accel_rad_s2 + s1, nc, &c->cont,
                                  NULL, 0, res->hist, TB_CAL_RESP_BINS, &res->cont);
  if (ret != TB_OK)
    goto out_an;
  double se = 0.0;
  for (size_t i = s1; i < s2; i++) {
    double d = ar[i] - rc->target_accel_rad_s2[i];
    se += d * d;
  }
  res->accel_error_rms = nc ? sqrt(se / (double)nc) : NAN;
  if (c->csv_path) {
    FILE *f = fopen(c->csv_path, "w");
    if (!f) {
      snprintf(err, err_len, "%s: cannot write", c->csv_path);
      ret = TB_EIO;
      goto out_rig_free;
    }
    fprintf(f, "t_s,speed_rad_s,torque_meas_nm,accel_meas_rad_s2,accel_target_rad_s2\n");
    for (size_t i = 0; i < rc->n; i++)
      fprintf(f, "%.6f,%.6f,%.3f,%.5f,%.5f\n", rc->t_s[i], rc->speed_rad_s[i],
              rc->torque_meas_nm[i], ar[i], rc->target_accel_rad_s2[i]);
    if (fclose(f) != 0) {
      snprintf(err, err_len, "%s: write failed", c->csv_path);
      ret = TB_EIO;
    }
  }
  goto out_rig_free;
out_an:
  snprintf(err, err_len, "response analysis: %s", tb_strerror(ret));
out_rig_free:
  free(ar);
out_rig:
  tb_cal_rig_close(&r);
  return ret;
}
