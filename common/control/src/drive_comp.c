/* SPDX-License-Identifier: Apache-2.0 */
/* Drive-lag compensation: cancel the drive's torque lag (eq. 39) and put a critically
 * damped one of a chosen time constant in its place. */
#include "tb/control.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int bad(char *msg, size_t len, const char *field, double v, const char *allowed)
{
  if (msg && len > 0)
    snprintf(msg, len, "drive_comp.%s: %g is outside the allowed range %s", field, v, allowed);
  return TB_EINVAL;
}

int tb_ctl_drive_comp_init(struct tb_ctl_drive_comp *dc, const struct tb_ctl_drive_comp_cfg *cfg,
                           double dt_s, char *msg, size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!dc || !cfg || !(dt_s > 0.0 && dt_s <= 0.1))
    return bad(msg, msg_len, "dt_s", dt_s, "(0, 0.1]");
  memset(dc, 0, sizeof *dc);
  dc->cfg = *cfg;
  if (cfg->tau_s == 0.0)
    return TB_OK;
  if (!(cfg->drive_a2_s2 >= 0.0 && cfg->drive_a2_s2 < 1.0))
    return bad(msg, msg_len, "drive_a2_s2", cfg->drive_a2_s2, "[0, 1)");
  if (!(cfg->drive_a1_s >= 0.0 && cfg->drive_a1_s < 1.0))
    return bad(msg, msg_len, "drive_a1_s", cfg->drive_a1_s, "[0, 1)");
  if (!(cfg->tau_s >= dt_s / 2.0 && cfg->tau_s <= 1.0))
    return bad(msg, msg_len, "tau_s", cfg->tau_s, "0 (off) or [dt_s/2, 1]");
  const double num[3] = {1.0, cfg->drive_a1_s, cfg->drive_a2_s2};
  const double den[3] = {1.0, 2.0 * cfg->tau_s, cfg->tau_s * cfg->tau_s};
  struct tb_ctl_tf p;
  if (tb_ctl_tf_set(&p, num, 3, den, 3) != TB_OK ||
      tb_ctl_dss_init_tustin(&dc->blk, &p, dt_s, 0.0) != TB_OK)
    return bad(msg, msg_len, "tau_s", cfg->tau_s, "a value Tustin can discretise");
  dc->on = 1;
  return TB_OK;
}

double tb_ctl_drive_comp_step(struct tb_ctl_drive_comp *dc, double u)
{
  return dc->on ? tb_ctl_dss_step(&dc->blk, u) : u;
}

double tb_ctl_drive_comp_step_limited(struct tb_ctl_drive_comp *dc, double u, double lo, double hi,
                                      double *u_eff)
{
  double ue = u;
  double y;
  if (!dc->on) {
    y = fmin(fmax(u, lo), hi);
    ue = y;
  } else {
    const double cx = tb_ctl_dss_output(&dc->blk, 0.0); /* y = C x + D u */
    y = cx + dc->blk.d * u;
    if (y > hi || y < lo) {
      y = y > hi ? hi : lo;
      ue = (y - cx) / dc->blk.d; /* D = P(s = 2/dt) > 0 for a lag over a faster lag */
    }
    (void)tb_ctl_dss_step(&dc->blk, ue);
  }
  if (u_eff)
    *u_eff = ue;
  return y;
}

void tb_ctl_drive_comp_reset(struct tb_ctl_drive_comp *dc, double u)
{
  if (dc->on)
    tb_ctl_dss_reset(&dc->blk, u);
}

void tb_ctl_drive_comp_model(const struct tb_ctl_drive_comp_cfg *cfg, struct tb_ctl_model *m)
{
  if (!cfg || !m || !(cfg->tau_s > 0.0))
    return;
  m->motor_a2_s2 = cfg->tau_s * cfg->tau_s;
  m->motor_a1_s = 2.0 * cfg->tau_s;
}
