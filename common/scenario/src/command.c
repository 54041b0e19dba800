/* SPDX-License-Identifier: Apache-2.0 */
/* The master's judgement of a station's torque command: cycles at its limit, chatter. */
#include <math.h>
#include <string.h>

#include "tb/scenario.h"

void tb_scn_cmd_add(struct tb_scn_cmd_stats *c, const struct tb_scn_criteria *crit, double rate_hz,
                    double t_s, double cmd_nm)
{
  if (!c || !crit || !(rate_hz > 0) || !isfinite(cmd_nm))
    return;
  /* 2nd-order Butterworth low-pass at command_fc_hz (bilinear, pre-warped), causal: the
   * master sees the samples as they come. tb-report runs the same filter forwards and
   * backwards (zero phase); for a command that is mostly chatter the two agree closely, on
   * slow ramps the causal one's lag adds slope × 11 ms at 20 Hz. */
  const double k = tan(M_PI * crit->command_fc_hz / rate_hz), q = M_SQRT2;
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - q * k + k * k) * norm;
  if (!c->primed) {
    c->x1 = c->x2 = c->y1 = c->y2 = cmd_nm;
    c->primed = 1;
  }
  double y = b0 * cmd_nm + b1 * c->x1 + b2 * c->x2 - a1 * c->y1 - a2 * c->y2;
  c->x2 = c->x1, c->x1 = cmd_nm, c->y2 = c->y1, c->y1 = y;
  if (t_s < crit->command_skip_s)
    return;
  double d = cmd_nm - y;
  c->sum_sq += d * d;
  c->judged++;
  if (fabs(cmd_nm) >= crit->command_limit_nm * (1.0 - 1e-9))
    c->at_limit++;
}

double tb_scn_cmd_chatter_nm(const struct tb_scn_cmd_stats *c)
{
  return c && c->judged ? sqrt(c->sum_sq / (double)c->judged) : 0.0;
}

double tb_scn_cmd_limit_pct(const struct tb_scn_cmd_stats *c)
{
  return c && c->judged ? 100.0 * (double)c->at_limit / (double)c->judged : 0.0;
}
