/* SPDX-License-Identifier: Apache-2.0 */
/* Unit tests of tb_can: spec errors, frame checks, udpbus delivery, filters, drops,
 * malformed input, fault injection, statistics, two processes and a killed node. */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <cmocka.h>
#include <linux/can/error.h>

#include "tb/can.h"
#include "can_priv.h" /* for the bus's group address in the malformed-input test */

/* |a - b| <= tol (cmocka's assert_float_equal works in float). */
#define ASSERT_NEAR(a, b, tol) assert_true(fabs((double)(a) - (double)(b)) <= (double)(tol))

static void bus_spec(char *buf, size_t len, const char *test)
{
  /* A bus name per test and process, so that tests run in parallel. */
  (void)snprintf(buf, len, "udpbus:t%ld-%s", (long)getpid(), test);
}

static tb_can *open_node(const char *spec, const struct tb_can_opts *opts)
{
  tb_can *c = NULL;
  char err[200] = "";
  struct tb_can_opts o = {0};
  if (opts != NULL) {
    o = *opts;
  }
  o.errbuf = err;
  o.errbuf_len = sizeof err;
  int ret = tb_can_open(&c, spec, &o);
  if (ret != 0) {
    print_error("open %s: %s: %s\n", spec, tb_strerror(ret), err);
  }
  assert_int_equal(ret, 0);
  assert_non_null(c);
  return c;
}

static struct can_frame mkframe(canid_t id, uint8_t len, uint8_t seed)
{
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.len = len;
  for (uint8_t i = 0; i < len && i < CAN_MAX_DLEN; i++) {
    f.data[i] = (uint8_t)(seed + i * 17u);
  }
  return f;
}

static int64_t now_ns(clockid_t clk)
{
  struct timespec ts;
  clock_gettime(clk, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Receive one frame, waiting at most 1 s (loopback delivers in microseconds). */
static int recv_wait(tb_can *c, struct tb_can_rx *rx)
{
  int64_t end = now_ns(CLOCK_MONOTONIC) + 1000000000;
  for (;;) {
    int ret = tb_can_recv(c, rx);
    if (ret != TB_EAGAIN) {
      return ret;
    }
    int64_t left = end - now_ns(CLOCK_MONOTONIC);
    if (left <= 0) {
      return TB_ETIMEDOUT;
    }
    ret = tb_can_wait(c, left);
    if (ret == TB_ETIMEDOUT) {
      return ret;
    }
  }
}

static void assert_frame_eq(const struct can_frame *a, const struct can_frame *b)
{
  assert_int_equal(a->can_id, b->can_id);
  assert_int_equal(a->len, b->len);
  assert_memory_equal(a->data, b->data, a->len);
}

static void test_spec_errors(void **state)
{
  (void)state;
  static const struct {
    const char *spec;
    const char *needle;
  } bad[] = {
      {"vcan0", "expected BACKEND:NAME"},
      {"foo:bar", "backend 'foo' must be socketcan or udpbus"},
      {"udpbus:", "1..63 characters"},
      {"udpbus:a/b", "character 2"},
      {"udpbus:0123456789012345678901234567890123456789012345678901234567890123", "1..63"},
      {"udpbus:x@", "interface name after '@' must have 1..15 characters"},
      {"udpbus:x@abcdefghijklmnop", "interface name after '@' must have 1..15"},
      {"udpbus:@lo", "bus name must have 1..63"},
      {"udpbus:a/b@lo", "character 2"},
      {"socketcan:", "1..15 characters"},
      {"socketcan:abcdefghijklmnop", "1..15 characters"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char err[200] = "";
    struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
    tb_can *c = (tb_can *)&o; /* must be cleared on failure */
    assert_int_equal(tb_can_open(&c, bad[i].spec, &o), TB_EINVAL);
    assert_null(c);
    if (strstr(err, bad[i].needle) == NULL) {
      print_error("spec '%s': message '%s' lacks '%s'\n", bad[i].spec, err, bad[i].needle);
      fail();
    }
  }
  char err[200] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err, .err_mask = 0x80000000u};
  tb_can *c = NULL;
  assert_int_equal(tb_can_open(&c, "udpbus:x", &o), TB_EINVAL);
  assert_non_null(strstr(err, "opts.err_mask"));
  assert_int_equal(tb_can_open(&c, NULL, NULL), TB_EINVAL);
  assert_int_equal(tb_can_open(NULL, "udpbus:x", NULL), TB_EINVAL);
  tb_can_close(NULL);
  tb_can_close(&c); /* c is NULL: a no-op */
}

static void test_udpbus_port_taken(void **state)
{
  (void)state;
  /* Another program holds the bus's port without SO_REUSEADDR: open fails and says so. */
  char spec[96];
  bus_spec(spec, sizeof spec, "taken");
  struct sockaddr_in group;
  (void)tb_can_udpbus_addr(spec + strlen("udpbus:"), &group);
  struct sockaddr_in any = {.sin_family = AF_INET, .sin_port = group.sin_port};
  int s = socket(AF_INET, SOCK_DGRAM, 0);
  assert_true(s >= 0);
  if (bind(s, (const struct sockaddr *)&any, sizeof any) != 0) {
    close(s);
    skip(); /* the port is in use by something else already */
  }
  char err[200] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
  tb_can *c = NULL;
  assert_int_equal(tb_can_open(&c, spec, &o), TB_EIO);
  assert_null(c);
  char want[32];
  snprintf(want, sizeof want, "port %u", (unsigned)ntohs(group.sin_port));
  if (strstr(err, "bind") == NULL || strstr(err, want) == NULL) {
    print_error("message '%s' lacks 'bind' or '%s'\n", err, want);
    fail();
  }
  close(s);
  c = open_node(spec, NULL); /* free again: opens */
  tb_can_close(&c);
}

/* udpbus:NAME@IFNAME: the bus on an interface (across hosts, tests/multipc). On lo it is the
 * same bus as udpbus:NAME: one group and port from NAME alone, both joined on lo. */
static void test_udpbus_on_interface(void **state)
{
  (void)state;
  char spec[96], on_lo[100];
  bus_spec(spec, sizeof spec, "iface");
  (void)snprintf(on_lo, sizeof on_lo, "%s@lo", spec);
  tb_can *a = open_node(on_lo, NULL), *b = open_node(spec, NULL);
  struct can_frame fa = mkframe(0x181, 8, 3), fb = mkframe(0x201, 4, 9);
  assert_int_equal(tb_can_send(a, &fa), 0);
  assert_int_equal(tb_can_send(b, &fb), 0);
  struct tb_can_rx rx;
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &fa);
  assert_int_equal(recv_wait(a, &rx), 0);
  assert_frame_eq(&rx.frame, &fb);
  assert_int_equal(tb_can_recv(a, &rx), TB_EAGAIN); /* not its own */
  tb_can_close(&a);
  tb_can_close(&b);

  char err[200] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
  tb_can *c = NULL;
  assert_int_equal(tb_can_open(&c, "udpbus:x@tbnosuch0", &o), TB_ENOENT);
  assert_null(c);
  assert_non_null(strstr(err, "udpbus:x@tbnosuch0: no such interface"));
}

static void test_socketcan_unavailable(void **state)
{
  (void)state;
  /* This machine's kernel has no CAN (TB_ENOTSUP); on one with CAN the interface does
   * not exist (TB_ENOENT). Either way a clear error, no handle. */
  char err[200] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
  tb_can *c = NULL;
  int ret = tb_can_open(&c, "socketcan:tbnone0", &o);
  assert_null(c);
  if (ret == TB_ENOTSUP) {
    assert_non_null(strstr(err, "socket(PF_CAN)"));
  } else {
    assert_int_equal(ret, TB_ENOENT);
    assert_non_null(strstr(err, "no such interface"));
  }
}

static void test_frame_bits(void **state)
{
  (void)state;
  /* Davis et al. 2007 eq. 1: 8n + g + 13 + floor((g + 8n - 1) / 4). */
  struct can_frame f = mkframe(0x181, 8, 0);
  assert_int_equal(tb_can_frame_bits(&f), 135); /* 64+34+13+floor(97/4)=24 */
  f.len = 0;
  assert_int_equal(tb_can_frame_bits(&f), 55); /* 34+13+floor(33/4)=8: a SYNC */
  f.len = 2;
  assert_int_equal(tb_can_frame_bits(&f), 75); /* 16+34+13+floor(49/4)=12 */
  f = mkframe(CAN_EFF_FLAG | 0x1abcdef, 8, 0);
  assert_int_equal(tb_can_frame_bits(&f), 160); /* 64+54+13+floor(117/4)=29 */
  f = mkframe(CAN_RTR_FLAG | 0x701, 8, 0);
  assert_int_equal(tb_can_frame_bits(&f), 55); /* a remote frame carries no data */
  assert_int_equal(tb_can_frame_bits(NULL), 0);
}

static void test_send_validation(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "valid");
  tb_can *a = open_node(spec, NULL);
  tb_can *b = open_node(spec, NULL);
  assert_string_equal(tb_can_backend(a), "udpbus");
  struct can_frame f = mkframe(0x123, 9, 0);
  assert_int_equal(tb_can_send(a, &f), TB_EINVAL); /* len 9 */
  f = mkframe(0x800, 1, 0);
  assert_int_equal(tb_can_send(a, &f), TB_EINVAL); /* 12-bit id without EFF */
  f = mkframe(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8, 0);
  assert_int_equal(tb_can_send(a, &f), TB_EINVAL); /* error frames are not sent */
  assert_int_equal(tb_can_send(a, NULL), TB_EINVAL);
  assert_int_equal(tb_can_send(NULL, &f), TB_EINVAL);
  f = mkframe(CAN_EFF_FLAG | CAN_EFF_MASK, 8, 3);
  assert_int_equal(tb_can_send(a, &f), 0);
  struct can_frame r = mkframe(CAN_RTR_FLAG | 0x7ff, 0, 0);
  assert_int_equal(tb_can_send(a, &r), 0);
  struct tb_can_rx rx;
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &f);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &r);
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_int_equal(st.tx_frames, 2); /* refused frames are not counted as sent */
  assert_int_equal(tb_can_stats(NULL, &st), TB_EINVAL);
  tb_can_close(&a);
  tb_can_close(&b);
  assert_null(a);
}

static void test_three_nodes(void **state)
{
  (void)state;
  char spec[96], other[96];
  bus_spec(spec, sizeof spec, "three");
  bus_spec(other, sizeof other, "three-other");
  tb_can *n[3];
  for (int i = 0; i < 3; i++) {
    n[i] = open_node(spec, NULL);
  }
  tb_can *x = open_node(other, NULL); /* another bus: must see nothing */
  int64_t t0 = now_ns(CLOCK_REALTIME);
  enum { PER_NODE = 50 };
  for (int k = 0; k < PER_NODE; k++) {
    for (int i = 0; i < 3; i++) {
      struct can_frame f = mkframe((canid_t)(0x100 + i), (uint8_t)(k % 9), (uint8_t)k);
      assert_int_equal(tb_can_send(n[i], &f), 0);
    }
  }
  int64_t t1 = now_ns(CLOCK_REALTIME);
  for (int i = 0; i < 3; i++) {
    int next[3] = {0, 0, 0};
    struct tb_can_rx rx;
    for (int got = 0; got < 2 * PER_NODE; got++) {
      assert_int_equal(recv_wait(n[i], &rx), 0);
      int from = (int)rx.frame.can_id - 0x100;
      assert_true(from >= 0 && from < 3);
      assert_int_not_equal(from, i); /* never its own frames */
      struct can_frame want = mkframe(rx.frame.can_id, (uint8_t)(next[from] % 9),
                                      (uint8_t)next[from]); /* send order per sender */
      assert_frame_eq(&rx.frame, &want);
      next[from]++;
      assert_int_equal(rx.flags, 0);
      /* Kernel receive stamp on CLOCK_REALTIME, between send start and now (1 ms slack
       * for clock granularity). */
      assert_true(rx.rx_time_ns >= t0 - 1000000);
      assert_true(rx.rx_time_ns <= now_ns(CLOCK_REALTIME) + 1000000);
    }
    assert_int_equal(tb_can_recv(n[i], &rx), TB_EAGAIN);
    struct tb_can_stats st;
    assert_int_equal(tb_can_stats(n[i], &st), 0);
    assert_int_equal(st.rx_frames, 2 * PER_NODE);
    assert_int_equal(st.tx_frames, PER_NODE);
    assert_int_equal(st.rx_lost, 0);
    assert_int_equal(st.rx_overflow_drops, 0);
    assert_int_equal(st.rx_malformed, 0);
  }
  (void)t1;
  struct tb_can_rx rx;
  assert_int_equal(tb_can_wait(x, 20000000), TB_ETIMEDOUT);
  assert_int_equal(tb_can_recv(x, &rx), TB_EAGAIN);
  for (int i = 0; i < 3; i++) {
    tb_can_close(&n[i]);
  }
  tb_can_close(&x);
}

static void test_filters(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "filt");
  tb_can *a = open_node(spec, NULL);
  tb_can *b = open_node(spec, NULL);
  static const canid_t ids[] = {0x080, 0x181, 0x182, 0x201, 0x701, 0x000};
  enum { NIDS = sizeof ids / sizeof ids[0] };
  struct {
    struct can_filter f[2];
    size_t n;
    const struct can_filter *p;
    int want[NIDS];
  } cases[] = {
      /* TPDO1 of any node: 0x180..0x1ff */
      {{{0x180, 0x780}}, 1, NULL, {0, 1, 1, 0, 0, 0}},
      /* SYNC exactly, or heartbeat of node 1 */
      {{{0x080, CAN_SFF_MASK}, {0x701, CAN_SFF_MASK}}, 2, NULL, {1, 0, 0, 0, 1, 0}},
      /* everything except node 1's TPDO1 (inverted) */
      {{{0x181 | CAN_INV_FILTER, CAN_SFF_MASK}}, 1, NULL, {1, 0, 1, 1, 1, 1}},
      /* no filters: nothing */
      {{{0, 0}}, 0, NULL, {0, 0, 0, 0, 0, 0}},
  };
  uint64_t filtered = 0;
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    assert_int_equal(tb_can_set_filters(b, cases[k].f, cases[k].n), 0);
    int expect = 0;
    for (size_t i = 0; i < NIDS; i++) {
      struct can_frame f = mkframe(ids[i], 1, (uint8_t)i);
      assert_int_equal(tb_can_send(a, &f), 0);
      expect += cases[k].want[i];
    }
    struct can_frame end = mkframe(0x7ff, 0, 0); /* a marker, let through below */
    filtered += NIDS - (size_t)expect;
    struct tb_can_rx rx;
    for (size_t i = 0; i < NIDS; i++) {
      if (!cases[k].want[i]) {
        continue;
      }
      assert_int_equal(recv_wait(b, &rx), 0);
      assert_int_equal(rx.frame.can_id, ids[i]);
    }
    assert_int_equal(tb_can_wait(b, 5000000) == 0 ? tb_can_recv(b, &rx) : TB_EAGAIN, TB_EAGAIN);
    (void)end;
  }
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(b, &st), 0);
  assert_int_equal(st.rx_filtered, filtered);
  /* back to all */
  assert_int_equal(tb_can_set_filters(b, NULL, 0), 0);
  struct can_frame f = mkframe(0x555, 2, 1);
  assert_int_equal(tb_can_send(a, &f), 0);
  struct tb_can_rx rx;
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_int_equal(rx.frame.can_id, 0x555);
  struct can_filter many[TB_CAN_MAX_FILTERS + 1];
  memset(many, 0, sizeof many);
  assert_int_equal(tb_can_set_filters(b, many, TB_CAN_MAX_FILTERS + 1), TB_EINVAL);
  assert_int_equal(tb_can_set_filters(b, NULL, 1), TB_EINVAL);
  tb_can_close(&a);
  tb_can_close(&b);
}

static void test_drops_counted(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "drops");
  tb_can *a = open_node(spec, NULL);
  struct tb_can_opts small = {.rx_queue_frames = 16};
  tb_can *b = open_node(spec, &small);
  enum { N = 2000 };
  for (int k = 0; k < N; k++) {
    struct can_frame f = mkframe(0x181, 8, (uint8_t)k);
    assert_int_equal(tb_can_send(a, &f), 0);
  }
  /* Let the kernel finish delivering: under load, datagrams can wait in the per-CPU
   * backlog for ksoftirqd and would else trickle in while we drain. */
  struct timespec settle = {0, 50000000};
  nanosleep(&settle, NULL);
  struct tb_can_rx rx;
  uint64_t got = 0;
  while (tb_can_recv(b, &rx) == 0) {
    got++;
  }
  /* rx_queue_frames becomes SO_RCVBUF through a measured per-datagram cost (truesize),
   * which differs a little between kernels: allow a factor of two around 16. */
  assert_true(got >= 8 && got <= 32);
  /* One more frame reveals the gap in a's sequence numbers. */
  struct can_frame last = mkframe(0x181, 1, 0xee);
  assert_int_equal(tb_can_send(a, &last), 0);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &last);
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(b, &st), 0);
  /* Exact bookkeeping: every frame is either received or counted as dropped, by the
   * kernel's counter (SO_RXQ_OVFL) and by the sequence numbers alike. */
  assert_int_equal(st.rx_frames, got + 1);
  assert_int_equal(st.rx_overflow_drops, N - got);
  assert_int_equal(st.rx_lost, N - got);
  assert_int_equal(st.rx_reordered, 0);
  /* The sender never reads, yet its own looped-back frames cost it no drops it could
   * confuse with the bus: they are not counted as lost. */
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_int_equal(st.rx_lost, 0);
  tb_can_close(&a);
  tb_can_close(&b);
}

/* A batch of frames is one datagram: the receiver gets them one by one, in order, its
 * descriptor readable until the last is taken; statistics per frame; bad frames in a batch
 * refuse the whole batch before anything is sent. */
static void test_send_batch(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "batch");
  tb_can *a = open_node(spec, NULL), *b = open_node(spec, NULL);
  struct can_frame f[11];
  for (int i = 0; i < 11; i++)
    f[i] = mkframe((canid_t)(0x181 + i), (uint8_t)(i % 9), (uint8_t)i);
  size_t sent = 99;
  struct can_frame bad[2] = {f[0], {.can_id = 0x181, .len = 9}};
  assert_int_equal(tb_can_send_batch(a, bad, 2, &sent), TB_EINVAL);
  assert_int_equal(sent, 0);
  assert_int_equal(tb_can_send_batch(a, f, 0, &sent), 0);
  assert_int_equal(tb_can_send_batch(a, f, 11, &sent), 0); /* two datagrams: 8 + 3 */
  assert_int_equal(sent, 11);
  struct tb_can_rx rx;
  for (int i = 0; i < 11; i++) {
    assert_int_equal(recv_wait(b, &rx), 0);
    assert_frame_eq(&rx.frame, &f[i]);
    if (i == 2) { /* frames left in the userspace buffer: tb_can_pending and wait say so */
      assert_true(tb_can_pending(b));
      assert_int_equal(tb_can_wait(b, 0), 0);
    }
  }
  assert_int_equal(tb_can_recv(b, &rx), TB_EAGAIN);
  assert_false(tb_can_pending(b));
  assert_int_equal(tb_can_wait(b, 1000000), TB_ETIMEDOUT);
  struct tb_can_stats sa, sb;
  assert_int_equal(tb_can_stats(a, &sa), 0);
  assert_int_equal(tb_can_stats(b, &sb), 0);
  assert_int_equal(sa.tx_frames, 11);
  assert_int_equal(sb.rx_frames, 11);
  assert_int_equal(sb.rx_lost, 0);
  tb_can_close(&a);
  tb_can_close(&b);
}

static void test_malformed_input(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "malformed");
  tb_can *b = open_node(spec, NULL);
  tb_can *a = open_node(spec, NULL);
  int s = socket(AF_INET, SOCK_DGRAM, 0);
  assert_true(s >= 0);
  struct in_addr lo = {.s_addr = htonl(INADDR_LOOPBACK)};
  assert_int_equal(setsockopt(s, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo), 0);
  const struct sockaddr *to = (const struct sockaddr *)&b->group;
  socklen_t tolen = sizeof b->group;

  unsigned char good[48];
  uint32_t magic = 0x42434254u;
  uint16_t ver = 2, res = 1; /* version 2, one frame */
  uint64_t node = 42, seq = 0;
  memcpy(good + 0, &magic, 4);
  memcpy(good + 4, &ver, 2);
  memcpy(good + 6, &res, 2);
  memcpy(good + 8, &b->bus_hash, 8);
  memcpy(good + 16, &node, 8);
  memcpy(good + 24, &seq, 8);
  struct can_frame f = mkframe(0x181, 8, 1);
  memcpy(good + 32, &f, sizeof f);
  assert_int_equal(sendto(s, good, sizeof good, 0, to, tolen), 48); /* valid, from "node 42" */

  unsigned char bad[64];
  int nbad = 0;
  memset(bad, 0xa5, sizeof bad);
  assert_int_equal(sendto(s, bad, 5, 0, to, tolen), 5); /* short garbage */
  nbad++;
  assert_int_equal(sendto(s, bad, 64, 0, to, tolen), 64); /* long garbage */
  nbad++;
  assert_int_equal(sendto(s, bad, 48, 0, to, tolen), 48); /* right size, wrong magic */
  nbad++;
  memcpy(bad, good, 48);
  bad[4] = 9; /* unknown version */
  assert_int_equal(sendto(s, bad, 48, 0, to, tolen), 48);
  nbad++;
  static const struct can_frame wrong[] = {
      {.can_id = 0x181, .len = 9},
      {.can_id = 0x900, .len = 1},
      {.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF, .len = 8},
  };
  for (size_t i = 0; i < sizeof wrong / sizeof wrong[0]; i++) {
    memcpy(bad, good, 48);
    seq++;
    memcpy(bad + 24, &seq, 8);
    memcpy(bad + 32, &wrong[i], sizeof wrong[i]);
    assert_int_equal(sendto(s, bad, 48, 0, to, tolen), 48);
    nbad++;
  }
  seq++;
  memcpy(good + 24, &seq, 8);
  assert_int_equal(sendto(s, good, sizeof good, 0, to, tolen), 48); /* valid again */
  /* a frame for another bus on the same group and port: ignored, not malformed */
  memcpy(bad, good, 48);
  bad[8] ^= 1;
  assert_int_equal(sendto(s, bad, 48, 0, to, tolen), 48);
  close(s);

  struct tb_can_rx rx;
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &f);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &f);
  assert_int_equal(tb_can_wait(b, 5000000) == 0 ? tb_can_recv(b, &rx) : TB_EAGAIN, TB_EAGAIN);
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(b, &st), 0);
  assert_int_equal(st.rx_malformed, nbad);
  assert_int_equal(st.rx_frames, 2);
  assert_int_equal(st.rx_lost, 0); /* bad frames had their own sequence numbers */
  /* A sequence number 2^40 ahead is no overflow (queues are far smaller): taken as a
   * restarted sequence, nothing counted as lost. */
  s = socket(AF_INET, SOCK_DGRAM, 0);
  assert_true(s >= 0);
  assert_int_equal(setsockopt(s, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo), 0);
  seq += (uint64_t)1 << 40;
  memcpy(good + 24, &seq, 8);
  assert_int_equal(sendto(s, good, sizeof good, 0, to, tolen), 48);
  close(s);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_int_equal(tb_can_stats(b, &st), 0);
  assert_int_equal(st.rx_lost, 0);
  /* and the bus still works */
  struct can_frame g = mkframe(0x201, 4, 9);
  assert_int_equal(tb_can_send(a, &g), 0);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &g);
  tb_can_close(&a);
  tb_can_close(&b);
}

static void test_inject_bus_off(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "inject");
  tb_can *a = open_node(spec, NULL);
  tb_can *b = open_node(spec, NULL);
  struct can_frame f = mkframe(0x201, 8, 0);
  static const uint8_t detail[8] = {0, 0x10, 0, 0, 0, 0, 0x80, 0x7f};

  assert_int_equal(tb_can_inject_error(a, 0, NULL), TB_EINVAL);
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_FLAG, NULL), TB_EINVAL);
  assert_int_equal(tb_can_inject_error(NULL, CAN_ERR_BUSOFF, NULL), TB_EINVAL);

  assert_int_equal(tb_can_inject_error(a, CAN_ERR_BUSOFF, detail), 0);
  assert_int_equal(tb_can_send(a, &f), TB_EBUSOFF); /* bus-off at once */
  struct pollfd pfd = {.fd = tb_can_fd(a), .events = POLLIN};
  assert_int_equal(poll(&pfd, 1, 0), 1); /* the fd wakes for injected frames */
  assert_int_equal(tb_can_wait(a, 0), 0);
  struct tb_can_rx rx;
  assert_int_equal(tb_can_recv(a, &rx), 0);
  assert_int_equal(rx.flags, TB_CAN_RX_ERROR | TB_CAN_RX_INJECTED);
  assert_int_equal(rx.frame.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  assert_int_equal(rx.frame.len, CAN_ERR_DLC);
  assert_memory_equal(rx.frame.data, detail, 8);
  assert_true(rx.rx_time_ns > 0);
  assert_int_equal(tb_can_recv(a, &rx), TB_EAGAIN);
  assert_int_equal(poll(&pfd, 1, 0), 0); /* drained */
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_true(st.bus_off);
  assert_int_equal(st.error_frames, 1);
  assert_int_equal(st.last_error_class, CAN_ERR_BUSOFF);
  /* The other node is not affected: injection is local, as a controller's error is. */
  assert_int_equal(tb_can_send(b, &f), 0);
  assert_int_equal(recv_wait(a, &rx), 0); /* a bus-off node in this model still hears */
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_RESTARTED, NULL), 0);
  assert_int_equal(tb_can_send(a, &f), 0);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &f);
  assert_int_equal(tb_can_recv(a, &rx), 0);
  assert_int_equal(rx.frame.can_id, CAN_ERR_FLAG | CAN_ERR_RESTARTED);

  /* The ring holds 16 pending injections. */
  for (int i = 0; i < 16; i++) {
    assert_int_equal(tb_can_inject_error(a, CAN_ERR_CRTL, NULL), 0);
  }
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_CRTL, NULL), TB_ENOSPC);
  for (int i = 0; i < 16; i++) {
    assert_int_equal(tb_can_recv(a, &rx), 0);
  }
  assert_int_equal(tb_can_recv(a, &rx), TB_EAGAIN);
  tb_can_close(&a);
  tb_can_close(&b);

  /* err_mask: classes outside it are counted and follow state, but not delivered. */
  struct tb_can_opts o = {.err_mask = CAN_ERR_CRTL};
  a = open_node(spec, &o);
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_BUSOFF, NULL), 0);
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_CRTL, NULL), 0);
  assert_int_equal(tb_can_recv(a, &rx), 0);
  assert_int_equal(rx.frame.can_id, CAN_ERR_FLAG | CAN_ERR_CRTL);
  assert_int_equal(tb_can_recv(a, &rx), TB_EAGAIN);
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_int_equal(st.error_frames, 2);
  assert_true(st.bus_off);
  tb_can_close(&a);
  struct tb_can_opts none = {.no_error_frames = true};
  a = open_node(spec, &none);
  assert_int_equal(tb_can_inject_error(a, CAN_ERR_CRTL, NULL), 0);
  assert_int_equal(tb_can_recv(a, &rx), TB_EAGAIN);
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_int_equal(st.error_frames, 1);
  tb_can_close(&a);
}

static void test_stats_rates(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "stats");
  struct tb_can_opts o = {.bitrate_bps = 500000};
  tb_can *a = open_node(spec, &o);
  tb_can *b = open_node(spec, &o);
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(a, &st), 0); /* start an interval */
  assert_int_equal(tb_can_stats(b, &st), 0);
  enum { N = 200 };
  for (int k = 0; k < N; k++) {
    struct can_frame f = mkframe(0x181, 8, (uint8_t)k);
    assert_int_equal(tb_can_send(a, &f), 0);
  }
  struct tb_can_rx rx;
  for (int k = 0; k < N; k++) {
    assert_int_equal(recv_wait(b, &rx), 0);
  }
  struct timespec pause = {0, 20000000};
  nanosleep(&pause, NULL);
  assert_int_equal(tb_can_stats(a, &st), 0);
  assert_int_equal(st.tx_frames, N);
  assert_int_equal(st.bus_bits, N * 135u);
  assert_true(st.interval_s >= 0.02);
  /* Rates are counts over the interval; 1e-9 relative is rounding only. */
  ASSERT_NEAR(st.tx_fps * st.interval_s, N, N * 1e-9);
  ASSERT_NEAR(st.bus_load * st.interval_s * 500000.0, N * 135.0, N * 135.0 * 1e-9);
  ASSERT_NEAR(st.rx_fps, 0.0, 0.0);
  assert_int_equal(tb_can_stats(b, &st), 0);
  assert_int_equal(st.rx_frames, N);
  assert_int_equal(st.bus_bits, N * 135u);
  ASSERT_NEAR(st.rx_fps * st.interval_s, N, N * 1e-9);
  /* A new interval with no traffic: zero rates, cumulative counters kept. */
  assert_int_equal(tb_can_stats(b, &st), 0);
  ASSERT_NEAR(st.rx_fps, 0.0, 0.0);
  ASSERT_NEAR(st.bus_load, 0.0, 0.0);
  assert_int_equal(st.rx_frames, N);
  tb_can_close(&a);
  tb_can_close(&b);
}

static void test_wait_timeout(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "wait");
  tb_can *a = open_node(spec, NULL);
  int64_t t0 = now_ns(CLOCK_MONOTONIC);
  assert_int_equal(tb_can_wait(a, 30000000), TB_ETIMEDOUT);
  int64_t dt = now_ns(CLOCK_MONOTONIC) - t0;
  assert_true(dt >= 30000000); /* ppoll never returns early on timeout */
  assert_int_equal(tb_can_wait(a, 0), TB_ETIMEDOUT);
  assert_int_equal(tb_can_wait(NULL, 0), TB_EINVAL);
  tb_can_close(&a);
}

/* Child of the two-process test: echo every frame back with id + 1 until id 0x7ff. */
static int echo_child(const char *spec, int ready_fd)
{
  tb_can *c = NULL;
  if (tb_can_open(&c, spec, NULL) != 0) {
    return 10;
  }
  if (write(ready_fd, "r", 1) != 1) {
    return 11;
  }
  for (;;) {
    struct tb_can_rx rx;
    int ret = tb_can_recv(c, &rx);
    if (ret == TB_EAGAIN) {
      if (tb_can_wait(c, 2000000000) == TB_ETIMEDOUT) {
        return 12;
      }
      continue;
    }
    if (ret != 0) {
      return 13;
    }
    if (rx.frame.can_id == 0x7ff) {
      break;
    }
    rx.frame.can_id += 1;
    while ((ret = tb_can_send(c, &rx.frame)) == TB_EAGAIN) {
    }
    if (ret != 0) {
      return 14;
    }
  }
  tb_can_close(&c);
  return 0;
}

static void test_two_processes(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "fork");
  int p[2];
  assert_int_equal(pipe(p), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(p[0]);
    _exit(echo_child(spec, p[1]));
  }
  close(p[1]);
  tb_can *m = open_node(spec, NULL);
  char r;
  assert_int_equal(read(p[0], &r, 1), 1); /* the child's node is open */
  close(p[0]);
  enum { N = 1000 };
  struct tb_can_rx rx;
  for (int k = 0; k < N; k++) {
    struct can_frame f = mkframe((canid_t)(0x200 + (k % 0x100) * 2), (uint8_t)(k % 9), (uint8_t)k);
    assert_int_equal(tb_can_send(m, &f), 0);
    assert_int_equal(recv_wait(m, &rx), 0);
    f.can_id += 1;
    assert_frame_eq(&rx.frame, &f);
  }
  struct can_frame stop = mkframe(0x7ff, 0, 0);
  assert_int_equal(tb_can_send(m, &stop), 0);
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status));
  assert_int_equal(WEXITSTATUS(status), 0);
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(m, &st), 0);
  assert_int_equal(st.rx_frames, N);
  assert_int_equal(st.rx_lost, 0);
  tb_can_close(&m);
}

static void test_killed_node(void **state)
{
  (void)state;
  char spec[96];
  bus_spec(spec, sizeof spec, "kill");
  tb_can *a = open_node(spec, NULL);
  tb_can *b = open_node(spec, NULL);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    /* A node that sends as fast as it can until it is killed. */
    tb_can *k = NULL;
    if (tb_can_open(&k, spec, NULL) != 0) {
      _exit(1);
    }
    struct can_frame f = mkframe(0x1ff, 8, 0);
    for (;;) {
      (void)!tb_can_send(k, &f);
      f.data[0]++;
    }
  }
  struct tb_can_rx rx;
  int seen = 0;
  while (seen < 100) { /* it is alive and on the bus */
    assert_int_equal(recv_wait(a, &rx), 0);
    seen += rx.frame.can_id == 0x1ff;
  }
  assert_int_equal(kill(pid, SIGKILL), 0);
  int status;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFSIGNALED(status));
  /* Drain what it sent before dying (after letting the kernel deliver what may still
   * wait in its backlog under load), then the bus carries on between a and b. */
  struct timespec settle = {0, 100000000};
  nanosleep(&settle, NULL);
  while (tb_can_recv(a, &rx) == 0) {
  }
  while (tb_can_recv(b, &rx) == 0) {
  }
  struct tb_can_stats before;
  assert_int_equal(tb_can_stats(b, &before), 0);
  for (int k = 0; k < 100; k++) {
    struct can_frame f = mkframe(0x181, 8, (uint8_t)k);
    assert_int_equal(tb_can_send(a, &f), 0);
    assert_int_equal(recv_wait(b, &rx), 0);
    assert_frame_eq(&rx.frame, &f);
    struct can_frame g = mkframe(0x201, 2, (uint8_t)k);
    assert_int_equal(tb_can_send(b, &g), 0);
    assert_int_equal(recv_wait(a, &rx), 0);
    assert_frame_eq(&rx.frame, &g);
  }
  struct tb_can_stats st;
  assert_int_equal(tb_can_stats(b, &st), 0);
  assert_int_equal(st.rx_malformed, 0);
  assert_int_equal(st.rx_lost, before.rx_lost); /* no loss between the survivors */
  /* A node that joins after the death works too. */
  tb_can *c = open_node(spec, NULL);
  struct can_frame h = mkframe(0x701, 1, 5);
  assert_int_equal(tb_can_send(c, &h), 0);
  assert_int_equal(recv_wait(a, &rx), 0);
  assert_frame_eq(&rx.frame, &h);
  assert_int_equal(recv_wait(b, &rx), 0);
  assert_frame_eq(&rx.frame, &h);
  tb_can_close(&c);
  tb_can_close(&a);
  tb_can_close(&b);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_spec_errors),         cmocka_unit_test(test_udpbus_port_taken),
      cmocka_unit_test(test_udpbus_on_interface), cmocka_unit_test(test_socketcan_unavailable),
      cmocka_unit_test(test_frame_bits),          cmocka_unit_test(test_send_validation),
      cmocka_unit_test(test_three_nodes),         cmocka_unit_test(test_filters),
      cmocka_unit_test(test_drops_counted),       cmocka_unit_test(test_send_batch),
      cmocka_unit_test(test_malformed_input),     cmocka_unit_test(test_inject_bus_off),
      cmocka_unit_test(test_stats_rates),         cmocka_unit_test(test_wait_timeout),
      cmocka_unit_test(test_two_processes),       cmocka_unit_test(test_killed_node),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
