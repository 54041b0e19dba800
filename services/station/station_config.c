/* SPDX-License-Identifier: Apache-2.0 */
/* A station file (deploy/stations/) into struct station_config, through tb_config:
 * every bad field is reported as FILE:LINE: field: problem (allowed range). */
#include <stdio.h>
#include <string.h>

#include "station.h"
#include "tb/config.h"

static int load_can(tb_cfg_doc *doc, const tb_cfg_node *root, struct station_config *c)
{
  static const char *const keys[] = {"left", "right", "bitrate_bps", NULL};
  const tb_cfg_node *can = tb_cfg_find(root, "can");
  if (!can)
    return TB_OK;
  int ret = tb_cfg_check_keys(doc, can, keys);
  const char *names[2] = {"left", "right"};
  for (int s = 0; s < 2 && ret == TB_OK; s++) {
    const char *spec = NULL;
    if (tb_cfg_find(can, names[s])) {
      ret = tb_cfg_get_string(doc, can, names[s], sizeof c->can_spec[s] - 1, &spec);
      if (ret == TB_OK)
        snprintf(c->can_spec[s], sizeof c->can_spec[s], "%s", spec);
    }
  }
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, can, "bitrate_bps", 10000, 1e7, c->bitrate_bps, &c->bitrate_bps);
  return ret;
}

static int opt_u8(tb_cfg_doc *doc, const tb_cfg_node *m, const char *key, long lo, long hi,
                  uint8_t *v)
{
  long x = *v;
  int ret = tb_cfg_opt_long(doc, m, key, lo, hi, x, &x);
  *v = (uint8_t)x;
  return ret;
}

static int opt_u16(tb_cfg_doc *doc, const tb_cfg_node *m, const char *key, long lo, long hi,
                   uint16_t *v)
{
  long x = *v;
  int ret = tb_cfg_opt_long(doc, m, key, lo, hi, x, &x);
  *v = (uint16_t)x;
  return ret;
}

/* Optional sub-mapping: absent is fine, present must be a mapping with known keys. */
static const tb_cfg_node *section(tb_cfg_doc *doc, const tb_cfg_node *root, const char *name,
                                  const char *const *keys, int *ret)
{
  const tb_cfg_node *n = tb_cfg_find(root, name);
  if (n && *ret == TB_OK)
    *ret = tb_cfg_check_keys(doc, n, keys);
  return n;
}

int station_config_load(struct station_config *c, const char *path, char *err, size_t len)
{
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret != TB_OK)
    goto out;
  const tb_cfg_node *root = tb_cfg_root(doc);
  static const char *const top[] = {"control_rate_hz",
                                    "clock",
                                    "can",
                                    "nodes",
                                    "heartbeat_ms",
                                    "drive",
                                    "rated_speed_rad_s",
                                    "physical_inertia_kgm2",
                                    "control",
                                    "limits",
                                    "realtime",
                                    NULL};
  ret = tb_cfg_check_keys(doc, root, top);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, root, "control_rate_hz", 100, 5000, c->rate_hz, &c->rate_hz);
  if (ret == TB_OK && tb_cfg_find(root, "clock")) {
    static const char *const clocks[] = {"realtime", "lockstep", NULL};
    const char *clock = NULL;
    ret = tb_cfg_get_string(doc, root, "clock", 16, &clock);
    if (ret == TB_OK && strcmp(clock, "realtime") == 0)
      c->clock = CLOCK_REALTIME_MODE;
    else if (ret == TB_OK && strcmp(clock, "lockstep") == 0)
      c->clock = CLOCK_LOCKSTEP;
    else if (ret == TB_OK)
      ret = tb_cfg_fail(doc, tb_cfg_find(root, "clock"), "'%s' is not one of %s, %s", clock,
                        clocks[0], clocks[1]);
  }
  if (ret == TB_OK)
    ret = load_can(doc, root, c);
  static const char *const node_keys[] = {"master", "drive", "sensor", NULL};
  const tb_cfg_node *nodes = section(doc, root, "nodes", node_keys, &ret);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "master", 1, 127, &c->master_node);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "drive", 1, 127, &c->drive_node);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "sensor", 1, 127, &c->sensor_node);
  static const char *const hb_keys[] = {"master", "drive", "sensor", "timeout", NULL};
  const tb_cfg_node *hb = section(doc, root, "heartbeat_ms", hb_keys, &ret);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "master", 1, 10000, &c->master_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "drive", 1, 10000, &c->drive_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "sensor", 1, 10000, &c->sensor_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "timeout", 2, 60000, &c->hb_timeout_ms);
  static const char *const drive_keys[] = {"rated_torque_nm", "gear_ratio", NULL};
  const tb_cfg_node *drive = section(doc, root, "drive", drive_keys, &ret);
  if (drive && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, drive, "rated_torque_nm", 1, 1e6, c->rated_torque_nm,
                            &c->rated_torque_nm);
  if (drive && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, drive, "gear_ratio", 0.01, 1000, c->gear_ratio, &c->gear_ratio);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, root, "rated_speed_rad_s", 0.1, 1000, c->rated_speed_rad_s,
                            &c->rated_speed_rad_s);
  if (ret == TB_OK)
    ret = tb_cfg_opt_double(doc, root, "physical_inertia_kgm2", 0, 1e5, c->physical_inertia_kgm2,
                            &c->physical_inertia_kgm2);
  static const char *const ctl_keys[] = {"dob_q_tau_s",      "kp",
                                         "ki",               "nominal_inertia_kgm2",
                                         "rate_limit_nm_s",  "drive_lag",
                                         "drive_comp_tau_s", "torque_ff",
                                         "torque_ff_lead_s", NULL};
  const tb_cfg_node *ctl = section(doc, root, "control", ctl_keys, &ret);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "dob_q_tau_s", 0.0005, 0.5, c->q_tau_s, &c->q_tau_s);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "kp", 0, 1e6, c->kp, &c->kp);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "ki", 0, 1e7, c->ki, &c->ki);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "nominal_inertia_kgm2", 1, 1e6, c->nominal_inertia_kgm2,
                            &c->nominal_inertia_kgm2);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "rate_limit_nm_s", 1, 1e9, c->rate_limit_nm_s,
                            &c->rate_limit_nm_s);
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "drive_comp_tau_s", 0, 1, c->drive_comp_tau_s,
                            &c->drive_comp_tau_s);
  if (ctl && ret == TB_OK && c->drive_comp_tau_s > 0.0 && c->drive_comp_tau_s < 0.5 / c->rate_hz)
    ret = tb_cfg_fail(doc, tb_cfg_find(ctl, "drive_comp_tau_s"),
                      "%g s is below half the control period (%g s); 0 turns it off",
                      c->drive_comp_tau_s, 0.5 / c->rate_hz);
  static const char *const lag_keys[] = {"a2_s2", "a1_s", NULL};
  const tb_cfg_node *lag = ctl ? section(doc, ctl, "drive_lag", lag_keys, &ret) : NULL;
  if (lag && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lag, "a2_s2", 0, 0.1, c->drive_lag_a2_s2, &c->drive_lag_a2_s2);
  if (lag && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lag, "a1_s", 0, 0.1, c->drive_lag_a1_s, &c->drive_lag_a1_s);
  if (ctl && ret == TB_OK) {
    int ff = c->torque_ff;
    ret = tb_cfg_opt_bool(doc, ctl, "torque_ff", ff, &ff);
    c->torque_ff = ff != 0;
  }
  if (ctl && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, ctl, "torque_ff_lead_s", 0, 0.1, c->torque_ff_lead_s,
                            &c->torque_ff_lead_s);
  static const char *const lim_keys[] = {"command_torque_nm", "torque_nm", "tracking_rad_s", NULL};
  const tb_cfg_node *lim = section(doc, root, "limits", lim_keys, &ret);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "command_torque_nm", 1, 1e6, c->command_torque_nm,
                            &c->command_torque_nm);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "torque_nm", 1, 1e6, c->torque_limit_nm, &c->torque_limit_nm);
  if (lim && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, lim, "tracking_rad_s", 0.01, 1000, c->tracking_limit_rad_s,
                            &c->tracking_limit_rad_s);
  static const char *const rt_keys[] = {"lock_memory", "priority", "cpu", NULL};
  const tb_cfg_node *rt = section(doc, root, "realtime", rt_keys, &ret);
  if (rt && ret == TB_OK) {
    int lock = c->rt.lock_memory;
    ret = tb_cfg_opt_bool(doc, rt, "lock_memory", lock, &lock);
    c->rt.lock_memory = lock != 0;
  }
  if (rt && ret == TB_OK) {
    long prio = c->rt.priority, cpu = c->rt.cpu;
    ret = tb_cfg_opt_long(doc, rt, "priority", 0, 99, prio, &prio);
    if (ret == TB_OK)
      ret = tb_cfg_opt_long(doc, rt, "cpu", -1, 1023, cpu, &cpu);
    c->rt.priority = (int)prio;
    c->rt.cpu = (int)cpu;
  }
  if (ret == TB_OK && c->drive_node == c->sensor_node)
    ret = tb_cfg_fail(doc, nodes ? nodes : root, "drive and sensor node ids must differ (both %u)",
                      c->drive_node);
out:
  if (ret != TB_OK)
    snprintf(err, len, "%s", doc ? tb_cfg_error(doc) : "out of memory");
  tb_cfg_free(&doc);
  return ret;
}
