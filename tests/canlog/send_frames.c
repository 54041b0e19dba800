/* SPDX-License-Identifier: Apache-2.0 */
/* Sends N known frames on a bus for test_canlog.sh (11- and 29-bit ids, DLC 0..8, remote
 * frames) and prints each as "ID EFF RTR LEN DATA" (hex) for the test to compare with what
 * can-utils read from tb-canlog's log. Usage: send_frames SPEC N */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tb/can.h"

int main(int argc, char **argv)
{
  if (argc != 3) {
    fprintf(stderr, "usage: send_frames SPEC N\n");
    return 2;
  }
  long n = strtol(argv[2], NULL, 10);
  char err[256] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
  tb_can *c = NULL;
  if (tb_can_open(&c, argv[1], &o) != TB_OK) {
    fprintf(stderr, "send_frames: %s: %s\n", argv[1], err);
    return 1;
  }
  static const struct {
    canid_t id;
    uint8_t len;
  } kinds[] = {
      {0x080, 0},                     /* SYNC */
      {0x205, 8},                     /* RPDO1 of drive 5 */
      {0x185, 8},                     /* TPDO1 of drive 5 */
      {0x12345678 | CAN_EFF_FLAG, 3}, /* a 29-bit id */
      {0x705 | CAN_RTR_FLAG, 1},      /* a remote frame with a length */
      {0x7FF, 1},                     /* the highest 11-bit id */
      {0x000, 2},                     /* NMT */
      {0x1FFFFFFF | CAN_EFF_FLAG, 8}, /* the highest 29-bit id */
  };
  for (long i = 0; i < n; i++) {
    struct can_frame f = {.can_id = kinds[i % 8].id, .len = kinds[i % 8].len};
    if (!(f.can_id & CAN_RTR_FLAG))
      for (int k = 0; k < f.len; k++)
        f.data[k] = (uint8_t)(i * 7 + k * 31);
    if (tb_can_send(c, &f) != TB_OK) {
      fprintf(stderr, "send_frames: frame %ld not sent\n", i);
      tb_can_close(&c);
      return 1;
    }
    printf("%X %d %d %d ", (unsigned)(f.can_id & CAN_EFF_MASK), !!(f.can_id & CAN_EFF_FLAG),
           !!(f.can_id & CAN_RTR_FLAG), f.len);
    for (int k = 0; k < f.len && !(f.can_id & CAN_RTR_FLAG); k++)
      printf("%02X", f.data[k]);
    printf("\n");
    if (i % 64 == 63) { /* give the listener time to drain: nothing here is timed */
      struct timespec ts = {0, 2000000};
      nanosleep(&ts, NULL);
    }
  }
  tb_can_close(&c);
  return 0;
}
