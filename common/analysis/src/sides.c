/* SPDX-License-Identifier: Apache-2.0 */
/* Do the two stations of a run describe one vehicle? Cycles and distances side by side. */
#include <math.h>
#include <string.h>

#include "tb/analysis.h"

void tb_an_sides_limits_default(struct tb_an_sides_limits *l)
{
  l->max_distance_m = 1.0;
  l->max_distance_rel = 0.02;
  l->max_cycles = 100;
  l->max_cycles_rel = 0.01;
}

int tb_an_sides_agree(const uint64_t *seq_l, const double *dist_l, size_t n_l,
                      const uint64_t *seq_r, const double *dist_r, size_t n_r,
                      const struct tb_an_sides_limits *lim, struct tb_an_sides *out)
{
  if (!lim || !out || (n_l && (!seq_l || !dist_l)) || (n_r && (!seq_r || !dist_r)))
    return TB_EINVAL;
  memset(out, 0, sizeof *out);
  out->cycles[0] = n_l;
  out->cycles[1] = n_r;
  if (n_l == 0 || n_r == 0)
    return TB_ENOENT;
  out->distance_end_m[0] = dist_l[n_l - 1];
  out->distance_end_m[1] = dist_r[n_r - 1];
  /* Walk the cycles present on both sides (each side's seq increases). */
  size_t i = 0, j = 0;
  double travelled = 0.0;
  while (i < n_l && j < n_r) {
    if (seq_l[i] < seq_r[j]) {
      i++;
      continue;
    }
    if (seq_r[j] < seq_l[i]) {
      j++;
      continue;
    }
    double d = fabs(dist_l[i] - dist_r[j]);
    if (d > out->worst_distance_m || out->common == 0) {
      out->worst_distance_m = d;
      out->worst_seq = seq_l[i];
    }
    travelled = fmax(travelled, fmax(fabs(dist_l[i] - dist_l[0]), fabs(dist_r[j] - dist_r[0])));
    out->common++;
    i++;
    j++;
  }
  out->travelled_m = travelled;
  /* Whichever limit is larger: a short run may differ by the absolute amount, a long one by
   * the relative one (the per-side model lets the halves drift by metres on a slope). */
  out->allowed_distance_m = fmax(lim->max_distance_m, lim->max_distance_rel * travelled);
  double n_max = (double)(n_l > n_r ? n_l : n_r);
  out->allowed_cycles = fmax((double)lim->max_cycles, lim->max_cycles_rel * n_max);
  double dn = fabs((double)n_l - (double)n_r);
  out->distance_ok = out->common > 0 && out->worst_distance_m <= out->allowed_distance_m;
  out->cycles_ok = dn <= out->allowed_cycles;
  out->agree = out->distance_ok && out->cycles_ok;
  return TB_OK;
}
