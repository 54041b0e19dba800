/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the udpbus datagram decoder and frame checks never crash and let only valid
 * frames through. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "can_priv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define WIRE_LEN 48u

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
  unsigned char w[WIRE_LEN + 1];
  size_t n;
  bool truncated = false;
  if (mode & 1) {
    /* Raw bytes as they could arrive from any local program. */
    n = size > sizeof w ? sizeof w : size;
    truncated = size > sizeof w;
    memcpy(w, data, n);
  } else {
    /* A valid header for this bus with fuzzed sender (few ids: the table of 64 senders
     * overflows), sequence number and frame: reaches the frame checks. */
    uint32_t magic = 0x42434254u;
    uint16_t ver = 1, res = 0;
    uint64_t node = (uint64_t)(mode >> 1) + 1u, seq = 0;
    memcpy(w + 0, &magic, 4);
    memcpy(w + 4, &ver, 2);
    memcpy(w + 6, &res, 2);
    memcpy(w + 8, &c.bus_hash, 8);
    memcpy(w + 16, &node, 8);
    memset(w + 24, 0, WIRE_LEN - 24);
    size_t take = size > 8 ? 8 : size;
    memcpy(&seq, data, take);
    memcpy(w + 24, &seq, 8);
    if (size > take) {
      size_t rest = size - take;
      memcpy(w + 32, data + take, rest > 16 ? 16 : rest);
    }
    n = WIRE_LEN;
  }
  struct tb_can_stats before = c.st;
  struct tb_can_rx rx;
  memset(&rx, 0, sizeof rx);
  int r = tb_can_udpbus_decode(&c, w, n, truncated, &rx);
  must(r == 0 || r == TB_CAN_SKIP);
  if (r == 0) {
    /* Only valid classic frames reach the caller. */
    must(tb_can_frame_valid(&rx.frame));
    must(rx.frame.len <= CAN_MAX_DLEN);
    must(!(rx.frame.can_id & CAN_ERR_FLAG));
    uint32_t bits = tb_can_frame_bits(&rx.frame);
    must(bits >= 55 && bits <= 160);
    must(c.st.rx_malformed == before.rx_malformed);
  } else {
    must(c.st.rx_malformed <= before.rx_malformed + 1);
  }
  /* Counters only grow. */
  must(c.st.rx_lost >= before.rx_lost && c.st.rx_reordered >= before.rx_reordered);
  return 0;
}
