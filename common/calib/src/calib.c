/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cal: two-torque inertia (eq. 45-47), deceleration check, calibration table (eq. 48,
 * Fig. 24) and the correction of a requested inertia (§5.1). */
#include "tb/calib.h"

#include <math.h>
#include <string.h>

#include "tb/analysis.h"

int tb_cal_phase_fit(const struct tb_cal_series *s, double w_lo_rad_s, double w_hi_rad_s,
                     bool decel, double *scratch, struct tb_cal_phase *out)
{
  if (!s || !out || !s->t_s || !s->speed_rad_s || !(w_hi_rad_s > w_lo_rad_s) ||
      !isfinite(w_lo_rad_s) || !isfinite(w_hi_rad_s))
    return TB_EINVAL;
  size_t i0 = 0;
  /* Enter the window at its lower end on a rise, at its upper end on a fall. */
  while (i0 < s->n && (decel ? s->speed_rad_s[i0] > w_hi_rad_s : s->speed_rad_s[i0] < w_lo_rad_s))
    i0++;
  size_t i1 = i0;
  /* Leave it at the far end only: noise that crosses back over the near edge just after
   * entry does not end the phase. */
  while (i1 < s->n && (decel ? s->speed_rad_s[i1] >= w_lo_rad_s : s->speed_rad_s[i1] <= w_hi_rad_s))
    i1++;
  if (i1 - i0 < 3)
    return TB_ENOENT;
  struct tb_an_line line;
  int ret = tb_an_lsq_line(s->t_s, s->speed_rad_s, i0, i1, &line);
  if (ret != TB_OK)
    return ret;
  double torque = NAN;
  if (s->torque_nm) {
    ret = tb_an_mean(s->torque_nm, i0, i1, &torque);
    if (ret != TB_OK)
      return ret;
  }
  double accel_sw = NAN, torque_sw = NAN;
  if (scratch && s->torque_nm) {
    /* Weights α_i dt_i from a smooth derivative over the whole series (the window's edges
     * see real neighbours): Σ α dt ≈ Δω, Σ α² dt / Σ α dt = (1/Δω)∫α dω. */
    ret = tb_an_derivative(s->t_s, s->speed_rad_s, s->n, TB_CAL_SW_WINDOW_S, scratch);
    if (ret != TB_OK)
      return ret;
    double sw = 0.0, swa = 0.0, swt = 0.0;
    for (size_t i = i0; i < i1; i++) {
      double dt = i + 1 < s->n ? s->t_s[i + 1] - s->t_s[i] : s->t_s[i] - s->t_s[i - 1];
      double w = scratch[i] * dt;
      sw += w;
      swa += w * scratch[i];
      swt += w * s->torque_nm[i];
    }
    if (sw == 0.0)
      return TB_ERANGE;
    accel_sw = swa / sw;
    torque_sw = swt / sw;
  }
  *out = (struct tb_cal_phase){.accel_rad_s2 = line.slope,
                               .torque_nm = torque,
                               .accel_sw_rad_s2 = accel_sw,
                               .torque_sw_nm = torque_sw,
                               .t0_s = s->t_s[i0],
                               .t1_s = s->t_s[i1 - 1],
                               .rms_resid_rad_s = line.rms_resid,
                               .n = i1 - i0};
  return TB_OK;
}

int tb_cal_two_torque(const struct tb_cal_phase *p1, const struct tb_cal_phase *p2,
                      enum tb_cal_means means, double reference_kgm2, struct tb_cal_inertia *out)
{
  if (!p1 || !p2 || !out || (means != TB_CAL_TIME_MEANS && means != TB_CAL_SPEED_MEANS) ||
      (!isnan(reference_kgm2) && !(reference_kgm2 > 0.0)))
    return TB_EINVAL;
  bool sw = means == TB_CAL_SPEED_MEANS;
  double t1 = sw ? p1->torque_sw_nm : p1->torque_nm, t2 = sw ? p2->torque_sw_nm : p2->torque_nm;
  double a1 = sw ? p1->accel_sw_rad_s2 : p1->accel_rad_s2;
  double a2 = sw ? p2->accel_sw_rad_s2 : p2->accel_rad_s2;
  if (!isfinite(t1) || !isfinite(t2) || !isfinite(a1) || !isfinite(a2))
    return TB_EINVAL;
  double dt = t1 - t2, da = a1 - a2;
  if (dt == 0.0 || da == 0.0)
    return TB_ERANGE;
  double j = dt / da; /* eq. 47 */
  *out =
      (struct tb_cal_inertia){.inertia_kgm2 = j,
                              .resistance1_nm = t1 - j * a1,
                              .resistance2_nm = t2 - j * a2,
                              .reference_kgm2 = reference_kgm2,
                              .deviation = isnan(reference_kgm2) ? NAN : j / reference_kgm2 - 1.0};
  return TB_OK;
}

int tb_cal_decel_check(const struct tb_cal_series *coast, double w_lo_rad_s, double w_hi_rad_s,
                       size_t n_intervals, double inertia_kgm2, double tol_rel,
                       struct tb_cal_decel *out)
{
  if (!coast || !out || n_intervals == 0 || n_intervals > 8 || !(inertia_kgm2 > 0.0) ||
      !(tol_rel >= 0.0) || !(w_hi_rad_s > w_lo_rad_s))
    return TB_EINVAL;
  memset(out, 0, sizeof *out);
  double width = (w_hi_rad_s - w_lo_rad_s) / (double)n_intervals;
  double lo = INFINITY, hi = -INFINITY, sum = 0.0;
  for (size_t k = 0; k < n_intervals; k++) {
    /* Intervals from the top down: the order in which the coast passes them. */
    double top = w_hi_rad_s - (double)k * width;
    struct tb_cal_phase ph;
    int ret = tb_cal_phase_fit(coast, top - width, top, true, NULL, &ph);
    if (ret != TB_OK)
      return ret;
    out->accel_rad_s2[k] = ph.accel_rad_s2;
    lo = fmin(lo, ph.accel_rad_s2);
    hi = fmax(hi, ph.accel_rad_s2);
    sum += ph.accel_rad_s2;
  }
  out->n_intervals = n_intervals;
  out->mean_rad_s2 = sum / (double)n_intervals;
  if (out->mean_rad_s2 == 0.0)
    return TB_ERANGE;
  out->spread = (hi - lo) / fabs(out->mean_rad_s2);
  out->resistance_nm = -inertia_kgm2 * out->mean_rad_s2;
  out->steady = out->spread <= tol_rel;
  return TB_OK;
}

void tb_cal_table_init(struct tb_cal_table *t, const char *id, double basic_inertia_kgm2)
{
  if (!t)
    return;
  memset(t, 0, sizeof *t);
  if (id) {
    strncpy(t->id, id, sizeof t->id - 1);
  }
  t->basic_inertia_kgm2 = basic_inertia_kgm2;
}

static bool point_ok(double setpoint, double measured)
{
  return isfinite(setpoint) && isfinite(measured) && setpoint > 0.0 && measured > 0.0;
}

int tb_cal_table_add(struct tb_cal_table *t, double setpoint_kgm2, double measured_kgm2)
{
  if (!t || !point_ok(setpoint_kgm2, measured_kgm2))
    return TB_EINVAL;
  if (t->n >= TB_CAL_TABLE_MAX)
    return TB_ENOSPC;
  size_t i = 0;
  while (i < t->n && t->pt[i].setpoint_kgm2 < setpoint_kgm2)
    i++;
  if (i < t->n && t->pt[i].setpoint_kgm2 == setpoint_kgm2)
    return TB_EINVAL;
  if ((i > 0 && !(t->pt[i - 1].measured_kgm2 < measured_kgm2)) ||
      (i < t->n && !(measured_kgm2 < t->pt[i].measured_kgm2)))
    return TB_ERANGE;
  memmove(&t->pt[i + 1], &t->pt[i], (t->n - i) * sizeof t->pt[0]);
  t->pt[i] = (struct tb_cal_point){setpoint_kgm2, measured_kgm2};
  t->n++;
  return TB_OK;
}

int tb_cal_table_check(const struct tb_cal_table *t)
{
  if (!t || t->n > TB_CAL_TABLE_MAX || !(t->basic_inertia_kgm2 >= 0.0) || t->id[0] == '\0' ||
      memchr(t->id, '\0', sizeof t->id) == NULL)
    return TB_EINVAL;
  for (size_t i = 0; i < t->n; i++) {
    if (!point_ok(t->pt[i].setpoint_kgm2, t->pt[i].measured_kgm2))
      return TB_EINVAL;
    if (i > 0 && (!(t->pt[i - 1].setpoint_kgm2 < t->pt[i].setpoint_kgm2) ||
                  !(t->pt[i - 1].measured_kgm2 < t->pt[i].measured_kgm2)))
      return TB_EINVAL;
  }
  return TB_OK;
}

int tb_cal_table_deviation(const struct tb_cal_table *t, size_t i, double *deviation)
{
  if (!t || !deviation || i >= t->n)
    return TB_EINVAL;
  double ja_req = t->pt[i].setpoint_kgm2 - t->basic_inertia_kgm2;
  if (!(ja_req > 0.0))
    return TB_EINVAL;
  *deviation = (t->pt[i].measured_kgm2 - t->basic_inertia_kgm2) / ja_req - 1.0; /* eq. 48 */
  return TB_OK;
}

/* Linear interpolation of column y against column x (both increasing). */
static int interp(const struct tb_cal_table *t, bool inverse, double x, double *y)
{
  for (size_t i = 0; i + 1 < t->n; i++) {
    const struct tb_cal_point *a = &t->pt[i], *b = &t->pt[i + 1];
    double xa = inverse ? a->measured_kgm2 : a->setpoint_kgm2;
    double xb = inverse ? b->measured_kgm2 : b->setpoint_kgm2;
    double ya = inverse ? a->setpoint_kgm2 : a->measured_kgm2;
    double yb = inverse ? b->setpoint_kgm2 : b->measured_kgm2;
    if (x >= xa && x <= xb) {
      *y = ya + (yb - ya) * (x - xa) / (xb - xa);
      return TB_OK;
    }
  }
  return TB_ERANGE;
}

int tb_cal_table_simulated(const struct tb_cal_table *t, double setpoint_kgm2,
                           double *simulated_kgm2)
{
  if (!t || !simulated_kgm2 || t->n == 0 || !(setpoint_kgm2 > 0.0) || !isfinite(setpoint_kgm2))
    return TB_EINVAL;
  if (t->n == 1) {
    *simulated_kgm2 = setpoint_kgm2 * t->pt[0].measured_kgm2 / t->pt[0].setpoint_kgm2;
    return TB_OK;
  }
  return interp(t, false, setpoint_kgm2, simulated_kgm2);
}

int tb_cal_table_correct(const struct tb_cal_table *t, double requested_kgm2, double *input_kgm2)
{
  if (!t || !input_kgm2 || t->n == 0 || !(requested_kgm2 > 0.0) || !isfinite(requested_kgm2))
    return TB_EINVAL;
  if (t->n == 1) {
    *input_kgm2 = requested_kgm2 * t->pt[0].setpoint_kgm2 / t->pt[0].measured_kgm2;
    return TB_OK;
  }
  return interp(t, true, requested_kgm2, input_kgm2);
}
