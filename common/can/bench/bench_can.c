/* SPDX-License-Identifier: Apache-2.0 */
/* bench_can: udpbus round-trip latency between two processes and cost per send with N nodes. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/wait.h>

#include "tb/can.h"

#define MAX_NODES 32

static int64_t mono_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int cmp_i64(const void *a, const void *b)
{
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

static void usage(FILE *to)
{
  fprintf(to, "usage: bench_can [--iterations N] [--json] [--help]\n"
              "Measures the udpbus backend of tb_can on this host:\n"
              "  1. round trip between two processes (a frame out, the echo back), N times\n"
              "     after 1000 warm-up round trips: p50, p99, max in microseconds;\n"
              "  2. cost of one tb_can_send with 1..32 nodes on the bus (ns per send).\n"
              "  --iterations N  round trips, 1000..10000000 (default 20000)\n"
              "  --json          print one JSON object instead of the table\n"
              "Figures only: there is no pass/fail threshold (ctest label bench).\n");
}

/* The echo side: returns each frame with id + 1 until id 0x7ff. */
static int echo(const char *spec, int ready_fd)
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
      if (tb_can_wait(c, 5000000000) == TB_ETIMEDOUT) {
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
    rx.frame.can_id++;
    while (tb_can_send(c, &rx.frame) == TB_EAGAIN) {
    }
  }
  tb_can_close(&c);
  return 0;
}

static int round_trips(const char *spec, long n, int64_t *rtt)
{
  int p[2];
  if (pipe(p) != 0) {
    perror("bench_can: pipe");
    return -1;
  }
  pid_t pid = fork();
  if (pid < 0) {
    perror("bench_can: fork");
    return -1;
  }
  if (pid == 0) {
    close(p[0]);
    _exit(echo(spec, p[1]));
  }
  close(p[1]);
  tb_can *c = NULL;
  char err[200] = "";
  struct tb_can_opts o = {.errbuf = err, .errbuf_len = sizeof err};
  int ret = tb_can_open(&c, spec, &o);
  char r;
  if (ret != 0 || read(p[0], &r, 1) != 1) {
    fprintf(stderr, "bench_can: open %s: %s %s\n", spec, tb_strerror(ret), err);
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    return -1;
  }
  close(p[0]);
  const long warm = 1000;
  int status = 0;
  for (long k = -warm; k < n; k++) {
    struct can_frame f = {.can_id = 0x200, .len = 8};
    memcpy(f.data, &k, sizeof k < 8 ? sizeof k : 8);
    int64_t t0 = mono_ns();
    if (tb_can_send(c, &f) != 0) {
      status = -1;
      break;
    }
    struct tb_can_rx rx;
    for (;;) {
      ret = tb_can_recv(c, &rx);
      if (ret == 0) {
        break;
      }
      if (ret != TB_EAGAIN || tb_can_wait(c, 1000000000) == TB_ETIMEDOUT) {
        fprintf(stderr, "bench_can: no echo for round trip %ld\n", k);
        status = -1;
        break;
      }
    }
    if (status != 0) {
      break;
    }
    if (k >= 0) {
      rtt[k] = mono_ns() - t0;
    }
  }
  struct can_frame stop = {.can_id = 0x7ff, .len = 0};
  (void)!tb_can_send(c, &stop);
  int wst;
  waitpid(pid, &wst, 0);
  tb_can_close(&c);
  if (status == 0 && !(WIFEXITED(wst) && WEXITSTATUS(wst) == 0)) {
    fprintf(stderr, "bench_can: echo process failed\n");
    status = -1;
  }
  return status;
}

/* ns per tb_can_send with `nodes` receiving nodes besides the sender. */
static double send_cost(const char *spec, int nodes)
{
  tb_can *tx = NULL, *rx[MAX_NODES] = {NULL};
  double result = -1.0;
  if (tb_can_open(&tx, spec, NULL) != 0) {
    return -1.0;
  }
  int opened = 0;
  for (; opened < nodes; opened++) {
    if (tb_can_open(&rx[opened], spec, NULL) != 0) {
      goto close_all;
    }
  }
  enum { BATCH = 200, BATCHES = 25 };
  int64_t total = 0;
  for (int b = 0; b < BATCHES; b++) {
    struct can_frame f = {.can_id = 0x181, .len = 8};
    int64_t t0 = mono_ns();
    for (int k = 0; k < BATCH; k++) {
      f.data[0] = (uint8_t)k;
      if (tb_can_send(tx, &f) != 0) {
        goto close_all;
      }
    }
    total += mono_ns() - t0;
    struct tb_can_rx r;
    for (int i = 0; i < nodes; i++) { /* drain, untimed */
      while (tb_can_recv(rx[i], &r) == 0) {
      }
    }
    while (tb_can_recv(tx, &r) == 0) {
    }
  }
  result = (double)total / (BATCH * BATCHES);
close_all:
  for (int i = 0; i < opened; i++) {
    tb_can_close(&rx[i]);
  }
  tb_can_close(&tx);
  return result;
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {{"iterations", required_argument, NULL, 'n'},
                                       {"json", no_argument, NULL, 'j'},
                                       {"help", no_argument, NULL, 'h'},
                                       {NULL, 0, NULL, 0}};
  long n = 20000;
  bool json = false;
  int ch;
  while ((ch = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    switch (ch) {
    case 'n': {
      char *end;
      errno = 0;
      n = strtol(optarg, &end, 10);
      if (errno || *end || n < 1000 || n > 10000000) {
        fprintf(stderr, "bench_can: --iterations: '%s' is not in 1000..10000000\n", optarg);
        return 2;
      }
      break;
    }
    case 'j': json = true; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (optind != argc) {
    fprintf(stderr, "bench_can: unexpected argument '%s' (see --help)\n", argv[optind]);
    return 2;
  }
  char spec[64];
  snprintf(spec, sizeof spec, "udpbus:bench-%ld", (long)getpid());
  int64_t *rtt = malloc((size_t)n * sizeof *rtt);
  if (rtt == NULL) {
    fprintf(stderr, "bench_can: out of memory\n");
    return 1;
  }
  if (round_trips(spec, n, rtt) != 0) {
    free(rtt);
    return 1;
  }
  qsort(rtt, (size_t)n, sizeof *rtt, cmp_i64);
  double p50 = (double)rtt[n / 2] * 1e-3;
  double p99 = (double)rtt[(n * 99) / 100] * 1e-3;
  double mx = (double)rtt[n - 1] * 1e-3;
  free(rtt);
  static const int counts[] = {1, 2, 4, 8, 16, 32};
  double cost[sizeof counts / sizeof counts[0]];
  for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++) {
    snprintf(spec, sizeof spec, "udpbus:bench-%ld-%d", (long)getpid(), counts[i]);
    cost[i] = send_cost(spec, counts[i]);
    if (cost[i] < 0) {
      fprintf(stderr, "bench_can: send cost with %d nodes failed\n", counts[i]);
      return 1;
    }
  }
  if (json) {
    printf("{\"round_trips\":%ld,\"rtt_us\":{\"p50\":%.2f,\"p99\":%.2f,\"max\":%.2f},"
           "\"send_ns\":{",
           n, p50, p99, mx);
    for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++) {
      printf("%s\"%d\":%.0f", i ? "," : "", counts[i] + 1, cost[i]);
    }
    printf("}}\n");
  } else {
    printf("udpbus round trip between two processes, %ld samples (us): p50 %.2f  p99 %.2f  "
           "max %.2f\n",
           n, p50, p99, mx);
    printf("cost of one tb_can_send (ns) by nodes on the bus (sender included):\n");
    for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++) {
      printf("  %2d nodes: %8.0f ns\n", counts[i] + 1, cost[i]);
    }
  }
  return 0;
}
