/* SPDX-License-Identifier: Apache-2.0 */
/* The station-core keys of a station file, through tb_config: FILE:LINE: field errors. */
#include "tb/station_file.h"

#include <stdio.h>

void tb_stc_settings_default(struct tb_stc_settings *s)
{
  /* The loop's defaults are the station core's (tb_stc_cfg_default); the file's own are the
   * DOB nominal inertia, the slew limit and the limits. */
  const double rated_speed_rad_s = 60.0, command_torque_nm = 40000.0;
  struct tb_stc_cfg d;
  tb_stc_cfg_default(&d, 1e-3, rated_speed_rad_s, command_torque_nm);
  *s = (struct tb_stc_settings){.rated_speed_rad_s = rated_speed_rad_s,
                                .physical_inertia_kgm2 = d.physical_inertia_kgm2,
                                .q_tau_s = d.ctl.dob.q_tau_s,
                                .kp = d.ctl.kp,
                                .ki = d.ctl.ki,
                                .nominal_inertia_kgm2 = 1000.0,
                                .rate_limit_nm_s = 1.0e7,
                                .drive_lag_a2_s2 = d.drive_comp.drive_a2_s2,
                                .drive_lag_a1_s = d.drive_comp.drive_a1_s,
                                .drive_comp_tau_s = d.drive_comp.tau_s,
                                .torque_ff = d.ctl.torque_ff != 0,
                                .torque_ff_lead_s = d.ctl.torque_ff_lead_s,
                                .torque_ff_lead_pole_s = d.ctl.torque_ff_lead_pole_s,
                                .road_torque_ff_lead_s = d.road_torque_ff_lead_s,
                                .speed_filter_tau_s = d.ctl.speed_filter_tau_s,
                                .command_torque_nm = command_torque_nm,
                                .torque_limit_nm = 45000.0,
                                .tracking_limit_rad_s = 3.0,
                                .overrun_stop_count = d.limits.overrun_stop_count,
                                .overrun_window_s = d.limits.overrun_window_s,
                                .inertia_min_kgm2 = d.inertia_min_kgm2,
                                .inertia_max_kgm2 = d.inertia_max_kgm2};
}

static int parse_control(tb_cfg_doc *doc, const tb_cfg_node *ctl, double rate_hz,
                         struct tb_stc_settings *s)
{
  int ret = tb_cfg_opt_double(doc, ctl, "dob_q_tau_s", 0.0005, 0.5, s->q_tau_s, &s->q_tau_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "kp", 0, 1e6, s->kp, &s->kp);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "ki", 0, 1e7, s->ki, &s->ki);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "nominal_inertia_kgm2", 1, 1e6, s->nominal_inertia_kgm2,
                            &s->nominal_inertia_kgm2);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "rate_limit_nm_s", 1, 1e9, s->rate_limit_nm_s,
                            &s->rate_limit_nm_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "drive_comp_tau_s", 0, 1, s->drive_comp_tau_s,
                            &s->drive_comp_tau_s);
  if (ret == TB_OK && s->drive_comp_tau_s > 0.0 && s->drive_comp_tau_s < 0.5 / rate_hz)
    ret = tb_cfg_fail(doc, tb_cfg_find(ctl, "drive_comp_tau_s"),
                      "%g s is below half the control period (%g s); 0 turns it off",
                      s->drive_comp_tau_s, 0.5 / rate_hz);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "speed_filter_tau_s", 0, 0.1, s->speed_filter_tau_s,
                            &s->speed_filter_tau_s);
  if (ret == TB_OK && s->speed_filter_tau_s > 0.0 && s->speed_filter_tau_s < 0.25 / rate_hz)
    ret = tb_cfg_fail(doc, tb_cfg_find(ctl, "speed_filter_tau_s"),
                      "%g s is below a quarter of the control period (%g s); 0 turns it off",
                      s->speed_filter_tau_s, 0.25 / rate_hz);
  static const char *const lag_keys[] = {"a2_s2", "a1_s", NULL};
  const tb_cfg_node *lag = tb_cfg_section(doc, ctl, "drive_lag", lag_keys, &ret);
  if (lag && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lag, "a2_s2", 0, 0.1, s->drive_lag_a2_s2, &s->drive_lag_a2_s2);
  if (lag && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lag, "a1_s", 0, 0.1, s->drive_lag_a1_s, &s->drive_lag_a1_s);
  if (ret == TB_OK) {
    int ff = s->torque_ff;
    ret = tb_cfg_opt_bool(doc, ctl, "torque_ff", ff, &ff);
    s->torque_ff = ff != 0;
  }
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "torque_ff_lead_s", 0, 0.1, s->torque_ff_lead_s,
                            &s->torque_ff_lead_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "road_torque_ff_lead_s", 0, 0.1, s->road_torque_ff_lead_s,
                            &s->road_torque_ff_lead_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "torque_ff_lead_pole_s", 0.25 / rate_hz, 0.1,
                            s->torque_ff_lead_pole_s, &s->torque_ff_lead_pole_s);
  if (ret == TB_OK && s->torque_ff_lead_s > 0.0 && s->torque_ff_lead_pole_s > s->torque_ff_lead_s)
    ret = tb_cfg_fail(
        doc,
        tb_cfg_find(ctl, "torque_ff_lead_pole_s") ? tb_cfg_find(ctl, "torque_ff_lead_pole_s") : ctl,
        "%g s is above torque_ff_lead_s (%g s): that would be a lag", s->torque_ff_lead_pole_s,
        s->torque_ff_lead_s);
  return ret;
}

int tb_stc_settings_parse(tb_cfg_doc *doc, const tb_cfg_node *root, double rate_hz,
                          struct tb_stc_settings *s)
{
  if (!doc || !root || !s || !(rate_hz > 0.0))
    return TB_EINVAL;
  int ret = tb_cfg_opt_double(doc, root, "rated_speed_rad_s", 0.1, 1000, s->rated_speed_rad_s,
                              &s->rated_speed_rad_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, root, "physical_inertia_kgm2", 0, 1e5, s->physical_inertia_kgm2,
                            &s->physical_inertia_kgm2);
  static const char *const ctl_keys[] = {"dob_q_tau_s",
                                         "kp",
                                         "ki",
                                         "nominal_inertia_kgm2",
                                         "rate_limit_nm_s",
                                         "drive_lag",
                                         "drive_comp_tau_s",
                                         "torque_ff",
                                         "torque_ff_lead_s",
                                         "torque_ff_lead_pole_s",
                                         "road_torque_ff_lead_s",
                                         "speed_filter_tau_s",
                                         NULL};
  const tb_cfg_node *ctl = tb_cfg_section(doc, root, "control", ctl_keys, &ret);
  if (ctl && ret == TB_OK)
    ret = parse_control(doc, ctl, rate_hz, s);
  static const char *const lim_keys[] = {
      "command_torque_nm", "torque_nm",        "tracking_rad_s",   "overrun_stop_count",
      "overrun_window_s",  "inertia_min_kgm2", "inertia_max_kgm2", NULL};
  const tb_cfg_node *lim = tb_cfg_section(doc, root, "limits", lim_keys, &ret);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "command_torque_nm", 1, 1e6, s->command_torque_nm,
                            &s->command_torque_nm);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "torque_nm", 1, 1e6, s->torque_limit_nm, &s->torque_limit_nm);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "tracking_rad_s", 0.01, 1000, s->tracking_limit_rad_s,
                            &s->tracking_limit_rad_s);
  if (lim && ret == TB_OK) {
    long n = (long)s->overrun_stop_count;
    ret = tb_cfg_opt_long(doc, lim, "overrun_stop_count", 1, 64, n, &n);
    s->overrun_stop_count = (unsigned)n;
  }
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "overrun_window_s", 0.01, 60, s->overrun_window_s,
                            &s->overrun_window_s);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "inertia_min_kgm2", 1, 1e6, s->inertia_min_kgm2,
                            &s->inertia_min_kgm2);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "inertia_max_kgm2", s->inertia_min_kgm2, 1e6,
                            s->inertia_max_kgm2, &s->inertia_max_kgm2);
  return ret;
}

int tb_stc_settings_load(const char *path, struct tb_stc_settings *s, double *rate_hz, char *err,
                         size_t err_len)
{
  tb_cfg_doc *doc = NULL;
  double rate = 1000.0;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, tb_cfg_root(doc), "control_rate_hz", 100, 5000, rate, &rate);
  if (ret == TB_OK)
    ret = tb_stc_settings_parse(doc, tb_cfg_root(doc), rate, s);
  if (ret != TB_OK && err && err_len)
    snprintf(err, err_len, "%s", doc ? tb_cfg_error(doc) : "out of memory");
  if (ret == TB_OK && rate_hz)
    *rate_hz = rate;
  tb_cfg_free(&doc);
  return ret;
}

void tb_stc_settings_apply(const struct tb_stc_settings *s, double dt_s, struct tb_stc_cfg *cfg)
{
  tb_stc_cfg_default(cfg, dt_s, s->rated_speed_rad_s, s->command_torque_nm);
  cfg->limits.max_torque_nm = s->torque_limit_nm;
  cfg->limits.trip_torque_nm = 1.25 * s->torque_limit_nm;
  cfg->limits.tracking_max_rad_s = s->tracking_limit_rad_s;
  cfg->limits.tracking_warn_rad_s = 0.5 * s->tracking_limit_rad_s;
  cfg->limits.overrun_stop_count = s->overrun_stop_count;
  cfg->limits.overrun_window_s = s->overrun_window_s;
  cfg->physical_inertia_kgm2 = s->physical_inertia_kgm2;
  cfg->inertia_min_kgm2 = s->inertia_min_kgm2;
  cfg->inertia_max_kgm2 = s->inertia_max_kgm2;
  cfg->ctl.dob.q_tau_s = s->q_tau_s;
  cfg->ctl.kp = s->kp;
  cfg->ctl.ki = s->ki;
  cfg->ctl.dob.model.inertia_kgm2 = s->nominal_inertia_kgm2;
  cfg->ctl.rate_max = s->rate_limit_nm_s;
  cfg->drive_comp = (struct tb_ctl_drive_comp_cfg){.drive_a2_s2 = s->drive_lag_a2_s2,
                                                   .drive_a1_s = s->drive_lag_a1_s,
                                                   .tau_s = s->drive_comp_tau_s};
  cfg->ctl.torque_ff = s->torque_ff ? 1 : 0;
  cfg->ctl.torque_ff_lead_s = s->torque_ff_lead_s;
  cfg->ctl.torque_ff_lead_pole_s = s->torque_ff_lead_pole_s;
  cfg->road_torque_ff_lead_s = s->road_torque_ff_lead_s;
  cfg->ctl.speed_filter_tau_s = s->speed_filter_tau_s;
}
