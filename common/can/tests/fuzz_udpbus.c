/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the udpbus datagram decoder and frame checks never crash and let only valid
 * frames through. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "can_priv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define HDR_LEN  32u
#define WIRE_MAX (HDR_LEN + TB_CAN_UDPBUS_BATCH * 16u)

static void must(int cond)
{
  if (!cond) {
    abort();
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  /* One node that lives across inputs, so that the sender table fills and evicts. */
  static struct tb_can c;
  if (c.bus_hash == 0) {
    c.bus_hash = 0x0123456789abcdefu;
    c.node_id = 7;
  }
  if (size == 0) {
    return 0;
  }
  uint8_t mode = data[0];
  data++;
  size--;
  unsigned char w[WIRE_MAX + 1];
  size_t n;
  bool truncated = false;
  uint16_t count = 0;
  if (mode & 1) {
    /* Raw bytes as they could arrive from any local program. */
    n = size > sizeof w ? sizeof w : size;
    truncated = size > sizeof w;
    memcpy(w, data, n);
  } else {
    /* A valid header for this bus with fuzzed sender (few ids: the table of 64 senders
     * overflows), frame count, sequence number and frames: reaches the frame checks. */
    uint32_t magic = 0x42434254u;
    uint16_t ver = 2;
    count = (uint16_t)(1u + ((mode >> 1) & 7u));
    uint64_t node = (uint64_t)(mode >> 4) + 1u, seq = 0;
    memcpy(w + 0, &magic, 4);
    memcpy(w + 4, &ver, 2);
    memcpy(w + 6, &count, 2);
    memcpy(w + 8, &c.bus_hash, 8);
    memcpy(w + 16, &node, 8);
    memset(w + 24, 0, WIRE_MAX - 24);
    size_t take = size > 8 ? 8 : size;
    memcpy(&seq, data, take);
    memcpy(w + 24, &seq, 8);
    if (size > take) {
      size_t rest = size - take, room = (size_t)count * 16u;
      memcpy(w + HDR_LEN, data + take, rest > room ? room : rest);
    }
    n = HDR_LEN + (size_t)count * 16u;
  }
  struct tb_can_stats before = c.st;
  struct tb_can_rx rx;
  memset(&rx, 0, sizeof rx);
  int r = tb_can_udpbus_decode(&c, w, n, truncated, &rx);
  must(r == 0 || r == TB_CAN_SKIP);
  must(c.rx_pend_n <= TB_CAN_UDPBUS_BATCH && c.rx_pend_i <= c.rx_pend_n);
  if (r == 0) {
    /* Only valid classic frames reach the caller, the first and the ones kept. */
    for (unsigned k = 0; k < c.rx_pend_n; k++) {
      const struct can_frame *f = k == 0 ? &rx.frame : &c.rx_pend[k];
      must(tb_can_frame_valid(f));
      must(f->len <= CAN_MAX_DLEN);
      must(!(f->can_id & CAN_ERR_FLAG));
      uint32_t bits = tb_can_frame_bits(f);
      must(bits >= 55 && bits <= 160);
    }
    must(c.rx_pend_n >= 1);
  }
  /* A bad frame is counted once; a bad datagram once. */
  must(c.st.rx_malformed <= before.rx_malformed + (count ? count : 1));
  /* Counters only grow. */
  must(c.st.rx_lost >= before.rx_lost && c.st.rx_reordered >= before.rx_reordered);
  return 0;
}
