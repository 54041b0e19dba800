/* SPDX-License-Identifier: Apache-2.0 */
/* Slope profile: segment lookup and the hull inclination over grade breaks (paper Fig. 2-4). */
#include "tb/vehicle.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

int tb_veh_profile_init(struct tb_veh_profile *p, const struct tb_veh_segment *seg, size_t n,
                        char *msg, size_t len)
{
  if (!p || !seg)
    return TB_EINVAL;
  int ret = tb_veh_check(msg, len, "segments (count)", (double)n, 1, TB_VEH_MAX_SEGMENTS);
  if (ret < 0)
    return ret;
  for (size_t i = 0; i < n; i++) {
    if ((ret = tb_veh_check_at(msg, len, "segments", i, "length_m", seg[i].length_m, 0.01, 1e6)) <
            0 ||
        (ret = tb_veh_check_at(msg, len, "segments", i, "grade_rad", seg[i].grade_rad, -M_PI / 3,
                               M_PI / 3)) < 0)
      return ret;
  }
  p->n = n;
  memcpy(p->seg, seg, n * sizeof(*seg));
  p->start_m[0] = p->x_m[0] = p->y_m[0] = 0.0;
  for (size_t i = 1; i < n; i++) {
    p->start_m[i] = p->start_m[i - 1] + seg[i - 1].length_m;
    p->x_m[i] = p->x_m[i - 1] + seg[i - 1].length_m * cos(seg[i - 1].grade_rad);
    p->y_m[i] = p->y_m[i - 1] + seg[i - 1].length_m * sin(seg[i - 1].grade_rad);
  }
  return TB_OK;
}

int tb_veh_profile_check(const struct tb_veh_profile *p, double contact_length_m, char *msg,
                         size_t len)
{
  if (!p)
    return TB_EINVAL;
  for (size_t i = 1; i + 1 < p->n; i++) {
    int ret = tb_veh_check_at(msg, len, "segments", i, "length_m", p->seg[i].length_m,
                              contact_length_m, 1e6);
    if (ret < 0) {
      if (msg && len > 0) {
        size_t k = strlen(msg);
        snprintf(msg + k, len - k, "; inner segments must be at least the contact length");
      }
      return ret;
    }
  }
  return TB_OK;
}

/* start_m[i] <= s < start_m[i+1], with segment 0 open backwards and n-1 forwards. */
static int contains(const struct tb_veh_profile *p, size_t i, double s)
{
  return (i == 0 || p->start_m[i] <= s) && (i + 1 == p->n || s < p->start_m[i + 1]);
}

size_t tb_veh_profile_find(const struct tb_veh_profile *p, double s_m, size_t *hint)
{
  if (hint && *hint < p->n) {
    size_t h = *hint;
    if (contains(p, h, s_m))
      return h;
    /* A vehicle moves into the neighbouring segment far more often than it jumps. */
    if (h + 1 < p->n && contains(p, h + 1, s_m))
      return *hint = h + 1;
    if (h > 0 && contains(p, h - 1, s_m))
      return *hint = h - 1;
  }
  /* Binary search for the last start <= s. */
  size_t lo = 0, hi = p->n; /* answer in [lo, hi) */
  while (hi - lo > 1) {
    size_t mid = lo + (hi - lo) / 2;
    if (p->start_m[mid] <= s_m)
      lo = mid;
    else
      hi = mid;
  }
  if (hint)
    *hint = lo;
  return lo;
}

void tb_veh_profile_pose(const struct tb_veh_profile *p, const struct tb_veh_contact *c, double s_m,
                         size_t *hint, struct tb_veh_pose *out)
{
  double l = c->length_m;
  out->grade_rad = p->seg[tb_veh_profile_find(p, s_m, hint)].grade_rad;

  /* Rear end of the contact, measured along the road. Inner segments are at least L long,
   * so it lies in the segment of s or the one before: start from a copy of the hint. */
  double u_r = s_m - 0.5 * l;
  size_t rear_hint = hint ? *hint : 0;
  size_t i = tb_veh_profile_find(p, u_r, &rear_hint);
  double th_i = p->seg[i].grade_rad;
  out->gamma_rad = th_i;
  out->stage = 0;
  if (i + 1 >= p->n)
    return;
  double brk = p->start_m[i + 1];
  if (u_r + l <= brk)
    return; /* the whole contact on segment i */
  double th_j = p->seg[i + 1].grade_rad;
  double d = th_j - th_i;
  double a = brk - u_r; /* rear end to the break, 0 < a < L */
  if (d > 0.0) {
    /* Sag (concave break): the straight contact rests on both sides of the break. Its
     * front end is b past the break on segment i+1 with |a d_i + b d_j| = L:
     * b² + 2ab cos Δ + a² - L² = 0. The hull lies along the chord. */
    double b = -a * cos(d) + sqrt(l * l - a * a * sin(d) * sin(d));
    double cx = a * cos(th_i) + b * cos(th_j);
    double cy = a * sin(th_i) + b * sin(th_j);
    out->gamma_rad = atan2(cy, cx);
    out->stage = 1;
  } else if (d < 0.0) {
    /* Crest (convex break): the contact lies on segment i, overhanging the crest, until
     * the centroid - l_d ahead of the contact middle, h_c above the contact line - is
     * vertically above the crest; then it tips onto segment i+1. With the contact along
     * θ_i the centroid is ahead of the crest when (x_c - a) cos θ_i - h_c sin θ_i >= 0,
     * x_c = L/2 + l_d the centroid's distance from the rear end. */
    double x_c = 0.5 * l + c->centroid_offset_m;
    if (a <= x_c - c->centroid_height_m * tan(th_i)) {
      out->gamma_rad = th_j;
      out->stage = 3;
    } else {
      out->stage = 2;
    }
  }
}
