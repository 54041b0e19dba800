/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: arbitrary frames into every decoder and into a master, drive and sensor on one
 * bus. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tb/canopen.h"

/*
 * Input: byte 0 picks the mode (CST/CSV); then records of 12 bytes:
 *   0-1  identifier, little-endian; bit 15 sets CAN_RTR_FLAG, bit 14 CAN_EFF_FLAG,
 *        bit 13 CAN_ERR_FLAG, bits 0-10 the identifier
 *   2    can_dlc as given (0..255: the decoders must cope with any value)
 *   3    bits 0-1: who receives it (0 master, 1 drive, 2 sensor, 3 all);
 *        bits 2-7: simulated time to advance afterwards, in 0.5 ms steps
 *   4-11 data
 * Between records the three nodes tick and hear each other, so that the fuzzer can
 * steer them through start-up into running and enabled states.
 */

#define MS 1000000LL

static void check_stats(const struct tb_co_rx_stats *s)
{
  if (s->frames != s->handled + s->malformed + s->unknown + s->rtr_err)
    abort(); /* every frame must be counted exactly once */
}

static void decode_all(const struct can_frame *f)
{
  enum tb_co_nmt_cmd cmd;
  enum tb_co_nmt_state st;
  uint8_t node;
  bool srv;
  struct tb_co_emcy e;
  struct tb_co_sdo s;
  struct tb_co_drive_rpdo r;
  struct tb_co_drive_tpdo t;
  struct tb_co_sensor_tpdo p;
  int rets[9];
  rets[0] = tb_co_nmt_decode(f, &cmd, &node);
  rets[1] = tb_co_sync_decode(f);
  rets[2] = tb_co_hb_decode(f, &node, &st);
  rets[3] = tb_co_emcy_decode(f, &node, &e);
  rets[4] = tb_co_sdo_decode(f, &node, &srv, &s);
  rets[5] = tb_co_drive_rpdo_decode(f, 2, &r);
  rets[6] = tb_co_drive_tpdo_decode(f, 2, &t);
  rets[7] = tb_co_sensor_tpdo_decode(f, 3, &p);
  rets[8] = 0;
  for (int i = 0; i < 9; i++)
    if (rets[i] != 0 && rets[i] != TB_ENOENT && rets[i] != TB_EPARSE)
      abort();
  /* Re-encoding what decoded must give the same bytes (SDO aside: it normalises). */
  struct can_frame g;
  if (rets[2] == 0 && (tb_co_hb_encode(&g, node, st) != 0 || memcmp(g.data, f->data, 1) != 0))
    abort();
  if (rets[5] == 0 && (tb_co_drive_rpdo_encode(&g, 2, &r) != 0 || memcmp(g.data, f->data, 8)))
    abort();
  (void)tb_co402_state_decode((uint16_t)(f->data[0] | (f->data[1] << 8)));
  (void)tb_co402_next((enum tb_co402_state)(f->data[2] % TB_CO402_UNKNOWN),
                      (uint16_t)(f->data[0] | (f->data[1] << 8)), f->data[3], NULL);
}

struct sys {
  struct tb_co_master m;
  struct tb_co_drive d;
  struct tb_co_sensor s;
};

static void exchange(struct sys *y, int64_t t)
{
  struct can_frame out[TB_CO_TXQ_LEN];
  size_t n;
  if (tb_co_master_tick(&y->m, t, out, TB_CO_TXQ_LEN, &n))
    abort();
  for (size_t i = 0; i < n; i++)
    if (tb_co_drive_process_rx(&y->d, &out[i], t) || tb_co_sensor_process_rx(&y->s, &out[i], t))
      abort();
  if (tb_co_drive_tick(&y->d, t, out, TB_CO_TXQ_LEN, &n))
    abort();
  for (size_t i = 0; i < n; i++)
    if (tb_co_master_process_rx(&y->m, &out[i], t) || tb_co_sensor_process_rx(&y->s, &out[i], t))
      abort();
  if (tb_co_sensor_tick(&y->s, t, out, TB_CO_TXQ_LEN, &n))
    abort();
  for (size_t i = 0; i < n; i++)
    if (tb_co_master_process_rx(&y->m, &out[i], t) || tb_co_drive_process_rx(&y->d, &out[i], t))
      abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static struct sys y;
  if (size < 1)
    return 0;
  struct tb_co_master_cfg mc = {
      .master_node_id = 1,
      .drive_node_id = 2,
      .sensor_node_id = 3,
      .sync_period_ns = 1 * MS,
      .master_hb_ms = 10,
      .drive_hb_ms = 10,
      .sensor_hb_ms = 10,
      .drive_hb_timeout_ms = 25,
      .sensor_hb_timeout_ms = 25,
      .drive_master_timeout_ms = 25,
      .sdo_timeout_ns = 5 * MS,
      .sdo_retries = 1,
      .boot_timeout_ns = 50 * MS,
      .rated_torque_nm = 100.0,
      .gear_ratio = 5.0,
      .mode = (data[0] & 1) ? TB_CO402_MODE_CSV : TB_CO402_MODE_CST,
      .bitrate_bps = 1e6,
  };
  struct tb_co_drive_cfg dc = {.node_id = 2, .rated_torque_nm = 1.0, .quick_stop_ramp_ns = 3 * MS};
  struct tb_co_sensor_cfg sc = {.node_id = 3, .hb_producer_ms = (uint16_t)(data[0] >> 4)};
  if (tb_co_master_init(&y.m, &mc, NULL, 0) || tb_co_drive_init(&y.d, &dc) ||
      tb_co_sensor_init(&y.s, &sc))
    abort();
  if (tb_co_master_request(&y.m, (data[0] & 2) ? TB_CO_REQ_ENABLE : TB_CO_REQ_DISABLE) ||
      tb_co_master_set_command(&y.m, 250.0, 50.0))
    abort();
  int64_t t = 0;
  for (int i = 0; i < 12; i++) { /* start-up, so that inputs meet a running system */
    exchange(&y, t);
    t += MS;
  }
  for (size_t off = 1; off + 12 <= size; off += 12) {
    const uint8_t *r = &data[off];
    struct can_frame f;
    memset(&f, 0, sizeof f);
    uint16_t raw = (uint16_t)(r[0] | (r[1] << 8));
    f.can_id = raw & 0x7FFu;
    if (raw & 0x8000u)
      f.can_id |= CAN_RTR_FLAG;
    if (raw & 0x4000u)
      f.can_id |= CAN_EFF_FLAG | ((uint32_t)r[5] << 11);
    if (raw & 0x2000u)
      f.can_id |= CAN_ERR_FLAG;
    f.can_dlc = r[2];
    memcpy(f.data, &r[4], 8);
    decode_all(&f);
    unsigned who = r[3] & 3u;
    if ((who == 0 || who == 3) && tb_co_master_process_rx(&y.m, &f, t))
      abort();
    if ((who == 1 || who == 3) && tb_co_drive_process_rx(&y.d, &f, t))
      abort();
    if ((who == 2 || who == 3) && tb_co_sensor_process_rx(&y.s, &f, t))
      abort();
    if (r[3] & 0x80u)
      if (tb_co_master_fault_reset(&y.m))
        abort();
    t += (int64_t)(r[3] >> 2) * (MS / 2);
    exchange(&y, t);
  }
  struct tb_co_master_status st;
  tb_co_master_status(&y.m, &st);
  check_stats(&st.rx);
  check_stats(&y.d.s.rx);
  check_stats(&y.s.s.rx);
  if (tb_co_drive_state(&y.d) >= TB_CO402_UNKNOWN)
    abort();
  return 0;
}
