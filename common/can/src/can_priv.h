/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can internals shared by the front end and the socketcan and udpbus backends. */
#ifndef TB_CAN_PRIV_H
#define TB_CAN_PRIV_H

#include <stdint.h>
#include <sys/socket.h>
#include <netinet/in.h>

#include "tb/can.h"

#define TB_CAN_INJECT_MAX   16u
#define TB_CAN_UDPBUS_PEERS 64u
#define TB_CAN_UDPBUS_BATCH 8u /* frames per datagram at most */
#define TB_CAN_NAME_MAX     63u

enum tb_can_kind { TB_CAN_SOCKETCAN, TB_CAN_UDPBUS };

/* Result of one backend receive besides 0 / TB_EAGAIN / TB_EIO: skip and read again. */
#define TB_CAN_SKIP 1

/* Sequence tracking of one udpbus sender. */
struct tb_can_peer {
  uint64_t node_id;  /* 0: free slot */
  uint64_t next_seq; /* sequence number expected next */
  uint64_t last_use; /* c->tick when last seen, for eviction */
};

struct tb_can {
  enum tb_can_kind kind;
  int sock; /* the CAN_RAW or UDP socket */
  int evfd; /* eventfd: injected error frames pending */
  int epfd; /* epoll set of sock and evfd, returned by tb_can_fd */

  uint32_t bitrate_bps;
  uint32_t err_mask;
  bool no_error_frames;

  /* Receive filters applied in userspace (udpbus); socketcan uses the kernel. */
  struct can_filter filters[TB_CAN_MAX_FILTERS];
  size_t nfilters;
  bool filter_all; /* default: receive every data frame */

  /* Injected error frames, a ring. */
  struct can_frame inj[TB_CAN_INJECT_MAX];
  unsigned inj_head, inj_count;

  /* Statistics. */
  struct tb_can_stats st;
  uint32_t ovfl_last; /* last SO_RXQ_OVFL value, for wrap-safe deltas */
  int64_t win_start_ns;
  uint64_t win_rx, win_tx, win_bits;

  /* udpbus */
  char name[TB_CAN_NAME_MAX + 1];
  uint64_t bus_hash;
  uint64_t node_id;
  uint64_t tx_seq;
  uint64_t tick;
  struct sockaddr_in group;
  struct tb_can_peer peers[TB_CAN_UDPBUS_PEERS];
  /* Frames of the last datagram not yet returned (a datagram carries 1..
   * TB_CAN_UDPBUS_BATCH frames; tb_can_pending), and whether evfd is raised (injected). */
  struct can_frame rx_pend[TB_CAN_UDPBUS_BATCH];
  unsigned rx_pend_n, rx_pend_i;
  int64_t rx_pend_time_ns;
  bool ev_raised;
};

/* Backend entry points. open_* fill c->sock; errors go to errbuf. */
int tb_can_socketcan_open(struct tb_can *c, const char *ifname, uint32_t rx_queue_frames,
                          char *errbuf, size_t errbuf_len);
int tb_can_socketcan_send(struct tb_can *c, const struct can_frame *f);
int tb_can_socketcan_recv(struct tb_can *c, struct tb_can_rx *rx);
int tb_can_socketcan_set_filters(struct tb_can *c, const struct can_filter *f, size_t n);

/* The multicast group and port of bus NAME; returns the bus hash. */
uint64_t tb_can_udpbus_addr(const char *name, struct sockaddr_in *group);
/* arg is NAME (the bus on lo, this host) or NAME@IFNAME (on that interface: every host on
 * its link that opens NAME@its-interface is on the bus), as parse_spec checked it. */
int tb_can_udpbus_open(struct tb_can *c, const char *arg, uint32_t rx_queue_frames, char *errbuf,
                       size_t errbuf_len);
int tb_can_udpbus_send(struct tb_can *c, const struct can_frame *f, size_t n);
int tb_can_udpbus_recv(struct tb_can *c, struct tb_can_rx *rx);
/* Checks one received datagram of n bytes (truncated: it was longer than the buffer), stores
 * its first frame in rx and keeps the others for the next calls of tb_can_udpbus_recv: 0, or
 * TB_CAN_SKIP after counting what was wrong. No I/O; the fuzz target calls it directly. */
int tb_can_udpbus_decode(struct tb_can *c, const unsigned char *w, size_t n, bool truncated,
                         struct tb_can_rx *rx);

/* Shared helpers (can.c). */
void tb_can_errf(char *errbuf, size_t errbuf_len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int tb_can_frame_valid(const struct can_frame *f);
/* Raise or clear evfd so that tb_can_fd polls readable while error frames are injected. */
void tb_can_sync_evfd(struct tb_can *c);
void tb_can_note_ovfl(struct tb_can *c, uint32_t cumulative);
int64_t tb_can_timespec_ns(const struct timespec *ts);
int tb_can_set_rcvbuf(int sock, uint32_t rx_queue_frames, uint32_t bytes_per_frame);
/* One non-blocking recvmsg on c->sock with the kernel time stamp (SO_TIMESTAMPNS) and the
 * drop counter (SO_RXQ_OVFL) taken from the control messages: 0 with the datagram's
 * length, TB_EAGAIN (nothing), TB_CAN_SKIP (interrupted) or TB_EIO. */
int tb_can_recvmsg(struct tb_can *c, void *buf, size_t len, size_t *n, bool *truncated,
                   int64_t *rx_time_ns);

#endif
