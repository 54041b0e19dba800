/* SPDX-License-Identifier: Apache-2.0 */
/* Simulated CiA 402 drive node: object dictionary, power state machine, PDOs, safe state on
 * heartbeat loss. */
#include <math.h>
#include <string.h>

#include "co_internal.h"

/* 0x1000 device type: bits 0-15 profile 402, bits 16-23 0x02 servo drive. */
#define DRIVE_DEVICE_TYPE 0x00020192u

static void set_state(struct tb_co_drive *d, enum tb_co402_state next, int transition)
{
  if (next == d->state)
    return;
  d->state = next;
  d->last_transition = transition;
  d->transitions++;
}

/* Begin a torque (and velocity) ramp to zero from the present command. */
static void start_ramp(struct tb_co_drive *d, int64_t t_ns)
{
  bool was_on = d->state == TB_CO402_OPERATION_ENABLED;
  d->ramp_start_ns = t_ns;
  d->ramp_from_pm = was_on ? d->target_torque_pm : 0;
  d->ramp_from_vel = was_on ? d->target_velocity : 0;
}

/* Quick stop as the reaction to a lost master (heartbeat, NMT): from operation enabled
 * ramp down (11, then 12 when done); from ready / switched on disable at once (7, 10). */
static void comm_loss_reaction(struct tb_co_drive *d, int64_t t_ns)
{
  switch (d->state) {
  case TB_CO402_OPERATION_ENABLED:
    start_ramp(d, t_ns);
    set_state(d, TB_CO402_QUICK_STOP_ACTIVE, 11);
    break;
  case TB_CO402_SWITCHED_ON: set_state(d, TB_CO402_SWITCH_ON_DISABLED, 10); break;
  case TB_CO402_READY_TO_SWITCH_ON: set_state(d, TB_CO402_SWITCH_ON_DISABLED, 7); break;
  default: break;
  }
}

static void apply_controlword(struct tb_co_drive *d, uint16_t cw, int64_t t_ns)
{
  int tr;
  enum tb_co402_state was = d->state;
  enum tb_co402_state next = tb_co402_next(d->state, cw, d->controlword, &tr);
  d->prev_controlword = d->controlword;
  d->controlword = cw;
  if (tr == 0)
    return;
  if (next == TB_CO402_QUICK_STOP_ACTIVE)
    start_ramp(d, t_ns);
  set_state(d, next, tr);
  if (was == TB_CO402_FAULT && tr == 15) {
    d->fault_code = 0;
    d->s.err_reg_app = 0;
    d->s.err_reg = d->s.hb_cons_lost ? (TB_CO_ERR_REG_GENERIC | TB_CO_ERR_REG_COMM) : 0;
    tb_co_slave_emcy(&d->s, TB_CO_EMCY_NO_ERROR, d->s.err_reg);
  }
}

static void reset_application(struct tb_co_drive *d)
{
  d->state = TB_CO402_SWITCH_ON_DISABLED;
  d->controlword = d->prev_controlword = 0;
  d->mode = d->mode_display = 0;
  d->target_torque_pm = 0;
  d->target_velocity = 0;
  d->rated_torque_mnm = d->rated_torque_default_mnm;
  d->rpdo_pending = false;
  d->fault_code = 0;
  d->s.err_reg_app = 0;
  d->s.err_reg = 0;
}

static uint32_t od_read(void *obj, uint16_t index, uint8_t sub, uint32_t *v, uint8_t *size)
{
  struct tb_co_drive *d = obj;
  switch (index) {
  case 0x603F:
    *v = d->fault_code;
    *size = 2;
    break;
  case 0x6040:
    *v = d->controlword;
    *size = 2;
    break;
  case 0x6041:
    *v = tb_co_drive_statusword(d);
    *size = 2;
    break;
  case 0x6060:
    *v = (uint8_t)d->mode;
    *size = 1;
    break;
  case 0x6061:
    *v = (uint8_t)d->mode_display;
    *size = 1;
    break;
  case 0x606C:
    *v = (uint32_t)d->velocity_actual;
    *size = 4;
    break;
  case 0x6071:
    *v = (uint16_t)d->target_torque_pm;
    *size = 2;
    break;
  case 0x6076:
    *v = d->rated_torque_mnm;
    *size = 4;
    break;
  case 0x6077:
    *v = (uint16_t)d->torque_actual_pm;
    *size = 2;
    break;
  case 0x60FF:
    *v = (uint32_t)d->target_velocity;
    *size = 4;
    break;
  default: return TB_CO_SDO_ABORT_NO_OBJECT;
  }
  return sub == 0 ? 0 : TB_CO_SDO_ABORT_NO_SUB;
}

static uint32_t od_write(void *obj, uint16_t index, uint8_t sub, uint32_t v, uint8_t size)
{
  struct tb_co_drive *d = obj;
  uint8_t want;
  switch (index) {
  case 0x603F:
  case 0x6041:
  case 0x6061:
  case 0x606C:
  case 0x6077: return sub == 0 ? TB_CO_SDO_ABORT_READ_ONLY : TB_CO_SDO_ABORT_NO_SUB;
  case 0x6040:
  case 0x6071: want = 2; break;
  case 0x6060: want = 1; break;
  case 0x6076:
  case 0x60FF: want = 4; break;
  default: return TB_CO_SDO_ABORT_NO_OBJECT;
  }
  if (sub != 0)
    return TB_CO_SDO_ABORT_NO_SUB;
  if (size != want)
    return TB_CO_SDO_ABORT_LENGTH;
  switch (index) {
  case 0x6040: apply_controlword(d, (uint16_t)v, d->now_ns); break;
  case 0x6071: d->target_torque_pm = tb_co_i16((uint16_t)v); break;
  case 0x60FF: d->target_velocity = tb_co_i32(v); break;
  case 0x6060:
    if (v != TB_CO402_MODE_CST && v != TB_CO402_MODE_CSV)
      return TB_CO_SDO_ABORT_RANGE;
    d->mode = d->mode_display = (int8_t)v;
    break;
  case 0x6076:
    if (v == 0)
      return TB_CO_SDO_ABORT_RANGE;
    if (d->state == TB_CO402_OPERATION_ENABLED || d->state == TB_CO402_QUICK_STOP_ACTIVE ||
        d->state == TB_CO402_FAULT_REACTION_ACTIVE)
      return TB_CO_SDO_ABORT_STATE; /* not while torque is on */
    d->rated_torque_mnm = v;
    break;
  default: break;
  }
  return 0;
}

static const struct tb_co_od_ops drive_ops = {
    .device_type = DRIVE_DEVICE_TYPE, .read = od_read, .write = od_write};

int tb_co_drive_init(struct tb_co_drive *d, const struct tb_co_drive_cfg *cfg)
{
  if (!d || !cfg || cfg->node_id < 1 || cfg->node_id > TB_CO_NODE_ID_MAX ||
      !isfinite(cfg->rated_torque_nm) || cfg->rated_torque_nm <= 0.0 ||
      cfg->rated_torque_nm > 4e6 || cfg->quick_stop_ramp_ns < 0 ||
      (cfg->hb_consumer & 0xFF800000u) != 0)
    return TB_EINVAL;
  memset(d, 0, sizeof *d);
  tb_co_slave_init(&d->s, cfg->node_id, cfg->hb_producer_ms, cfg->hb_consumer);
  d->rated_torque_default_mnm = (uint32_t)lround(cfg->rated_torque_nm * 1000.0);
  if (d->rated_torque_default_mnm == 0)
    d->rated_torque_default_mnm = 1;
  d->quick_stop_ramp_ns = cfg->quick_stop_ramp_ns;
  reset_application(d); /* transitions 0 and 1 happen at once on this simulated drive */
  return 0;
}

void tb_co_drive_fini(struct tb_co_drive *d)
{
  if (d)
    memset(d, 0, sizeof *d);
}

static void on_sync(struct tb_co_drive *d, int64_t t_ns)
{
  /* Synchronous RPDO (transmission type 1): data received since the last SYNC are
   * applied now, then TPDO1 samples the actual values. */
  if (d->rpdo_pending) {
    d->rpdo_pending = false;
    d->target_torque_pm = d->rpdo.target_torque_pm;
    d->target_velocity = d->rpdo.target_velocity;
    apply_controlword(d, d->rpdo.controlword, t_ns);
  }
  struct tb_co_drive_tpdo p = {.statusword = tb_co_drive_statusword(d),
                               .torque_actual_pm = d->torque_actual_pm,
                               .velocity_actual = d->velocity_actual};
  struct can_frame f;
  if (tb_co_drive_tpdo_encode(&f, d->s.node_id, &p) == 0)
    (void)tb_co_txq_push(&d->s.txq, &f);
}

int tb_co_drive_process_rx(struct tb_co_drive *d, const struct can_frame *f, int64_t t_ns)
{
  if (!d || !f)
    return TB_EINVAL;
  d->now_ns = t_ns;
  enum tb_co_nmt_cmd cmd;
  enum tb_co_nmt_state nmt_before = d->s.nmt;
  switch (tb_co_slave_rx(&d->s, f, t_ns, &drive_ops, d, &cmd)) {
  case TB_CO_SLAVE_RX_DONE: return 0;
  case TB_CO_SLAVE_RX_SYNC: on_sync(d, t_ns); return 0;
  case TB_CO_SLAVE_RX_NMT:
    if (cmd == TB_CO_NMT_RESET_NODE) {
      reset_application(d);
    } else if (nmt_before == TB_CO_NMT_OPERATIONAL && d->s.nmt != TB_CO_NMT_OPERATIONAL) {
      d->rpdo_pending = false;
      comm_loss_reaction(d, t_ns); /* PDOs stop: behave as on a lost master */
    }
    return 0;
  case TB_CO_SLAVE_RX_OTHER: break;
  }
  if ((f->can_id & CAN_SFF_MASK) == TB_CO_COB_RPDO1 + d->s.node_id) {
    if (d->s.nmt != TB_CO_NMT_OPERATIONAL) {
      d->s.rx.unknown++; /* PDOs are only processed in operational */
      return 0;
    }
    struct tb_co_drive_rpdo p;
    if (tb_co_drive_rpdo_decode(f, d->s.node_id, &p) != 0) {
      tb_co_rx_bad(&d->s.rx, f, t_ns, "RPDO1: DLC is not 8");
      tb_co_slave_emcy(&d->s, TB_CO_EMCY_RPDO_LEN, d->s.err_reg); /* CiA 301 PDO length */
      return 0;
    }
    d->s.rx.handled++;
    d->rpdo = p;
    d->rpdo_pending = true;
    return 0;
  }
  d->s.rx.unknown++;
  return 0;
}

int tb_co_drive_tick(struct tb_co_drive *d, int64_t t_ns, struct can_frame *out, size_t max,
                     size_t *n)
{
  if (!d || !n || (!out && max > 0))
    return TB_EINVAL;
  d->now_ns = t_ns;
  if (tb_co_slave_tick(&d->s, t_ns))
    comm_loss_reaction(d, t_ns);
  bool ramp_done = t_ns - d->ramp_start_ns >= d->quick_stop_ramp_ns;
  if (d->state == TB_CO402_QUICK_STOP_ACTIVE && ramp_done)
    set_state(d, TB_CO402_SWITCH_ON_DISABLED, 12);
  else if (d->state == TB_CO402_FAULT_REACTION_ACTIVE && ramp_done)
    set_state(d, TB_CO402_FAULT, 14);
  tb_co_txq_drain(&d->s.txq, out, max, n);
  return 0;
}

int tb_co_drive_set_actual(struct tb_co_drive *d, double torque_nm, double velocity_rad_s)
{
  if (!d || !isfinite(torque_nm) || isnan(velocity_rad_s))
    return TB_EINVAL;
  int ret = tb_co_torque_nm_to_pm(torque_nm, 1.0, (double)d->rated_torque_mnm * 1e-3,
                                  &d->torque_actual_pm);
  int ret2 = tb_co_velocity_from_rad_s(velocity_rad_s, &d->velocity_actual);
  return ret ? ret : ret2;
}

int tb_co_drive_raise_fault(struct tb_co_drive *d, uint16_t emcy_code, uint8_t err_reg_bits,
                            int64_t t_ns)
{
  if (!d || emcy_code == 0)
    return TB_EINVAL;
  if (d->state == TB_CO402_FAULT || d->state == TB_CO402_FAULT_REACTION_ACTIVE)
    return 0; /* one fault at a time; the first one is kept */
  start_ramp(d, t_ns);
  set_state(d, TB_CO402_FAULT_REACTION_ACTIVE, 13);
  d->fault_code = emcy_code;
  d->s.err_reg_app = (uint8_t)(TB_CO_ERR_REG_GENERIC | err_reg_bits);
  d->s.err_reg |= d->s.err_reg_app;
  tb_co_slave_emcy(&d->s, emcy_code, d->s.err_reg);
  return 0;
}

/* Fraction of the ramp still to go at t_ns, 1 at the start, 0 at the end. */
static double ramp_left(const struct tb_co_drive *d, int64_t t_ns)
{
  if (d->quick_stop_ramp_ns <= 0)
    return 0.0;
  double x = 1.0 - (double)(t_ns - d->ramp_start_ns) / (double)d->quick_stop_ramp_ns;
  return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

void tb_co_drive_output(const struct tb_co_drive *d, int64_t t_ns, struct tb_co_drive_output *o)
{
  memset(o, 0, sizeof *o);
  o->mode = (enum tb_co402_mode)d->mode_display;
  double rated_nm = (double)d->rated_torque_mnm * 1e-3;
  bool csv = d->mode_display == TB_CO402_MODE_CSV;
  bool cst = d->mode_display == TB_CO402_MODE_CST;
  if (d->state == TB_CO402_OPERATION_ENABLED) {
    o->torque_on = true;
    if (cst)
      o->torque_nm = tb_co_torque_pm_to_nm(d->target_torque_pm, 1.0, rated_nm);
    if (csv)
      o->velocity_rad_s = tb_co_velocity_to_rad_s(d->target_velocity);
  } else if (d->state == TB_CO402_QUICK_STOP_ACTIVE || d->state == TB_CO402_FAULT_REACTION_ACTIVE) {
    double k = ramp_left(d, t_ns);
    o->torque_on = true;
    if (cst)
      o->torque_nm = k * tb_co_torque_pm_to_nm(d->ramp_from_pm, 1.0, rated_nm);
    if (csv)
      o->velocity_rad_s = k * tb_co_velocity_to_rad_s(d->ramp_from_vel);
  }
}

enum tb_co402_state tb_co_drive_state(const struct tb_co_drive *d)
{
  return d->state;
}

uint16_t tb_co_drive_statusword(const struct tb_co_drive *d)
{
  uint16_t sw = tb_co402_state_bits(d->state);
  switch (d->state) {
  case TB_CO402_READY_TO_SWITCH_ON:
  case TB_CO402_SWITCHED_ON:
  case TB_CO402_OPERATION_ENABLED:
  case TB_CO402_QUICK_STOP_ACTIVE:
  case TB_CO402_FAULT_REACTION_ACTIVE: sw |= TB_CO402_SW_VOLTAGE_ENABLED; break;
  default: break;
  }
  if (d->state == TB_CO402_OPERATION_ENABLED)
    sw |= TB_CO402_SW_FOLLOWING;
  if (d->s.hb_cons_lost)
    sw |= TB_CO402_SW_WARNING;
  sw |= TB_CO402_SW_REMOTE;
  return sw;
}
