/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an: response time of the inertia simulation (§4.4 step and continuous tests,
 * 40 CFR 1066.245 settling time). */
#include "tb/analysis.h"

#include <math.h>

int tb_an_tail_mean(const double *t_s, const double *y, size_t n, double tail_s, double *out)
{
  if (!t_s || !y || !out || !(tail_s >= 0.0))
    return TB_EINVAL;
  if (n == 0)
    return TB_ENOENT;
  size_t i0 = n - 1;
  while (i0 > 0 && t_s[i0 - 1] >= t_s[n - 1] - tail_s)
    i0--;
  return tb_an_mean(y, i0, n, out);
}

int tb_an_find_step(const double *t_s, const double *y, size_t n, double *t_step_s, double *size)
{
  if (!t_s || !y || !t_step_s || n < 2)
    return TB_EINVAL;
  size_t best = 1;
  for (size_t i = 2; i < n; i++)
    if (fabs(y[i] - y[i - 1]) > fabs(y[best] - y[best - 1]))
      best = i;
  *t_step_s = t_s[best];
  if (size)
    *size = y[best] - y[best - 1];
  return TB_OK;
}

int tb_an_settling_time(const double *t_s, const double *y, size_t n, double t_step_s,
                        double y_final, double band_rel, double band_abs, double *t_settle_s,
                        double *t_respond_s)
{
  if (!t_s || !y || !t_settle_s || !(band_rel >= 0.0) || !(band_abs >= 0.0) || !isfinite(y_final))
    return TB_EINVAL;
  const double band = fmax(band_rel * fabs(y_final), band_abs);
  if (!(band > 0.0))
    return TB_ERANGE;
  size_t i_s = 0;
  while (i_s < n && t_s[i_s] < t_step_s)
    i_s++;
  if (i_s >= n)
    return TB_ENOENT;
  /* the value before the step: the last sample before it, else the first one */
  const double y0 = i_s > 0 ? y[i_s - 1] : y[i_s];
  if (t_respond_s) {
    *t_respond_s = NAN;
    for (size_t i = i_s; i < n; i++)
      if (fabs(y[i] - y0) > band) {
        *t_respond_s = t_s[i] - t_step_s;
        break;
      }
  }
  size_t last_out = SIZE_MAX;
  for (size_t i = i_s; i < n; i++)
    if (fabs(y[i] - y_final) > band)
      last_out = i;
  if (last_out == SIZE_MAX) {
    *t_settle_s = 0.0;
    return TB_OK;
  }
  if (last_out + 1 >= n) {
    *t_settle_s = t_s[last_out] - t_step_s;
    return TB_ETIMEDOUT;
  }
  *t_settle_s = t_s[last_out + 1] - t_step_s;
  return TB_OK;
}

int tb_an_response_continuous(const double *t_s, const double *accel_meas_rad_s2,
                              const double *accel_target_rad_s2, size_t n,
                              const struct tb_an_resp_cfg *cfg, struct tb_an_resp_event *events_out,
                              size_t cap_events, uint32_t *hist, size_t n_bins,
                              struct tb_an_resp *out)
{
  if (!t_s || !accel_meas_rad_s2 || !accel_target_rad_s2 || !cfg || !out || (n_bins > 0 && !hist) ||
      (cap_events > 0 && !events_out) || !(cfg->tol_rel > 0.0) || !(cfg->event_delta > 0.0) ||
      !(cfg->min_accel >= 0.0) || !(cfg->max_time_s > 0.0) || !(cfg->hist_bin_s > 0.0))
    return TB_EINVAL;
  const double *ar = accel_meas_rad_s2, *at = accel_target_rad_s2;
  for (size_t k = 0; k < n_bins; k++)
    hist[k] = 0;
  *out = (struct tb_an_resp){0};
  double sum = 0.0;
  size_t resolved = 0;
  double ref = n > 0 ? at[0] : 0.0;
  for (size_t i = 1; i < n; i++) {
    if (!(fabs(at[i] - ref) > cfg->event_delta))
      continue;
    /* an event at t0 = t[i]: the target α_t(t0) is held while α_r approaches it */
    ref = at[i];
    const double target = at[i], t0 = t_s[i];
    if (fabs(target) < cfg->min_accel)
      continue;
    out->events++;
    double tau = NAN, e_prev = ar[i] - target;
    /* α_r approaches α_t(t0) from below (+1) or above (−1) */
    const double dir = target > ar[i] ? 1.0 : -1.0;
    bool superseded = false;
    size_t k = i;
    for (; k < n && t_s[k] - t0 <= cfg->max_time_s; k++) {
      const double e = ar[k] - target;
      /* Figure 26: |α_r − α_t| / |α_r| < 1 %, or α_r passed α_t between two samples */
      if (fabs(e) < cfg->tol_rel * fabs(ar[k]) || (k > i && (e > 0.0) != (e_prev > 0.0))) {
        tau = t_s[k] - t0;
        break;
      }
      /* the target turned back towards α_r by more than event_delta (α_t(t0) was a peak):
       * this event will not be reached and a new one starts here */
      if (dir * (at[k] - target) < -cfg->event_delta) {
        superseded = true;
        break;
      }
      e_prev = e;
    }
    /* the data ended before the event was resolved or max_time_s had passed */
    const bool truncated = !superseded && isnan(tau) && k >= n;
    if (out->events <= cap_events)
      events_out[out->events - 1] =
          (struct tb_an_resp_event){t0, target, tau, superseded, truncated};
    if (truncated) {
      out->truncated++;
      break;
    }
    if (superseded) {
      out->superseded++;
      i = k - 1; /* k > i: the loop's i++ makes k the next event's start */
      continue;
    }
    if (isnan(tau)) {
      out->unresolved++;
    } else {
      resolved++;
      sum += tau;
      if (tau > out->max_s)
        out->max_s = tau;
      if (n_bins > 0) {
        double b = floor(tau / cfg->hist_bin_s);
        size_t bin = b >= (double)(n_bins - 1) ? n_bins - 1 : (size_t)b;
        hist[bin]++;
      }
    }
    i = k; /* the next event only after this one ended */
  }
  out->mean_s = resolved > 0 ? sum / (double)resolved : NAN;
  if (resolved == 0)
    out->max_s = NAN;
  return TB_OK;
}
