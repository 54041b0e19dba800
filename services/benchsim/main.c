/* SPDX-License-Identifier: Apache-2.0 */
/* tb-benchsim: the simulated bench (plant + CANopen drive and sensor nodes) on the stations'
 * CAN buses; optional truth topic on DDS. */
#include <errno.h>
#include <sys/resource.h>
#include <linux/can/error.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tb/cli.h"
#include "tb/bsim.h"
#include "tb/can.h"
#include "tb/plant_bench.h"
#include "tb/rt.h"
#include "tb/svc.h"
#include "tb/topics.h"
#include "truth.h"

#define PROG            "tb-benchsim"
#define TRUTH_HZ        100
#define TRUTH_RING      1024 /* records: 10 s of truth at 100 Hz */
#define TX_BATCH        64
#define RX_BATCH        256
#define IDLE_WAIT_NS    100000000LL /* wake at least every 100 ms (progress, duration) */
#define RT_IDLE_WAIT_NS 1000000LL   /* real time before SYNC: 1 ms, for the heartbeats */

struct options {
  const char *bench;
  const char *bus_spec[TB_PLANT_SIDES];
  const char *faults;
  enum tb_plant_clock_mode clock;
  double rate_hz;
  double phase_us;
  bool seed_set;
  uint64_t seed;
  int domain;
  const char *partition;
  bool no_dds;
  bool driver_on_plant_time; /* --driver-start sim */
  double duration_s;
  bool quiet, json;
  unsigned drive_node, sensor_node;
  double rated_torque_nm;
  double quick_stop_ms;
};

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: " PROG " --bench FILE --bus left=SPEC [--bus right=SPEC] [OPTIONS]\n"
          "\n"
          "The simulated test bench: the tested vehicle or calibration rig and both load\n"
          "stations' motors, reducers, benches and sensors (common/plant, CVODE), and on each\n"
          "station's CAN bus the devices a real bench has there: the CiA 402 drive (node 5)\n"
          "and the torque meter / encoder (node 6). The station is the CANopen master.\n"
          "\n"
          "Per control period: the station sends RPDO1 then SYNC; at SYNC the devices take\n"
          "the RPDO, the plant advances one period with that command, the devices latch the\n"
          "new values and send their TPDO1s.\n"
          "\n"
          "Options:\n"
          "  --bench FILE          bench file (deploy/benches/*.yaml), required\n"
          "  --bus SIDE=SPEC       SIDE left|right, SPEC udpbus:NAME or socketcan:IFNAME;\n"
          "                        a side without --bus is absent (one-sided rigs)\n"
          "  --clock MODE          lockstep (default): one period per SYNC, with two buses\n"
          "                        only once both SYNCs of the period came; never sleeps;\n"
          "                        same inputs and seed give the same run. realtime: steps\n"
          "                        on a clock phase-locked to SYNC; a side whose SYNC is\n"
          "                        missing is stepped anyway and counted\n"
          "  --rate-hz HZ          control (SYNC) rate, 1..10000 (default 1000)\n"
          "  --phase-us US         realtime: step this long after SYNC (default 250)\n"
          "  --faults F            fault schedule: a faults file (YAML, faults: [...]) or\n"
          "                        the text form, e.g. 't=1:silent-node:node=drive:dur=0.5;\n"
          "                        t=2:drive-fault:code=0x2310:side=left'; added to the\n"
          "                        bench file's faults. Kinds: frame-drop, frame-delay,\n"
          "                        stuck-sensor, silent-node, bus-off, drive-fault,\n"
          "                        torque-spike (docs/plant.md, docs/benchsim.md)\n"
          "  --seed N              seed of sensor noise and frame faults (default: the\n"
          "                        bench file's)\n"
          "  --drive-node ID       drive node id, 1..127 (default 5)\n"
          "  --sensor-node ID      torque meter / encoder node id, 1..127 (default 6)\n"
          "  --rated-torque-nm T   drive's 0x6076 until the master writes it (default 1000)\n"
          "  --quick-stop-ms MS    drive quick stop / fault reaction ramp (default 20)\n"
          "  --domain N            DDS domain of the truth topic (default 0)\n"
          "  --partition P         DDS partition (default " TB_DEFAULT_PARTITION ")\n"
          "  --insecure            DDS without security: development only (also TB_INSECURE=1)\n"
          "  --no-dds              do not publish the truth topic (tb_bench_truth, 100 Hz)\n"
          "  --driver-start WHEN   run (default with DDS): the vehicle driver's scripts start\n"
          "                        when run control starts a run (script t = 0 is the run's\n"
          "                        start), hold their t = 0 values before it and their last\n"
          "                        values after it; sim: on simulated time from the start\n"
          "  --duration-s S        stop after S seconds (simulated in lockstep)\n"
          "  --quiet               no progress lines (otherwise one a second on stderr)\n"
          "  --json                print a summary as JSON on stdout at exit\n"
          "  --help, -h            this text\n"
          "  --version             the program's name and version\n"
          "\n"
          "Exit status: 0 after --duration-s or on SIGINT/SIGTERM, 1 on runtime errors,\n"
          "2 on bad input (bench file errors name file:line: field).\n");
}

/* Integers as strtoull reads them with base 0 (0x hexadecimal node ids), through tb_cli. */
static int parse_u(const char *opt, const char *s, uint64_t lo, uint64_t hi, uint64_t *v)
{
  return tb_cli_u64(PROG, opt, s, lo, hi, v) == TB_OK ? 0 : -1;
}

static int parse_d(const char *opt, const char *s, double lo, double hi, double *v)
{
  return tb_cli_double(PROG, opt, s, lo, hi, v) == TB_OK ? 0 : -1;
}

static int parse_args(int argc, char **argv, struct options *o)
{
  static const struct option longopts[] = {{"bench", required_argument, NULL, 'b'},
                                           {"bus", required_argument, NULL, 'B'},
                                           {"clock", required_argument, NULL, 'c'},
                                           {"rate-hz", required_argument, NULL, 'r'},
                                           {"phase-us", required_argument, NULL, 'P'},
                                           {"faults", required_argument, NULL, 'f'},
                                           {"seed", required_argument, NULL, 's'},
                                           {"domain", required_argument, NULL, 'D'},
                                           {"partition", required_argument, NULL, 'p'},
                                           {"no-dds", no_argument, NULL, 'n'},
                                           {"driver-start", required_argument, NULL, 'W'},
                                           {"duration-s", required_argument, NULL, 't'},
                                           {"quiet", no_argument, NULL, 'q'},
                                           {"json", no_argument, NULL, 'j'},
                                           {"drive-node", required_argument, NULL, 'd'},
                                           {"sensor-node", required_argument, NULL, 'S'},
                                           {"rated-torque-nm", required_argument, NULL, 'R'},
                                           {"quick-stop-ms", required_argument, NULL, 'Q'},
                                           {"help", no_argument, NULL, 'h'},
                                           TB_SVC_OPTION_VERSION,
                                           TB_TOPIC_OPTION_INSECURE,
                                           {NULL, 0, NULL, 0}};
  uint64_t u;
  int c;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case 'b': o->bench = optarg; break;
    case 'B': {
      int side;
      const char *spec;
      if (strncmp(optarg, "left=", 5) == 0) {
        side = TB_PLANT_LEFT;
        spec = optarg + 5;
      } else if (strncmp(optarg, "right=", 6) == 0) {
        side = TB_PLANT_RIGHT;
        spec = optarg + 6;
      } else {
        fprintf(stderr, PROG ": --bus: '%s' is not left=SPEC or right=SPEC\n", optarg);
        return 2;
      }
      if (o->bus_spec[side]) {
        fprintf(stderr, PROG ": --bus: side %s given twice\n", side ? "right" : "left");
        return 2;
      }
      o->bus_spec[side] = spec;
      break;
    }
    case 'c':
      if (strcmp(optarg, "lockstep") == 0)
        o->clock = TB_PLANT_CLOCK_LOCKSTEP;
      else if (strcmp(optarg, "realtime") == 0)
        o->clock = TB_PLANT_CLOCK_REALTIME;
      else {
        fprintf(stderr, PROG ": --clock: '%s' is not lockstep or realtime\n", optarg);
        return 2;
      }
      break;
    case 'r':
      if (parse_d("--rate-hz", optarg, 1, 10000, &o->rate_hz))
        return 2;
      break;
    case 'P':
      if (parse_d("--phase-us", optarg, 0, 1e6, &o->phase_us))
        return 2;
      break;
    case 'f': o->faults = optarg; break;
    case 's':
      if (parse_u("--seed", optarg, 0, UINT64_MAX, &u))
        return 2;
      o->seed = u;
      o->seed_set = true;
      break;
    case 'D':
      if (parse_u("--domain", optarg, 0, 230, &u))
        return 2;
      o->domain = (int)u;
      break;
    case 'p': o->partition = optarg; break;
    case 'n': o->no_dds = true; break;
    case 'W':
      if (strcmp(optarg, "run") == 0)
        o->driver_on_plant_time = false;
      else if (strcmp(optarg, "sim") == 0)
        o->driver_on_plant_time = true;
      else {
        fprintf(stderr, PROG ": --driver-start: '%s' is not run or sim\n", optarg);
        return 2;
      }
      break;
    case 't':
      if (parse_d("--duration-s", optarg, 1e-6, 1e9, &o->duration_s))
        return 2;
      break;
    case 'q': o->quiet = true; break;
    case 'j': o->json = true; break;
    case 'd':
      if (parse_u("--drive-node", optarg, 1, 127, &u))
        return 2;
      o->drive_node = (unsigned)u;
      break;
    case 'S':
      if (parse_u("--sensor-node", optarg, 1, 127, &u))
        return 2;
      o->sensor_node = (unsigned)u;
      break;
    case 'R':
      if (parse_d("--rated-torque-nm", optarg, 1e-3, 4e6, &o->rated_torque_nm))
        return 2;
      break;
    case 'Q':
      if (parse_d("--quick-stop-ms", optarg, 0, 60000, &o->quick_stop_ms))
        return 2;
      break;
    case 'h': usage(stdout); return 0;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version(PROG);
    case TB_TOPIC_OPT_INSECURE: tb_topic_set_insecure(); break;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, PROG ": unexpected argument '%s' (see --help)\n", argv[optind]);
    return 2;
  }
  if (!o->bench) {
    fprintf(stderr, PROG ": --bench FILE is required (see --help)\n");
    return 2;
  }
  if (!o->bus_spec[0] && !o->bus_spec[1]) {
    fprintf(stderr, PROG ": at least one --bus left=SPEC or right=SPEC is required\n");
    return 2;
  }
  if (o->bus_spec[0] && o->bus_spec[1] && strcmp(o->bus_spec[0], o->bus_spec[1]) == 0) {
    fprintf(stderr, PROG ": --bus: left and right are both '%s' (one bus per side)\n",
            o->bus_spec[0]);
    return 2;
  }
  if (o->drive_node == o->sensor_node) {
    fprintf(stderr, PROG ": --sensor-node: %u is the drive's node id (must differ)\n",
            o->sensor_node);
    return 2;
  }
  double period_us = 1e6 / o->rate_hz;
  if (o->phase_us >= period_us) {
    fprintf(stderr, PROG ": --phase-us: %g is not below the period, %g us\n", o->phase_us,
            period_us);
    return 2;
  }
  return -1; /* go on */
}

/* --faults: a file if one exists at that path, else the text form. */
static int load_faults(const char *arg, struct tb_plant_faults *f, char *err, size_t len)
{
  struct stat st;
  if (stat(arg, &st) == 0)
    return tb_plant_faults_load(arg, f, err, len);
  int ret = tb_plant_faults_parse_list(f, arg, err, len);
  if (ret) {
    char tmp[512];
    snprintf(tmp, sizeof tmp, "--faults: %s", err);
    snprintf(err, len, "%s", tmp);
  }
  return ret;
}

/* ---- the loop -------------------------------------------------------------------------- */

struct app {
  const struct options *opt;
  tb_bsim *sim;
  tb_can *can[TB_PLANT_SIDES];
  bool bus_off_injected[TB_PLANT_SIDES];
  uint64_t send_refused[TB_PLANT_SIDES]; /* tb_can_send failed (bus-off, queue full) */
  struct tb_bsim_truth *truth;
  uint64_t truth_every;
  char bench_id[33];
  struct tb_svc_sig *sig; /* SIGINT/SIGTERM, read from sfd in the loop's ppoll */
  int sfd;
  bool done; /* lock-step: --duration-s of simulated time reached */
  const char *stop_reason;
};

static int flush_tx(struct app *a, int64_t now)
{
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!a->can[i])
      continue;
    struct can_frame f[TX_BATCH];
    size_t n;
    do {
      if (tb_bsim_poll_tx(a->sim, i, now, f, TX_BATCH, &n))
        return TB_EINVAL;
      size_t sent = 0;
      int ret = tb_can_send_batch(a->can[i], f, n, &sent);
      if (ret == TB_EBUSOFF || ret == TB_EAGAIN) {
        a->send_refused[i] += n - sent;
      } else if (ret) {
        fprintf(stderr, PROG ": %s bus: send: %s\n", i ? "right" : "left", tb_strerror(ret));
        return ret;
      }
    } while (n == TX_BATCH);
  }
  return TB_OK;
}

/* Follow the bus-off fault on our own node of that bus (tb_can_inject_error). */
static void follow_bus_off(struct app *a)
{
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!a->can[i])
      continue;
    bool off = tb_bsim_bus_off(a->sim, i);
    if (off == a->bus_off_injected[i])
      continue;
    if (tb_can_inject_error(a->can[i], off ? CAN_ERR_BUSOFF : CAN_ERR_RESTARTED, NULL) == 0)
      a->bus_off_injected[i] = off;
  }
}

static int do_step(struct app *a, int64_t now)
{
  int ret = tb_bsim_step(a->sim, now);
  if (ret) {
    fprintf(stderr, PROG ": plant step failed: %s\n", tb_strerror(ret));
    return ret;
  }
  follow_bus_off(a);
  if (a->truth)
    tb_bsim_driver_run(a->sim, atomic_load(&a->truth->run_state) == 1);
  if (a->opt->duration_s > 0 && a->opt->clock == TB_PLANT_CLOCK_LOCKSTEP &&
      tb_bsim_outputs(a->sim)->t_s >= a->opt->duration_s - 1e-12)
    a->done = true;
  struct tb_bsim_stats st;
  tb_bsim_stats(a->sim, &st);
  if (a->truth)
    tb_bsim_truth_accumulate(a->truth, a->sim);
  if (a->truth && st.steps % a->truth_every == 0) {
    tb_BenchTruth t;
    tb_bsim_truth_fill(a->truth, a->sim, a->bench_id, &t);
    if (tb_ring_push(&a->truth->ring, &t) != TB_OK) {
      /* full: counted by the ring and reported in --json */
    }
  }
  return TB_OK;
}

/* Lock-step under tb-master's pacing: the next period only once its grant and commands are
 * in (docs/lockstep.md). */
static bool gate_open(struct app *a)
{
  if (!a->truth)
    return true;
  struct tb_bsim_stats st;
  tb_bsim_stats(a->sim, &st);
  return tb_bsim_truth_gate_open(a->truth, st.steps);
}

/* Drain every bus; in lock-step step whenever all SYNCs of the period are in. */
static int drain_rx(struct app *a, int64_t now, bool *stepped)
{
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!a->can[i])
      continue;
    struct tb_can_rx rx;
    for (int k = 0; k < RX_BATCH; k++) {
      int ret = tb_can_recv(a->can[i], &rx);
      if (ret == TB_EAGAIN)
        break;
      if (ret) {
        fprintf(stderr, PROG ": %s bus: receive: %s\n", i ? "right" : "left", tb_strerror(ret));
        return ret;
      }
      /* Real time: the kernel's receive time stamp (CLOCK_REALTIME) on the monotonic
       * clock, so that the loop's own wake-up latency stays out of the SYNC phase. */
      int64_t t_rx = now;
      if (a->opt->clock == TB_PLANT_CLOCK_REALTIME && rx.rx_time_ns > 0) {
        t_rx = rx.rx_time_ns - (tb_real_ns() - tb_mono_ns());
        if (t_rx > now)
          t_rx = now;
      }
      if (tb_bsim_rx(a->sim, i, &rx.frame, t_rx) < 0)
        return TB_EINVAL;
      while (!a->done && tb_bsim_step_due(a->sim) && gate_open(a)) {
        if ((ret = do_step(a, now)))
          return ret;
        *stepped = true;
        if ((ret = flush_tx(a, now)))
          return ret;
      }
    }
  }
  return TB_OK;
}

static void progress(const struct app *a)
{
  struct tb_bsim_stats st;
  tb_bsim_stats(a->sim, &st);
  fprintf(stderr,
          PROG ": t=%.3f s steps %" PRIu64 " sync left %" PRIu64 " right %" PRIu64
               " faults active %u dropped %" PRIu64 "/%" PRIu64,
          st.sim_time_s, st.steps, st.side[0].syncs, st.side[1].syncs, st.faults_active,
          st.side[0].dropped, st.side[1].dropped);
  if (a->opt->clock == TB_PLANT_CLOCK_REALTIME)
    fprintf(stderr, " phase err %" PRId64 " ns%s no-sync steps %" PRIu64 "/%" PRIu64,
            st.phase_error_ns, st.locked ? " (locked)" : "", st.side[0].steps_no_sync,
            st.side[1].steps_no_sync);
  fputc('\n', stderr);
}

static void print_json(const struct app *a, const char *reason)
{
  struct tb_bsim_stats st;
  tb_bsim_stats(a->sim, &st);
  printf("{\"stop\":\"%s\",\"clock\":\"%s\",\"steps\":%" PRIu64 ",\"sim_time_s\":%.9f,"
         "\"overruns\":%" PRIu64 ",\"phase_error_ns\":%" PRId64 ",\"max_phase_error_ns\":%" PRId64
         ",\"locked\":%s,\"phase_syncs\":%" PRIu64 ",\"mean_abs_phase_error_ns\":%.1f,"
         "\"phase_outliers\":%" PRIu64 ",\"ref_side\":%d,\"truth_written\":%" PRIu64
         ",\"truth_overflows\":%" PRIu64 ",\"sides\":{",
         reason, a->opt->clock == TB_PLANT_CLOCK_LOCKSTEP ? "lockstep" : "realtime", st.steps,
         st.sim_time_s, st.overruns, st.phase_error_ns, st.max_phase_error_ns,
         st.locked ? "true" : "false", st.phase_syncs, st.mean_abs_phase_error_ns,
         st.phase_outliers, st.ref_side, a->truth ? a->truth->written : 0,
         a->truth ? tb_ring_overflows(&a->truth->ring) : 0);
  bool first = true;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!a->can[i])
      continue;
    const struct tb_bsim_side_stats *s = &st.side[i];
    printf("%s\"%s\":{\"rx_frames\":%" PRIu64 ",\"syncs\":%" PRIu64 ",\"steps_no_sync\":%" PRIu64
           ",\"extra_syncs\":%" PRIu64 ",\"tx_frames\":%" PRIu64 ",\"dropped\":%" PRIu64
           ",\"delayed\":%" PRIu64 ",\"rx_bus_off\":%" PRIu64 ",\"drive_faults\":%" PRIu64
           ",\"send_refused\":%" PRIu64 ",\"backlog_full\":%" PRIu64 ",\"syncs_ignored\":%" PRIu64
           ",\"rpdo_replaced\":%" PRIu64 ",\"outbox_full\":%" PRIu64
           ",\"answered_at_sync\":%" PRIu64 ",\"drive_state\":\"%s\"}",
           first ? "" : ",", i ? "right" : "left", s->rx_frames, s->syncs, s->steps_no_sync,
           s->extra_syncs, s->tx_frames, s->dropped, s->delayed, s->rx_bus_off, s->drive_faults,
           a->send_refused[i], s->backlog_full, s->syncs_ignored, s->rpdo_replaced, s->outbox_full,
           s->answered_at_sync, tb_co402_state_name(tb_co_drive_state(tb_bsim_drive(a->sim, i))));
    first = false;
  }
  printf("}}\n");
  fflush(stdout);
}

static int run(struct app *a)
{
  const struct options *o = a->opt;
  struct pollfd pfd[TB_PLANT_SIDES + 2];
  nfds_t nfd = 0;
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (a->can[i]) {
      pfd[nfd] = (struct pollfd){.fd = tb_can_fd(a->can[i]), .events = POLLIN};
      nfd++;
    }
  int wake_at = -1;
  if (a->truth && a->truth->wake_fd >= 0) {
    wake_at = (int)nfd;
    pfd[nfd] = (struct pollfd){.fd = a->truth->wake_fd, .events = POLLIN};
    nfd++;
  }
  pfd[nfd] = (struct pollfd){.fd = a->sfd, .events = POLLIN};
  nfd++;

  const bool rt = o->clock == TB_PLANT_CLOCK_REALTIME;
  const int64_t t_start = tb_mono_ns();
  int64_t last_progress = t_start;
  const char *reason = "duration";
  for (;;) {
    int64_t now = tb_mono_ns();
    int64_t wait_ns = rt ? RT_IDLE_WAIT_NS : IDLE_WAIT_NS, next_tick;
    if (rt && tb_bsim_next_tick_ns(a->sim, &next_tick) == TB_OK)
      wait_ns = next_tick - now < 0
                    ? 0
                    : (next_tick - now < IDLE_WAIT_NS ? next_tick - now : IDLE_WAIT_NS);
    for (int i = 0; i < TB_PLANT_SIDES; i++)
      if (a->can[i] && tb_can_pending(a->can[i]))
        wait_ns = 0; /* frames already received: no blocking */
    struct timespec ts = {.tv_sec = (time_t)(wait_ns / 1000000000),
                          .tv_nsec = (long)(wait_ns % 1000000000)};
    int pr = ppoll(pfd, nfd, &ts, NULL);
    if (pr < 0 && errno != EINTR) {
      fprintf(stderr, PROG ": ppoll: %s\n", strerror(errno));
      return 1;
    }
    now = tb_mono_ns();
    if (pr > 0 && (pfd[nfd - 1].revents & POLLIN)) {
      int signo = tb_svc_sig_fd_read(a->sig, a->sfd);
      if (signo != 0) {
        reason = signo == SIGINT ? "SIGINT" : "SIGTERM";
        break;
      }
    }
    if (wake_at >= 0 && pr > 0 && (pfd[wake_at].revents & POLLIN)) {
      uint64_t v;
      (void)!read(a->truth->wake_fd, &v, sizeof v);
    }
    bool stepped = false;
    if (drain_rx(a, now, &stepped))
      return 1;
    /* A period held at the gate goes once its grant is in (no frame wakes it). */
    while (!rt && !a->done && tb_bsim_step_due(a->sim) && gate_open(a)) {
      if (do_step(a, now) || flush_tx(a, now))
        return 1;
      stepped = true;
    }
    if (rt) {
      now = tb_mono_ns();
      if (tb_bsim_next_tick_ns(a->sim, &next_tick) == TB_OK && now >= next_tick) {
        if (do_step(a, now))
          return 1;
        stepped = true;
      }
      if (tb_bsim_tick(a->sim, now))
        return 1;
    }
    if (flush_tx(a, now))
      return 1;
    if (!o->quiet && now - last_progress >= 1000000000) {
      progress(a);
      last_progress = now;
    }
    if (a->done || (rt && o->duration_s > 0 && (double)(now - t_start) * 1e-9 >= o->duration_s))
      break;
  }
  if (!o->quiet)
    progress(a);
  a->stop_reason = reason;
  return 0;
}

int main(int argc, char **argv)
{
  struct options o = {.clock = TB_PLANT_CLOCK_LOCKSTEP,
                      .rate_hz = 1000,
                      .phase_us = 250,
                      .partition = TB_DEFAULT_PARTITION,
                      .drive_node = 5,
                      .sensor_node = 6,
                      .rated_torque_nm = 1000,
                      .quick_stop_ms = 20};
  int pa = parse_args(argc, argv, &o);
  if (pa >= 0)
    return pa;

  static struct tb_bsim_cfg cfg; /* large (plant configuration, fault schedule) */
  char err[512] = "";
  int ret = tb_plant_bench_load(o.bench, &cfg.plant, &cfg.faults, err, sizeof err);
  if (ret) {
    fprintf(stderr, PROG ": %s\n", err[0] ? err : tb_strerror(ret));
    return ret == TB_ENOMEM ? 1 : 2; /* a file that cannot be read is bad input too */
  }
  if (o.faults && (ret = load_faults(o.faults, &cfg.faults, err, sizeof err))) {
    fprintf(stderr, PROG ": %s\n", err[0] ? err : tb_strerror(ret));
    return 2;
  }
  if (o.seed_set)
    cfg.plant.seed = o.seed;
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    cfg.bus[i] = o.bus_spec[i] != NULL;
  cfg.drive_node = (uint8_t)o.drive_node;
  cfg.sensor_node = (uint8_t)o.sensor_node;
  cfg.period_ns = (int64_t)llround(1e9 / o.rate_hz);
  cfg.clock = o.clock;
  cfg.phase_ns = (int64_t)llround(o.phase_us * 1e3);
  cfg.seed = cfg.plant.seed;
  cfg.rated_torque_nm = o.rated_torque_nm;
  cfg.quick_stop_ramp_ns = (int64_t)llround(o.quick_stop_ms * 1e6);
  cfg.epoch_ns = 1000000000LL;
  cfg.driver_with_run = !o.no_dds && !o.driver_on_plant_time;

  static struct tb_svc_sig sig;
  struct app a = {.opt = &o, .sig = &sig, .sfd = -1};
  snprintf(a.bench_id, sizeof a.bench_id, "benchsim");
  ret = tb_bsim_create(&a.sim, &cfg, err, sizeof err);
  if (ret) {
    fprintf(stderr, PROG ": %s: %s\n", o.bench, err[0] ? err : tb_strerror(ret));
    return ret == TB_EINVAL ? 2 : 1;
  }
  a.truth_every = (uint64_t)llround(o.rate_hz / TB_BSIM_TRUTH_HZ);
  if (a.truth_every == 0)
    a.truth_every = 1;

  int exit_code = 1;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!o.bus_spec[i])
      continue;
    char cerr[256] = "";
    struct tb_can_opts co = {.errbuf = cerr, .errbuf_len = sizeof cerr};
    ret = tb_can_open(&a.can[i], o.bus_spec[i], &co);
    if (ret) {
      fprintf(stderr, PROG ": --bus %s=%s: %s\n", i ? "right" : "left", o.bus_spec[i],
              cerr[0] ? cerr : tb_strerror(ret));
      exit_code = ret == TB_EINVAL ? 2 : 1;
      goto out_can;
    }
  }

  /* Stop signals are blocked before any thread exists and read through a signalfd in the
   * loop's ppoll: the loop waits in one place for frames, the clock and signals. A signal
   * ends the run normally (exit 0, the summary says which). */
  int serr = 0;
  if (tb_svc_sig_block(&sig, &serr) != TB_OK) {
    fprintf(stderr, PROG ": pthread_sigmask: %s\n", strerror(serr));
    goto out_can;
  }
  if (tb_svc_sig_fd(&sig, &a.sfd, &serr) != TB_OK) {
    fprintf(stderr, PROG ": signalfd: %s\n", strerror(serr));
    goto out_can;
  }

  static struct tb_bsim_truth truth;
  if (!o.no_dds) {
    if (tb_bsim_truth_start(&truth, o.domain, o.partition))
      goto out_sfd;
    a.truth = &truth;
  }
  if (o.clock == TB_PLANT_CLOCK_REALTIME) {
    char warn[512] = "";
    struct tb_rt_cfg rc = {.lock_memory = true, .priority = 40, .cpu = -1};
    if (tb_rt_setup(&rc, warn, sizeof warn) == TB_OK && warn[0] && !o.quiet)
      fprintf(stderr, PROG ": real-time set-up (carrying on): %s\n", warn);
  }
  if (!o.quiet)
    fprintf(stderr, PROG ": %s rig, %s clock, %.0f Hz, left %s, right %s, %zu faults scheduled\n",
            tb_plant_rig_name(cfg.plant.rig),
            o.clock == TB_PLANT_CLOCK_LOCKSTEP ? "lock-step" : "real-time", o.rate_hz,
            o.bus_spec[0] ? o.bus_spec[0] : "-", o.bus_spec[1] ? o.bus_spec[1] : "-", cfg.faults.n);
  exit_code = run(&a);
  tb_bsim_truth_stop(&truth); /* writes what is left in the ring */
  if (exit_code == 0 && o.json)
    print_json(&a, a.stop_reason);
out_sfd:
  close(a.sfd);
out_can:
  for (int i = TB_PLANT_SIDES - 1; i >= 0; i--)
    tb_can_close(&a.can[i]);
  tb_bsim_destroy(&a.sim);
  return exit_code;
}
