/* SPDX-License-Identifier: Apache-2.0 */
/* tb-bsim-master: a small CANopen master (tb_co_master over tb_can) for testing tb-benchsim. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tb/can.h"
#include "tb/canopen.h"
#include "tb/rt.h"

#define PROG "tb-bsim-master"

struct options {
  const char *bus;
  unsigned master_node, drive_node, sensor_node;
  double rate_hz;
  unsigned long periods;
  double torque_nm;
  double gear_ratio, rated_torque_nm;
  bool realtime;
  double wait_ms;
  unsigned hb_ms, hb_timeout_ms;
  const char *log_path;
  bool json;
  double startup_timeout_s;
};

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: " PROG " --bus SPEC [OPTIONS]\n"
          "\n"
          "Test master for tb-benchsim: boots and configures the drive and sensor nodes\n"
          "(tb_co_master), enables the drive, commands a constant torque and runs a number of\n"
          "SYNC periods. Logs every TPDO1 and EMCY it receives with the SYNC count, and\n"
          "prints a summary of the master's status.\n"
          "\n"
          "Options:\n"
          "  --bus SPEC            udpbus:NAME or socketcan:IFNAME (required)\n"
          "  --master-node ID      own node id (default 1)\n"
          "  --drive-node ID       drive node id (default 5)\n"
          "  --sensor-node ID      sensor node id (default 6)\n"
          "  --rate-hz HZ          SYNC rate, 1..10000 (default 1000)\n"
          "  --periods N           SYNC periods to run once running (default 1000)\n"
          "  --torque-nm T         torque command, sprocket side (default 0)\n"
          "  --gear-ratio R        reducer ratio motor:sprocket (default 1)\n"
          "  --rated-torque-nm T   motor rated torque written to 0x6076 (default 1000)\n"
          "  --clock MODE          lockstep (default): the master's time moves one period per\n"
          "                        cycle and each cycle waits for both TPDOs (up to --wait-ms);\n"
          "                        realtime: SYNC by CLOCK_MONOTONIC every period\n"
          "  --wait-ms MS          lockstep: longest wait for a cycle's TPDOs (default 100)\n"
          "  --hb-ms MS            heartbeat periods of all nodes (default 20)\n"
          "  --hb-timeout-ms MS    heartbeat consumer times (default 60)\n"
          "  --startup-timeout-s S give up when not running after S wall seconds (default 10)\n"
          "  --log FILE            TPDO/EMCY trace, one line per frame\n"
          "  --json                summary as JSON on stdout\n"
          "  --help                this text\n"
          "\n"
          "Exit status: 0 when the periods ran, 1 on start-up failure or errors, 2 on bad\n"
          "usage.\n");
}

static int num(const char *opt, const char *s, double lo, double hi, double *v)
{
  char *end;
  double x = strtod(s, &end);
  if (*end || end == s || !isfinite(x) || x < lo || x > hi) {
    fprintf(stderr, PROG ": %s: '%s' is not a number in %g..%g\n", opt, s, lo, hi);
    return -1;
  }
  *v = x;
  return 0;
}

static int parse(int argc, char **argv, struct options *o)
{
  static const struct option lo[] = {{"bus", required_argument, NULL, 'b'},
                                     {"master-node", required_argument, NULL, 'M'},
                                     {"drive-node", required_argument, NULL, 'd'},
                                     {"sensor-node", required_argument, NULL, 's'},
                                     {"rate-hz", required_argument, NULL, 'r'},
                                     {"periods", required_argument, NULL, 'n'},
                                     {"torque-nm", required_argument, NULL, 't'},
                                     {"gear-ratio", required_argument, NULL, 'g'},
                                     {"rated-torque-nm", required_argument, NULL, 'R'},
                                     {"clock", required_argument, NULL, 'c'},
                                     {"wait-ms", required_argument, NULL, 'w'},
                                     {"hb-ms", required_argument, NULL, 'H'},
                                     {"hb-timeout-ms", required_argument, NULL, 'T'},
                                     {"startup-timeout-s", required_argument, NULL, 'S'},
                                     {"log", required_argument, NULL, 'l'},
                                     {"json", no_argument, NULL, 'j'},
                                     {"help", no_argument, NULL, 'h'},
                                     {NULL, 0, NULL, 0}};
  int c;
  double v;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'b': o->bus = optarg; break;
    case 'M':
    case 'd':
    case 's':
      if (num("node id", optarg, 1, 127, &v))
        return 2;
      *(c == 'M' ? &o->master_node : c == 'd' ? &o->drive_node : &o->sensor_node) = (unsigned)v;
      break;
    case 'r':
      if (num("--rate-hz", optarg, 1, 10000, &o->rate_hz))
        return 2;
      break;
    case 'n':
      if (num("--periods", optarg, 1, 1e9, &v))
        return 2;
      o->periods = (unsigned long)v;
      break;
    case 't':
      if (num("--torque-nm", optarg, -1e6, 1e6, &o->torque_nm))
        return 2;
      break;
    case 'g':
      if (num("--gear-ratio", optarg, 1e-3, 1e3, &o->gear_ratio))
        return 2;
      break;
    case 'R':
      if (num("--rated-torque-nm", optarg, 1e-3, 4e6, &o->rated_torque_nm))
        return 2;
      break;
    case 'c':
      if (strcmp(optarg, "lockstep") == 0)
        o->realtime = false;
      else if (strcmp(optarg, "realtime") == 0)
        o->realtime = true;
      else {
        fprintf(stderr, PROG ": --clock: '%s' is not lockstep or realtime\n", optarg);
        return 2;
      }
      break;
    case 'w':
      if (num("--wait-ms", optarg, 0.01, 60000, &o->wait_ms))
        return 2;
      break;
    case 'H':
      if (num("--hb-ms", optarg, 1, 60000, &v))
        return 2;
      o->hb_ms = (unsigned)v;
      break;
    case 'T':
      if (num("--hb-timeout-ms", optarg, 2, 65535, &v))
        return 2;
      o->hb_timeout_ms = (unsigned)v;
      break;
    case 'S':
      if (num("--startup-timeout-s", optarg, 0.1, 3600, &o->startup_timeout_s))
        return 2;
      break;
    case 'l': o->log_path = optarg; break;
    case 'j': o->json = true; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc || !o->bus) {
    fprintf(stderr, PROG ": %s (see --help)\n",
            o->bus ? "unexpected argument" : "--bus SPEC is required");
    return 2;
  }
  if (o->hb_timeout_ms <= o->hb_ms) {
    fprintf(stderr, PROG ": --hb-timeout-ms: %u is not above --hb-ms %u\n", o->hb_timeout_ms,
            o->hb_ms);
    return 2;
  }
  return -1;
}

struct tmaster {
  const struct options *o;
  struct tb_co_master m;
  tb_can *can;
  FILE *log;
  uint64_t k; /* SYNCs sent */
  uint64_t drive_pdos, sensor_pdos, emcys;
  uint64_t marks; /* lock-step step markers received */
  int64_t t_ns;
  double first_speed, last_speed, last_shaft_torque;
  uint64_t first_speed_k, last_speed_k;
};

static void on_frame(struct tmaster *tm, const struct can_frame *f)
{
  uint32_t id = f->can_id & CAN_SFF_MASK;
  const struct options *o = tm->o;
  bool drive_pdo = id == TB_CO_COB_TPDO1 + o->drive_node;
  bool sensor_pdo = id == TB_CO_COB_TPDO1 + o->sensor_node;
  bool emcy = f->can_dlc == 8 &&
              (id == TB_CO_COB_EMCY + o->drive_node || id == TB_CO_COB_EMCY + o->sensor_node);
  tm->drive_pdos += drive_pdo;
  tm->sensor_pdos += sensor_pdo;
  tm->emcys += emcy;
  if (sensor_pdo) {
    struct tb_co_sensor_tpdo p;
    if (tb_co_sensor_tpdo_decode(f, (uint8_t)o->sensor_node, &p) == 0) {
      double w = tb_co_velocity_to_rad_s(p.shaft_speed);
      if (tm->sensor_pdos == 1) {
        tm->first_speed = w;
        tm->first_speed_k = tm->k;
      }
      tm->last_speed = w;
      tm->last_speed_k = tm->k;
      tm->last_shaft_torque = tb_co_shaft_torque_to_nm(p.shaft_torque);
    }
  }
  if (tm->log && (drive_pdo || sensor_pdo || emcy)) {
    fprintf(tm->log, "%" PRIu64 " %03x", tm->k, (unsigned)id);
    for (int i = 0; i < f->can_dlc; i++)
      fprintf(tm->log, " %02x", f->data[i]);
    fputc('\n', tm->log);
  }
}

static int drain(struct tmaster *tm)
{
  struct tb_can_rx rx;
  int ret;
  while ((ret = tb_can_recv(tm->can, &rx)) == 0) {
    if (rx.flags & TB_CAN_RX_ERROR)
      continue;
    if (tb_can_lockstep_mark(&rx.frame, NULL)) {
      tm->marks++;
      continue;
    }
    if (tb_co_master_process_rx(&tm->m, &rx.frame, tm->t_ns))
      return TB_EINVAL;
    on_frame(tm, &rx.frame);
  }
  return ret == TB_EAGAIN ? 0 : ret;
}

static int tick(struct tmaster *tm)
{
  struct can_frame out[32];
  size_t n;
  if (tb_co_master_tick(&tm->m, tm->t_ns, out, 32, &n))
    return TB_EINVAL;
  for (size_t i = 0; i < n; i++)
    if (tb_co_sync_decode(&out[i]) == 0)
      tm->k++;
  int ret = tb_can_send_batch(tm->can, out, n, NULL);
  return ret && ret != TB_EAGAIN ? ret : 0;
}

static struct tb_co_master_status status(const struct tmaster *tm)
{
  struct tb_co_master_status st;
  tb_co_master_status(&tm->m, &st);
  return st;
}

/* Lock-step: wait (wall time) until both TPDOs of the SYNC sent at t_ns are in. */
static int wait_pdos(struct tmaster *tm, bool running, bool first_sync)
{
  /* The first SYNC may wait for the other side's station to start (lock-step pairs the
   * SYNCs of both buses): up to the start-up timeout, so that no run starts with a
   * timing-dependent timeout. */
  double wait_ms = first_sync ? tm->o->startup_timeout_s * 1e3 : tm->o->wait_ms;
  if (!running && wait_ms > 20)
    wait_ms = 20; /* start-up: answers come within microseconds, or not at all */
  int64_t deadline = tb_mono_ns() + (int64_t)(wait_ms * 1e6);
  uint64_t d0 = tm->drive_pdos, s0 = tm->sensor_pdos, m0 = tm->marks;
  for (;;) {
    int64_t left = deadline - tb_mono_ns();
    if (left <= 0)
      return 0;
    int ret = tb_can_wait(tm->can, left);
    if (ret == TB_ETIMEDOUT)
      return 0;
    if (ret && ret != TB_EAGAIN)
      return ret;
    if ((ret = drain(tm)))
      return ret;
    if (running ? (tm->drive_pdos > d0 && tm->sensor_pdos > s0) || tm->marks > m0 : false)
      return 0; /* both TPDOs, or the step marker behind whatever the step sent */
    if (!running) {
      /* start-up: the answer to this cycle's request has come; take what follows it */
      struct timespec ts = {0, 200000};
      nanosleep(&ts, NULL);
      return drain(tm);
    }
  }
}

static void summary(const struct tmaster *tm, unsigned long ran)
{
  struct tb_co_master_status st = status(tm);
  double dt = 1.0 / tm->o->rate_hz;
  double alpha = tm->last_speed_k > tm->first_speed_k
                     ? (tm->last_speed - tm->first_speed) /
                           ((double)(tm->last_speed_k - tm->first_speed_k) * dt)
                     : 0.0;
  printf("{\"phase\":%d,\"running\":%s,\"periods\":%lu,\"syncs\":%" PRIu64
         ",\"drive_state\":\"%s\",\"faults\":%u,\"drive_hb_lost\":%s,\"sensor_hb_lost\":%s,"
         "\"drive_emcy\":%s,\"drive_fault_state\":%s,\"drive_emcy_code\":%u,"
         "\"drive_pdos\":%" PRIu64 ",\"sensor_pdos\":%" PRIu64 ",\"emcys\":%" PRIu64
         ",\"drive_pdo_missed\":%" PRIu64 ",\"sensor_pdo_missed\":%" PRIu64
         ",\"hb_timeouts\":%" PRIu64 ",\"sync_late\":%" PRIu64
         ",\"drive_torque_nm\":%.6f,\"shaft_torque_nm\":%.6f,\"shaft_speed_rad_s\":%.6f,"
         "\"mean_alpha_rad_s2\":%.6f,\"startup_error\":%d}\n",
         (int)st.phase, st.phase == TB_CO_MASTER_RUNNING ? "true" : "false", ran, st.syncs,
         tb_co402_state_name(st.drive_state), st.faults,
         st.faults & TB_CO_FAULT_DRIVE_HB ? "true" : "false",
         st.faults & TB_CO_FAULT_SENSOR_HB ? "true" : "false",
         st.faults & TB_CO_FAULT_DRIVE_EMCY ? "true" : "false",
         st.faults & TB_CO_FAULT_DRIVE_STATE ? "true" : "false", st.drive_emcy_code, tm->drive_pdos,
         tm->sensor_pdos, tm->emcys, st.drive_pdo_missed, st.sensor_pdo_missed, st.hb_timeouts,
         st.sync_late, st.drive_torque_nm, tm->last_shaft_torque, tm->last_speed, alpha,
         st.startup_error);
  fflush(stdout);
}

int main(int argc, char **argv)
{
  struct options o = {.master_node = 1,
                      .drive_node = 5,
                      .sensor_node = 6,
                      .rate_hz = 1000,
                      .periods = 1000,
                      .gear_ratio = 1,
                      .rated_torque_nm = 1000,
                      .wait_ms = 100,
                      .hb_ms = 20,
                      .hb_timeout_ms = 60,
                      .startup_timeout_s = 10};
  int pr = parse(argc, argv, &o);
  if (pr >= 0)
    return pr;
  static struct tmaster tm;
  tm.o = &o;
  const int64_t period = (int64_t)llround(1e9 / o.rate_hz);
  struct tb_co_master_cfg mc = {
      .master_node_id = (uint8_t)o.master_node,
      .drive_node_id = (uint8_t)o.drive_node,
      .sensor_node_id = (uint8_t)o.sensor_node,
      .sync_period_ns = period,
      .master_hb_ms = (uint16_t)o.hb_ms,
      .drive_hb_ms = (uint16_t)o.hb_ms,
      .sensor_hb_ms = (uint16_t)o.hb_ms,
      .drive_hb_timeout_ms = (uint16_t)o.hb_timeout_ms,
      .sensor_hb_timeout_ms = (uint16_t)o.hb_timeout_ms,
      .drive_master_timeout_ms = (uint16_t)o.hb_timeout_ms,
      .sdo_timeout_ns = 50 * period > 20000000 ? 50 * period : 20000000,
      .sdo_retries = 3,
      .boot_timeout_ns = 2000000000LL,
      .rated_torque_nm = o.rated_torque_nm,
      .gear_ratio = o.gear_ratio,
      .mode = TB_CO402_MODE_CST,
  };
  char err[256] = "";
  if (tb_co_master_init(&tm.m, &mc, err, sizeof err)) {
    fprintf(stderr, PROG ": %s\n", err);
    return 2;
  }
  struct tb_can_opts co = {.errbuf = err, .errbuf_len = sizeof err};
  int ret = tb_can_open(&tm.can, o.bus, &co);
  if (ret) {
    fprintf(stderr, PROG ": --bus %s: %s\n", o.bus, err[0] ? err : tb_strerror(ret));
    return ret == TB_EINVAL ? 2 : 1;
  }
  int exit_code = 1;
  if (o.log_path && !(tm.log = fopen(o.log_path, "w"))) {
    fprintf(stderr, PROG ": %s: %s\n", o.log_path, strerror(errno));
    goto out_can;
  }
  if (tb_co_master_request(&tm.m, TB_CO_REQ_ENABLE) ||
      tb_co_master_set_command(&tm.m, o.torque_nm, 0.0))
    goto out_log;

  const int64_t wall0 = tb_mono_ns();
  tm.t_ns = o.realtime ? tb_mono_ns() : 1000000000LL;
  struct tb_periodic per;
  if (o.realtime && tb_periodic_init(&per, period))
    goto out_log;
  uint64_t k_run = 0;
  unsigned long ran = 0;
  bool running = false;
  for (;;) {
    if (o.realtime) {
      int perr = 0;
      if (tb_periodic_wait(&per, NULL, &perr)) {
        fprintf(stderr, PROG ": clock_nanosleep: %s\n", strerror(perr));
        goto out_log;
      }
      tm.t_ns = tb_mono_ns();
      if ((ret = drain(&tm)))
        goto out_io;
    }
    uint64_t k_before = tm.k;
    if ((ret = tick(&tm)))
      goto out_io;
    struct tb_co_master_status st = status(&tm);
    if (st.phase == TB_CO_MASTER_FAILED) {
      fprintf(stderr, PROG ": start-up failed: %s (abort 0x%08x at 0x%04x:%02x)\n",
              tb_strerror(st.startup_error), st.startup_abort_code, st.startup_index,
              st.startup_sub);
      summary(&tm, ran);
      goto out_log;
    }
    if (!running && st.phase == TB_CO_MASTER_RUNNING) {
      running = true;
      k_run = tm.k > k_before ? k_before : tm.k; /* the SYNC of this tick counts */
    }
    if (!o.realtime && (ret = wait_pdos(&tm, tm.k > k_before, running && tm.k == k_run + 1)))
      goto out_io;
    if (running)
      ran = (unsigned long)(tm.k - k_run);
    if (running && ran >= o.periods)
      break;
    if (!running && (double)(tb_mono_ns() - wall0) * 1e-9 > o.startup_timeout_s) {
      fprintf(stderr, PROG ": not running after %g s (phase %d)\n", o.startup_timeout_s,
              (int)st.phase);
      summary(&tm, ran);
      goto out_log;
    }
    if (!o.realtime)
      tm.t_ns += period;
  }
  if (o.realtime) {
    /* the last TPDOs */
    struct timespec ts = {0, (long)(period / 2)};
    nanosleep(&ts, NULL);
    if ((ret = drain(&tm)))
      goto out_io;
  }
  if (o.json)
    summary(&tm, ran);
  exit_code = 0;
  goto out_log;
out_io:
  fprintf(stderr, PROG ": %s\n", tb_strerror(ret));
out_log:
  if (tm.log)
    fclose(tm.log);
out_can:
  tb_can_close(&tm.can);
  return exit_code;
}
