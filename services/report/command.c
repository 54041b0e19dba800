/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: the torque command judged: share of cycles at its limit, and its chatter. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"

void rep_command_analyze(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res)
{
  struct rep_command *c = &res->command;
  memset(c, 0, sizeof *c);
  c->pass = true;
  for (int k = 0; k < 2; k++) {
    const struct tb_store_series *s = &r->side[k];
    struct rep_command_side *cs = &c->side[k];
    if (s->n < 2 || !(s->rate_hz > 0))
      continue;
    double *lp = malloc(s->n * sizeof *lp);
    if (!lp)
      continue;
    tb_an_lowpass_zero_phase(s->torque_cmd_nm, lp, s->n, o->command_fc_hz, 1.0 / s->rate_hz);
    double c2 = 0, u2 = 0;
    for (size_t i = 0; i < s->n; i++) {
      if (s->t_s[i] < o->command_skip_s)
        continue;
      double u = s->torque_cmd_nm[i], d = u - lp[i];
      c2 += d * d;
      u2 += u * u;
      if (fabs(u) >= o->command_limit_nm * (1.0 - 1e-9))
        cs->at_limit++;
      cs->judged++;
    }
    free(lp);
    if (cs->judged == 0)
      continue;
    cs->evaluated = true;
    cs->limit_share = (double)cs->at_limit / (double)cs->judged;
    cs->chatter_nm = sqrt(c2 / (double)cs->judged);
    cs->rms_nm = sqrt(u2 / (double)cs->judged);
    c->evaluated = true;
    c->limit_share = fmax(c->limit_share, cs->limit_share);
    c->chatter_nm = fmax(c->chatter_nm, cs->chatter_nm);
  }
  if (c->evaluated)
    c->pass = c->limit_share <= o->max_command_limit_share && c->chatter_nm <= o->max_chatter_nm;
}
