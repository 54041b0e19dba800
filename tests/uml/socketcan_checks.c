/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can_socketcan_checks: the socketcan backend's filters, drop counting, time stamps and error
 * frames on a real vcan. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/socket.h>
#include <net/if.h>

#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "tb/can.h"

static int failures;
static int checks;

static void check(int ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void check(int ok, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  checks++;
  printf("%s %d - ", ok ? "ok" : "not ok", checks);
  vprintf(fmt, ap);
  printf("\n");
  va_end(ap);
  failures += !ok;
}

static int64_t real_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static tb_can *open_or_die(const char *spec, uint32_t rxq)
{
  char err[256] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err, .rx_queue_frames = rxq};
  tb_can *c = NULL;
  int ret = tb_can_open(&c, spec, &o);
  check(ret == 0, "open %s: %s %s", spec, tb_strerror(ret), err);
  return c;
}

static int recv_wait(tb_can *c, struct tb_can_rx *rx)
{
  for (int i = 0; i < 100; i++) {
    int ret = tb_can_recv(c, rx);
    if (ret != TB_EAGAIN) {
      return ret;
    }
    (void)!tb_can_wait(c, 10000000);
  }
  return TB_ETIMEDOUT;
}

/* An error frame on vcan0 from a plain CAN_RAW socket: CAN_RAW does not refuse
 * CAN_ERR_FLAG, and receivers get it through their CAN_RAW_ERR_FILTER, as they would get
 * a controller's report on real hardware. */
static int send_raw_error_frame(canid_t cls)
{
  int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    return -1;
  }
  struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = (int)if_nametoindex("vcan0")};
  struct can_frame f = {.can_id = CAN_ERR_FLAG | cls, .len = CAN_ERR_DLC};
  int ok = bind(s, (struct sockaddr *)&addr, sizeof addr) == 0 &&
           write(s, &f, sizeof f) == (ssize_t)sizeof f;
  close(s);
  return ok ? 0 : -1;
}

int main(int argc, char **argv)
{
  if (argc > 1) {
    printf("usage: tb_can_socketcan_checks\n"
           "Checks the tb_can socketcan backend on vcan0 (inside the UML guest): unknown\n"
           "interface, receive filters, SO_RXQ_OVFL drop counts, kernel time stamps,\n"
           "error frames and bus-off. Prints TAP lines; exit status 0 when all pass.\n");
    return strcmp(argv[1], "--help") == 0 ? 0 : 2;
  }
  char err[256] = "";
  struct tb_can_opts eo = {.errbuf = err, .errbuf_len = sizeof err};
  tb_can *none = NULL;
  int ret = tb_can_open(&none, "socketcan:tbnone0", &eo);
  check(ret == TB_ENOENT && none == NULL && strstr(err, "no such interface") != NULL,
        "unknown interface: %s (%s)", tb_strerror(ret), err);

  tb_can *a = open_or_die("socketcan:vcan0", 0);
  tb_can *b = open_or_die("socketcan:vcan0", 0);
  tb_can *small = open_or_die("socketcan:vcan0", 64);
  if (a == NULL || b == NULL || small == NULL) {
    return 1;
  }
  check(strcmp(tb_can_backend(a), "socketcan") == 0, "backend name");

  /* Kernel filter: only TPDO1 of any node on b. */
  struct can_filter tpdo = {.can_id = 0x180, .can_mask = 0x780};
  check(tb_can_set_filters(b, &tpdo, 1) == 0, "set filter 0x180/0x780");
  int64_t t0 = real_ns();
  static const canid_t ids[] = {0x080, 0x181, 0x201, 0x1ff, 0x701};
  for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
    struct can_frame f = {.can_id = ids[i], .len = 1, .data = {(uint8_t)i}};
    check(tb_can_send(a, &f) == 0, "send 0x%03X", ids[i]);
  }
  struct tb_can_rx rx;
  check(recv_wait(b, &rx) == 0 && rx.frame.can_id == 0x181, "filter passes 0x181");
  int64_t t1 = real_ns();
  check(rx.rx_time_ns >= t0 && rx.rx_time_ns <= t1,
        "kernel time stamp within the send/receive window (%lld ns after send start)",
        (long long)(rx.rx_time_ns - t0));
  check(recv_wait(b, &rx) == 0 && rx.frame.can_id == 0x1ff, "filter passes 0x1FF");
  check(tb_can_recv(b, &rx) == TB_EAGAIN, "filter stops 0x080, 0x201, 0x701");
  check(tb_can_recv(a, &rx) == TB_EAGAIN, "a sender does not receive its own frames");
  struct can_filter nothing[1];
  check(tb_can_set_filters(b, nothing, 0) == 0, "zero filters");

  /* Drop counting: small's queue holds a few frames; the kernel counts the rest. */
  while (tb_can_recv(small, &rx) == 0) {
  }
  struct tb_can_stats st0;
  check(tb_can_stats(small, &st0) == 0, "stats");
  enum { N = 300 };
  int sent = 0;
  for (int k = 0; k < N; k++) {
    struct can_frame f = {.can_id = 0x181, .len = 8, .data = {(uint8_t)k}};
    int r = tb_can_send(a, &f);
    sent += r == 0;
    if (r == TB_EAGAIN) {
      usleep(100);
    }
  }
  /* Let the kernel finish delivering: on a loaded (guest) kernel the frames can wait in
   * the per-CPU backlog for ksoftirqd and would else trickle in while we drain. */
  usleep(100000);
  uint64_t got = 0;
  while (recv_wait(small, &rx) == 0) {
    got++;
  }
  /* The kernel stamps each queued frame with the drop count at that moment, so drops
   * show with the next frame that gets queued after them: send one more. */
  struct can_frame last = {.can_id = 0x181, .len = 1, .data = {0xee}};
  check(tb_can_send(a, &last) == 0, "send one more frame");
  check(recv_wait(small, &rx) == 0 && rx.frame.data[0] == 0xee, "it is received");
  struct tb_can_stats st;
  check(tb_can_stats(small, &st) == 0, "stats");
  uint64_t drops = st.rx_overflow_drops - st0.rx_overflow_drops;
  /* rx_queue_frames becomes SO_RCVBUF through an estimate of the kernel's per-frame
   * cost, so the depth is approximate: within a factor of two of the 64 asked for. */
  check(got >= 32 && got <= 128, "queue of 64 frames held %llu of %d", (unsigned long long)got,
        sent);
  check(got + drops == (uint64_t)sent, "received %llu + dropped %llu (SO_RXQ_OVFL) == sent %d",
        (unsigned long long)got, (unsigned long long)drops, sent);
  check(tb_can_recv(b, &rx) == TB_EAGAIN, "zero filters receive nothing");

  /* Error frames: bus-off stops sending until the controller restarts. */
  check(send_raw_error_frame(CAN_ERR_BUSOFF) == 0, "error frame BUSOFF on vcan0");
  ret = recv_wait(a, &rx);
  check(ret == 0 && (rx.flags & TB_CAN_RX_ERROR) && (rx.frame.can_id & CAN_ERR_BUSOFF),
        "error frame received with TB_CAN_RX_ERROR");
  check(tb_can_stats(a, &st) == 0, "stats");
  check(st.bus_off && st.error_frames == 1, "bus-off state, one error frame counted");
  struct can_frame f = {.can_id = 0x201, .len = 2};
  check(tb_can_send(a, &f) == TB_EBUSOFF, "send refused while bus-off");
  check(send_raw_error_frame(CAN_ERR_RESTARTED) == 0, "error frame RESTARTED on vcan0");
  check(recv_wait(a, &rx) == 0 && (rx.frame.can_id & CAN_ERR_RESTARTED), "restart received");
  check(tb_can_send(a, &f) == 0, "send works after restart");
  check(tb_can_inject_error(a, CAN_ERR_CRTL, NULL) == 0 && recv_wait(a, &rx) == 0 &&
            rx.flags == (TB_CAN_RX_ERROR | TB_CAN_RX_INJECTED),
        "injection works on socketcan");

  tb_can_close(&a);
  tb_can_close(&b);
  tb_can_close(&small);
  printf("1..%d\n", checks);
  return failures ? 1 : 0;
}
