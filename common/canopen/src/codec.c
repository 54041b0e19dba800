/* SPDX-License-Identifier: Apache-2.0 */
/* CANopen frame codecs (NMT, SYNC, heartbeat, EMCY, expedited SDO, bench PDOs), scaling, bus load.
 */
#include <math.h>
#include <string.h>

#include "tb/canopen.h"
#include "co_internal.h"

/* Standard data frame with an 11-bit identifier and nothing else set. */
static bool plain_frame(const struct can_frame *f)
{
  return (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0;
}

static void frame_start(struct can_frame *f, uint32_t id, uint8_t dlc)
{
  memset(f, 0, sizeof *f);
  f->can_id = id;
  f->can_dlc = dlc;
}

static bool valid_node(uint8_t node_id)
{
  return node_id >= 1 && node_id <= TB_CO_NODE_ID_MAX;
}

void tb_co_put_u16(uint8_t *p, uint16_t v)
{
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

void tb_co_put_u32(uint8_t *p, uint32_t v)
{
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)(v >> 24);
}

uint16_t tb_co_get_u16(const uint8_t *p)
{
  return (uint16_t)(p[0] | (p[1] << 8));
}

uint32_t tb_co_get_u32(const uint8_t *p)
{
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Two's-complement reinterpretation without implementation-defined conversions. */
int16_t tb_co_i16(uint16_t v)
{
  return v < 0x8000u ? (int16_t)v : (int16_t)(-(int32_t)(0x10000u - v));
}

int32_t tb_co_i32(uint32_t v)
{
  return v < 0x80000000u ? (int32_t)v : (int32_t)(-(int64_t)(0x100000000ull - v));
}

/* ----- NMT ----- */

int tb_co_nmt_encode(struct can_frame *f, enum tb_co_nmt_cmd cmd, uint8_t node_id)
{
  if (!f || node_id > TB_CO_NODE_ID_MAX)
    return TB_EINVAL;
  switch (cmd) {
  case TB_CO_NMT_START:
  case TB_CO_NMT_STOP:
  case TB_CO_NMT_ENTER_PREOP:
  case TB_CO_NMT_RESET_NODE:
  case TB_CO_NMT_RESET_COMM: break;
  default: return TB_EINVAL;
  }
  frame_start(f, TB_CO_COB_NMT, 2);
  f->data[0] = (uint8_t)cmd;
  f->data[1] = node_id;
  return 0;
}

int tb_co_nmt_decode(const struct can_frame *f, enum tb_co_nmt_cmd *cmd, uint8_t *node_id)
{
  if (!f || !cmd || !node_id)
    return TB_EINVAL;
  if (!plain_frame(f) || f->can_id != TB_CO_COB_NMT)
    return TB_ENOENT;
  if (f->can_dlc != 2 || f->data[1] > TB_CO_NODE_ID_MAX)
    return TB_EPARSE;
  switch (f->data[0]) {
  case TB_CO_NMT_START:
  case TB_CO_NMT_STOP:
  case TB_CO_NMT_ENTER_PREOP:
  case TB_CO_NMT_RESET_NODE:
  case TB_CO_NMT_RESET_COMM: break;
  default: return TB_EPARSE;
  }
  *cmd = (enum tb_co_nmt_cmd)f->data[0];
  *node_id = f->data[1];
  return 0;
}

/* ----- SYNC ----- */

int tb_co_sync_encode(struct can_frame *f)
{
  if (!f)
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_SYNC, 0);
  return 0;
}

int tb_co_sync_decode(const struct can_frame *f)
{
  if (!f)
    return TB_EINVAL;
  if (!plain_frame(f) || f->can_id != TB_CO_COB_SYNC)
    return TB_ENOENT;
  /* CiA 301: DLC 0, or DLC 1 with a counter 1..240 when the counter is in use. */
  if (f->can_dlc == 0)
    return 0;
  if (f->can_dlc == 1 && f->data[0] >= 1 && f->data[0] <= 240)
    return 0;
  return TB_EPARSE;
}

/* ----- Heartbeat ----- */

static bool valid_nmt_state(uint8_t s)
{
  return s == TB_CO_NMT_BOOTUP || s == TB_CO_NMT_STOPPED || s == TB_CO_NMT_OPERATIONAL ||
         s == TB_CO_NMT_PREOP;
}

int tb_co_hb_encode(struct can_frame *f, uint8_t node_id, enum tb_co_nmt_state st)
{
  if (!f || !valid_node(node_id) || !valid_nmt_state((uint8_t)st))
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_HB + node_id, 1);
  f->data[0] = (uint8_t)st;
  return 0;
}

int tb_co_hb_decode(const struct can_frame *f, uint8_t *node_id, enum tb_co_nmt_state *st)
{
  if (!f || !node_id || !st)
    return TB_EINVAL;
  if (!plain_frame(f) || f->can_id <= TB_CO_COB_HB || f->can_id > TB_CO_COB_HB + 127u)
    return TB_ENOENT;
  /* Bit 7 of the state byte is the (unused here) node-guarding toggle: must be 0. */
  if (f->can_dlc != 1 || !valid_nmt_state(f->data[0]))
    return TB_EPARSE;
  *node_id = (uint8_t)(f->can_id - TB_CO_COB_HB);
  *st = (enum tb_co_nmt_state)f->data[0];
  return 0;
}

/* ----- EMCY ----- */

int tb_co_emcy_encode(struct can_frame *f, uint8_t node_id, const struct tb_co_emcy *e)
{
  if (!f || !e || !valid_node(node_id))
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_EMCY + node_id, 8);
  tb_co_put_u16(&f->data[0], e->code);
  f->data[2] = e->reg;
  memcpy(&f->data[3], e->mfr, 5);
  return 0;
}

int tb_co_emcy_decode(const struct can_frame *f, uint8_t *node_id, struct tb_co_emcy *e)
{
  if (!f || !node_id || !e)
    return TB_EINVAL;
  if (!plain_frame(f) || f->can_id <= TB_CO_COB_EMCY || f->can_id > TB_CO_COB_EMCY + 127u)
    return TB_ENOENT;
  if (f->can_dlc != 8)
    return TB_EPARSE;
  *node_id = (uint8_t)(f->can_id - TB_CO_COB_EMCY);
  e->code = tb_co_get_u16(&f->data[0]);
  e->reg = f->data[2];
  memcpy(e->mfr, &f->data[3], 5);
  return 0;
}

/* ----- SDO (expedited only) -----
 * Byte 0, command specifier (CiA 301):
 *   client download initiate  001x nnes   (ccs 1); expedited: e=1, s=1, n = 4 - size
 *   server download response  0110 0000   (scs 3)
 *   client upload initiate    0100 0000   (ccs 2)
 *   server upload response    010x nnes   (scs 2)
 *   abort                     1000 0000   (cs 4), abort code in bytes 4..7
 * Bytes 1-2 index (LE), byte 3 sub-index, bytes 4-7 data.
 */

int tb_co_sdo_encode(struct can_frame *f, uint8_t node_id, bool from_server,
                     const struct tb_co_sdo *s)
{
  if (!f || !s || !valid_node(node_id))
    return TB_EINVAL;
  uint8_t cs;
  bool server;
  switch (s->kind) {
  case TB_CO_SDO_DOWNLOAD_REQ:
  case TB_CO_SDO_UPLOAD_RSP:
    if (s->size < 1 || s->size > 4 || (s->size < 4 && (s->value >> (8u * s->size)) != 0))
      return TB_EINVAL;
    cs = (uint8_t)((s->kind == TB_CO_SDO_DOWNLOAD_REQ ? 0x20u : 0x40u) |
                   ((unsigned)(4 - s->size) << 2) | 0x03u);
    server = s->kind == TB_CO_SDO_UPLOAD_RSP;
    break;
  case TB_CO_SDO_DOWNLOAD_RSP:
    cs = 0x60;
    server = true;
    break;
  case TB_CO_SDO_UPLOAD_REQ:
    cs = 0x40;
    server = false;
    break;
  case TB_CO_SDO_ABORT:
    cs = 0x80;
    server = from_server;
    break;
  default: return TB_EINVAL;
  }
  frame_start(f, (server ? TB_CO_COB_SDO_TX : TB_CO_COB_SDO_RX) + node_id, 8);
  f->data[0] = cs;
  tb_co_put_u16(&f->data[1], s->index);
  f->data[3] = s->sub;
  if (s->kind == TB_CO_SDO_ABORT)
    tb_co_put_u32(&f->data[4], s->abort_code);
  else if (s->kind == TB_CO_SDO_DOWNLOAD_REQ || s->kind == TB_CO_SDO_UPLOAD_RSP)
    tb_co_put_u32(&f->data[4], s->value);
  return 0;
}

int tb_co_sdo_decode(const struct can_frame *f, uint8_t *node_id, bool *from_server,
                     struct tb_co_sdo *s)
{
  if (!f || !node_id || !from_server || !s)
    return TB_EINVAL;
  if (!plain_frame(f))
    return TB_ENOENT;
  bool server;
  if (f->can_id > TB_CO_COB_SDO_TX && f->can_id <= TB_CO_COB_SDO_TX + 127u)
    server = true;
  else if (f->can_id > TB_CO_COB_SDO_RX && f->can_id <= TB_CO_COB_SDO_RX + 127u)
    server = false;
  else
    return TB_ENOENT;
  memset(s, 0, sizeof *s);
  *node_id = (uint8_t)(f->can_id - (server ? TB_CO_COB_SDO_TX : TB_CO_COB_SDO_RX));
  *from_server = server;
  if (f->can_dlc != 8)
    return TB_EPARSE;
  uint8_t cs = f->data[0];
  s->index = tb_co_get_u16(&f->data[1]);
  s->sub = f->data[3];
  uint32_t data = tb_co_get_u32(&f->data[4]);
  unsigned spec = cs >> 5;
  if (spec == 4) {
    if (cs != 0x80)
      return TB_EPARSE;
    s->kind = TB_CO_SDO_ABORT;
    s->abort_code = data;
    return 0;
  }
  if (!server && spec == 1) { /* download initiate */
    if ((cs & 0x10u) || (cs & 0x02u) == 0)
      return TB_EPARSE; /* non-expedited (segmented) download: not supported */
    s->kind = TB_CO_SDO_DOWNLOAD_REQ;
  } else if (!server && spec == 2) {
    if (cs != 0x40)
      return TB_EPARSE;
    s->kind = TB_CO_SDO_UPLOAD_REQ;
    return 0;
  } else if (server && spec == 3) {
    if (cs != 0x60)
      return TB_EPARSE;
    s->kind = TB_CO_SDO_DOWNLOAD_RSP;
    return 0;
  } else if (server && spec == 2) { /* upload initiate response */
    if ((cs & 0x10u) || (cs & 0x02u) == 0)
      return TB_EPARSE; /* segmented upload: not supported */
    s->kind = TB_CO_SDO_UPLOAD_RSP;
  } else {
    return TB_EPARSE; /* segments, block transfer, wrong direction */
  }
  /* Expedited with data: size indicated (s=1) gives 4 - n bytes, else 4 bytes. */
  uint8_t size = (cs & 0x01u) ? (uint8_t)(4u - ((cs >> 2) & 0x03u)) : 4u;
  s->size = size;
  s->value = size == 4 ? data : (data & ((1u << (8u * size)) - 1u));
  return 0;
}

/* ----- Bench PDOs ----- */

static int pdo_check(const struct can_frame *f, uint32_t cob)
{
  if (!plain_frame(f) || f->can_id != cob)
    return TB_ENOENT;
  return f->can_dlc == 8 ? 0 : TB_EPARSE;
}

int tb_co_drive_rpdo_encode(struct can_frame *f, uint8_t node_id, const struct tb_co_drive_rpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_RPDO1 + node_id, 8);
  tb_co_put_u16(&f->data[0], p->controlword);
  tb_co_put_u16(&f->data[2], (uint16_t)p->target_torque_pm);
  tb_co_put_u32(&f->data[4], (uint32_t)p->target_velocity);
  return 0;
}

int tb_co_drive_rpdo_decode(const struct can_frame *f, uint8_t node_id, struct tb_co_drive_rpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  int ret = pdo_check(f, TB_CO_COB_RPDO1 + node_id);
  if (ret)
    return ret;
  p->controlword = tb_co_get_u16(&f->data[0]);
  p->target_torque_pm = tb_co_i16(tb_co_get_u16(&f->data[2]));
  p->target_velocity = tb_co_i32(tb_co_get_u32(&f->data[4]));
  return 0;
}

int tb_co_drive_tpdo_encode(struct can_frame *f, uint8_t node_id, const struct tb_co_drive_tpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_TPDO1 + node_id, 8);
  tb_co_put_u16(&f->data[0], p->statusword);
  tb_co_put_u16(&f->data[2], (uint16_t)p->torque_actual_pm);
  tb_co_put_u32(&f->data[4], (uint32_t)p->velocity_actual);
  return 0;
}

int tb_co_drive_tpdo_decode(const struct can_frame *f, uint8_t node_id, struct tb_co_drive_tpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  int ret = pdo_check(f, TB_CO_COB_TPDO1 + node_id);
  if (ret)
    return ret;
  p->statusword = tb_co_get_u16(&f->data[0]);
  p->torque_actual_pm = tb_co_i16(tb_co_get_u16(&f->data[2]));
  p->velocity_actual = tb_co_i32(tb_co_get_u32(&f->data[4]));
  return 0;
}

int tb_co_sensor_tpdo_encode(struct can_frame *f, uint8_t node_id,
                             const struct tb_co_sensor_tpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  frame_start(f, TB_CO_COB_TPDO1 + node_id, 8);
  tb_co_put_u32(&f->data[0], (uint32_t)p->shaft_torque);
  tb_co_put_u32(&f->data[4], (uint32_t)p->shaft_speed);
  return 0;
}

int tb_co_sensor_tpdo_decode(const struct can_frame *f, uint8_t node_id,
                             struct tb_co_sensor_tpdo *p)
{
  if (!f || !p || !valid_node(node_id))
    return TB_EINVAL;
  int ret = pdo_check(f, TB_CO_COB_TPDO1 + node_id);
  if (ret)
    return ret;
  p->shaft_torque = tb_co_i32(tb_co_get_u32(&f->data[0]));
  p->shaft_speed = tb_co_i32(tb_co_get_u32(&f->data[4]));
  return 0;
}

/* ----- Scaling ----- */

/* Round x to the nearest integer in [lo, hi]; TB_ERANGE when clamped. */
static int round_clamp(double x, double lo, double hi, double *out)
{
  double r = nearbyint(x);
  if (r < lo) {
    *out = lo;
    return TB_ERANGE;
  }
  if (r > hi) {
    *out = hi;
    return TB_ERANGE;
  }
  *out = r;
  return 0;
}

int tb_co_torque_nm_to_pm(double torque_nm, double gear_ratio, double rated_torque_nm, int16_t *pm)
{
  if (!pm || !isfinite(torque_nm) || !isfinite(gear_ratio) || !isfinite(rated_torque_nm) ||
      gear_ratio <= 0.0 || rated_torque_nm <= 0.0)
    return TB_EINVAL;
  double r;
  int ret = round_clamp(1000.0 * torque_nm / gear_ratio / rated_torque_nm, -32767.0, 32767.0, &r);
  *pm = (int16_t)r;
  return ret;
}

double tb_co_torque_pm_to_nm(int16_t pm, double gear_ratio, double rated_torque_nm)
{
  if (!(gear_ratio > 0.0) || !(rated_torque_nm > 0.0))
    return 0.0;
  return (double)pm * 1e-3 * rated_torque_nm * gear_ratio;
}

int tb_co_velocity_from_rad_s(double speed_rad_s, int32_t *counts)
{
  if (!counts || isnan(speed_rad_s))
    return TB_EINVAL;
  double r;
  int ret = round_clamp(speed_rad_s / TB_CO_VEL_UNIT_RAD_S, -2147483647.0, 2147483647.0, &r);
  *counts = (int32_t)r;
  return ret;
}

double tb_co_velocity_to_rad_s(int32_t counts)
{
  return (double)counts * TB_CO_VEL_UNIT_RAD_S;
}

int tb_co_shaft_torque_from_nm(double torque_nm, int32_t *counts)
{
  if (!counts || isnan(torque_nm))
    return TB_EINVAL;
  double r;
  int ret = round_clamp(torque_nm / TB_CO_TORQUE_UNIT_NM, -2147483647.0, 2147483647.0, &r);
  *counts = (int32_t)r;
  return ret;
}

double tb_co_shaft_torque_to_nm(int32_t counts)
{
  return (double)counts * TB_CO_TORQUE_UNIT_NM;
}

/* ----- Bus load ----- */

unsigned tb_co_frame_bits_worst(unsigned dlc)
{
  if (dlc > 8)
    dlc = 8;
  /* 34 bits of a standard frame are subject to stuffing besides the data (SOF, id, RTR,
   * IDE, r0, DLC, CRC); 13 are not (CRC delimiter, ACK, EOF, 3-bit interframe space).
   * At worst one stuff bit per 4 bits after the first. */
  return 47u + 8u * dlc + (34u + 8u * dlc - 1u) / 4u;
}

int tb_co_bus_load(double sync_rate_hz, double bitrate_bps, double heartbeat_period_s, double *load)
{
  if (!load || !isfinite(sync_rate_hz) || !isfinite(bitrate_bps) || !isfinite(heartbeat_period_s) ||
      sync_rate_hz <= 0.0 || bitrate_bps <= 0.0 || heartbeat_period_s < 0.0)
    return TB_EINVAL;
  /* Per SYNC: SYNC (0 bytes), drive RPDO1, drive TPDO1, sensor TPDO1 (8 bytes each). */
  double per_sync = (double)(tb_co_frame_bits_worst(0) + 3u * tb_co_frame_bits_worst(8));
  double bits_s = per_sync * sync_rate_hz;
  if (heartbeat_period_s > 0.0)
    bits_s += 3.0 * (double)tb_co_frame_bits_worst(1) / heartbeat_period_s;
  *load = bits_s / bitrate_bps;
  return 0;
}
