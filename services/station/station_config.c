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
  const tb_cfg_node *nodes = tb_cfg_section(doc, root, "nodes", node_keys, &ret);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "master", 1, 127, &c->master_node);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "drive", 1, 127, &c->drive_node);
  if (nodes && ret == TB_OK)
    ret = opt_u8(doc, nodes, "sensor", 1, 127, &c->sensor_node);
  static const char *const hb_keys[] = {"master", "drive", "sensor", "timeout", NULL};
  const tb_cfg_node *hb = tb_cfg_section(doc, root, "heartbeat_ms", hb_keys, &ret);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "master", 1, 10000, &c->master_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "drive", 1, 10000, &c->drive_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "sensor", 1, 10000, &c->sensor_hb_ms);
  if (hb && ret == TB_OK)
    ret = opt_u16(doc, hb, "timeout", 2, 60000, &c->hb_timeout_ms);
  static const char *const drive_keys[] = {"rated_torque_nm", "gear_ratio", NULL};
  const tb_cfg_node *drive = tb_cfg_section(doc, root, "drive", drive_keys, &ret);
  if (drive && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, drive, "rated_torque_nm", 1, 1e6, c->rated_torque_nm,
                            &c->rated_torque_nm);
  if (drive && ret == TB_OK)
    ret = tb_cfg_opt_double(doc, drive, "gear_ratio", 0.01, 1000, c->gear_ratio, &c->gear_ratio);
  if (ret == TB_OK)
    ret = tb_stc_settings_parse(doc, root, c->rate_hz, &c->core);
  static const char *const rt_keys[] = {"lock_memory", "priority", "cpu", NULL};
  const tb_cfg_node *rt = tb_cfg_section(doc, root, "realtime", rt_keys, &ret);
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
