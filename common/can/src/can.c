/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can front end: spec parsing, validation, filters, error state, injection, stats. */
#include <errno.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <net/if.h>

#include <linux/can/error.h>

#include <sys/socket.h>
#include "can_priv.h"

void tb_can_errf(char *errbuf, size_t errbuf_len, const char *fmt, ...)
{
  if (errbuf == NULL || errbuf_len == 0) {
    return;
  }
  va_list ap;
  va_start(ap, fmt);
  (void)vsnprintf(errbuf, errbuf_len, fmt, ap);
  va_end(ap);
}

int64_t tb_can_timespec_ns(const struct timespec *ts)
{
  return (int64_t)ts->tv_sec * 1000000000 + (int64_t)ts->tv_nsec;
}

static int64_t mono_ns(void)
{
  struct timespec ts;
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return tb_can_timespec_ns(&ts);
}

int tb_can_set_rcvbuf(int sock, uint32_t rx_queue_frames, uint32_t bytes_per_frame)
{
  /* The kernel doubles the value for its bookkeeping; ask for half. SO_RCVBUFFORCE
   * needs CAP_NET_ADMIN and is not capped by rmem_max; fall back to SO_RCVBUF. */
  uint64_t want = (uint64_t)rx_queue_frames * bytes_per_frame / 2u;
  if (want > (uint64_t)INT32_MAX / 2) {
    want = (uint64_t)INT32_MAX / 2;
  }
  int v = (int)want;
  if (setsockopt(sock, SOL_SOCKET, SO_RCVBUFFORCE, &v, sizeof v) == 0) {
    return 0;
  }
  if (setsockopt(sock, SOL_SOCKET, SO_RCVBUF, &v, sizeof v) == 0) {
    return 0;
  }
  return TB_EIO;
}

int tb_can_frame_valid(const struct can_frame *f)
{
  if (f->len > CAN_MAX_DLEN) {
    return 0;
  }
  if (f->can_id & CAN_ERR_FLAG) {
    return 0;
  }
  canid_t id = f->can_id & ~(CAN_EFF_FLAG | CAN_RTR_FLAG);
  if (f->can_id & CAN_EFF_FLAG) {
    return id <= CAN_EFF_MASK;
  }
  return id <= CAN_SFF_MASK;
}

uint32_t tb_can_frame_bits(const struct can_frame *f)
{
  if (f == NULL) {
    return 0;
  }
  uint32_t n = (f->can_id & CAN_RTR_FLAG) ? 0u : f->len;
  if (n > CAN_MAX_DLEN) {
    n = CAN_MAX_DLEN;
  }
  uint32_t g = (f->can_id & CAN_EFF_FLAG) ? 54u : 34u;
  return 8u * n + g + 13u + (g + 8u * n - 1u) / 4u;
}

void tb_can_note_ovfl(struct tb_can *c, uint32_t cumulative)
{
  /* SO_RXQ_OVFL carries the socket's cumulative drop counter (32 bits, wraps). */
  c->st.rx_overflow_drops += (uint32_t)(cumulative - c->ovfl_last);
  c->ovfl_last = cumulative;
}

static int parse_spec(const char *spec, enum tb_can_kind *kind, const char **arg, char *errbuf,
                      size_t errbuf_len)
{
  const char *colon = strchr(spec, ':');
  if (colon == NULL) {
    tb_can_errf(errbuf, errbuf_len,
                "spec: '%s': expected BACKEND:NAME with BACKEND socketcan or udpbus", spec);
    return TB_EINVAL;
  }
  size_t blen = (size_t)(colon - spec);
  *arg = colon + 1;
  size_t alen = strlen(*arg);
  if (blen == 9 && strncmp(spec, "socketcan", 9) == 0) {
    *kind = TB_CAN_SOCKETCAN;
    if (alen == 0 || alen >= IFNAMSIZ) {
      tb_can_errf(errbuf, errbuf_len, "spec: '%s': interface name must have 1..%d characters", spec,
                  IFNAMSIZ - 1);
      return TB_EINVAL;
    }
    return 0;
  }
  if (blen == 6 && strncmp(spec, "udpbus", 6) == 0) {
    *kind = TB_CAN_UDPBUS;
    /* udpbus:NAME or udpbus:NAME@IFNAME (the bus on a network interface, across hosts) */
    const char *at = strchr(*arg, '@');
    if (at != NULL) {
      size_t ilen = strlen(at + 1);
      if (ilen == 0 || ilen >= IFNAMSIZ) {
        tb_can_errf(errbuf, errbuf_len,
                    "spec: '%s': interface name after '@' must have 1..%d characters", spec,
                    IFNAMSIZ - 1);
        return TB_EINVAL;
      }
      alen = (size_t)(at - *arg);
    }
    if (alen == 0 || alen > TB_CAN_NAME_MAX) {
      tb_can_errf(errbuf, errbuf_len, "spec: '%s': bus name must have 1..%u characters", spec,
                  TB_CAN_NAME_MAX);
      return TB_EINVAL;
    }
    for (size_t i = 0; i < alen; i++) {
      char ch = (*arg)[i];
      int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
               ch == '.' || ch == '_' || ch == '-';
      if (!ok) {
        tb_can_errf(errbuf, errbuf_len,
                    "spec: '%s': bus name character %zu is not one of [A-Za-z0-9._-]", spec, i + 1);
        return TB_EINVAL;
      }
    }
    return 0;
  }
  tb_can_errf(errbuf, errbuf_len, "spec: '%s': backend '%.*s' must be socketcan or udpbus", spec,
              (int)blen, spec);
  return TB_EINVAL;
}

int tb_can_open(tb_can **out, const char *spec, const struct tb_can_opts *opts)
{
  static const struct tb_can_opts defaults;
  if (out == NULL) {
    return TB_EINVAL;
  }
  *out = NULL;
  if (opts == NULL) {
    opts = &defaults;
  }
  char *errbuf = opts->errbuf;
  size_t errbuf_len = opts->errbuf_len;
  if (spec == NULL) {
    tb_can_errf(errbuf, errbuf_len, "spec: NULL: expected socketcan:IFNAME or udpbus:NAME");
    return TB_EINVAL;
  }
  if (opts->err_mask & ~CAN_ERR_MASK) {
    tb_can_errf(errbuf, errbuf_len, "opts.err_mask: 0x%x has bits outside CAN_ERR_MASK 0x%x",
                opts->err_mask, CAN_ERR_MASK);
    return TB_EINVAL;
  }
  if (opts->rx_queue_frames > 1000000u) {
    tb_can_errf(errbuf, errbuf_len, "opts.rx_queue_frames: %u is above 1000000",
                opts->rx_queue_frames);
    return TB_EINVAL;
  }
  enum tb_can_kind kind;
  const char *arg;
  int ret = parse_spec(spec, &kind, &arg, errbuf, errbuf_len);
  if (ret < 0) {
    return ret;
  }

  struct tb_can *c = calloc(1, sizeof *c);
  if (c == NULL) {
    tb_can_errf(errbuf, errbuf_len, "out of memory");
    return TB_ENOMEM;
  }
  c->kind = kind;
  c->sock = -1;
  c->bitrate_bps = opts->bitrate_bps ? opts->bitrate_bps : TB_CAN_DEFAULT_BITRATE_BPS;
  c->err_mask = opts->err_mask ? opts->err_mask : CAN_ERR_MASK;
  c->no_error_frames = opts->no_error_frames;
  c->filter_all = true;
  uint32_t rxq = opts->rx_queue_frames ? opts->rx_queue_frames : 1024u;

  c->evfd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (c->evfd < 0) {
    tb_can_errf(errbuf, errbuf_len, "eventfd: %s", strerror(errno));
    ret = TB_EIO;
    goto free_c;
  }
  if (kind == TB_CAN_SOCKETCAN) {
    ret = tb_can_socketcan_open(c, arg, rxq, errbuf, errbuf_len);
  } else {
    ret = tb_can_udpbus_open(c, arg, rxq, errbuf, errbuf_len);
  }
  if (ret < 0) {
    goto close_evfd;
  }
  c->epfd = epoll_create1(EPOLL_CLOEXEC);
  if (c->epfd < 0) {
    tb_can_errf(errbuf, errbuf_len, "epoll_create1: %s", strerror(errno));
    ret = TB_EIO;
    goto close_sock;
  }
  struct epoll_event ev = {.events = EPOLLIN};
  ev.data.fd = c->sock;
  if (epoll_ctl(c->epfd, EPOLL_CTL_ADD, c->sock, &ev) < 0) {
    goto epoll_failed;
  }
  ev.data.fd = c->evfd;
  if (epoll_ctl(c->epfd, EPOLL_CTL_ADD, c->evfd, &ev) < 0) {
    goto epoll_failed;
  }
  c->win_start_ns = mono_ns();
  *out = c;
  return 0;

epoll_failed:
  tb_can_errf(errbuf, errbuf_len, "epoll_ctl: %s", strerror(errno));
  ret = TB_EIO;
  (void)close(c->epfd);
close_sock:
  (void)close(c->sock);
close_evfd:
  (void)close(c->evfd);
free_c:
  free(c);
  return ret;
}

void tb_can_close(tb_can **pc)
{
  if (pc == NULL || *pc == NULL) {
    return;
  }
  struct tb_can *c = *pc;
  (void)close(c->epfd);
  (void)close(c->sock);
  (void)close(c->evfd);
  free(c);
  *pc = NULL;
}

const char *tb_can_backend(const tb_can *c)
{
  if (c == NULL) {
    return "none";
  }
  return c->kind == TB_CAN_SOCKETCAN ? "socketcan" : "udpbus";
}

int tb_can_fd(const tb_can *c)
{
  return c ? c->epfd : -1;
}

int tb_can_send(tb_can *c, const struct can_frame *f)
{
  if (c == NULL || f == NULL || !tb_can_frame_valid(f)) {
    return TB_EINVAL;
  }
  if (c->st.bus_off) {
    return TB_EBUSOFF;
  }
  int ret = c->kind == TB_CAN_SOCKETCAN ? tb_can_socketcan_send(c, f) : tb_can_udpbus_send(c, f, 1);
  if (ret == 0) {
    c->st.tx_frames++;
    c->st.bus_bits += tb_can_frame_bits(f);
  } else if (ret == TB_EAGAIN) {
    c->st.tx_dropped++;
  }
  return ret;
}

int tb_can_send_batch(tb_can *c, const struct can_frame *f, size_t n, size_t *sent)
{
  if (sent)
    *sent = 0;
  if (c == NULL || (f == NULL && n > 0)) {
    return TB_EINVAL;
  }
  for (size_t i = 0; i < n; i++)
    if (!tb_can_frame_valid(&f[i]))
      return TB_EINVAL;
  if (n > 0 && c->st.bus_off) {
    return TB_EBUSOFF;
  }
  size_t done = 0;
  while (done < n) {
    size_t k = 1;
    int ret;
    if (c->kind == TB_CAN_SOCKETCAN) {
      ret = tb_can_socketcan_send(c, &f[done]);
    } else {
      k = n - done < TB_CAN_UDPBUS_BATCH ? n - done : TB_CAN_UDPBUS_BATCH;
      ret = tb_can_udpbus_send(c, &f[done], k);
    }
    if (ret == TB_EAGAIN) {
      c->st.tx_dropped += n - done; /* the rest is not sent either */
    }
    if (ret != 0) {
      if (sent)
        *sent = done;
      return ret;
    }
    for (size_t i = done; i < done + k; i++) {
      c->st.tx_frames++;
      c->st.bus_bits += tb_can_frame_bits(&f[i]);
    }
    done += k;
  }
  if (sent)
    *sent = done;
  return 0;
}

bool tb_can_pending(const tb_can *c)
{
  return c && (c->inj_count > 0 || c->rx_pend_i < c->rx_pend_n);
}

void tb_can_sync_evfd(struct tb_can *c)
{
  bool want = c->inj_count > 0;
  if (want == c->ev_raised)
    return;
  uint64_t v = 1;
  if (want)
    c->ev_raised = write(c->evfd, &v, sizeof v) == (ssize_t)sizeof v;
  else
    c->ev_raised = read(c->evfd, &v, sizeof v) != (ssize_t)sizeof v && errno != EAGAIN;
}

/* Follow bus-off / restart from an error class. */
static void apply_error_state(struct tb_can *c, uint32_t cls)
{
  if (cls & CAN_ERR_BUSOFF) {
    c->st.bus_off = true;
  }
  if (cls & CAN_ERR_RESTARTED) {
    c->st.bus_off = false;
  }
}

/* Count an error frame and, for received ones, follow its state change. Returns whether
 * to deliver it. Injected frames changed the state when they were injected. */
static bool note_error_frame(struct tb_can *c, const struct can_frame *f, bool apply)
{
  uint32_t cls = f->can_id & CAN_ERR_MASK;
  c->st.error_frames++;
  c->st.last_error_class = cls;
  if (apply) {
    apply_error_state(c, cls);
  }
  return !c->no_error_frames && (cls & c->err_mask) != 0;
}

static bool filters_match(const struct tb_can *c, canid_t id)
{
  if (c->filter_all) {
    return true;
  }
  for (size_t i = 0; i < c->nfilters; i++) {
    canid_t fid = c->filters[i].can_id;
    canid_t mask = c->filters[i].can_mask & ~CAN_INV_FILTER;
    bool hit = (id & mask) == (fid & ~CAN_INV_FILTER & mask);
    if (fid & CAN_INV_FILTER) {
      hit = !hit;
    }
    if (hit) {
      return true;
    }
  }
  return false;
}

static int recv_injected(struct tb_can *c, struct tb_can_rx *rx)
{
  while (c->inj_count > 0) {
    struct can_frame f = c->inj[c->inj_head];
    c->inj_head = (c->inj_head + 1u) % TB_CAN_INJECT_MAX;
    c->inj_count--;
    tb_can_sync_evfd(c);
    if (note_error_frame(c, &f, false)) {
      struct timespec ts;
      (void)clock_gettime(CLOCK_REALTIME, &ts);
      rx->frame = f;
      rx->rx_time_ns = tb_can_timespec_ns(&ts);
      rx->flags = TB_CAN_RX_ERROR | TB_CAN_RX_INJECTED;
      return 0;
    }
  }
  return TB_EAGAIN;
}

int tb_can_recv(tb_can *c, struct tb_can_rx *rx)
{
  if (c == NULL || rx == NULL) {
    return TB_EINVAL;
  }
  if (recv_injected(c, rx) == 0) {
    return 0;
  }
  for (;;) {
    int ret =
        c->kind == TB_CAN_SOCKETCAN ? tb_can_socketcan_recv(c, rx) : tb_can_udpbus_recv(c, rx);
    if (ret == TB_CAN_SKIP) {
      continue;
    }
    if (ret < 0) {
      return ret;
    }
    if (rx->frame.can_id & CAN_ERR_FLAG) {
      if (!note_error_frame(c, &rx->frame, true)) {
        continue;
      }
      rx->flags = TB_CAN_RX_ERROR;
      return 0;
    }
    if (c->kind == TB_CAN_UDPBUS && !filters_match(c, rx->frame.can_id)) {
      c->st.rx_filtered++;
      continue;
    }
    c->st.rx_frames++;
    c->st.bus_bits += tb_can_frame_bits(&rx->frame);
    rx->flags = 0;
    return 0;
  }
}

int tb_can_wait(tb_can *c, int64_t timeout_ns)
{
  if (c == NULL) {
    return TB_EINVAL;
  }
  if (c->inj_count > 0 || c->rx_pend_i < c->rx_pend_n) {
    return 0;
  }
  struct pollfd pfd = {.fd = c->epfd, .events = POLLIN};
  struct timespec ts;
  struct timespec *tsp = NULL;
  if (timeout_ns >= 0) {
    ts.tv_sec = (time_t)(timeout_ns / 1000000000);
    ts.tv_nsec = (long)(timeout_ns % 1000000000);
    tsp = &ts;
  }
  int n = ppoll(&pfd, 1, tsp, NULL);
  if (n < 0) {
    return errno == EINTR ? TB_EAGAIN : TB_EIO;
  }
  return n > 0 ? 0 : TB_ETIMEDOUT;
}

int tb_can_set_filters(tb_can *c, const struct can_filter *filters, size_t n)
{
  if (c == NULL || n > TB_CAN_MAX_FILTERS || (filters == NULL && n > 0)) {
    return TB_EINVAL;
  }
  if (c->kind == TB_CAN_SOCKETCAN) {
    int ret = tb_can_socketcan_set_filters(c, filters, n);
    if (ret < 0) {
      return ret;
    }
  }
  c->filter_all = filters == NULL;
  c->nfilters = n;
  if (n > 0) {
    memcpy(c->filters, filters, n * sizeof *filters);
  }
  return 0;
}

int tb_can_stats(tb_can *c, struct tb_can_stats *st)
{
  if (c == NULL || st == NULL) {
    return TB_EINVAL;
  }
  int64_t now = mono_ns();
  double dt = (double)(now - c->win_start_ns) * 1e-9;
  c->st.interval_s = dt;
  if (dt > 0.0) {
    c->st.rx_fps = (double)(c->st.rx_frames - c->win_rx) / dt;
    c->st.tx_fps = (double)(c->st.tx_frames - c->win_tx) / dt;
    c->st.bus_load = (double)(c->st.bus_bits - c->win_bits) / (dt * (double)c->bitrate_bps);
  } else {
    c->st.rx_fps = c->st.tx_fps = c->st.bus_load = 0.0;
  }
  c->win_start_ns = now;
  c->win_rx = c->st.rx_frames;
  c->win_tx = c->st.tx_frames;
  c->win_bits = c->st.bus_bits;
  *st = c->st;
  return 0;
}

int tb_can_inject_error(tb_can *c, uint32_t err_class, const uint8_t data[8])
{
  if (c == NULL || err_class == 0 || (err_class & ~CAN_ERR_MASK)) {
    return TB_EINVAL;
  }
  if (c->inj_count >= TB_CAN_INJECT_MAX) {
    return TB_ENOSPC;
  }
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = CAN_ERR_FLAG | err_class;
  f.len = CAN_ERR_DLC;
  if (data != NULL) {
    memcpy(f.data, data, CAN_ERR_DLC);
  }
  unsigned slot = (c->inj_head + c->inj_count) % TB_CAN_INJECT_MAX;
  c->inj[slot] = f;
  c->inj_count++;
  apply_error_state(c, err_class);
  tb_can_sync_evfd(c);
  return c->ev_raised ? 0 : TB_EIO;
}

int tb_can_recvmsg(struct tb_can *c, void *buf, size_t len, size_t *n_out, bool *truncated,
                   int64_t *rx_time_ns)
{
  union {
    char b[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t))];
    struct cmsghdr align;
  } ctl;
  struct iovec iov = {.iov_base = buf, .iov_len = len};
  struct msghdr msg;
  memset(&msg, 0, sizeof msg);
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = ctl.b;
  msg.msg_controllen = sizeof ctl.b;
  ssize_t n = recvmsg(c->sock, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return TB_EAGAIN;
    }
    if (errno == EINTR) {
      return TB_CAN_SKIP;
    }
    return TB_EIO;
  }
  *rx_time_ns = 0;
  for (struct cmsghdr *cm = CMSG_FIRSTHDR(&msg); cm != NULL; cm = CMSG_NXTHDR(&msg, cm)) {
    if (cm->cmsg_level != SOL_SOCKET) {
      continue;
    }
    if (cm->cmsg_type == SO_TIMESTAMPNS) {
      struct timespec ts;
      memcpy(&ts, CMSG_DATA(cm), sizeof ts);
      *rx_time_ns = tb_can_timespec_ns(&ts);
    } else if (cm->cmsg_type == SO_RXQ_OVFL) {
      uint32_t v;
      memcpy(&v, CMSG_DATA(cm), sizeof v);
      tb_can_note_ovfl(c, v);
    }
  }
  *n_out = (size_t)n;
  *truncated = (msg.msg_flags & MSG_TRUNC) != 0;
  return 0;
}
