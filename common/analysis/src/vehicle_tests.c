/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an: the paper's vehicle tests: load test (§5.2, Table 1), slope test (§5.3),
 * acceleration bands (§5.4, Table 2), gear shifts (§5.2), tracking and sampling checks. */
#include "tb/analysis.h"

#include <math.h>

/* Mean α over the samples [i0, i1): Δω/Δt between the first and the last sample's time, ω at
 * each edge from an LSQ line through the edge's 5 % of the samples (at least 2), evaluated at
 * the edge. The mean of α is this for any shape of α(t). A line's value at the end of its
 * stretch h is off by −(α'/2) h²/6; both edges are off alike, so only the change of α'
 * between them remains, Δα' h² / (12 T) (h = 0.2 s in a 4 s window of the §5.2 runs, where
 * α' goes from −0.014 to −0.065 rad/s³: 4e-5 rad/s², 5e-5 of α). For white speed noise σ at n
 * samples over T the result has a noise of about 2 √2 σ / (√(n/20) T), 3.6 times that of the LSQ
 * slope over the window. */
static int mean_accel(const double *t, const double *w, size_t i0, size_t i1, double *alpha)
{
  const size_t n = i1 - i0, m = n / 20 > 2 ? n / 20 : 2;
  struct tb_an_line a, b;
  int ret;
  if ((ret = tb_an_lsq_line(t, w, i0, i0 + m, &a)) < 0 ||
      (ret = tb_an_lsq_line(t, w, i1 - m, i1, &b)) < 0)
    return ret;
  const double ta = t[i0], tb = t[i1 - 1];
  const double wa = a.intercept + a.slope * (ta - a.x_ref);
  const double wb = b.intercept + b.slope * (tb - b.x_ref);
  *alpha = (wb - wa) / (tb - ta); /* tb > ta: the fits above need distinct times */
  return TB_OK;
}

int tb_an_load_test(const struct tb_an_series *s, double inertia_kgm2, struct tb_an_window w,
                    struct tb_an_load *out)
{
  if (!s || !out || !s->t_s || !s->speed_rad_s || !s->torque_meas_nm || !s->road_torque_nm ||
      !(inertia_kgm2 > 0.0) || !isfinite(inertia_kgm2))
    return TB_EINVAL;
  size_t i0, i1;
  int ret = tb_an_window_index(s->t_s, s->n, w, &i0, &i1);
  if (ret < 0)
    return ret;
  if (i1 - i0 < 2)
    return TB_ENOENT;
  struct tb_an_line fit;
  double alpha, road, meas;
  if ((ret = tb_an_lsq_line(s->t_s, s->speed_rad_s, i0, i1, &fit)) < 0 ||
      (ret = mean_accel(s->t_s, s->speed_rad_s, i0, i1, &alpha)) < 0 ||
      (ret = tb_an_mean(s->road_torque_nm, i0, i1, &road)) < 0 ||
      (ret = tb_an_mean(s->torque_meas_nm, i0, i1, &meas)) < 0)
    return ret;
  /* §5.2: T = J α + T_road (2723.6 × 0.63 + 4204 = 5928.03 Nm). The torques are means over
   * the window, so α must be the mean too: mean(J α + T_road) = J ᾱ + mean(T_road) for any
   * α(t). The LSQ slope is a mean of α weighted by 6 (t − t0)(t1 − t) / T³; it equals ᾱ
   * only while α is constant or linear in t, and against mean torques it reads a curved α(t)
   * as a load error (the §5.2 scenario in real time: α from 0.86 to 0.70 rad/s² in 9..13 s,
   * LSQ 0.819 against ᾱ 0.811, a deviation of 0.32 % where the bench was 0.01 % off). */
  const double t_th = inertia_kgm2 * alpha + road;
  out->accel_rad_s2 = alpha;
  out->accel_lsq_rad_s2 = fit.slope;
  out->inertia_kgm2 = inertia_kgm2;
  out->inertia_torque_nm = inertia_kgm2 * alpha;
  out->road_torque_nm = road;
  out->theoretical_torque_nm = t_th;
  out->measured_torque_nm = meas;
  out->n = i1 - i0;
  if (t_th == 0.0) {
    out->deviation = NAN;
    return TB_ERANGE;
  }
  out->deviation = fabs(meas - t_th) / fabs(t_th);
  return TB_OK;
}

int tb_an_slope_test(const struct tb_an_series *s, double inertia_kgm2,
                     const struct tb_an_window *windows, size_t n_windows,
                     struct tb_an_slope *per_window, struct tb_an_slope *total)
{
  if (!s || !windows || n_windows == 0 || !total || !s->t_s || !s->speed_rad_s ||
      !s->torque_meas_nm || !s->road_torque_nm || !(inertia_kgm2 >= 0.0))
    return TB_EINVAL;
  double sum_road = 0.0, sum_meas = 0.0, sum_inertia = 0.0, sum_dur = 0.0;
  size_t sum_n = 0;
  for (size_t k = 0; k < n_windows; k++) {
    size_t i0, i1;
    int ret = tb_an_window_index(s->t_s, s->n, windows[k], &i0, &i1);
    if (ret < 0)
      return ret;
    if (i1 - i0 < 2)
      return TB_ENOENT;
    double road, meas;
    if ((ret = tb_an_mean(s->road_torque_nm, i0, i1, &road)) < 0 ||
        (ret = tb_an_mean(s->torque_meas_nm, i0, i1, &meas)) < 0)
      return ret;
    const double dur = windows[k].t1_s - windows[k].t0_s;
    /* mean α over the area: Δω/Δt between the means of its first and last 1 % of samples.
     * mean(J_e α) is J_e times this for any shape of α(t) (the torque may ramp inside an
     * area), where an LSQ slope is right only for constant or linear α; averaging the ends
     * keeps encoder noise down. */
    const size_t m = (i1 - i0) / 100 > 0 ? (i1 - i0) / 100 : 1;
    double wa, wb, ta, tb;
    if ((ret = tb_an_mean(s->speed_rad_s, i0, i0 + m, &wa)) < 0 ||
        (ret = tb_an_mean(s->speed_rad_s, i1 - m, i1, &wb)) < 0 ||
        (ret = tb_an_mean(s->t_s, i0, i0 + m, &ta)) < 0 ||
        (ret = tb_an_mean(s->t_s, i1 - m, i1, &tb)) < 0)
      return ret;
    const double alpha = tb > ta ? (wb - wa) / (tb - ta) : 0.0;
    if (per_window) {
      struct tb_an_slope *r = &per_window[k];
      r->road_torque_nm = road;
      r->measured_torque_nm = meas;
      r->inertia_torque_nm = inertia_kgm2 * alpha;
      const double with_j = road + r->inertia_torque_nm;
      r->deviation = road != 0.0 ? fabs(meas - road) / fabs(road) : NAN;
      r->deviation_inertia = with_j != 0.0 ? fabs(meas - with_j) / fabs(with_j) : NAN;
      r->duration_s = dur;
      r->n = i1 - i0;
    }
    sum_road += road * dur;
    sum_meas += meas * dur;
    sum_inertia += inertia_kgm2 * alpha * dur;
    sum_dur += dur;
    sum_n += i1 - i0;
  }
  if (!(sum_dur > 0.0))
    return TB_ENOENT;
  total->road_torque_nm = sum_road / sum_dur;
  total->measured_torque_nm = sum_meas / sum_dur;
  total->inertia_torque_nm = sum_inertia / sum_dur;
  total->duration_s = sum_dur;
  total->n = sum_n;
  if (total->road_torque_nm == 0.0) {
    total->deviation = total->deviation_inertia = NAN;
    return TB_ERANGE;
  }
  /* §5.3: |11 573 − 11 528| / 11 528 = 0.39 % */
  total->deviation =
      fabs(total->measured_torque_nm - total->road_torque_nm) / fabs(total->road_torque_nm);
  const double with_j = total->road_torque_nm + total->inertia_torque_nm;
  total->deviation_inertia =
      with_j != 0.0 ? fabs(total->measured_torque_nm - with_j) / fabs(with_j) : NAN;
  return TB_OK;
}

static bool bad_geometry(double radius_m, double slip)
{
  return !(radius_m > 0.0) || !isfinite(radius_m) || !(slip >= 0.0) || !(slip < 1.0);
}

int tb_an_band(const struct tb_an_series *s, double sprocket_radius_m, double slip_ratio,
               struct tb_an_window w, struct tb_an_band *out)
{
  if (!s || !out || !s->t_s || !s->speed_rad_s || bad_geometry(sprocket_radius_m, slip_ratio))
    return TB_EINVAL;
  size_t i0, i1;
  int ret = tb_an_window_index(s->t_s, s->n, w, &i0, &i1);
  if (ret < 0)
    return ret;
  if (i1 - i0 < 2)
    return TB_ENOENT;
  /* eq. 5: v = ω R (1 − δ), in km/h */
  const double k = sprocket_radius_m * (1.0 - slip_ratio) * TB_AN_KMH_PER_M_S;
  double lo = INFINITY, hi = -INFINITY;
  for (size_t i = i0; i < i1; i++) {
    lo = fmin(lo, s->speed_rad_s[i] * k);
    hi = fmax(hi, s->speed_rad_s[i] * k);
  }
  struct tb_an_line fit;
  if ((ret = tb_an_lsq_line(s->t_s, s->speed_rad_s, i0, i1, &fit)) < 0)
    return ret;
  out->window = w;
  out->min_speed_kmh = lo;
  out->max_speed_kmh = hi;
  out->accel_time_s = w.t1_s - w.t0_s;
  /* Table 2: (9.08 − 3.32) km/h / 3.6 / 5.15 s = 0.31 m/s² */
  out->avg_accel_m_s2 =
      out->accel_time_s > 0.0 ? (hi - lo) / TB_AN_KMH_PER_M_S / out->accel_time_s : NAN;
  out->lsq_accel_m_s2 = fit.slope * k / TB_AN_KMH_PER_M_S;
  return TB_OK;
}

int tb_an_gear_shift(const struct tb_an_series *s, double sprocket_radius_m, double slip_ratio,
                     double t_shift_s, double t_end_s, double tol_kmh, struct tb_an_shift *out)
{
  if (!s || !out || !s->t_s || !s->speed_rad_s || !s->target_speed_rad_s ||
      bad_geometry(sprocket_radius_m, slip_ratio) || !(tol_kmh > 0.0))
    return TB_EINVAL;
  size_t i0, i1;
  struct tb_an_window w = {t_shift_s, t_end_s};
  int ret = tb_an_window_index(s->t_s, s->n, w, &i0, &i1);
  if (ret < 0)
    return ret;
  const double k = sprocket_radius_m * (1.0 - slip_ratio) * TB_AN_KMH_PER_M_S;
  double max_e = -1.0, t_max = t_shift_s;
  size_t last_out = SIZE_MAX;
  for (size_t i = i0; i < i1; i++) {
    double e = fabs(s->target_speed_rad_s[i] - s->speed_rad_s[i]) * k;
    if (e > max_e)
      max_e = e, t_max = s->t_s[i];
    if (e > tol_kmh)
      last_out = i;
  }
  out->t_shift_s = t_shift_s;
  out->max_error_kmh = max_e;
  out->t_max_error_s = t_max;
  if (last_out == SIZE_MAX) {
    out->converge_time_s = 0.0;
    out->converged = true;
  } else if (last_out + 1 >= i1) {
    out->converge_time_s = s->t_s[last_out] - t_shift_s;
    out->converged = false;
  } else {
    out->converge_time_s = s->t_s[last_out + 1] - t_shift_s;
    out->converged = true;
  }
  return TB_OK;
}

int tb_an_detect_shifts(const double *t_s, const double *target_accel_rad_s2, size_t n,
                        double accel_on, double decel_threshold, double min_gap_s, double *t_out,
                        size_t cap, size_t *count)
{
  if (!t_s || !target_accel_rad_s2 || !count || (cap > 0 && !t_out) || !(decel_threshold > 0.0) ||
      !(min_gap_s >= 0.0) || !isfinite(accel_on))
    return TB_EINVAL;
  size_t found = 0;
  bool armed = false;
  double last = -INFINITY;
  for (size_t i = 0; i < n; i++) {
    const double a = target_accel_rad_s2[i];
    if (a > accel_on)
      armed = true;
    else if (armed && a < -decel_threshold && t_s[i] - last >= min_gap_s) {
      if (found < cap)
        t_out[found] = t_s[i];
      found++;
      last = t_s[i];
      armed = false;
    }
  }
  *count = found;
  return found > cap ? TB_ENOSPC : TB_OK;
}

int tb_an_tracking(const struct tb_an_series *s, size_t i0, size_t i1, struct tb_an_tracking *out)
{
  if (!s || !out || !s->t_s || !s->speed_rad_s || !s->target_speed_rad_s || i1 > s->n)
    return TB_EINVAL;
  if (i1 <= i0)
    return TB_ENOENT;
  double sum = 0.0, sq = 0.0, mx = -1.0, t_mx = s->t_s[i0];
  for (size_t i = i0; i < i1; i++) {
    double e = s->target_speed_rad_s[i] - s->speed_rad_s[i];
    sum += e;
    sq += e * e;
    if (fabs(e) > mx)
      mx = fabs(e), t_mx = s->t_s[i];
  }
  const double n = (double)(i1 - i0);
  out->mean_rad_s = sum / n;
  out->rms_rad_s = sqrt(sq / n);
  out->max_abs_rad_s = mx;
  out->t_max_abs_s = t_mx;
  out->n = i1 - i0;
  return TB_OK;
}

int tb_an_sampling(const uint64_t *seq, const int64_t *t_ns, size_t n, double rate_hz,
                   struct tb_an_sampling *out)
{
  if (!seq || !t_ns || !out || n < 2 || !(rate_hz > 0.0) || !isfinite(rate_hz))
    return TB_EINVAL;
  *out = (struct tb_an_sampling){.count = n};
  for (size_t i = 1; i < n; i++) {
    if (seq[i] <= seq[i - 1])
      out->seq_disorder++;
    else if (seq[i] > seq[i - 1] + 1) {
      out->seq_gaps++;
      out->seq_missing += seq[i] - seq[i - 1] - 1;
    }
    if (t_ns[i] <= t_ns[i - 1])
      out->time_disorder++;
    double dt = (double)(t_ns[i] - t_ns[i - 1]) * 1e-9;
    if (dt > out->max_interval_s)
      out->max_interval_s = dt;
  }
  out->duration_s = (double)(t_ns[n - 1] - t_ns[0]) * 1e-9;
  out->expected = out->duration_s * rate_hz + 1.0;
  out->rate_hz = out->duration_s > 0.0 ? (double)(n - 1) / out->duration_s : 0.0;
  return TB_OK;
}
