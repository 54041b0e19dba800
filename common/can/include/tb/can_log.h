/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can_log: CAN frames as lines of can-utils' log format, which candump -l writes and
 * canplayer, log2asc and log2long read: "(1700000000.000100) can0 185#0102030405060708". */
#ifndef TB_CAN_LOG_H
#define TB_CAN_LOG_H

#include <stddef.h>
#include <stdint.h>
#include <linux/can.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest line tb_can_log_line writes for an interface name of IFNAMSIZ - 1 characters,
 * with its newline and terminator. */
#define TB_CAN_LOG_LINE_MAX 64

/**
 * One frame as a log line with its newline, as can-utils' candump -l: "(SEC.USEC) IFNAME "
 * then the frame as its lib.c writes it: an 11-bit id as 3 hex digits, a 29-bit one (and
 * an error frame's, with CAN_ERR_FLAG) as 8, '#', then the data bytes as 2 upper-case hex
 * digits each, or 'R' for a remote frame (followed by its length when it has one).
 * @param time_ns  CLOCK_REALTIME in ns (negative is refused)
 * @param ifname   interface name, 1..IFNAMSIZ-1 characters, no white space
 * @return the line's length (without the terminator); TB_EINVAL for a bad argument or a
 *         frame longer than 8 bytes; TB_ENOSPC when len is too short.
 * Does not allocate. Cycle-safe.
 */
TB_MUST_CHECK int tb_can_log_line(char *buf, size_t len, int64_t time_ns, const char *ifname,
                                  const struct can_frame *f);

#ifdef __cplusplus
}
#endif
#endif
