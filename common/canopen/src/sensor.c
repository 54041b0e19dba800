/* SPDX-License-Identifier: Apache-2.0 */
/* Simulated torque meter / encoder node: shaft torque and speed in a SYNC-triggered TPDO1. */
#include <math.h>
#include <string.h>

#include "co_internal.h"

/* 0x1000 device type: no standard profile (0), manufacturer-specific torque/speed meter. */
#define SENSOR_DEVICE_TYPE 0x00000000u

static uint32_t od_read(void *obj, uint16_t index, uint8_t sub, uint32_t *v, uint8_t *size)
{
  struct tb_co_sensor *s = obj;
  switch (index) {
  case 0x2010: *v = (uint32_t)s->shaft_torque; break;
  case 0x2011: *v = (uint32_t)s->shaft_speed; break;
  default: return TB_CO_SDO_ABORT_NO_OBJECT;
  }
  *size = 4;
  return sub == 0 ? 0 : TB_CO_SDO_ABORT_NO_SUB;
}

static uint32_t od_write(void *obj, uint16_t index, uint8_t sub, uint32_t v, uint8_t size)
{
  (void)obj;
  (void)v;
  (void)size;
  if (index == 0x2010 || index == 0x2011)
    return sub == 0 ? TB_CO_SDO_ABORT_READ_ONLY : TB_CO_SDO_ABORT_NO_SUB;
  return TB_CO_SDO_ABORT_NO_OBJECT;
}

static const struct tb_co_od_ops sensor_ops = {
    .device_type = SENSOR_DEVICE_TYPE, .read = od_read, .write = od_write};

int tb_co_sensor_init(struct tb_co_sensor *s, const struct tb_co_sensor_cfg *cfg)
{
  if (!s || !cfg || cfg->node_id < 1 || cfg->node_id > TB_CO_NODE_ID_MAX)
    return TB_EINVAL;
  memset(s, 0, sizeof *s);
  tb_co_slave_init(&s->s, cfg->node_id, cfg->hb_producer_ms, 0);
  return 0;
}

void tb_co_sensor_fini(struct tb_co_sensor *s)
{
  if (s)
    memset(s, 0, sizeof *s);
}

int tb_co_sensor_process_rx(struct tb_co_sensor *s, const struct can_frame *f, int64_t t_ns)
{
  if (!s || !f)
    return TB_EINVAL;
  enum tb_co_nmt_cmd cmd;
  switch (tb_co_slave_rx(&s->s, f, t_ns, &sensor_ops, s, &cmd)) {
  case TB_CO_SLAVE_RX_SYNC: {
    struct tb_co_sensor_tpdo p = {.shaft_torque = s->shaft_torque, .shaft_speed = s->shaft_speed};
    struct can_frame out;
    if (tb_co_sensor_tpdo_encode(&out, s->s.node_id, &p) == 0)
      (void)tb_co_txq_push(&s->s.txq, &out);
    return 0;
  }
  case TB_CO_SLAVE_RX_OTHER: s->s.rx.unknown++; return 0;
  case TB_CO_SLAVE_RX_DONE:
  case TB_CO_SLAVE_RX_NMT: return 0;
  }
  return 0;
}

int tb_co_sensor_tick(struct tb_co_sensor *s, int64_t t_ns, struct can_frame *out, size_t max,
                      size_t *n)
{
  if (!s || !n || (!out && max > 0))
    return TB_EINVAL;
  (void)tb_co_slave_tick(&s->s, t_ns);
  tb_co_txq_drain(&s->s.txq, out, max, n);
  return 0;
}

int tb_co_sensor_set_actual(struct tb_co_sensor *s, double torque_nm, double speed_rad_s)
{
  if (!s || isnan(torque_nm) || isnan(speed_rad_s))
    return TB_EINVAL;
  int ret = tb_co_shaft_torque_from_nm(torque_nm, &s->shaft_torque);
  int ret2 = tb_co_velocity_from_rad_s(speed_rad_s, &s->shaft_speed);
  return ret ? ret : ret2;
}

int tb_co_sensor_report(struct tb_co_sensor *s, uint16_t emcy_code)
{
  if (!s)
    return TB_EINVAL;
  s->s.err_reg_app = emcy_code ? TB_CO_ERR_REG_GENERIC : 0;
  s->s.err_reg = (uint8_t)(s->s.err_reg_app | (s->s.hb_cons_lost ? TB_CO_ERR_REG_COMM : 0));
  tb_co_slave_emcy(&s->s, emcy_code, s->s.err_reg);
  return 0;
}
