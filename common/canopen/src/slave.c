/* SPDX-License-Identifier: Apache-2.0 */
/* CiA 301 slave part shared by the drive and sensor nodes: NMT, heartbeat, SDO server, EMCY. */
#include <stdio.h>
#include <string.h>

#include "co_internal.h"

void tb_co_rx_bad(struct tb_co_rx_stats *s, const struct can_frame *f, int64_t t_ns,
                  const char *why)
{
  s->malformed++;
  s->last_bad_why = why;
  s->last_bad_id = f->can_id;
  s->last_bad_dlc = f->can_dlc;
  s->last_bad_t_ns = t_ns;
}

int tb_co_rx_describe(const struct tb_co_rx_stats *s, char *buf, size_t len)
{
  if (!s || !buf || len == 0)
    return 0;
  buf[0] = '\0';
  if (!s->last_bad_why)
    return 0;
  int64_t t = s->last_bad_t_ns;
  return snprintf(buf, len, "COB-ID 0x%03x DLC %u at t=%s%lld.%09lld s: %s",
                  (unsigned)(s->last_bad_id & CAN_SFF_MASK), (unsigned)s->last_bad_dlc,
                  t < 0 ? "-" : "", (long long)((t < 0 ? -t : t) / 1000000000),
                  (long long)((t < 0 ? -t : t) % 1000000000), s->last_bad_why);
}

void tb_co_txq_init(struct tb_co_txq *q)
{
  memset(q, 0, sizeof *q);
}

bool tb_co_txq_push(struct tb_co_txq *q, const struct can_frame *f)
{
  if (q->count == TB_CO_TXQ_LEN) {
    q->dropped++;
    return false;
  }
  q->f[(q->head + q->count) % TB_CO_TXQ_LEN] = *f;
  q->count++;
  return true;
}

void tb_co_txq_drain(struct tb_co_txq *q, struct can_frame *out, size_t max, size_t *n)
{
  size_t k = 0;
  while (q->count > 0 && k < max) {
    out[k++] = q->f[q->head];
    q->head = (q->head + 1) % TB_CO_TXQ_LEN;
    q->count--;
  }
  *n = k;
}

void tb_co_slave_init(struct tb_co_slave *s, uint8_t node_id, uint16_t hb_ms, uint32_t hb_cons)
{
  memset(s, 0, sizeof *s);
  s->node_id = node_id;
  s->nmt = TB_CO_NMT_BOOTUP;
  s->hb_producer_ms = hb_ms;
  s->hb_consumer = hb_cons;
  s->hb_producer_default = hb_ms;
  s->hb_consumer_default = hb_cons;
  tb_co_txq_init(&s->txq);
}

void tb_co_slave_emcy(struct tb_co_slave *s, uint16_t code, uint8_t reg)
{
  struct tb_co_emcy e = {.code = code, .reg = reg};
  struct can_frame f;
  if (tb_co_emcy_encode(&f, s->node_id, &e) == 0)
    (void)tb_co_txq_push(&s->txq, &f);
}

static void reset_comm(struct tb_co_slave *s)
{
  s->hb_producer_ms = s->hb_producer_default;
  s->hb_consumer = s->hb_consumer_default;
  s->hb_cons_active = false;
  s->hb_cons_lost = false;
  s->booted = false; /* boot-up goes out with the next tick */
  s->nmt = TB_CO_NMT_BOOTUP;
}

static void apply_nmt(struct tb_co_slave *s, enum tb_co_nmt_cmd cmd)
{
  switch (cmd) {
  case TB_CO_NMT_START:
    if (s->booted)
      s->nmt = TB_CO_NMT_OPERATIONAL;
    break;
  case TB_CO_NMT_STOP:
    if (s->booted)
      s->nmt = TB_CO_NMT_STOPPED;
    break;
  case TB_CO_NMT_ENTER_PREOP:
    if (s->booted)
      s->nmt = TB_CO_NMT_PREOP;
    break;
  case TB_CO_NMT_RESET_NODE:
  case TB_CO_NMT_RESET_COMM: reset_comm(s); break;
  }
}

static void sdo_reply(struct tb_co_slave *s, const struct tb_co_sdo *rsp)
{
  struct can_frame f;
  if (tb_co_sdo_encode(&f, s->node_id, true, rsp) == 0)
    (void)tb_co_txq_push(&s->txq, &f);
}

static void sdo_abort(struct tb_co_slave *s, uint16_t index, uint8_t sub, uint32_t code)
{
  struct tb_co_sdo a = {.kind = TB_CO_SDO_ABORT, .index = index, .sub = sub, .abort_code = code};
  sdo_reply(s, &a);
}

static void sdo_server(struct tb_co_slave *s, const struct can_frame *f, int64_t t_ns,
                       const struct tb_co_od_ops *ops, void *obj)
{
  uint8_t node;
  bool from_server;
  struct tb_co_sdo req;
  int ret = tb_co_sdo_decode(f, &node, &from_server, &req);
  if (ret == TB_EPARSE) {
    tb_co_rx_bad(
        &s->rx, f, t_ns,
        "SDO: DLC is not 8 or the command specifier is not an expedited initiate or abort");
    /* A request we cannot serve (segment, block, wrong DLC) gets an abort, as CiA 301
     * asks of a server receiving an unknown command specifier. */
    sdo_abort(s, req.index, req.sub, TB_CO_SDO_ABORT_CS);
    return;
  }
  if (ret != 0) {
    tb_co_rx_bad(&s->rx, f, t_ns, "SDO: not a request");
    return;
  }
  s->rx.handled++;
  struct tb_co_sdo rsp = {.index = req.index, .sub = req.sub};
  uint32_t abort;
  switch (req.kind) {
  case TB_CO_SDO_ABORT: return; /* transfers are single-frame: nothing in progress */
  case TB_CO_SDO_DOWNLOAD_REQ:
    if (req.index == 0x1000) { /* the device type exists and is read-only (CiA 301) */
      sdo_abort(s, req.index, req.sub,
                req.sub == 0 ? TB_CO_SDO_ABORT_READ_ONLY : TB_CO_SDO_ABORT_NO_SUB);
      return;
    }
    abort = ops->write(obj, req.index, req.sub, req.value, req.size);
    if (abort == TB_CO_SDO_ABORT_NO_OBJECT)
      abort = tb_co_slave_od_write(s, req.index, req.sub, req.value, req.size);
    if (abort) {
      sdo_abort(s, req.index, req.sub, abort);
      return;
    }
    rsp.kind = TB_CO_SDO_DOWNLOAD_RSP;
    sdo_reply(s, &rsp);
    return;
  case TB_CO_SDO_UPLOAD_REQ:
    if (req.index == 0x1000) {
      abort = req.sub == 0 ? 0 : TB_CO_SDO_ABORT_NO_SUB;
      rsp.value = ops->device_type;
      rsp.size = 4;
    } else {
      abort = ops->read(obj, req.index, req.sub, &rsp.value, &rsp.size);
      if (abort == TB_CO_SDO_ABORT_NO_OBJECT)
        abort = tb_co_slave_od_read(s, req.index, req.sub, &rsp.value, &rsp.size);
    }
    if (abort) {
      sdo_abort(s, req.index, req.sub, abort);
      return;
    }
    rsp.kind = TB_CO_SDO_UPLOAD_RSP;
    sdo_reply(s, &rsp);
    return;
  default: return; /* the decoder gives only requests and aborts on 0x600+id */
  }
}

enum tb_co_slave_rx tb_co_slave_rx(struct tb_co_slave *s, const struct can_frame *f, int64_t t_ns,
                                   const struct tb_co_od_ops *ops, void *obj,
                                   enum tb_co_nmt_cmd *cmd)
{
  s->rx.frames++;
  if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) {
    s->rx.rtr_err++;
    return TB_CO_SLAVE_RX_DONE;
  }
  if (f->can_dlc > CAN_MAX_DLEN) {
    tb_co_rx_bad(&s->rx, f, t_ns, "DLC is above 8");
    return TB_CO_SLAVE_RX_DONE;
  }
  uint32_t id = f->can_id & CAN_SFF_MASK;
  if (id == TB_CO_COB_NMT) {
    uint8_t node;
    if (tb_co_nmt_decode(f, cmd, &node) != 0) {
      tb_co_rx_bad(&s->rx, f, t_ns, "NMT: DLC is not 2, unknown command or node id above 127");
      return TB_CO_SLAVE_RX_DONE;
    }
    if (node != 0 && node != s->node_id) {
      s->rx.unknown++;
      return TB_CO_SLAVE_RX_DONE;
    }
    s->rx.handled++;
    apply_nmt(s, *cmd);
    return TB_CO_SLAVE_RX_NMT;
  }
  if (id == TB_CO_COB_SYNC) {
    if (tb_co_sync_decode(f) != 0) {
      tb_co_rx_bad(&s->rx, f, t_ns, "SYNC: DLC is not 0, or its counter is outside 1..240");
      return TB_CO_SLAVE_RX_DONE;
    }
    s->rx.handled++;
    return s->nmt == TB_CO_NMT_OPERATIONAL ? TB_CO_SLAVE_RX_SYNC : TB_CO_SLAVE_RX_DONE;
  }
  uint8_t cons_node = (uint8_t)((s->hb_consumer >> 16) & 0x7Fu);
  if (s->hb_consumer != 0 && id == TB_CO_COB_HB + cons_node) {
    uint8_t node;
    enum tb_co_nmt_state st;
    if (tb_co_hb_decode(f, &node, &st) != 0) {
      tb_co_rx_bad(&s->rx, f, t_ns,
                   "heartbeat: DLC is not 1 or the state is not 0x00/0x04/0x05/0x7F");
      return TB_CO_SLAVE_RX_DONE;
    }
    s->rx.handled++;
    if (s->hb_cons_lost) {
      /* Heartbeat back: the communication error is gone (CiA 301 error reset EMCY). */
      s->err_reg = s->err_reg_app;
      tb_co_slave_emcy(s, TB_CO_EMCY_NO_ERROR, s->err_reg);
    }
    s->hb_cons_active = true;
    s->hb_cons_lost = false;
    s->hb_cons_last_ns = t_ns;
    return TB_CO_SLAVE_RX_DONE;
  }
  if (id == TB_CO_COB_SDO_RX + s->node_id) {
    if (s->nmt == TB_CO_NMT_PREOP || s->nmt == TB_CO_NMT_OPERATIONAL)
      sdo_server(s, f, t_ns, ops, obj);
    else
      s->rx.unknown++; /* SDO is not available in stopped / before boot-up */
    return TB_CO_SLAVE_RX_DONE;
  }
  return TB_CO_SLAVE_RX_OTHER;
}

bool tb_co_slave_tick(struct tb_co_slave *s, int64_t t_ns)
{
  struct can_frame f;
  if (!s->booted) {
    if (tb_co_hb_encode(&f, s->node_id, TB_CO_NMT_BOOTUP) == 0)
      (void)tb_co_txq_push(&s->txq, &f);
    s->booted = true;
    s->nmt = TB_CO_NMT_PREOP;
    s->hb_next_ns = t_ns + (int64_t)s->hb_producer_ms * 1000000;
  } else if (s->hb_producer_ms > 0 && t_ns >= s->hb_next_ns) {
    if (tb_co_hb_encode(&f, s->node_id, s->nmt) == 0)
      (void)tb_co_txq_push(&s->txq, &f);
    int64_t period = (int64_t)s->hb_producer_ms * 1000000;
    s->hb_next_ns += period;
    if (s->hb_next_ns <= t_ns) /* fell behind (caller paused): do not burst */
      s->hb_next_ns = t_ns + period;
  }
  int64_t cons_ns = (int64_t)(s->hb_consumer & 0xFFFFu) * 1000000;
  if (s->hb_consumer != 0 && cons_ns > 0 && s->hb_cons_active && !s->hb_cons_lost &&
      t_ns - s->hb_cons_last_ns > cons_ns) {
    s->hb_cons_lost = true;
    s->err_reg |= TB_CO_ERR_REG_GENERIC | TB_CO_ERR_REG_COMM;
    tb_co_slave_emcy(s, TB_CO_EMCY_HEARTBEAT, s->err_reg);
    return true;
  }
  return false;
}

uint32_t tb_co_slave_od_read(const struct tb_co_slave *s, uint16_t index, uint8_t sub,
                             uint32_t *value, uint8_t *size)
{
  switch (index) {
  case 0x1001:
    if (sub != 0)
      return TB_CO_SDO_ABORT_NO_SUB;
    *value = s->err_reg;
    *size = 1;
    return 0;
  case 0x1016:
    if (sub == 0) {
      *value = 1;
      *size = 1;
      return 0;
    }
    if (sub != 1)
      return TB_CO_SDO_ABORT_NO_SUB;
    *value = s->hb_consumer;
    *size = 4;
    return 0;
  case 0x1017:
    if (sub != 0)
      return TB_CO_SDO_ABORT_NO_SUB;
    *value = s->hb_producer_ms;
    *size = 2;
    return 0;
  default: return TB_CO_SDO_ABORT_NO_OBJECT;
  }
}

uint32_t tb_co_slave_od_write(struct tb_co_slave *s, uint16_t index, uint8_t sub, uint32_t value,
                              uint8_t size)
{
  switch (index) {
  case 0x1001:
    if (sub != 0)
      return TB_CO_SDO_ABORT_NO_SUB;
    return TB_CO_SDO_ABORT_READ_ONLY;
  case 0x1016:
    if (sub == 0)
      return TB_CO_SDO_ABORT_READ_ONLY;
    if (sub != 1)
      return TB_CO_SDO_ABORT_NO_SUB;
    if (size != 4)
      return TB_CO_SDO_ABORT_LENGTH;
    if ((value & 0xFF000000u) != 0 || ((value >> 16) & 0xFFu) > TB_CO_NODE_ID_MAX)
      return TB_CO_SDO_ABORT_RANGE;
    s->hb_consumer = value;
    s->hb_cons_active = false;
    s->hb_cons_lost = false;
    return 0;
  case 0x1017:
    if (sub != 0)
      return TB_CO_SDO_ABORT_NO_SUB;
    if (size != 2)
      return TB_CO_SDO_ABORT_LENGTH;
    s->hb_producer_ms = (uint16_t)value;
    return 0;
  default: return TB_CO_SDO_ABORT_NO_OBJECT;
  }
}
