/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can: one CAN transport interface over SocketCAN or a userspace loopback bus. */
#ifndef TB_CAN_H
#define TB_CAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <linux/can.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A tb_can is one node on one CAN bus. The bus is named by a spec string:
 *
 *   "socketcan:IFNAME"  PF_CAN / CAN_RAW on a kernel interface (can0, vcan0, ...):
 *                       non-blocking, kernel receive filters, error frames
 *                       (CAN_RAW_ERR_FILTER), SO_RXQ_OVFL drop counting and kernel
 *                       receive time stamps (SO_TIMESTAMPNS).
 *   "udpbus:NAME"       a userspace bus for kernels without CAN: every node opened with
 *                       the same NAME on this host sees the frames of every other node
 *                       (not its own, as on vcan), in send order per sender. Loopback
 *                       only, no daemon, any number of nodes, NAME chosen freely
 *                       ([A-Za-z0-9._-], 1..63 characters) so that tests run in parallel.
 *   "udpbus:NAME@IFNAME" the same bus on network interface IFNAME instead of lo: every
 *                       node on that link (any host) that opens NAME on its interface is
 *                       on it (TTL 1, never routed). Little-endian hosts only.
 *                       See docs/can-transport.md for how it works.
 *
 * Threads: one tb_can is used by one thread at a time (no internal locking). Different
 * tb_can objects are independent.
 *
 * Time stamps: tb_can_rx.rx_time_ns is the kernel receive time on CLOCK_REALTIME in ns
 * (SO_TIMESTAMPNS), for both backends; 0 when the kernel gave none.
 */

/** Opaque CAN node handle. Created by tb_can_open, destroyed by tb_can_close. */
typedef struct tb_can tb_can;

/** Most receive filters accepted by tb_can_set_filters. */
#define TB_CAN_MAX_FILTERS 32

/** Bit rate used for the bus-load estimate when tb_can_opts.bitrate_bps is 0. */
#define TB_CAN_DEFAULT_BITRATE_BPS 1000000u

/** Options for tb_can_open. Zero-initialise and set what you need; 0 means default. */
struct tb_can_opts {
  /** Nominal bus bit rate in bit/s, for the bus-load estimate only (default 1 Mbit/s). */
  uint32_t bitrate_bps;
  /**
   * Receive queue depth in frames, turned into SO_RCVBUF (default 1024). Frames that
   * arrive while the queue is full are dropped by the kernel and counted in
   * tb_can_stats.rx_overflow_drops.
   */
  uint32_t rx_queue_frames;
  /**
   * Error classes (CAN_ERR_* bits of can_id, CAN_ERR_MASK for all) delivered as error
   * frames. 0 means CAN_ERR_MASK (all). Set no_error_frames to receive none.
   */
  uint32_t err_mask;
  /** Do not deliver error frames at all (they are still counted where seen). */
  bool no_error_frames;
  /**
   * Where tb_can_open writes a one-line reason when it fails, e.g.
   * "spec: 'foo:x': backend must be socketcan or udpbus". NULL for none.
   */
  char *errbuf;
  size_t errbuf_len;
};

/** tb_can_rx.flags bits. */
enum tb_can_rx_flags {
  TB_CAN_RX_ERROR = 1u << 0,    /**< frame is an error frame (can_id has CAN_ERR_FLAG) */
  TB_CAN_RX_INJECTED = 1u << 1, /**< frame came from tb_can_inject_error on this node */
};

/** One received frame. */
struct tb_can_rx {
  struct can_frame frame; /**< the frame; len 0..8 */
  int64_t rx_time_ns;     /**< kernel receive time, CLOCK_REALTIME, ns; 0 if none */
  uint32_t flags;         /**< enum tb_can_rx_flags */
};

/** Counters since open (cumulative) and rates over the last interval. */
struct tb_can_stats {
  uint64_t rx_frames;         /**< data/remote frames delivered by tb_can_recv */
  uint64_t tx_frames;         /**< frames accepted by tb_can_send */
  uint64_t error_frames;      /**< error frames seen (received or injected) */
  uint64_t tx_dropped;        /**< sends refused because the transmit queue was full */
  uint64_t rx_overflow_drops; /**< frames the kernel dropped, receive queue full (SO_RXQ_OVFL);
                                   known when the next frame after them is received */
  uint64_t rx_lost;           /**< udpbus: frames missing from other senders' sequence numbers
                                   (seen at their next frame; a gap > 2^20 is a restart) */
  uint64_t rx_reordered;      /**< udpbus: frames that arrived after a later one */
  uint64_t rx_malformed;      /**< received datagrams or frames that were not valid, ignored */
  uint64_t rx_filtered;       /**< udpbus: frames discarded by the receive filters */
  uint64_t bus_bits;          /**< worst-case bits on the wire of all frames seen (rx + tx) */
  uint32_t last_error_class;  /**< CAN_ERR_* bits of the last error frame, 0 if none */
  bool bus_off;               /**< the controller reported bus-off and has not restarted */
  /* Rates over the interval since the previous tb_can_stats call (or since open). */
  double interval_s; /**< length of that interval in seconds */
  double rx_fps;     /**< received frames per second */
  double tx_fps;     /**< sent frames per second */
  double bus_load;   /**< fraction of the bit rate used by frames seen (worst case); can
                          exceed 1 on the udpbus, which has no bit timing */
};

/**
 * Open a node on a bus.
 * @param out   receives the new handle; set to NULL on failure
 * @param spec  "socketcan:IFNAME", "udpbus:NAME" or "udpbus:NAME@IFNAME"
 * @param opts  options, or NULL for defaults
 * @return 0; TB_EINVAL for a malformed spec or option; TB_ENOTSUP when the kernel has no
 *         CAN (socketcan) or the host is big-endian (udpbus on an interface); TB_ENOENT
 *         when the interface does not exist; TB_ENOMEM;
 *         TB_EIO for other socket errors (errno kept).
 * Allocates. Not cycle-safe.
 */
TB_MUST_CHECK int tb_can_open(tb_can **out, const char *spec, const struct tb_can_opts *opts);

/**
 * Close a node and free it. *c is set to NULL. Accepts NULL and *c == NULL.
 * Frees. Not cycle-safe.
 */
void tb_can_close(tb_can **c);

/**
 * Send one frame, non-blocking.
 * @param f  classic CAN frame: len 0..8; 11-bit id unless CAN_EFF_FLAG (29-bit);
 *           CAN_RTR_FLAG allowed; CAN_ERR_FLAG is refused (use tb_can_inject_error).
 * @return 0 when queued; TB_EINVAL for a malformed frame; TB_EAGAIN when the transmit
 *         queue is full (counted in tx_dropped, the frame is not sent); TB_EBUSOFF when
 *         the node is bus-off; TB_EIO for other errors.
 * Does not allocate. Cycle-safe.
 */
TB_MUST_CHECK int tb_can_send(tb_can *c, const struct can_frame *f);

/**
 * Send n frames in order, non-blocking, as tb_can_send would one by one. On the udpbus up
 * to 8 go in one datagram: one system call and one wake-up of each receiver for a cycle's
 * frames (docs/can-transport.md). Every frame is checked before any is sent.
 * @param sent  if not NULL: how many were sent (all on 0)
 * @return 0; TB_EINVAL (a malformed frame: nothing sent); TB_EAGAIN (queue full: the rest
 *         counted in tx_dropped); TB_EBUSOFF; TB_EIO.
 * Does not allocate. Cycle-safe.
 */
TB_MUST_CHECK int tb_can_send_batch(tb_can *c, const struct can_frame *f, size_t n, size_t *sent);

/**
 * Receive one frame, non-blocking. Error frames are delivered too (flag
 * TB_CAN_RX_ERROR) unless opts.no_error_frames; a bus-off error frame sets the
 * bus_off state, CAN_ERR_RESTARTED clears it. Malformed input is counted and skipped.
 * @param rx  receives the frame, time stamp and flags
 * @return 0 when a frame was stored; TB_EAGAIN when nothing is pending; TB_EIO.
 * Does not allocate. Cycle-safe.
 */
TB_MUST_CHECK int tb_can_recv(tb_can *c, struct tb_can_rx *rx);

/**
 * File descriptor that polls readable (POLLIN) when tb_can_recv may have a frame,
 * for poll/epoll loops: an epoll descriptor over the socket and the injected-error
 * queue. Level-triggered: drain tb_can_recv until TB_EAGAIN. Owned by the handle; do not
 * close or read it.
 * Does not allocate. Cycle-safe.
 */
int tb_can_fd(const tb_can *c);

/**
 * Lock-step step marker (docs/lockstep.md): after every lock-step period a bench simulator
 * sends this frame on each bus, behind everything that period produced (TPDOs, heartbeats),
 * data = the number of periods stepped (u64, little-endian). A lock-step CANopen master waits
 * for it instead of for the TPDOs, so that a dropped or withheld TPDO is known at once, by
 * station time, not by a wall-clock timeout. The COB-ID is outside CANopen's predefined set.
 */
#define TB_CAN_LOCKSTEP_MARK_ID 0x6F0u

/** Is f a lock-step step marker? On true and steps != NULL, *steps is its period count. */
static inline bool tb_can_lockstep_mark(const struct can_frame *f, uint64_t *steps)
{
  if (f->can_id != TB_CAN_LOCKSTEP_MARK_ID || f->len != 8)
    return false;
  if (steps) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
      v = (v << 8) | f->data[i];
    *steps = v;
  }
  return true;
}

/**
 * Frames already in the handle (the rest of a udpbus datagram, injected error frames) that
 * tb_can_recv returns without a system call. A poll loop on tb_can_fd that drains only part
 * of the frames must not block while this is true. Does not allocate. Cycle-safe.
 */
bool tb_can_pending(const tb_can *c);

/**
 * Wait until a frame may be received or the timeout passes.
 * @param timeout_ns  0 to poll, < 0 to wait without limit
 * @return 0 when readable; TB_ETIMEDOUT; TB_EIO (EINTR is reported as TB_EAGAIN).
 * Does not allocate. Cycle-safe (it blocks for at most timeout_ns).
 */
TB_MUST_CHECK int tb_can_wait(tb_can *c, int64_t timeout_ns);

/**
 * Replace the receive filters, with CAN_RAW_FILTER semantics: a frame is received when
 * for some filter (rx_id & can_mask) == (can_id & can_mask), or, when can_id has
 * CAN_INV_FILTER, when that does not hold. n == 0 receives no data frames (error frames
 * still follow err_mask). filters == NULL with n == 0 restores the default, receive all.
 * @return 0; TB_EINVAL if n > TB_CAN_MAX_FILTERS or filters is NULL with n > 0; TB_EIO.
 * Does not allocate. Not cycle-safe (a set-up call, but harmless in the cycle).
 */
TB_MUST_CHECK int tb_can_set_filters(tb_can *c, const struct can_filter *filters, size_t n);

/**
 * Read the statistics and start a new rate interval.
 * @return 0; TB_EINVAL for NULL arguments. Does not allocate. Cycle-safe.
 */
TB_MUST_CHECK int tb_can_stats(tb_can *c, struct tb_can_stats *st);

/**
 * Fault injection on this node only, for tests and the bench simulator: queue an error
 * frame as if this node's CAN controller had reported it. It is received by tb_can_recv
 * of this node (flags TB_CAN_RX_ERROR | TB_CAN_RX_INJECTED) and wakes tb_can_fd. An
 * error class with CAN_ERR_BUSOFF puts the node bus-off: tb_can_send returns
 * TB_EBUSOFF until an error frame with CAN_ERR_RESTARTED is received or injected.
 * @param err_class  CAN_ERR_* bits (without CAN_ERR_FLAG), nonzero, within CAN_ERR_MASK
 * @param data       8 bytes of error detail as in linux/can/error.h, or NULL for zeros
 * @return 0; TB_EINVAL; TB_ENOSPC when 16 injected frames are already pending.
 * Does not allocate. Cycle-safe. Works on both backends.
 */
TB_MUST_CHECK int tb_can_inject_error(tb_can *c, uint32_t err_class, const uint8_t data[8]);

/**
 * Worst-case number of bits a classic CAN frame occupies on the bus, with bit stuffing
 * and the 3-bit interframe space: 8n + g + 13 + floor((g + 8n - 1) / 4), g = 34 for
 * 11-bit and 54 for 29-bit identifiers, n = data bytes (0 for remote frames)
 * (Davis, Burns, Bril, Lukkien 2007, Real-Time Systems 35(3), eq. 1).
 * E.g. 135 bits for an 8-byte 11-bit frame. Does not allocate. Cycle-safe.
 */
uint32_t tb_can_frame_bits(const struct can_frame *f);

/** Backend name of an open node: "socketcan" or "udpbus". Cycle-safe. */
const char *tb_can_backend(const tb_can *c);

#ifdef __cplusplus
}
#endif
#endif
