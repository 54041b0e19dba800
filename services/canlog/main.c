/* SPDX-License-Identifier: Apache-2.0 */
/* tb-canlog: listens to a CAN bus, the userspace udpbus that candump cannot see or a
 * SocketCAN interface, and writes every frame in can-utils' log format (candump -l), which
 * canplayer, log2asc and log2long read. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <net/if.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/can.h"
#include "tb/can_log.h"
#include "tb/cli.h"
#include "tb/rt.h"
#include "tb/svc.h"

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: tb-canlog --bus SPEC [OPTIONS]\n"
          "\n"
          "Listens to a CAN bus as one more node and writes each frame it receives as a line\n"
          "of can-utils' log format, as candump -l does: \"(SEC.USEC) IFNAME ID#DATA\". The\n"
          "userspace bus (udpbus:NAME) is invisible to candump; its log is read by canplayer,\n"
          "log2asc, log2long (docs/can.md). The node sends nothing.\n"
          "\n"
          "Options:\n"
          "  --bus SPEC        udpbus:NAME (as given to tb-station --can and tb-benchsim --bus)\n"
          "                    or socketcan:IFNAME\n"
          "  --ifname NAME     interface name written in each line (default can0)\n"
          "  --out FILE        the log file (default standard output)\n"
          "  --count N         stop after N frames\n"
          "  --duration-s S    stop after S seconds (wall clock)\n"
          "  --no-errors       leave error frames out (default: written, id with CAN_ERR_FLAG)\n"
          "  --quiet           no summary on standard error at the end\n"
          "  --help, -h        this text\n"
          "  --version         the program's name and version\n"
          "\n"
          "Time stamps are the kernel's receive time (CLOCK_REALTIME): on a lock-step bench\n"
          "they are wall time, not station time.\n"
          "Exit status: 0 at --count or --duration-s, 1 on errors, 2 on bad usage, 128+signal\n"
          "when stopped by a signal (every frame received is written first).\n");
}

struct options {
  const char *bus, *ifname, *out;
  long count;
  double duration_s;
  bool no_errors, quiet;
};

static int parse(int argc, char **argv, struct options *o)
{
  static const struct option longopts[] = {{"bus", required_argument, NULL, 'b'},
                                           {"ifname", required_argument, NULL, 'i'},
                                           {"out", required_argument, NULL, 'o'},
                                           {"count", required_argument, NULL, 'c'},
                                           {"duration-s", required_argument, NULL, 'd'},
                                           {"no-errors", no_argument, NULL, 'e'},
                                           {"quiet", no_argument, NULL, 'q'},
                                           {"help", no_argument, NULL, 'h'},
                                           TB_SVC_OPTION_VERSION,
                                           {NULL, 0, NULL, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case 'b': o->bus = optarg; break;
    case 'i': o->ifname = optarg; break;
    case 'o': o->out = optarg; break;
    case 'c':
      if (tb_cli_long("tb-canlog", "--count", optarg, 1, 2000000000L, &o->count) != TB_OK)
        return 2;
      break;
    case 'd':
      if (tb_cli_double("tb-canlog", "--duration-s", optarg, 1e-3, 1e7, &o->duration_s) != TB_OK)
        return 2;
      break;
    case 'e': o->no_errors = true; break;
    case 'q': o->quiet = true; break;
    case 'h': usage(stdout); return -1;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version("tb-canlog") == 0 ? -1 : 1;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "tb-canlog: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  if (!o->bus) {
    fprintf(stderr, "tb-canlog: --bus SPEC is required (udpbus:NAME or socketcan:IFNAME)\n");
    return 2;
  }
  char line[TB_CAN_LOG_LINE_MAX];
  struct can_frame probe = {.can_id = 0};
  if (tb_can_log_line(line, sizeof line, 0, o->ifname, &probe) < 0) {
    fprintf(stderr,
            "tb-canlog: --ifname: '%s' is not an interface name (1..%d characters, no "
            "white space)\n",
            o->ifname, IFNAMSIZ - 1);
    return 2;
  }
  return 0;
}

int main(int argc, char **argv)
{
  struct options o = {.ifname = "can0"};
  int rc = parse(argc, argv, &o);
  if (rc != 0)
    return rc < 0 ? 0 : rc;

  static struct tb_svc_sig sig;
  int perr = 0;
  if (tb_svc_sig_block(&sig, &perr) != TB_OK) {
    fprintf(stderr, "tb-canlog: pthread_sigmask: %s\n", strerror(perr));
    return 1;
  }
  char err[256] = "";
  struct tb_can_opts copts = {.rx_queue_frames = 8192, .errbuf = err, .errbuf_len = sizeof err};
  copts.no_error_frames = o.no_errors;
  tb_can *can = NULL;
  int ret = tb_can_open(&can, o.bus, &copts);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-canlog: --bus %s: %s\n", o.bus, err[0] ? err : tb_strerror(ret));
    return ret == TB_EINVAL ? 2 : 1;
  }
  FILE *out = o.out ? fopen(o.out, "w") : stdout;
  if (!out) {
    fprintf(stderr, "tb-canlog: --out %s: %s\n", o.out, strerror(errno));
    tb_can_close(&can);
    return 1;
  }
  if (tb_svc_sig_start(&sig, NULL, NULL, &perr) != TB_OK) {
    fprintf(stderr, "tb-canlog: signal thread: %s\n", strerror(perr));
    rc = 1;
    goto out_file;
  }

  if (!o.quiet)
    fprintf(stderr, "tb-canlog: listening on %s, writing %s as %s\n", o.bus,
            o.out ? o.out : "standard output", o.ifname);
  int64_t start_ns = tb_mono_ns();
  uint64_t frames = 0, errors = 0;
  rc = 0;
  while (!tb_svc_sig_signo(&sig)) {
    if (o.duration_s > 0 && (double)(tb_mono_ns() - start_ns) * 1e-9 >= o.duration_s)
      break;
    if (o.count > 0 && frames >= (uint64_t)o.count)
      break;
    ret = tb_can_wait(can, 100000000); /* 100 ms: the stop conditions are looked at */
    if (ret == TB_ETIMEDOUT || ret == TB_EAGAIN)
      continue;
    if (ret != TB_OK) {
      fprintf(stderr, "tb-canlog: waiting on %s: %s\n", o.bus, tb_strerror(ret));
      rc = 1;
      break;
    }
    struct tb_can_rx rx;
    while ((o.count == 0 || frames < (uint64_t)o.count) && (ret = tb_can_recv(can, &rx)) == TB_OK) {
      char line[TB_CAN_LOG_LINE_MAX];
      int n = tb_can_log_line(line, sizeof line, rx.rx_time_ns > 0 ? rx.rx_time_ns : tb_real_ns(),
                              o.ifname, &rx.frame);
      if (n < 0 || fwrite(line, 1, (size_t)n, out) != (size_t)n) {
        fprintf(stderr, "tb-canlog: writing %s: %s\n", o.out ? o.out : "standard output",
                n < 0 ? tb_strerror(n) : strerror(errno));
        rc = 1;
        break;
      }
      frames++;
      errors += (rx.flags & TB_CAN_RX_ERROR) ? 1u : 0u;
    }
    if (rc)
      break;
    if (ret != TB_OK && ret != TB_EAGAIN) {
      fprintf(stderr, "tb-canlog: receiving on %s: %s\n", o.bus, tb_strerror(ret));
      rc = 1;
      break;
    }
    fflush(out); /* a reader of the file sees each drained batch */
  }
  struct tb_can_stats st;
  if (!o.quiet && tb_can_stats(can, &st) == TB_OK)
    fprintf(stderr,
            "tb-canlog: %" PRIu64 " frames (%" PRIu64 " error frames) from %s; lost %" PRIu64
            ", reordered %" PRIu64 ", malformed %" PRIu64 ", receive queue drops %" PRIu64 "\n",
            frames, errors, o.bus, st.rx_lost, st.rx_reordered, st.rx_malformed,
            st.rx_overflow_drops);
  tb_svc_sig_stop(&sig);
  rc = tb_svc_sig_exit_code(&sig, rc);
out_file:
  if (out != stdout && fclose(out) != 0 && rc == 0) {
    fprintf(stderr, "tb-canlog: --out %s: %s\n", o.out, strerror(errno));
    rc = 1;
  } else if (out == stdout && fflush(stdout) != 0 && rc == 0) {
    rc = 1;
  }
  tb_can_close(&can);
  return rc;
}
