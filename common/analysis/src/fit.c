/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an: least-squares lines, windows, the centred sliding-LSQ derivative, band detection. */
#include "tb/analysis.h"

#include <math.h>

int tb_an_mean(const double *y, size_t i0, size_t i1, double *out)
{
  if (!y || !out)
    return TB_EINVAL;
  if (i1 <= i0)
    return TB_ENOENT;
  double sum = 0.0;
  for (size_t i = i0; i < i1; i++)
    sum += y[i];
  *out = sum / (double)(i1 - i0);
  return TB_OK;
}

int tb_an_lsq_line(const double *x, const double *y, size_t i0, size_t i1, struct tb_an_line *out)
{
  if (!x || !y || !out || i1 < i0 + 2)
    return TB_EINVAL;
  double n = (double)(i1 - i0), mx = 0.0, my = 0.0;
  for (size_t i = i0; i < i1; i++) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = i0; i < i1; i++) {
    double dx = x[i] - mx;
    sxx += dx * dx;
    sxy += dx * (y[i] - my);
  }
  if (!(sxx > 0.0))
    return TB_EINVAL;
  double slope = sxy / sxx, ss = 0.0;
  for (size_t i = i0; i < i1; i++) {
    double r = y[i] - (my + slope * (x[i] - mx));
    ss += r * r;
  }
  out->slope = slope;
  out->intercept = my;
  out->x_ref = mx;
  out->rms_resid = sqrt(ss / n);
  out->n = i1 - i0;
  return TB_OK;
}

/* First index with t[i] >= v (n if none). */
static size_t lower_bound(const double *t, size_t n, double v)
{
  size_t lo = 0, hi = n;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (t[mid] < v)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

/* First index with t[i] > v (n if none). */
static size_t upper_bound(const double *t, size_t n, double v)
{
  size_t lo = 0, hi = n;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (t[mid] <= v)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

int tb_an_window_index(const double *t_s, size_t n, struct tb_an_window w, size_t *i0, size_t *i1)
{
  if (!t_s || !i0 || !i1 || !(w.t1_s >= w.t0_s))
    return TB_EINVAL;
  size_t a = lower_bound(t_s, n, w.t0_s), b = upper_bound(t_s, n, w.t1_s);
  if (b <= a)
    return TB_ENOENT;
  *i0 = a;
  *i1 = b;
  return TB_OK;
}

int tb_an_window_by_distance(const double *t_s, const double *distance_m, size_t n, double d0_m,
                             double d1_m, struct tb_an_window *out)
{
  if (!t_s || !distance_m || !out || !(d1_m >= d0_m))
    return TB_EINVAL;
  /* distance is non-decreasing, so the same binary searches apply */
  size_t a = lower_bound(distance_m, n, d0_m), b = upper_bound(distance_m, n, d1_m);
  if (a >= n || b == 0 || b <= a)
    return TB_ENOENT;
  out->t0_s = t_s[a];
  out->t1_s = t_s[b - 1];
  return TB_OK;
}

int tb_an_window_by_rise(const double *t_s, const double *y, size_t n, double t_from_s, double y_lo,
                         double y_hi, struct tb_an_window *out)
{
  if (!t_s || !y || !out || !(y_hi > y_lo))
    return TB_EINVAL;
  size_t i = lower_bound(t_s, n, t_from_s), hi = SIZE_MAX, lo = SIZE_MAX;
  for (; i < n; i++) {
    if (y[i] <= y_lo)
      lo = i;
    else if (y[i] >= y_hi && lo != SIZE_MAX) {
      hi = i;
      break;
    }
  }
  if (hi == SIZE_MAX)
    return TB_ENOENT;
  out->t0_s = t_s[lo];
  out->t1_s = t_s[hi];
  return TB_OK;
}

/* Running sums for the sliding least-squares slope, about a base point (tb, yb) that is
 * moved every few windows so that the sums stay small and lose no digits. */
struct sums {
  double s0, sx, sy, sxx, sxy, tb, yb;
};

static void sums_add(struct sums *s, double t, double y, double sign)
{
  double x = t - s->tb, v = y - s->yb;
  s->s0 += sign;
  s->sx += sign * x;
  s->sy += sign * v;
  s->sxx += sign * x * x;
  s->sxy += sign * x * v;
}

int tb_an_derivative(const double *t_s, const double *y, size_t n, double window_s, double *out)
{
  if (!t_s || !y || !out || n < 2 || !(window_s > 0.0) || !isfinite(window_s))
    return TB_EINVAL;
  /* half width, widened by a relative 1e-9 so that samples on a regular grid exactly at
   * ±h are taken on both sides despite rounding of the times (an uneven window would add
   * an error of half a sample step times the second derivative) */
  const double h = window_s / 2.0 * (1.0 + 1e-9);
  struct sums s = {.tb = t_s[0], .yb = y[0]};
  size_t lo = 0, hi = 0; /* the window is [lo, hi) */
  for (size_t i = 0; i < n; i++) {
    while (hi < n && t_s[hi] - t_s[i] <= h)
      sums_add(&s, t_s[hi], y[hi], 1.0), hi++;
    while (t_s[i] - t_s[lo] > h)
      sums_add(&s, t_s[lo], y[lo], -1.0), lo++;
    if (t_s[i] - s.tb > 8.0 * window_s) {
      /* rebase: recompute the sums from scratch about this sample */
      s = (struct sums){.tb = t_s[i], .yb = y[i]};
      for (size_t k = lo; k < hi; k++)
        sums_add(&s, t_s[k], y[k], 1.0);
    }
    double den = s.s0 * s.sxx - s.sx * s.sx;
    if (hi - lo >= 2 && den > 0.0) {
      out[i] = (s.s0 * s.sxy - s.sx * s.sy) / den;
    } else {
      /* window narrower than the sampling step: difference of the neighbours */
      size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
      out[i] = (y[b] - y[a]) / (t_s[b] - t_s[a]);
    }
  }
  return TB_OK;
}

/* Time where the slope crosses level between samples a and b (slope[a] and slope[b] on
 * either side of it), by linear interpolation. */
static double crossing(const double *t, const double *slope, size_t a, size_t b, double level)
{
  double d = slope[b] - slope[a];
  if (d == 0.0)
    return t[b];
  double f = (level - slope[a]) / d;
  if (f < 0.0)
    f = 0.0;
  if (f > 1.0)
    f = 1.0;
  return t[a] + f * (t[b] - t[a]);
}

int tb_an_detect_accel(const double *t_s, const double *y, size_t n,
                       const struct tb_an_detect_cfg *cfg, double *slope_buf,
                       struct tb_an_window *out, size_t cap, size_t *count)
{
  if (!t_s || !y || !cfg || !slope_buf || !count || (cap > 0 && !out) || n < 2 ||
      !(cfg->min_accel > 0.0) || !(cfg->min_duration_s >= 0.0) || !(cfg->steady_tol_rel >= 0.0))
    return TB_EINVAL;
  int ret = tb_an_derivative(t_s, y, n, cfg->fit_window_s, slope_buf);
  if (ret < 0)
    return ret;
  const double *sl = slope_buf;
  size_t found = 0, i = 0;
  while (i < n) {
    if (!(sl[i] > cfg->min_accel)) {
      i++;
      continue;
    }
    size_t j = i;
    while (j < n && sl[j] > cfg->min_accel)
      j++;
    /* the stretch is [i, j); its level a: mean of the samples at or above the mean */
    double m1 = 0.0;
    for (size_t k = i; k < j; k++)
      m1 += sl[k];
    m1 /= (double)(j - i);
    double a = 0.0;
    size_t na = 0;
    for (size_t k = i; k < j; k++)
      if (sl[k] >= m1)
        a += sl[k], na++;
    a /= (double)na;
    const double half = a / 2.0;
    /* edges: the first and last samples at or above a/2, grown or shrunk from [i, j) */
    size_t s = i, e = j - 1;
    while (s > 0 && sl[s - 1] >= half)
      s--;
    while (s < e && sl[s] < half)
      s++;
    while (e + 1 < n && sl[e + 1] >= half)
      e++;
    while (e > s && sl[e] < half)
      e--;
    struct tb_an_window w = {
        .t0_s = s > 0 ? crossing(t_s, sl, s - 1, s, half) : t_s[s],
        .t1_s = e + 1 < n ? crossing(t_s, sl, e, e + 1, half) : t_s[e],
    };
    if (cfg->steady_tol_rel > 0.0) {
      /* the longest run of samples with |slope − a| <= tol·a */
      size_t best_s = 0, best_len = 0, run_s = s;
      for (size_t k = s; k <= e + 1; k++) {
        bool in = k <= e && fabs(sl[k] - a) <= cfg->steady_tol_rel * a;
        if (!in) {
          if (k > run_s && k - run_s > best_len)
            best_s = run_s, best_len = k - run_s;
          run_s = k + 1;
        }
      }
      if (best_len < 2) {
        i = e + 1 > j ? e + 1 : j;
        continue;
      }
      w.t0_s = t_s[best_s];
      w.t1_s = t_s[best_s + best_len - 1];
    }
    if (w.t1_s - w.t0_s >= cfg->min_duration_s) {
      if (found < cap)
        out[found] = w;
      found++;
    }
    i = e + 1 > j ? e + 1 : j;
  }
  *count = found;
  return found > cap ? TB_ENOSPC : TB_OK;
}
