/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can udpbus backend: a CAN bus emulated with IPv4 multicast on loopback or on a link. */
#include <errno.h>
#include <string.h>
#include <unistd.h>
#include <arpa/inet.h>
#include <net/if.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include "can_priv.h"

/*
 * Wire format of one datagram (host byte order: on lo the bus never leaves this host; across
 * hosts, NAME@IFNAME, every host must be little-endian, which open checks):
 *   0  u32 magic "TBCB"     4  u16 version (2)   6  u16 frames in it, 1..TB_CAN_UDPBUS_BATCH
 *   8  u64 bus hash        16  u64 sender node id   24  u64 sender sequence number of the first
 *  32  struct can_frame (16 bytes) per frame, in send order; the k-th has sequence number +k
 * One datagram carries the frames one tb_can_send_batch call sends (a cycle's RPDO and SYNC,
 * a step's TPDOs): one system call and one wake-up instead of one per frame.
 * Every node of bus NAME binds the same group:port (derived from a hash of NAME) with
 * SO_REUSEADDR and joins the group on lo only (NAME) or on one interface (NAME@IFNAME, TTL 1:
 * the datagrams cross the link, never a router), so the kernel, and on a link the switch,
 * copies each datagram to every node. A node's own datagrams come back too and are dropped
 * here by node id.
 */
#define UDPBUS_MAGIC    0x42434254u /* "TBCB" read as little-endian u32 */
#define UDPBUS_VERSION  2u
#define UDPBUS_HDR_LEN  32u
#define UDPBUS_WIRE_MAX (UDPBUS_HDR_LEN + TB_CAN_UDPBUS_BATCH * sizeof(struct can_frame))
/* Receive buffer bytes per queued datagram: the truesize of a 48-byte loopback multicast
 * datagram, measured on a 6.18 kernel (1024 requested frames queue exactly 1024). */
#define UDPBUS_BYTES_PER_FRAME 832u
#define UDPBUS_PORT_BASE       10000u
#define UDPBUS_PORT_SPAN       20000u

static uint64_t fnv1a64(const char *s)
{
  uint64_t h = 0xcbf29ce484222325u;
  for (; *s; s++) {
    h ^= (unsigned char)*s;
    h *= 0x100000001b3u;
  }
  return h;
}

static int set_int(int s, int level, int opt, int v)
{
  return setsockopt(s, level, opt, &v, sizeof v);
}

uint64_t tb_can_udpbus_addr(const char *name, struct sockaddr_in *group)
{
  uint64_t h = fnv1a64(name);
  /* Group 239.255.a.b (administratively scoped) and port 10000..29999, below the
   * ephemeral port range, both from the hash; the hash in each datagram separates
   * buses whose group and port collide. 239.255.255.250 (SSDP) is avoided. */
  uint32_t ab = (uint32_t)(h & 0xffffu);
  if (ab == 0xfffau) {
    ab = 0xfff9u;
  }
  uint16_t port = (uint16_t)(UDPBUS_PORT_BASE + (uint32_t)((h >> 16) % UDPBUS_PORT_SPAN));
  memset(group, 0, sizeof *group);
  group->sin_family = AF_INET;
  group->sin_port = htons(port);
  group->sin_addr.s_addr = htonl(0xefff0000u | ab);
  return h;
}

int tb_can_udpbus_open(struct tb_can *c, const char *arg, uint32_t rx_queue_frames, char *errbuf,
                       size_t errbuf_len)
{
  const char *at = strchr(arg, '@');
  const char *ifname = at != NULL ? at + 1 : NULL;
  size_t len = at != NULL ? (size_t)(at - arg) : strlen(arg);
  memcpy(c->name, arg, len);
  c->name[len] = '\0';
  const char *name = c->name;
  c->bus_hash = tb_can_udpbus_addr(name, &c->group);
  /* Where the bus is: lo (this host only) or the interface named after '@'. */
  unsigned ifindex = 0;
  if (ifname != NULL) {
#if __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
    tb_can_errf(errbuf, errbuf_len,
                "udpbus:%s@%s: the wire format is little-endian host order; this host is not", name,
                ifname);
    return TB_ENOTSUP;
#endif
    ifindex = if_nametoindex(ifname);
    if (ifindex == 0) {
      tb_can_errf(errbuf, errbuf_len, "udpbus:%s@%s: no such interface", name, ifname);
      return TB_ENOENT;
    }
  }
  uint16_t port = ntohs(c->group.sin_port);

  /* The node id tells a node's own datagrams apart and keys the receivers' sequence
   * tracking; 64 random bits make a clash between live nodes negligible. */
  uint64_t id = 0;
  while (id == 0) {
    if (getrandom(&id, sizeof id, 0) != (ssize_t)sizeof id) {
      tb_can_errf(errbuf, errbuf_len, "udpbus:%s: getrandom: %s", name, strerror(errno));
      return TB_EIO;
    }
  }
  c->node_id = id;

  int s = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s < 0) {
    tb_can_errf(errbuf, errbuf_len, "udpbus:%s: socket: %s", name, strerror(errno));
    return TB_EIO;
  }
  const char *what = "SO_REUSEADDR";
  if (set_int(s, SOL_SOCKET, SO_REUSEADDR, 1) < 0) {
    goto sockopt_failed;
  }
  what = "bind";
  if (bind(s, (const struct sockaddr *)&c->group, sizeof c->group) < 0) {
    goto sockopt_failed;
  }
  /* Joined and sent on the interface by index (lo: by its address, as before), so that
   * no multicast route is needed. */
  struct ip_mreqn mreq;
  memset(&mreq, 0, sizeof mreq);
  mreq.imr_multiaddr = c->group.sin_addr;
  if (ifname != NULL) {
    mreq.imr_ifindex = (int)ifindex;
  } else {
    mreq.imr_address.s_addr = htonl(INADDR_LOOPBACK);
  }
  what = ifname != NULL ? "IP_ADD_MEMBERSHIP" : "IP_ADD_MEMBERSHIP on lo";
  if (setsockopt(s, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
    goto sockopt_failed;
  }
  what = ifname != NULL ? "IP_MULTICAST_IF" : "IP_MULTICAST_IF lo";
  if (setsockopt(s, IPPROTO_IP, IP_MULTICAST_IF, &mreq, sizeof mreq) < 0) {
    goto sockopt_failed;
  }
  /* Only groups this socket joined (not every group joined on the host); loop back to
   * local sockets (other nodes of the bus on this host); TTL 0 on lo so that nothing
   * leaves the host, 1 on an interface so that nothing passes a router. */
  what = "IP_MULTICAST_ALL/LOOP/TTL";
  if (set_int(s, IPPROTO_IP, IP_MULTICAST_ALL, 0) < 0 ||
      set_int(s, IPPROTO_IP, IP_MULTICAST_LOOP, 1) < 0 ||
      set_int(s, IPPROTO_IP, IP_MULTICAST_TTL, ifname != NULL ? 1 : 0) < 0) {
    goto sockopt_failed;
  }
  what = "SO_RXQ_OVFL/SO_TIMESTAMPNS";
  if (set_int(s, SOL_SOCKET, SO_RXQ_OVFL, 1) < 0 || set_int(s, SOL_SOCKET, SO_TIMESTAMPNS, 1) < 0) {
    goto sockopt_failed;
  }
  what = "SO_RCVBUF";
  if (tb_can_set_rcvbuf(s, rx_queue_frames, UDPBUS_BYTES_PER_FRAME) < 0) {
    goto sockopt_failed;
  }
  c->sock = s;
  return 0;

sockopt_failed:
  tb_can_errf(errbuf, errbuf_len, "udpbus:%s%s%s: %s (group %s port %u): %s", name,
              ifname != NULL ? "@" : "", ifname != NULL ? ifname : "", what,
              inet_ntoa(c->group.sin_addr), (unsigned)port, strerror(errno));
  (void)close(s);
  return TB_EIO;
}

int tb_can_udpbus_send(struct tb_can *c, const struct can_frame *f, size_t n)
{
  if (n == 0 || n > TB_CAN_UDPBUS_BATCH)
    return TB_EINVAL;
  unsigned char w[UDPBUS_WIRE_MAX];
  uint32_t magic = UDPBUS_MAGIC;
  uint16_t ver = UDPBUS_VERSION, count = (uint16_t)n;
  memcpy(w + 0, &magic, 4);
  memcpy(w + 4, &ver, 2);
  memcpy(w + 6, &count, 2);
  memcpy(w + 8, &c->bus_hash, 8);
  memcpy(w + 16, &c->node_id, 8);
  memcpy(w + 24, &c->tx_seq, 8);
  memcpy(w + UDPBUS_HDR_LEN, f, n * sizeof *f);
  size_t len = UDPBUS_HDR_LEN + n * sizeof *f;
  ssize_t sent =
      sendto(c->sock, w, len, MSG_DONTWAIT, (const struct sockaddr *)&c->group, sizeof c->group);
  if (sent == (ssize_t)len) {
    c->tx_seq += n;
    return 0;
  }
  if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    return TB_EAGAIN;
  }
  return TB_EIO;
}

/* Sequence check for one sender: counts gaps as lost and late frames as reordered. */
static void track_seq(struct tb_can *c, uint64_t node, uint64_t seq)
{
  c->tick++;
  struct tb_can_peer *p = NULL, *oldest = &c->peers[0];
  for (unsigned i = 0; i < TB_CAN_UDPBUS_PEERS; i++) {
    struct tb_can_peer *q = &c->peers[i];
    if (q->node_id == node) {
      p = q;
      break;
    }
    if (q->last_use < oldest->last_use) {
      oldest = q;
    }
  }
  if (p == NULL) {
    /* A sender first seen now (or evicted earlier): start tracking from here. */
    p = oldest;
    p->node_id = node;
    p->next_seq = seq;
  }
  p->last_use = c->tick;
  if (seq >= p->next_seq) {
    /* A gap of more than 2^20 frames is no queue overflow (the queue is far smaller):
     * take it as a restarted sequence and count nothing (found by fuzzing). */
    uint64_t gap = seq - p->next_seq;
    if (gap <= (1u << 20)) {
      c->st.rx_lost += gap;
    }
    p->next_seq = seq + 1;
  } else {
    c->st.rx_reordered++;
  }
}

int tb_can_udpbus_decode(struct tb_can *c, const unsigned char *w, size_t n, bool truncated,
                         struct tb_can_rx *rx)
{
  uint32_t magic;
  uint16_t ver, count;
  uint64_t bus, node, seq;
  c->rx_pend_n = c->rx_pend_i = 0;
  if (n < UDPBUS_HDR_LEN || truncated) {
    c->st.rx_malformed++;
    return TB_CAN_SKIP;
  }
  memcpy(&magic, w + 0, 4);
  memcpy(&ver, w + 4, 2);
  memcpy(&count, w + 6, 2);
  memcpy(&bus, w + 8, 8);
  memcpy(&node, w + 16, 8);
  memcpy(&seq, w + 24, 8);
  if (magic != UDPBUS_MAGIC || ver != UDPBUS_VERSION || count < 1 || count > TB_CAN_UDPBUS_BATCH ||
      n != UDPBUS_HDR_LEN + count * sizeof(struct can_frame)) {
    c->st.rx_malformed++;
    return TB_CAN_SKIP;
  }
  if (bus != c->bus_hash || node == c->node_id) {
    return TB_CAN_SKIP; /* another bus on the same group:port, or our own frame */
  }
  /* before the frame check: a bad frame is not a lost one */
  for (uint16_t k = 0; k < count; k++)
    track_seq(c, node, seq + k);
  for (uint16_t k = 0; k < count; k++) {
    struct can_frame f;
    memcpy(&f, w + UDPBUS_HDR_LEN + k * sizeof f, sizeof f);
    if (!tb_can_frame_valid(&f)) {
      c->st.rx_malformed++;
      continue;
    }
    c->rx_pend[c->rx_pend_n++] = f;
  }
  if (c->rx_pend_n == 0)
    return TB_CAN_SKIP;
  c->rx_pend_time_ns = rx->rx_time_ns;
  rx->frame = c->rx_pend[0];
  c->rx_pend_i = 1;
  return 0;
}

int tb_can_udpbus_recv(struct tb_can *c, struct tb_can_rx *rx)
{
  if (c->rx_pend_i < c->rx_pend_n) {
    rx->frame = c->rx_pend[c->rx_pend_i++];
    rx->rx_time_ns = c->rx_pend_time_ns;
    return 0;
  }
  unsigned char w[UDPBUS_WIRE_MAX + 1];
  size_t n = 0;
  bool truncated = false;
  int ret = tb_can_recvmsg(c, w, sizeof w, &n, &truncated, &rx->rx_time_ns);
  if (ret != 0)
    return ret;
  return tb_can_udpbus_decode(c, w, n, truncated, rx);
}
