/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: picks the windows of each analysis (given or detected) and runs tb_analysis. */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"
#include "tb/svc.h"

static void skip(struct rep_results *res, enum rep_analysis a, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void skip(struct rep_results *res, enum rep_analysis a, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(res->reason[a], sizeof res->reason[a], fmt, ap);
  va_end(ap);
  res->state[a] = REP_SKIPPED;
  res->an_pass[a] = false;
}

static double pick(double option, double recorded)
{
  return isnan(option) ? recorded : option;
}

/* A user window that holds no samples is bad input: say what the run covers. */
static int check_window(const struct tb_store_series *v, const char *what, struct tb_an_window w,
                        char *err, size_t len)
{
  size_t i0, i1;
  if (tb_an_window_index(v->t_s, v->n, w, &i0, &i1) < 0 || i1 - i0 < 2)
    return tb_svc_fail(err, len, -1, "%s %g:%g s: fewer than 2 samples (the run covers 0..%.3f s)",
                       what, w.t0_s, w.t1_s, v->t_s[v->n - 1]);
  return 0;
}

static void sampling(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res)
{
  res->sampling_pass = true;
  for (int s = 0; s < 2; s++) {
    const struct tb_store_series *x = &r->side[s];
    res->sampling_ok[s] = false;
    if (x->n < 2)
      continue;
    double rate = pick(o->rate_hz, r->rate_hz[s]);
    if (tb_an_sampling(x->seq, x->t_mono_ns, x->n, isnan(rate) ? 1.0 : rate, &res->sampling[s]) < 0)
      continue;
    struct tb_an_sampling *sm = &res->sampling[s];
    if (isnan(rate))
      sm->expected = NAN; /* no nominal rate known: only continuity is checked */
    /* A lock-step run (simulated bench) is not paced by the wall clock: its station time
     * is its cycle count, so only continuity can be judged, not the rate. */
    res->sampling_lockstep[s] = r->lockstep[s];
    if (res->sampling_lockstep[s])
      sm->expected = NAN;
    res->sampling_ok[s] = true;
    /* every cycle is numbered: no hole, no disorder; count against duration × rate within
     * --max-rate-error-pct (0.1 %: the clock-rate difference between the nominal and the
     * station's clock; periods the station missed, its overruns, count against it) */
    bool ok = sm->seq_missing == 0 && sm->seq_disorder == 0 && sm->time_disorder == 0 &&
              r->gap_rows[s] == 0;
    if (!isnan(sm->expected))
      ok =
          ok && fabs((double)sm->count - sm->expected) <= fmax(2.0, o->max_rate_dev * sm->expected);
    res->sampling_pass = res->sampling_pass && ok;
  }
}

/* Both stations must describe one vehicle (issue 16): a run whose sides diverged (one side
 * 244.9 m, the other 570.5 m) must not pass on the average of the two. */
static void sides_check(const struct rep_run *r, struct rep_results *res)
{
  const struct tb_store_series *a = &r->side[0], *b = &r->side[1];
  struct tb_an_sides_limits lim;
  tb_an_sides_limits_default(&lim);
  res->sides_checked =
      r->n_sides == 2 && tb_an_sides_agree(a->seq, a->distance_m, a->n, b->seq, b->distance_m, b->n,
                                           &lim, &res->sides) == TB_OK;
}

static int load_test(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                     double *scratch, char *err, size_t len)
{
  const struct tb_store_series *v = &r->veh;
  struct tb_an_series sv;
  rep_series_view(v, &sv);
  if (isnan(res->inertia_kgm2))
    return tb_svc_fail(err, len, -1,
                       "run '%s' has no recorded vehicle parameters: give --inertia-kgm2",
                       r->run_id);
  struct tb_an_window w = o->load_window;
  if (o->have_load_window) {
    if (check_window(v, "--load-window", w, err, len) < 0)
      return -1;
  } else {
    /* the paper's window: uniform acceleration in a fixed gear (Figure 29b) */
    struct tb_an_detect_cfg cfg = {.fit_window_s = o->fit_window_s,
                                   .min_accel = o->min_accel,
                                   .min_duration_s = o->min_band_s,
                                   .steady_tol_rel = 0.05};
    struct tb_an_window found[REP_MAX_WINDOWS];
    size_t count = 0;
    int ret = tb_an_detect_accel(v->t_s, v->speed_meas_rad_s, v->n, &cfg, scratch, found,
                                 REP_MAX_WINDOWS, &count);
    if ((ret < 0 && ret != TB_ENOSPC) || count == 0) {
      skip(res, REP_LOAD_TEST, "no steady acceleration of %g s or more found; give --load-window",
           o->min_band_s);
      return 0;
    }
    size_t best = 0;
    for (size_t i = 1; i < count && i < REP_MAX_WINDOWS; i++)
      if (found[i].t1_s - found[i].t0_s > found[best].t1_s - found[best].t0_s)
        best = i;
    w = found[best];
  }
  res->load_w = w;
  double j_veh = res->inertia_kgm2;
  if (r->n_sides == 1)
    j_veh *= r->side[0].n ? res->left_share : 1.0 - res->left_share;
  int ret = tb_an_load_test(&sv, j_veh, w, &res->load);
  if (ret == TB_ERANGE) {
    skip(res, REP_LOAD_TEST, "theoretical torque is 0 in %.3f..%.3f s", w.t0_s, w.t1_s);
    return 0;
  }
  if (ret < 0) {
    skip(res, REP_LOAD_TEST, "window %.3f..%.3f s: %s", w.t0_s, w.t1_s, tb_strerror(ret));
    return 0;
  }
  for (int s = 0; s < 2; s++) {
    struct tb_an_series ss;
    rep_series_view(&r->side[s], &ss);
    double share = s == 0 ? res->left_share : 1.0 - res->left_share;
    res->load_side_ok[s] =
        r->side[s].n >= 2 && share > 0.0 &&
        tb_an_load_test(&ss, res->inertia_kgm2 * share, w, &res->load_side[s]) == TB_OK;
  }
  res->state[REP_LOAD_TEST] = REP_DONE;
  res->an_pass[REP_LOAD_TEST] = res->load.deviation <= o->max_load_dev;
  return 0;
}

/* Default slope-test areas: stretches where the grade under the centroid and the body
 * inclination are both constant and the grade is not 0 (the inclination settles only once
 * the whole track contact is on the new grade), 0.5 s trimmed at each end (the adjustment
 * area after a change of slope, §5.3). */
static size_t grade_stretches(const struct tb_store_series *v, struct tb_an_window *out, size_t cap)
{
  const double trim = 0.5, min_grade = 0.005;
  size_t n = 0, i = 0;
  while (i < v->n && n < cap) {
    size_t j = i + 1;
    while (j < v->n && fabs(v->grade_rad[j] - v->grade_rad[i]) < 1e-9 &&
           fabs(v->inclination_rad[j] - v->inclination_rad[i]) < 1e-9)
      j++;
    double t0 = v->t_s[i] + trim, t1 = v->t_s[j - 1] - trim;
    if (fabs(v->grade_rad[i]) >= min_grade && t1 - t0 >= 1.0)
      out[n++] = (struct tb_an_window){t0, t1};
    i = j;
  }
  return n;
}

static int slope_test(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                      char *err, size_t len)
{
  const struct tb_store_series *v = &r->veh;
  if (isnan(res->inertia_kgm2))
    return tb_svc_fail(err, len, -1,
                       "run '%s' has no recorded vehicle parameters: give --inertia-kgm2",
                       r->run_id);
  size_t n = 0;
  for (size_t i = 0; i < o->n_slope_t; i++) {
    if (check_window(v, "--slope-window", o->slope_t[i], err, len) < 0)
      return -1;
    res->slope_w[n++] = o->slope_t[i];
  }
  for (size_t i = 0; i < o->n_slope_d && n < REP_MAX_WINDOWS; i++) {
    struct tb_an_window w;
    if (tb_an_window_by_distance(v->t_s, v->distance_m, v->n, o->slope_d[i][0], o->slope_d[i][1],
                                 &w) < 0 ||
        check_window(v, "--slope-distance", w, err, len) < 0)
      return tb_svc_fail(
          err, len, -1,
          "slope-test area %g:%g m (--slope-distance or the scenario): not covered (the "
          "run covers %.1f..%.1f m)",
          o->slope_d[i][0], o->slope_d[i][1], v->distance_m[0], v->distance_m[v->n - 1]);
    res->slope_w[n++] = w;
  }
  if (n == 0)
    n = grade_stretches(v, res->slope_w, REP_MAX_WINDOWS);
  if (n == 0) {
    skip(res, REP_SLOPE_TEST, "no stretch of constant grade of 2 s or more; give --slope-window");
    return 0;
  }
  res->n_slope = n;
  double j = res->inertia_kgm2;
  if (r->n_sides == 1)
    j *= r->side[0].n ? res->left_share : 1.0 - res->left_share;
  struct tb_an_series sv;
  rep_series_view(v, &sv);
  int ret = tb_an_slope_test(&sv, j, res->slope_w, n, res->slope, &res->slope_total);
  if (ret < 0) {
    skip(res, REP_SLOPE_TEST, "%s", ret == TB_ERANGE ? "mean road torque is 0" : tb_strerror(ret));
    return 0;
  }
  res->state[REP_SLOPE_TEST] = REP_DONE;
  /* judged against T_road + J_e α: the paper's form (road alone) is printed too, and the
   * two agree at steady speed, but only the first is the bench's error while the speed
   * changes (an ideal bench fails the paper's form when it accelerates) */
  res->an_pass[REP_SLOPE_TEST] = res->slope_total.deviation_inertia <= o->max_slope_dev;
  return 0;
}

static int bands(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                 double *scratch, char *err, size_t len)
{
  const struct tb_store_series *v = &r->veh;
  if (isnan(res->radius_m) || isnan(res->slip))
    return tb_svc_fail(err, len, -1,
                       "run '%s' has no recorded sprocket radius / slip: give --radius-m, --slip",
                       r->run_id);
  struct tb_an_window w[REP_MAX_WINDOWS];
  size_t n = 0;
  for (size_t i = 0; i < REP_MAX_WINDOWS; i++)
    res->band_expected_time[i] = res->band_expected_accel[i] = NAN;
  for (size_t i = 0; i < o->n_band_t; i++) {
    if (check_window(v, "--band-window", o->band_t[i], err, len) < 0)
      return -1;
    w[n++] = o->band_t[i];
  }
  double t_from = 0.0;
  for (size_t i = 0; i < o->n_band_v && n < REP_MAX_WINDOWS; i++) {
    const struct rep_speed_band *b = &o->band_v[i];
    struct tb_an_window x;
    if (tb_an_window_by_rise(v->t_s, v->speed_meas_rad_s, v->n, t_from,
                             b->min_kmh / res->kmh_per_rad_s, b->max_kmh / res->kmh_per_rad_s,
                             &x) < 0) {
      skip(res, REP_BANDS, "the speed never rises from %g to %g km/h (after %.3f s)", b->min_kmh,
           b->max_kmh, t_from);
      return 0;
    }
    t_from = x.t1_s;
    res->band_expected_time[n] = b->expected_time_s;
    res->band_expected_accel[n] = b->expected_accel_m_s2;
    w[n++] = x;
  }
  if (n == 0) {
    struct tb_an_detect_cfg cfg = {.fit_window_s = o->fit_window_s,
                                   .min_accel = o->min_accel,
                                   .min_duration_s = o->min_band_s};
    int ret = tb_an_detect_accel(v->t_s, v->speed_meas_rad_s, v->n, &cfg, scratch, w,
                                 REP_MAX_WINDOWS, &n);
    if (ret < 0 && ret != TB_ENOSPC)
      n = 0;
    if (n > REP_MAX_WINDOWS)
      n = REP_MAX_WINDOWS;
  }
  if (n == 0) {
    skip(res, REP_BANDS, "no acceleration of %g s or more found", o->min_band_s);
    return 0;
  }
  struct tb_an_series sv;
  rep_series_view(v, &sv);
  bool pass = true;
  for (size_t i = 0; i < n; i++) {
    int ret = tb_an_band(&sv, res->radius_m, res->slip, w[i], &res->band[i]);
    if (ret < 0) {
      skip(res, REP_BANDS, "band %zu: %s", i + 1, tb_strerror(ret));
      return 0;
    }
    double et = res->band_expected_time[i], ea = res->band_expected_accel[i];
    if (!isnan(et) && fabs(res->band[i].accel_time_s - et) > o->max_band_time_dev * et)
      pass = false;
    if (!isnan(ea) && fabs(res->band[i].avg_accel_m_s2 - ea) > o->max_band_accel_dev * ea)
      pass = false;
  }
  res->n_bands = n;
  res->state[REP_BANDS] = REP_DONE;
  res->an_pass[REP_BANDS] = pass;
  return 0;
}

static int gear_shift(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                      char *err, size_t len)
{
  const struct tb_store_series *v = &r->veh;
  if (isnan(res->radius_m) || isnan(res->slip))
    return tb_svc_fail(err, len, -1,
                       "run '%s' has no recorded sprocket radius / slip: give --radius-m, --slip",
                       r->run_id);
  struct tb_an_window w[REP_MAX_WINDOWS];
  size_t n = 0;
  const double t_end = v->t_s[v->n - 1];
  for (size_t i = 0; i < o->n_shift; i++) {
    w[n] = o->shift[i];
    if (isnan(w[n].t1_s))
      w[n].t1_s = fmin(w[n].t0_s + o->shift_window_s, t_end);
    if (check_window(v, "--shift", w[n], err, len) < 0)
      return -1;
    n++;
  }
  if (n == 0) {
    double t[REP_MAX_WINDOWS];
    size_t found = 0;
    int ret = tb_an_detect_shifts(v->t_s, v->target_accel_rad_s2, v->n, o->min_accel, o->min_accel,
                                  1.0, t, REP_MAX_WINDOWS, &found);
    if (ret < 0 && ret != TB_ENOSPC)
      found = 0;
    if (found > REP_MAX_WINDOWS)
      found = REP_MAX_WINDOWS;
    for (size_t i = 0; i < found; i++) {
      /* judged until the next shift, shift_window_s, or the end of its range */
      double end = fmin(t[i] + o->shift_window_s, t_end);
      if (i + 1 < found)
        end = fmin(end, t[i + 1]);
      bool keep = o->n_shift_range == 0;
      for (size_t k = 0; k < o->n_shift_range; k++)
        if (t[i] >= o->shift_range[k].t0_s && t[i] <= o->shift_range[k].t1_s) {
          keep = true;
          end = fmin(end, o->shift_range[k].t1_s);
        }
      if (keep)
        w[n++] = (struct tb_an_window){t[i], end};
    }
  }
  if (n == 0) {
    skip(res, REP_GEAR_SHIFT, "no gear shift found (target deceleration after acceleration%s)",
         o->n_shift_range ? " in the given ranges" : "");
    return 0;
  }
  struct tb_an_series sv;
  rep_series_view(v, &sv);
  bool pass = true;
  res->shift_max_kmh = 0.0;
  res->shift_max_settle_s = 0.0;
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    if (tb_an_gear_shift(&sv, res->radius_m, res->slip, w[i].t0_s, w[i].t1_s, o->shift_tol_kmh,
                         &res->shift[k]) < 0)
      continue;
    res->shift_w[k] = w[i];
    const struct tb_an_shift *s = &res->shift[k++];
    res->shift_max_kmh = fmax(res->shift_max_kmh, s->max_error_kmh);
    res->shift_max_settle_s = fmax(res->shift_max_settle_s, s->converge_time_s);
    if (s->max_error_kmh > o->max_shift_kmh)
      pass = false;
    if (isfinite(o->max_shift_settle_s) &&
        (!s->converged || s->converge_time_s > o->max_shift_settle_s))
      pass = false;
  }
  res->n_shifts = k;
  if (k == 0) {
    skip(res, REP_GEAR_SHIFT, "no shift window holds samples");
    return 0;
  }
  res->state[REP_GEAR_SHIFT] = REP_DONE;
  res->an_pass[REP_GEAR_SHIFT] = pass;
  return 0;
}

static int response(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                    double *alpha, char *err, size_t len)
{
  const struct tb_store_series *v = &r->veh;
  if (tb_an_derivative(v->t_s, v->speed_meas_rad_s, v->n, o->resp_fit_window_s, alpha) < 0)
    return tb_svc_fail(err, len, -1, "cannot differentiate the measured speed");
  bool pass = true;
  /* step test (§4.4, Figure 25) */
  double t_step = o->step_time_s, size = NAN;
  if (isnan(t_step)) {
    if (tb_an_find_step(v->t_s, v->target_speed_rad_s, v->n, &t_step, &size) < 0 ||
        fabs(size) < o->step_min_rad_s)
      t_step = NAN;
  } else if (t_step > v->t_s[v->n - 1]) {
    return tb_svc_fail(err, len, -1, "--step-time %g s: after the run's end (%.3f s)", t_step,
                       v->t_s[v->n - 1]);
  }
  if (!isnan(t_step)) {
    size_t i0, i1;
    struct tb_an_window w = {fmax(0.0, t_step - 0.1), t_step + o->step_window_s};
    if (tb_an_window_index(v->t_s, v->n, w, &i0, &i1) == TB_OK && i1 - i0 >= 4) {
      res->have_step = true;
      res->step_t_s = t_step;
      res->step_size = size;
      const double *t = v->t_s + i0, *a = alpha + i0;
      size_t m = i1 - i0;
      double fin = 0.0;
      if (tb_an_tail_mean(t, a, m, 0.2 * o->step_window_s, &fin) < 0)
        fin = a[m - 1];
      res->step_final = fin;
      /* band: 10 % of the final value (40 CFR 1066.245), but at least 10 % of the largest
       * excursion, so that a final acceleration of 0 still has a band */
      double peak = 0.0;
      for (size_t i = 0; i < m; i++)
        if (t[i] >= t_step)
          peak = fmax(peak, fabs(a[i] - fin));
      int ret = tb_an_settling_time(t, a, m, t_step, fin, 0.10, 0.10 * peak, &res->step_settle_s,
                                    &res->step_respond_s);
      res->step_settled = ret == TB_OK;
      if (ret != TB_OK && ret != TB_ETIMEDOUT)
        res->have_step = false;
      else if (!res->step_settled || res->step_settle_s > o->max_settle_s)
        pass = false;
    }
  }
  /* RMS of α_r − α_t over the run: noise of the differentiator plus the bench's real
   * acceleration error; when it is large against 1 % of α_t the 1 % rule measures noise */
  {
    struct tb_an_series e = {.n = v->n,
                             .t_s = v->t_s,
                             .speed_rad_s = alpha,
                             .target_speed_rad_s = v->target_accel_rad_s2};
    struct tb_an_tracking tr;
    res->accel_err_rms = tb_an_tracking(&e, 0, v->n, &tr) == TB_OK ? tr.rms_rad_s : NAN;
  }
  /* continuous test (§4.4, Figures 26 and 27) */
  res->hist_bin_s = o->hist_bin_s;
  struct tb_an_resp_cfg cfg = {.tol_rel = o->resp_tol,
                               .event_delta = o->event_delta,
                               .min_accel = o->min_accel,
                               .max_time_s = o->resp_max_s,
                               .hist_bin_s = o->hist_bin_s};
  if (tb_an_response_continuous(v->t_s, alpha, v->target_accel_rad_s2, v->n, &cfg, NULL, 0,
                                res->hist, REP_HIST_BINS, &res->cont) < 0)
    return tb_svc_fail(err, len, -1, "continuous response test: bad settings");
  /* resolved events within the limit; unresolved ones (the target was held but never met)
   * at most max_unresolved of the events that were not superseded */
  const size_t judged = res->cont.events - res->cont.superseded - res->cont.truncated;
  const size_t resolved = judged - res->cont.unresolved;
  if (judged > 0 && ((double)res->cont.unresolved > o->max_unresolved * (double)judged ||
                     (resolved > 0 && !(res->cont.max_s <= o->max_resp_s))))
    pass = false;
  if (!res->have_step && judged == 0) {
    skip(res, REP_RESPONSE, "no target step of %g rad/s and no change of target acceleration",
         o->step_min_rad_s);
    return 0;
  }
  res->state[REP_RESPONSE] = REP_DONE;
  res->an_pass[REP_RESPONSE] = pass;
  return 0;
}

int rep_analyze(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                char *err, size_t len)
{
  memset(res, 0, sizeof *res);
  res->inertia_kgm2 = pick(o->inertia_kgm2, r->info.equivalent_inertia_kgm2);
  res->radius_m = pick(o->radius_m, r->info.sprocket_radius_m);
  res->slip = pick(o->slip, r->info.slip_ratio);
  res->left_share = pick(o->left_share, r->info.left_share);
  if (isnan(res->left_share))
    res->left_share = 0.5;
  res->kmh_per_rad_s = res->radius_m * (1.0 - res->slip) * TB_AN_KMH_PER_M_S;
  if (r->n_sides == 1)
    snprintf(res->note, sizeof res->note,
             "only the %s side is recorded: vehicle totals are that side's, with its share of J_e",
             r->side[0].n ? "left" : "right");

  sampling(o, r, res);
  sides_check(r, res);
  struct tb_an_series sv;
  rep_series_view(&r->veh, &sv);
  if (tb_an_tracking(&sv, 0, r->veh.n, &res->tracking) < 0)
    return tb_svc_fail(err, len, -1, "no samples to compare");

  double *scratch = malloc(r->veh.n * sizeof(double));
  if (!scratch)
    return tb_svc_fail(err, len, -1, "out of memory");
  int ret = 0;
  if (o->want[REP_LOAD_TEST] && (ret = load_test(o, r, res, scratch, err, len)) < 0)
    goto out;
  if (o->want[REP_SLOPE_TEST] && (ret = slope_test(o, r, res, err, len)) < 0)
    goto out;
  if (o->want[REP_BANDS] && (ret = bands(o, r, res, scratch, err, len)) < 0)
    goto out;
  if (o->want[REP_GEAR_SHIFT] && (ret = gear_shift(o, r, res, err, len)) < 0)
    goto out;
  if (o->want[REP_RESPONSE] && (ret = response(o, r, res, scratch, err, len)) < 0)
    goto out;
  rep_truth_analyze(o, r, res);
  rep_command_analyze(o, r, res);
  res->pass = res->sampling_pass && (!res->sides_checked || res->sides.agree);
  if (res->truth.evaluated && !res->truth.pass)
    res->pass = false;
  if (res->command.evaluated && !res->command.pass && o->command_verdict_fail)
    res->pass = false;
  for (int a = 0; a < REP_N_ANALYSES; a++) {
    if (res->state[a] == REP_DONE && !res->an_pass[a])
      res->pass = false;
    if (res->state[a] == REP_SKIPPED && o->explicit_analysis)
      res->pass = false;
  }
out:
  free(scratch);
  return ret;
}
