/* SPDX-License-Identifier: Apache-2.0 */
/* CANopen master of one load station: start-up, SYNC producer, PDOs, heartbeat, EMCY, CiA 402
 * control. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "co_internal.h"

#define NS_PER_MS 1000000

static int cfg_error(char *err, size_t err_len, const char *field, double value,
                     const char *allowed)
{
  if (err && err_len > 0)
    snprintf(err, err_len, "%s: %g is out of range (allowed %s)", field, value, allowed);
  return TB_EINVAL;
}

static int check_cfg(const struct tb_co_master_cfg *c, char *err, size_t n)
{
  if (c->master_node_id < 1 || c->master_node_id > 127)
    return cfg_error(err, n, "master_node_id", c->master_node_id, "1..127");
  if (c->drive_node_id < 1 || c->drive_node_id > 127 || c->drive_node_id == c->master_node_id)
    return cfg_error(err, n, "drive_node_id", c->drive_node_id, "1..127, not the master's");
  if (c->sensor_node_id < 1 || c->sensor_node_id > 127 || c->sensor_node_id == c->master_node_id ||
      c->sensor_node_id == c->drive_node_id)
    return cfg_error(err, n, "sensor_node_id", c->sensor_node_id,
                     "1..127, not the master's or the drive's");
  if (c->sync_period_ns <= 0)
    return cfg_error(err, n, "sync_period_ns", (double)c->sync_period_ns, "> 0");
  if (c->master_hb_ms == 0)
    return cfg_error(err, n, "master_hb_ms", 0, "1..65535");
  if (c->drive_hb_ms == 0)
    return cfg_error(err, n, "drive_hb_ms", 0, "1..65535");
  if (c->sensor_hb_ms == 0)
    return cfg_error(err, n, "sensor_hb_ms", 0, "1..65535");
  if (c->drive_hb_timeout_ms <= c->drive_hb_ms)
    return cfg_error(err, n, "drive_hb_timeout_ms", c->drive_hb_timeout_ms, "> drive_hb_ms");
  if (c->sensor_hb_timeout_ms <= c->sensor_hb_ms)
    return cfg_error(err, n, "sensor_hb_timeout_ms", c->sensor_hb_timeout_ms, "> sensor_hb_ms");
  if (c->drive_master_timeout_ms <= c->master_hb_ms)
    return cfg_error(err, n, "drive_master_timeout_ms", c->drive_master_timeout_ms,
                     "> master_hb_ms");
  if (c->sdo_timeout_ns <= 0)
    return cfg_error(err, n, "sdo_timeout_ns", (double)c->sdo_timeout_ns, "> 0");
  if (c->boot_timeout_ns <= 0)
    return cfg_error(err, n, "boot_timeout_ns", (double)c->boot_timeout_ns, "> 0");
  if (!(c->rated_torque_nm > 0.0) || !(c->rated_torque_nm <= 4e6))
    return cfg_error(err, n, "rated_torque_nm", c->rated_torque_nm, "(0, 4e6] (0x6076 in mN*m)");
  if (!(c->gear_ratio > 0.0) || !isfinite(c->gear_ratio))
    return cfg_error(err, n, "gear_ratio", c->gear_ratio, "> 0");
  if (c->mode != TB_CO402_MODE_CST && c->mode != TB_CO402_MODE_CSV)
    return cfg_error(err, n, "mode", (double)c->mode, "9 (CSV) or 10 (CST)");
  if (!(c->bitrate_bps >= 0.0) || !isfinite(c->bitrate_bps))
    return cfg_error(err, n, "bitrate_bps", c->bitrate_bps, ">= 0");
  if (c->bitrate_bps > 0.0) {
    double load;
    if (tb_co_bus_load(1e9 / (double)c->sync_period_ns, c->bitrate_bps,
                       (double)c->master_hb_ms * 1e-3, &load) != 0 ||
        load > TB_CO_BUS_LOAD_MAX) {
      if (err && n > 0)
        snprintf(err, n,
                 "sync_period_ns: %lld gives a bus load of %.1f %% at %g bit/s "
                 "(allowed <= %.0f %%)",
                 (long long)c->sync_period_ns, 100.0 * load, c->bitrate_bps,
                 100.0 * TB_CO_BUS_LOAD_MAX);
      return TB_ERANGE;
    }
  }
  return 0;
}

static void add_step(struct tb_co_master *m, uint8_t node, bool write, uint16_t index, uint8_t sub,
                     uint8_t size, uint32_t value)
{
  struct tb_co_sdo_step *s = &m->steps[m->n_steps++];
  *s = (struct tb_co_sdo_step){
      .node_id = node, .write = write, .index = index, .sub = sub, .size = size, .value = value};
}

int tb_co_master_init(struct tb_co_master *m, const struct tb_co_master_cfg *cfg, char *err,
                      size_t err_len)
{
  if (!m || !cfg)
    return TB_EINVAL;
  int ret = check_cfg(cfg, err, err_len);
  if (ret)
    return ret;
  memset(m, 0, sizeof *m);
  m->cfg = *cfg;
  m->st.phase = TB_CO_MASTER_RESET;
  m->st.drive_state = TB_CO402_UNKNOWN;
  m->st.drive_pdo_t_ns = -1;
  m->st.sensor_pdo_t_ns = -1;
  m->st.drive_nmt = TB_CO_NMT_BOOTUP;
  m->st.sensor_nmt = TB_CO_NMT_BOOTUP;
  tb_co_txq_init(&m->txq);
  /* Start-up configuration (docs/can.md), in this order. */
  uint8_t d = cfg->drive_node_id;
  add_step(m, d, true, 0x6060, 0, 1, (uint32_t)cfg->mode);
  add_step(m, d, false, 0x6061, 0, 1, (uint32_t)cfg->mode);
  add_step(m, d, true, 0x6076, 0, 4, (uint32_t)lround(cfg->rated_torque_nm * 1000.0));
  add_step(m, d, true, 0x1016, 1, 4,
           ((uint32_t)cfg->master_node_id << 16) | cfg->drive_master_timeout_ms);
  add_step(m, d, true, 0x1017, 0, 2, cfg->drive_hb_ms);
  add_step(m, cfg->sensor_node_id, true, 0x1017, 0, 2, cfg->sensor_hb_ms);
  return 0;
}

void tb_co_master_fini(struct tb_co_master *m)
{
  if (m)
    memset(m, 0, sizeof *m);
}

static void push(struct tb_co_master *m, const struct can_frame *f)
{
  (void)tb_co_txq_push(&m->txq, f);
}

static void fail_startup(struct tb_co_master *m, int err, uint32_t abort_code)
{
  const struct tb_co_sdo_step *s = m->step < m->n_steps ? &m->steps[m->step] : NULL;
  m->st.phase = TB_CO_MASTER_FAILED;
  m->st.faults |= TB_CO_FAULT_STARTUP;
  m->st.startup_error = err;
  m->st.startup_abort_code = abort_code;
  m->st.startup_index = s ? s->index : 0;
  m->st.startup_sub = s ? s->sub : 0;
  m->sdo_in_flight = false;
}

static void send_sdo_request(struct tb_co_master *m, int64_t t_ns)
{
  const struct tb_co_sdo_step *s = &m->steps[m->step];
  struct tb_co_sdo req = {.index = s->index, .sub = s->sub};
  if (s->write) {
    req.kind = TB_CO_SDO_DOWNLOAD_REQ;
    req.size = s->size;
    req.value = s->value;
  } else {
    req.kind = TB_CO_SDO_UPLOAD_REQ;
  }
  struct can_frame f;
  if (tb_co_sdo_encode(&f, s->node_id, false, &req) == 0)
    push(m, &f);
  m->sdo_in_flight = true;
  m->sdo_deadline_ns = t_ns + m->cfg.sdo_timeout_ns;
}

static void handle_sdo(struct tb_co_master *m, const struct can_frame *f, int64_t t_ns)
{
  uint8_t node;
  bool from_server;
  struct tb_co_sdo rsp;
  int ret = tb_co_sdo_decode(f, &node, &from_server, &rsp);
  if (ret != 0 || !from_server) {
    tb_co_rx_bad(
        &m->st.rx, f, t_ns,
        "SDO response: DLC is not 8 or not an expedited response or abort"); /* segments, toggles,
                                                                                block transfers: not
                                                                                ours, ignored */
    return;
  }
  const struct tb_co_sdo_step *s = m->step < m->n_steps ? &m->steps[m->step] : NULL;
  if (m->st.phase != TB_CO_MASTER_CONFIG || !m->sdo_in_flight || !s || node != s->node_id ||
      rsp.index != s->index || rsp.sub != s->sub) {
    m->st.sdo_unexpected++; /* late answer to a timed-out request, or not asked for */
    m->st.rx.handled++;
    return;
  }
  m->st.rx.handled++;
  if (rsp.kind == TB_CO_SDO_ABORT) {
    m->st.sdo_aborts++;
    fail_startup(m, TB_EPROTO, rsp.abort_code);
    return;
  }
  bool ok = s->write ? rsp.kind == TB_CO_SDO_DOWNLOAD_RSP
                     : rsp.kind == TB_CO_SDO_UPLOAD_RSP && rsp.value == s->value;
  if (!ok) {
    if (!s->write && rsp.kind == TB_CO_SDO_UPLOAD_RSP) {
      fail_startup(m, TB_EPROTO, 0); /* read back a different value */
    } else {
      m->st.sdo_unexpected++;
    }
    return;
  }
  m->sdo_in_flight = false;
  m->step++;
  m->sdo_tries = 0;
}

static void handle_hb(struct tb_co_master *m, const struct can_frame *f, int64_t t_ns)
{
  uint8_t node;
  enum tb_co_nmt_state st;
  if (tb_co_hb_decode(f, &node, &st) != 0) {
    tb_co_rx_bad(&m->st.rx, f, t_ns,
                 "heartbeat: DLC is not 1 or the state is not 0x00/0x04/0x05/0x7F");
    return;
  }
  bool drive = node == m->cfg.drive_node_id;
  if (!drive && node != m->cfg.sensor_node_id) {
    m->st.rx.unknown++;
    return;
  }
  m->st.rx.handled++;
  if (drive) {
    m->st.drive_nmt = st;
    m->drive_hb_last_ns = t_ns;
    m->drive_hb_lost = false;
    if (st == TB_CO_NMT_BOOTUP)
      m->drive_booted = true;
  } else {
    m->st.sensor_nmt = st;
    m->sensor_hb_last_ns = t_ns;
    m->sensor_hb_lost = false;
    if (st == TB_CO_NMT_BOOTUP)
      m->sensor_booted = true;
  }
  if (m->st.phase == TB_CO_MASTER_RUNNING) {
    /* A boot-up or stop while running means the node was reset or stopped; pre-operational
     * is allowed for one heartbeat timeout after NMT start (a heartbeat in flight). */
    int64_t grace_ns =
        (int64_t)(drive ? m->cfg.drive_hb_timeout_ms : m->cfg.sensor_hb_timeout_ms) * NS_PER_MS;
    if (st == TB_CO_NMT_BOOTUP || st == TB_CO_NMT_STOPPED ||
        (st == TB_CO_NMT_PREOP && t_ns - m->run_start_ns > grace_ns))
      m->st.faults |= TB_CO_FAULT_NMT;
  }
}

static void handle_emcy(struct tb_co_master *m, const struct can_frame *f, int64_t t_ns)
{
  uint8_t node;
  struct tb_co_emcy e;
  if (tb_co_emcy_decode(f, &node, &e) != 0) {
    tb_co_rx_bad(&m->st.rx, f, t_ns, "EMCY: DLC is not 8");
    return;
  }
  if (node == m->cfg.drive_node_id) {
    m->st.drive_emcy_code = e.code;
    if (e.code != TB_CO_EMCY_NO_ERROR)
      m->st.faults |= TB_CO_FAULT_DRIVE_EMCY;
  } else if (node == m->cfg.sensor_node_id) {
    m->st.sensor_emcy_code = e.code;
    if (e.code != TB_CO_EMCY_NO_ERROR)
      m->st.faults |= TB_CO_FAULT_SENSOR_EMCY;
  } else {
    m->st.rx.unknown++;
    return;
  }
  m->st.rx.handled++;
}

int tb_co_master_process_rx(struct tb_co_master *m, const struct can_frame *f, int64_t t_ns)
{
  if (!m || !f)
    return TB_EINVAL;
  m->st.rx.frames++;
  if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) {
    m->st.rx.rtr_err++;
    return 0;
  }
  if (f->can_dlc > CAN_MAX_DLEN) {
    tb_co_rx_bad(&m->st.rx, f, t_ns, "DLC is above 8");
    return 0;
  }
  uint32_t id = f->can_id & CAN_SFF_MASK;
  uint32_t fn = id & 0x780u, node = id & 0x7Fu;
  if (fn == TB_CO_COB_HB && node != 0) {
    handle_hb(m, f, t_ns);
  } else if (fn == TB_CO_COB_EMCY && node != 0) {
    handle_emcy(m, f, t_ns);
  } else if (fn == TB_CO_COB_SDO_TX && node != 0) {
    handle_sdo(m, f, t_ns);
  } else if (id == TB_CO_COB_TPDO1 + m->cfg.drive_node_id) {
    struct tb_co_drive_tpdo p;
    if (tb_co_drive_tpdo_decode(f, m->cfg.drive_node_id, &p) != 0) {
      tb_co_rx_bad(&m->st.rx, f, t_ns, "drive TPDO1: DLC is not 8");
      return 0;
    }
    m->st.rx.handled++;
    enum tb_co402_state was = m->st.drive_state;
    m->st.statusword = p.statusword;
    m->st.drive_state = tb_co402_state_decode(p.statusword);
    if (was == TB_CO402_OPERATION_ENABLED && m->st.drive_state != TB_CO402_OPERATION_ENABLED &&
        m->req == TB_CO_REQ_ENABLE && m->last_cw == TB_CO402_CW_ENABLE_OP) {
      /* The drive left operation enabled by itself (fault, lost master, NMT): never
       * re-enable it behind the station's back; the station must ask again. */
      m->req = TB_CO_REQ_DISABLE;
      m->st.drive_dropouts++;
    }
    if (m->st.drive_state == TB_CO402_FAULT || m->st.drive_state == TB_CO402_FAULT_REACTION_ACTIVE)
      m->st.faults |= TB_CO_FAULT_DRIVE_STATE;
    m->st.drive_torque_nm =
        tb_co_torque_pm_to_nm(p.torque_actual_pm, m->cfg.gear_ratio, m->cfg.rated_torque_nm);
    m->st.drive_velocity_rad_s = tb_co_velocity_to_rad_s(p.velocity_actual);
    m->st.drive_pdo_t_ns = t_ns;
    m->drive_pdo_since_sync = true;
  } else if (id == TB_CO_COB_TPDO1 + m->cfg.sensor_node_id) {
    struct tb_co_sensor_tpdo p;
    if (tb_co_sensor_tpdo_decode(f, m->cfg.sensor_node_id, &p) != 0) {
      tb_co_rx_bad(&m->st.rx, f, t_ns, "sensor TPDO1: DLC is not 8");
      return 0;
    }
    m->st.rx.handled++;
    m->st.shaft_torque_nm = tb_co_shaft_torque_to_nm(p.shaft_torque);
    m->st.shaft_speed_rad_s = tb_co_velocity_to_rad_s(p.shaft_speed);
    m->st.sensor_pdo_t_ns = t_ns;
    m->sensor_pdo_since_sync = true;
  } else {
    m->st.rx.unknown++;
  }
  return 0;
}

/* Controlword that moves the drive from its reported state towards the request. */
static uint16_t next_controlword(struct tb_co_master *m)
{
  enum tb_co402_state s = m->st.drive_state;
  if (m->fault_reset_req) {
    if (s == TB_CO402_FAULT)
      return (m->last_cw & TB_CO402_CW_FAULT_RESET) ? TB_CO402_CW_DISABLE_VOLT
                                                    : TB_CO402_CW_FAULT_RESET;
    if (s != TB_CO402_FAULT_REACTION_ACTIVE)
      m->fault_reset_req = false; /* left fault (or never was in it) */
  }
  if (s == TB_CO402_FAULT || s == TB_CO402_FAULT_REACTION_ACTIVE || s == TB_CO402_NOT_READY ||
      s == TB_CO402_UNKNOWN)
    return TB_CO402_CW_DISABLE_VOLT;
  if (s == TB_CO402_QUICK_STOP_ACTIVE)
    return TB_CO402_CW_QUICK_STOP; /* hold it: the drive ends in switch on disabled */
  switch (m->req) {
  case TB_CO_REQ_QUICK_STOP: return TB_CO402_CW_QUICK_STOP;
  case TB_CO_REQ_DISABLE: return TB_CO402_CW_SHUTDOWN;
  case TB_CO_REQ_ENABLE:
    switch (s) {
    case TB_CO402_SWITCH_ON_DISABLED: return TB_CO402_CW_SHUTDOWN;
    case TB_CO402_READY_TO_SWITCH_ON: return TB_CO402_CW_SWITCH_ON;
    default: return TB_CO402_CW_ENABLE_OP;
    }
  }
  return TB_CO402_CW_DISABLE_VOLT;
}

static void send_cycle(struct tb_co_master *m)
{
  if (m->st.syncs > 0) {
    if (!m->drive_pdo_since_sync)
      m->st.drive_pdo_missed++;
    if (!m->sensor_pdo_since_sync)
      m->st.sensor_pdo_missed++;
  }
  m->drive_pdo_since_sync = m->sensor_pdo_since_sync = false;
  struct tb_co_drive_rpdo p = {.controlword = next_controlword(m)};
  if (m->st.drive_state == TB_CO402_OPERATION_ENABLED && m->req == TB_CO_REQ_ENABLE &&
      p.controlword == TB_CO402_CW_ENABLE_OP) {
    int ret;
    if (m->cfg.mode == TB_CO402_MODE_CST)
      ret = tb_co_torque_nm_to_pm(m->torque_cmd_nm, m->cfg.gear_ratio, m->cfg.rated_torque_nm,
                                  &p.target_torque_pm);
    else
      ret = tb_co_velocity_from_rad_s(m->velocity_cmd_rad_s, &p.target_velocity);
    if (ret != 0)
      m->st.cmd_clamped++; /* sent clamped to the object's range */
  }
  m->last_cw = p.controlword;
  struct can_frame f;
  if (tb_co_drive_rpdo_encode(&f, m->cfg.drive_node_id, &p) == 0)
    push(m, &f);
  if (tb_co_sync_encode(&f) == 0)
    push(m, &f);
  m->st.syncs++;
}

static void check_heartbeats(struct tb_co_master *m, int64_t t_ns)
{
  if (!m->drive_hb_lost &&
      t_ns - m->drive_hb_last_ns > (int64_t)m->cfg.drive_hb_timeout_ms * NS_PER_MS) {
    m->drive_hb_lost = true;
    m->st.hb_timeouts++;
  }
  if (!m->sensor_hb_lost &&
      t_ns - m->sensor_hb_last_ns > (int64_t)m->cfg.sensor_hb_timeout_ms * NS_PER_MS) {
    m->sensor_hb_lost = true;
    m->st.hb_timeouts++;
  }
  if (m->drive_hb_lost)
    m->st.faults |= TB_CO_FAULT_DRIVE_HB;
  if (m->sensor_hb_lost)
    m->st.faults |= TB_CO_FAULT_SENSOR_HB;
}

int tb_co_master_tick(struct tb_co_master *m, int64_t t_ns, struct can_frame *out, size_t max,
                      size_t *n)
{
  if (!m || !n || (!out && max > 0))
    return TB_EINVAL;
  struct can_frame f;
  if (!m->started) {
    m->started = true;
    if (tb_co_nmt_encode(&f, TB_CO_NMT_RESET_COMM, 0) == 0)
      push(m, &f);
    m->phase_deadline_ns = t_ns + m->cfg.boot_timeout_ns;
    m->next_hb_ns = t_ns;
  }
  if (t_ns >= m->next_hb_ns) {
    if (tb_co_hb_encode(&f, m->cfg.master_node_id, TB_CO_NMT_OPERATIONAL) == 0)
      push(m, &f);
    int64_t period = (int64_t)m->cfg.master_hb_ms * NS_PER_MS;
    m->next_hb_ns += period;
    if (m->next_hb_ns <= t_ns)
      m->next_hb_ns = t_ns + period;
  }
  switch (m->st.phase) {
  case TB_CO_MASTER_RESET:
    if (m->drive_booted && m->sensor_booted) {
      m->st.phase = TB_CO_MASTER_CONFIG;
      m->step = 0;
    } else if (t_ns > m->phase_deadline_ns) {
      fail_startup(m, TB_ETIMEDOUT, 0);
      break;
    } else {
      break;
    }
    /* fall through */
  case TB_CO_MASTER_CONFIG:
    if (m->sdo_in_flight && t_ns > m->sdo_deadline_ns) {
      m->st.sdo_timeouts++;
      const struct tb_co_sdo_step *s = &m->steps[m->step];
      struct tb_co_sdo a = {.kind = TB_CO_SDO_ABORT,
                            .index = s->index,
                            .sub = s->sub,
                            .abort_code = TB_CO_SDO_ABORT_TIMEOUT};
      if (tb_co_sdo_encode(&f, s->node_id, false, &a) == 0)
        push(m, &f);
      if (m->sdo_tries >= m->cfg.sdo_retries) {
        fail_startup(m, TB_ETIMEDOUT, TB_CO_SDO_ABORT_TIMEOUT);
        break;
      }
      m->sdo_tries++;
      m->sdo_in_flight = false;
    }
    if (m->sdo_in_flight)
      break;
    if (m->step < m->n_steps) {
      send_sdo_request(m, t_ns);
      break;
    }
    if (tb_co_nmt_encode(&f, TB_CO_NMT_START, 0) == 0)
      push(m, &f);
    m->st.phase = TB_CO_MASTER_RUNNING;
    m->run_start_ns = t_ns;
    m->drive_hb_last_ns = m->sensor_hb_last_ns = t_ns; /* monitoring starts now */
    m->next_sync_ns = t_ns + m->cfg.sync_period_ns;
    break;
  case TB_CO_MASTER_RUNNING:
    check_heartbeats(m, t_ns);
    /* A tick up to half a period early still sends this SYNC: a periodic caller whose
     * wake-up jitters around the period boundary gets exactly one SYNC per tick. */
    if (t_ns >= m->next_sync_ns - m->cfg.sync_period_ns / 2) {
      send_cycle(m);
      m->next_sync_ns += m->cfg.sync_period_ns;
      if (m->next_sync_ns - m->cfg.sync_period_ns / 2 <= t_ns) { /* caller late: no burst */
        m->next_sync_ns = t_ns + m->cfg.sync_period_ns;
        m->st.sync_late++;
      }
    }
    break;
  case TB_CO_MASTER_FAILED:
  case TB_CO_MASTER_STOPPED: break;
  }
  tb_co_txq_drain(&m->txq, out, max, n);
  return 0;
}

int tb_co_master_stop(struct tb_co_master *m)
{
  if (!m)
    return TB_EINVAL;
  struct can_frame f;
  m->req = TB_CO_REQ_QUICK_STOP;
  if (tb_co_nmt_encode(&f, TB_CO_NMT_STOP, 0) == 0)
    push(m, &f);
  m->st.phase = TB_CO_MASTER_STOPPED;
  m->sdo_in_flight = false;
  return 0;
}

int tb_co_master_restart(struct tb_co_master *m)
{
  if (!m)
    return TB_EINVAL;
  m->started = false; /* the next tick sends NMT reset communication */
  m->st.phase = TB_CO_MASTER_RESET;
  m->st.faults = 0;
  m->st.startup_error = 0;
  m->st.startup_abort_code = 0;
  m->st.startup_index = 0;
  m->st.startup_sub = 0;
  m->st.drive_state = TB_CO402_UNKNOWN;
  m->step = 0;
  m->sdo_in_flight = false;
  m->sdo_tries = 0;
  m->drive_booted = m->sensor_booted = false;
  m->drive_hb_lost = m->sensor_hb_lost = false;
  m->req = TB_CO_REQ_DISABLE;
  m->fault_reset_req = false;
  return 0;
}

int tb_co_master_request(struct tb_co_master *m, enum tb_co_master_request req)
{
  if (!m || (req != TB_CO_REQ_DISABLE && req != TB_CO_REQ_ENABLE && req != TB_CO_REQ_QUICK_STOP))
    return TB_EINVAL;
  m->req = req;
  return 0;
}

int tb_co_master_fault_reset(struct tb_co_master *m)
{
  if (!m)
    return TB_EINVAL;
  m->fault_reset_req = true;
  m->req = TB_CO_REQ_DISABLE;
  /* Sticky flags are cleared; causes that persist (lost heartbeat, drive still in fault)
   * set them again at the next tick or TPDO. */
  m->st.faults &= TB_CO_FAULT_STARTUP;
  return 0;
}

int tb_co_master_set_command(struct tb_co_master *m, double torque_nm, double velocity_rad_s)
{
  if (!m || !isfinite(torque_nm) || !isfinite(velocity_rad_s))
    return TB_EINVAL;
  m->torque_cmd_nm = torque_nm;
  m->velocity_cmd_rad_s = velocity_rad_s;
  return 0;
}

void tb_co_master_status(const struct tb_co_master *m, struct tb_co_master_status *st)
{
  *st = m->st;
  st->txq_dropped = m->txq.dropped;
}
