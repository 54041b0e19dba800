/* SPDX-License-Identifier: Apache-2.0 */
/* Private helpers of tb_canopen: byte order, transmit queue, the CiA 301 slave part. */
#ifndef TB_CO_INTERNAL_H
#define TB_CO_INTERNAL_H

#include "tb/canopen.h"

void tb_co_put_u16(uint8_t *p, uint16_t v);
void tb_co_put_u32(uint8_t *p, uint32_t v);
uint16_t tb_co_get_u16(const uint8_t *p);
uint32_t tb_co_get_u32(const uint8_t *p);
int16_t tb_co_i16(uint16_t v);
int32_t tb_co_i32(uint32_t v);

/* Count f as malformed and remember it with the reason (a static string). */
void tb_co_rx_bad(struct tb_co_rx_stats *s, const struct can_frame *f, int64_t t_ns,
                  const char *why);

void tb_co_txq_init(struct tb_co_txq *q);
/* Queue a copy of f; false (and dropped counted) when full. */
bool tb_co_txq_push(struct tb_co_txq *q, const struct can_frame *f);
/* Move up to max queued frames into out, oldest first. */
void tb_co_txq_drain(struct tb_co_txq *q, struct can_frame *out, size_t max, size_t *n);

/* Object dictionary access of a device, for the SDO server. Return 0 or an SDO abort code. */
struct tb_co_od_ops {
  uint32_t device_type; /* 0x1000 */
  uint32_t (*read)(void *obj, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size);
  uint32_t (*write)(void *obj, uint16_t index, uint8_t sub, uint32_t value, uint8_t size);
};

enum tb_co_slave_rx {
  TB_CO_SLAVE_RX_DONE = 0, /* handled or counted as malformed/unknown */
  TB_CO_SLAVE_RX_NMT,      /* an NMT command for this node was applied */
  TB_CO_SLAVE_RX_SYNC,     /* a valid SYNC while operational */
  TB_CO_SLAVE_RX_OTHER,    /* not a common frame: the device decides (nothing counted yet) */
};

void tb_co_slave_init(struct tb_co_slave *s, uint8_t node_id, uint16_t hb_ms, uint32_t hb_cons);
/* Common receive part: counts frames, handles NMT, heartbeat consumer, SDO server. */
enum tb_co_slave_rx tb_co_slave_rx(struct tb_co_slave *s, const struct can_frame *f, int64_t t_ns,
                                   const struct tb_co_od_ops *ops, void *obj,
                                   enum tb_co_nmt_cmd *cmd);
/* Boot-up and heartbeat producer; returns true once when the consumer timeout fires. */
bool tb_co_slave_tick(struct tb_co_slave *s, int64_t t_ns);
/* Queue an EMCY of this node. */
void tb_co_slave_emcy(struct tb_co_slave *s, uint16_t code, uint8_t reg);
/* Common OD entries 0x1001, 0x1016, 0x1017; TB_CO_SDO_ABORT_NO_OBJECT if not one. */
uint32_t tb_co_slave_od_read(const struct tb_co_slave *s, uint16_t index, uint8_t sub,
                             uint32_t *value, uint8_t *size);
uint32_t tb_co_slave_od_write(struct tb_co_slave *s, uint16_t index, uint8_t sub, uint32_t value,
                              uint8_t size);

#endif
