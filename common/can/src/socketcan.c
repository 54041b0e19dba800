/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can socketcan backend: PF_CAN / CAN_RAW, non-blocking, with SO_RXQ_OVFL and time stamps. */
#include <errno.h>
#include <string.h>
#include <unistd.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "can_priv.h"

/* Receive buffer bytes per queued frame: the sk_buff overhead dominates; measured on a
 * 6.1 kernel with vcan (tests/uml: 64 frames asked for, 64 queued). */
#define SOCKETCAN_BYTES_PER_FRAME 768u

int tb_can_socketcan_open(struct tb_can *c, const char *ifname, uint32_t rx_queue_frames,
                          char *errbuf, size_t errbuf_len)
{
  int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    int e = errno;
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: socket(PF_CAN): %s%s", ifname, strerror(e),
                e == EAFNOSUPPORT ? " (this kernel has no CAN; use udpbus:NAME)" : "");
    return e == EAFNOSUPPORT || e == EPROTONOSUPPORT ? TB_ENOTSUP : TB_EIO;
  }
  int ret = TB_EIO;
  unsigned idx = if_nametoindex(ifname);
  if (idx == 0) {
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: no such interface", ifname);
    ret = TB_ENOENT;
    goto close_s;
  }
  /* All error classes in the kernel: the front end counts them all (bus-off state) and
   * delivers those in opts.err_mask. */
  can_err_mask_t em = CAN_ERR_MASK;
  if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em) < 0) {
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: CAN_RAW_ERR_FILTER: %s", ifname,
                strerror(errno));
    goto close_s;
  }
  int one = 1;
  if (setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) < 0 ||
      setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) < 0) {
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: SO_RXQ_OVFL/SO_TIMESTAMPNS: %s", ifname,
                strerror(errno));
    goto close_s;
  }
  if (tb_can_set_rcvbuf(s, rx_queue_frames, SOCKETCAN_BYTES_PER_FRAME) < 0) {
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: SO_RCVBUF: %s", ifname, strerror(errno));
    goto close_s;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = (int)idx;
  if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
    tb_can_errf(errbuf, errbuf_len, "socketcan:%s: bind: %s", ifname, strerror(errno));
    goto close_s;
  }
  c->sock = s;
  return 0;

close_s:
  (void)close(s);
  return ret;
}

int tb_can_socketcan_send(struct tb_can *c, const struct can_frame *f)
{
  ssize_t n = write(c->sock, f, sizeof *f);
  if (n == (ssize_t)sizeof *f) {
    return 0;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    return TB_EAGAIN;
  }
  return TB_EIO;
}

int tb_can_socketcan_recv(struct tb_can *c, struct tb_can_rx *rx)
{
  /* One byte more than a frame so that a longer (CAN FD) frame shows as malformed. */
  unsigned char buf[sizeof(struct can_frame) + 1];
  size_t n = 0;
  bool truncated = false;
  int ret = tb_can_recvmsg(c, buf, sizeof buf, &n, &truncated, &rx->rx_time_ns);
  if (ret != 0)
    return ret;
  if (n != sizeof(struct can_frame) || truncated) {
    c->st.rx_malformed++;
    return TB_CAN_SKIP;
  }
  memcpy(&rx->frame, buf, sizeof rx->frame);
  if (rx->frame.can_id & CAN_ERR_FLAG) {
    if (rx->frame.len > CAN_MAX_DLEN) {
      c->st.rx_malformed++;
      return TB_CAN_SKIP;
    }
    return 0;
  }
  if (!tb_can_frame_valid(&rx->frame)) {
    c->st.rx_malformed++;
    return TB_CAN_SKIP;
  }
  return 0;
}

int tb_can_socketcan_set_filters(struct tb_can *c, const struct can_filter *f, size_t n)
{
  struct can_filter all = {.can_id = 0, .can_mask = 0};
  const struct can_filter *p = f;
  size_t len = n * sizeof *f;
  if (f == NULL) {
    p = &all;
    len = sizeof all;
  }
  if (setsockopt(c->sock, SOL_CAN_RAW, CAN_RAW_FILTER, p, (socklen_t)len) < 0) {
    return TB_EIO;
  }
  return 0;
}
