/* SPDX-License-Identifier: Apache-2.0 */
/* tb_can_pdo_peer: test master (SYNC + RPDO1) and device (TPDO1 per SYNC) over tb_can, logging what
 * each sends. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "tb/can.h"

#define COB_NMT   0x000u
#define COB_SYNC  0x080u
#define COB_TPDO1 0x180u
#define COB_RPDO1 0x200u

struct args {
  bool master;
  const char *spec;
  unsigned node;
  double duration_s;
  long period_us;
  const char *sent_path;
  const char *recv_path;
  const char *ready_path;
  double idle_timeout_s;
  bool json;
};

static void usage(FILE *to)
{
  fprintf(to, "usage: tb_can_pdo_peer master|device [options]\n"
              "Test peer for the SocketCAN-in-UML test. The master sends SYNC (COB-ID 0x080)\n"
              "and RPDO1 (0x200+node) every period for the given duration, then NMT stop\n"
              "(0x000 02 node). The device answers every SYNC with TPDO1 (0x180+node) and\n"
              "exits on NMT stop. Each writes every frame it sent (and received) to a log,\n"
              "one 'ID#DATA' line per frame as candump -L prints them.\n"
              "  --spec SPEC        tb_can bus (default socketcan:vcan0)\n"
              "  --node N           node id 1..127 (default 1)\n"
              "  --duration-s S     master: how long to run, 0.1..60 (default 1.2)\n"
              "  --period-us U      master: cycle period, 100..100000 (default 1000)\n"
              "  --sent FILE        log of sent frames (required)\n"
              "  --received FILE    log of received frames (optional)\n"
              "  --ready FILE       device: create FILE once the node listens\n"
              "  --idle-timeout-s S device: give up after S s without a frame (default 10)\n"
              "  --json             print the summary as JSON\n"
              "  --help             this text\n"
              "Exit status: 0 success, 1 run-time failure, 2 bad usage.\n");
}

static int parse_double(const char *opt, const char *s, double lo, double hi, double *out)
{
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
    fprintf(stderr, "tb_can_pdo_peer: %s: '%s' is not a number in %g..%g\n", opt, s, lo, hi);
    return -1;
  }
  *out = v;
  return 0;
}

static int parse_args(int argc, char **argv, struct args *a)
{
  static const struct option opts[] = {
      {"spec", required_argument, NULL, 's'},
      {"node", required_argument, NULL, 'n'},
      {"duration-s", required_argument, NULL, 'd'},
      {"period-us", required_argument, NULL, 'p'},
      {"sent", required_argument, NULL, 'o'},
      {"received", required_argument, NULL, 'r'},
      {"ready", required_argument, NULL, 'y'},
      {"idle-timeout-s", required_argument, NULL, 'i'},
      {"json", no_argument, NULL, 'j'},
      {"help", no_argument, NULL, 'h'},
      {NULL, 0, NULL, 0},
  };
  *a = (struct args){.spec = "socketcan:vcan0",
                     .node = 1,
                     .duration_s = 1.2,
                     .period_us = 1000,
                     .idle_timeout_s = 10.0};
  if (argc >= 2 && strcmp(argv[1], "--help") == 0) {
    usage(stdout);
    exit(0);
  }
  if (argc < 2 || (strcmp(argv[1], "master") != 0 && strcmp(argv[1], "device") != 0)) {
    fprintf(stderr, "tb_can_pdo_peer: first argument: '%s' must be master or device\n",
            argc >= 2 ? argv[1] : "");
    return -1;
  }
  a->master = strcmp(argv[1], "master") == 0;
  optind = 2;
  int ch;
  double v;
  while ((ch = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    switch (ch) {
    case 's': a->spec = optarg; break;
    case 'n':
      if (parse_double("--node", optarg, 1, 127, &v) < 0 || v != (double)(unsigned)v) {
        return -1;
      }
      a->node = (unsigned)v;
      break;
    case 'd':
      if (parse_double("--duration-s", optarg, 0.1, 60, &a->duration_s) < 0) {
        return -1;
      }
      break;
    case 'p':
      if (parse_double("--period-us", optarg, 100, 100000, &v) < 0) {
        return -1;
      }
      a->period_us = (long)v;
      break;
    case 'o': a->sent_path = optarg; break;
    case 'r': a->recv_path = optarg; break;
    case 'y': a->ready_path = optarg; break;
    case 'i':
      if (parse_double("--idle-timeout-s", optarg, 0.1, 600, &a->idle_timeout_s) < 0) {
        return -1;
      }
      break;
    case 'j': a->json = true; break;
    case 'h': usage(stdout); exit(0);
    default: return -1;
    }
  }
  if (optind != argc) {
    fprintf(stderr, "tb_can_pdo_peer: unexpected argument '%s'\n", argv[optind]);
    return -1;
  }
  if (a->sent_path == NULL) {
    fprintf(stderr, "tb_can_pdo_peer: --sent FILE is required\n");
    return -1;
  }
  return 0;
}

static void log_frame(FILE *f, const struct can_frame *fr)
{
  if (f == NULL) {
    return;
  }
  if (fr->can_id & CAN_EFF_FLAG) {
    fprintf(f, "%08X#", fr->can_id & CAN_EFF_MASK);
  } else {
    fprintf(f, "%03X#", fr->can_id & CAN_SFF_MASK);
  }
  if (fr->can_id & CAN_RTR_FLAG) {
    fputc('R', f);
  } else {
    for (unsigned i = 0; i < fr->len; i++) {
      fprintf(f, "%02X", fr->data[i]);
    }
  }
  fputc('\n', f);
}

static int64_t mono_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

struct counts {
  uint64_t sent, received, send_retries, cycles, overruns, tpdo_missing;
};

/* Send, retrying a full queue for up to 100 ms; only a frame that went out is logged. */
static int send_logged(tb_can *c, const struct can_frame *f, FILE *log, struct counts *n)
{
  int64_t give_up = mono_ns() + 100000000;
  int ret;
  while ((ret = tb_can_send(c, f)) == TB_EAGAIN && mono_ns() < give_up) {
    n->send_retries++;
    struct timespec ts = {0, 100000};
    nanosleep(&ts, NULL);
  }
  if (ret != 0) {
    fprintf(stderr, "tb_can_pdo_peer: send 0x%03X: %s\n", f->can_id, tb_strerror(ret));
    return ret;
  }
  log_frame(log, f);
  n->sent++;
  return 0;
}

static void put_u32(uint8_t *p, uint32_t v)
{
  for (int i = 0; i < 4; i++) {
    p[i] = (uint8_t)(v >> (8 * i));
  }
}

static int run_master(const struct args *a, tb_can *c, FILE *sent, FILE *recvd, struct counts *n)
{
  const int64_t period_ns = a->period_us * 1000;
  const int64_t cycles = (int64_t)(a->duration_s * 1e9) / period_ns;
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  uint32_t tpdo_seen = 0;
  for (int64_t k = 0; k < cycles; k++) {
    next.tv_nsec += (long)period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      next.tv_sec++;
    }
    int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    if (rc != 0 && rc != EINTR) {
      fprintf(stderr, "tb_can_pdo_peer: clock_nanosleep: %s\n", strerror(rc));
      return 1;
    }
    int64_t late = mono_ns() - ((int64_t)next.tv_sec * 1000000000 + next.tv_nsec);
    if (late > period_ns) {
      n->overruns++;
    }
    struct tb_can_rx rx;
    while (tb_can_recv(c, &rx) == 0) {
      if (rx.flags & TB_CAN_RX_ERROR) {
        continue;
      }
      log_frame(recvd, &rx.frame);
      n->received++;
      tpdo_seen += rx.frame.can_id == COB_TPDO1 + a->node;
    }
    struct can_frame sync = {.can_id = COB_SYNC, .len = 0};
    struct can_frame rpdo = {.can_id = COB_RPDO1 + a->node, .len = 8};
    put_u32(rpdo.data, (uint32_t)k);  /* cycle counter */
    rpdo.data[4] = (uint8_t)(k * 7);  /* target torque, low */
    rpdo.data[5] = (uint8_t)(k >> 3); /* target torque, high */
    rpdo.data[6] = 0x0f;              /* controlword: enable op */
    rpdo.data[7] = 0x00;
    if (send_logged(c, &sync, sent, n) != 0 || send_logged(c, &rpdo, sent, n) != 0) {
      return 1;
    }
    n->cycles++;
  }
  /* Collect the last answers, then stop the device. */
  int64_t end = mono_ns() + 200000000;
  while (mono_ns() < end && tpdo_seen < n->cycles) {
    struct tb_can_rx rx;
    if (tb_can_recv(c, &rx) == 0) {
      if (!(rx.flags & TB_CAN_RX_ERROR)) {
        log_frame(recvd, &rx.frame);
        n->received++;
        tpdo_seen += rx.frame.can_id == COB_TPDO1 + a->node;
      }
    } else {
      (void)!tb_can_wait(c, 10000000);
    }
  }
  n->tpdo_missing = n->cycles - tpdo_seen;
  struct can_frame stop = {.can_id = COB_NMT, .len = 2, .data = {0x02, (uint8_t)a->node}};
  return send_logged(c, &stop, sent, n) == 0 ? 0 : 1;
}

static int run_device(const struct args *a, tb_can *c, FILE *sent, FILE *recvd, struct counts *n)
{
  if (a->ready_path != NULL) {
    FILE *r = fopen(a->ready_path, "w");
    if (r == NULL || fclose(r) != 0) {
      fprintf(stderr, "tb_can_pdo_peer: --ready %s: %s\n", a->ready_path, strerror(errno));
      return 1;
    }
  }
  uint32_t syncs = 0;
  uint8_t last_rpdo[4] = {0};
  int64_t idle_ns = (int64_t)(a->idle_timeout_s * 1e9);
  for (;;) {
    struct tb_can_rx rx;
    int ret = tb_can_recv(c, &rx);
    if (ret == TB_EAGAIN) {
      if (tb_can_wait(c, idle_ns) == TB_ETIMEDOUT) {
        fprintf(stderr, "tb_can_pdo_peer: device: no frame for %.1f s\n", a->idle_timeout_s);
        return 1;
      }
      continue;
    }
    if (ret != 0) {
      fprintf(stderr, "tb_can_pdo_peer: recv: %s\n", tb_strerror(ret));
      return 1;
    }
    if (rx.flags & TB_CAN_RX_ERROR) {
      continue;
    }
    log_frame(recvd, &rx.frame);
    n->received++;
    canid_t id = rx.frame.can_id;
    if (id == COB_NMT && rx.frame.len == 2 && rx.frame.data[0] == 0x02 &&
        rx.frame.data[1] == a->node) {
      return 0;
    }
    if (id == COB_RPDO1 + a->node && rx.frame.len == 8) {
      memcpy(last_rpdo, rx.frame.data, 4);
    }
    if (id == COB_SYNC) {
      struct can_frame tpdo = {.can_id = COB_TPDO1 + a->node, .len = 8};
      put_u32(tpdo.data, syncs++);         /* SYNCs seen */
      memcpy(tpdo.data + 4, last_rpdo, 4); /* echo: last RPDO1 cycle counter */
      if (send_logged(c, &tpdo, sent, n) != 0) {
        return 1;
      }
    }
  }
}

int main(int argc, char **argv)
{
  struct args a;
  if (parse_args(argc, argv, &a) < 0) {
    fprintf(stderr, "(see tb_can_pdo_peer --help)\n");
    return 2;
  }
  int status = 1;
  FILE *sent = fopen(a.sent_path, "w");
  if (sent == NULL) {
    fprintf(stderr, "tb_can_pdo_peer: --sent %s: %s\n", a.sent_path, strerror(errno));
    return 1;
  }
  FILE *recvd = NULL;
  if (a.recv_path != NULL && (recvd = fopen(a.recv_path, "w")) == NULL) {
    fprintf(stderr, "tb_can_pdo_peer: --received %s: %s\n", a.recv_path, strerror(errno));
    goto close_sent;
  }
  char err[256] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err, .rx_queue_frames = 4096};
  tb_can *c = NULL;
  int ret = tb_can_open(&c, a.spec, &o);
  if (ret != 0) {
    fprintf(stderr, "tb_can_pdo_peer: %s (%s)\n", err, tb_strerror(ret));
    goto close_recvd;
  }
  struct counts n = {0};
  status = a.master ? run_master(&a, c, sent, recvd, &n) : run_device(&a, c, sent, recvd, &n);
  struct tb_can_stats st;
  if (tb_can_stats(c, &st) != 0) {
    status = 1;
  }
  const char *role = a.master ? "master" : "device";
  if (a.json) {
    printf("{\"role\":\"%s\",\"status\":%d,\"sent\":%" PRIu64 ",\"received\":%" PRIu64
           ",\"cycles\":%" PRIu64 ",\"overruns\":%" PRIu64 ",\"tpdo_missing\":%" PRIu64
           ",\"send_retries\":%" PRIu64 ",\"rx_overflow_drops\":%" PRIu64
           ",\"error_frames\":%" PRIu64 ",\"rx_malformed\":%" PRIu64 ",\"bus_bits\":%" PRIu64
           ",\"bus_load\":%.4f}\n",
           role, status, n.sent, n.received, n.cycles, n.overruns, n.tpdo_missing, n.send_retries,
           st.rx_overflow_drops, st.error_frames, st.rx_malformed, st.bus_bits, st.bus_load);
  } else {
    printf("%s: status %d, sent %" PRIu64 ", received %" PRIu64 ", cycles %" PRIu64
           ", overruns %" PRIu64 ", tpdo missing %" PRIu64 ", send retries %" PRIu64
           ", rx drops %" PRIu64 "\n",
           role, status, n.sent, n.received, n.cycles, n.overruns, n.tpdo_missing, n.send_retries,
           st.rx_overflow_drops);
  }
  tb_can_close(&c);
close_recvd:
  if (recvd != NULL && fclose(recvd) != 0) {
    status = 1;
  }
close_sent:
  if (fclose(sent) != 0) {
    status = 1;
  }
  return status;
}
