/* SPDX-License-Identifier: Apache-2.0 */
/* tb-recorder: stores every DDS sample of a bench in SQLite; exports runs as CSV. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <dds/dds.h>

#include "tb/cli.h"
#include "tb/store.h"
#include "tb/svc.h"
#include "tb/topics.h"

#define TAKE_MAX 64

struct options {
  const char *db_path;
  const char *partition;
  dds_domainid_t domain;
  int commit_ms;
  double duration_s;
  int quiet;
};

struct recorder {
  const struct options *opt;
  tb_store *store;
  dds_entity_t participant, guard, waitset;
  dds_entity_t readers[TB_TOPIC_COUNT];
  dds_entity_t status_writer;
  struct tb_store_ingest ingest; /* runs, resume points, gaps (common/store) */
  int64_t oldest_uncommitted_ns; /* CLOCK_MONOTONIC of the first row of the open batch */
  uint64_t rows_since_commit;
  /* What the last commit made durable, per side: the acknowledgement that the stations and
   * tb-master follow (tb::RecorderStatus.committed_until_seq). */
  struct {
    char run_id[TB_STORE_ID_MAX];
    uint64_t until_seq;
  } committed[2];
  char error[160]; /* "" while storing works; then what failed, for tb::RecorderStatus */
};

static void usage(FILE *out)
{
  fprintf(out,
          "Usage: tb-recorder [OPTIONS]\n"
          "       tb-recorder export --db FILE --table TABLE [--run ID] [--side left|right]\n"
          "                          [--out FILE]\n"
          "       tb-recorder export --db FILE --format mcap --out FILE.mcap [--run ID]\n"
          "                          [--from-s S] [--to-s S]\n"
          "\n"
          "Subscribes to every trackbench topic and stores every sample in an SQLite\n"
          "database (WAL journal, one transaction per commit interval). Detects sequence\n"
          "gaps per station and reports them; the expected count is zero. A restarted\n"
          "recorder catches up from the stations' 10 s durable history without duplicates.\n"
          "Its status (tb_recorder_status, after every commit) says what is committed per\n"
          "side; when storing fails (a full disk) it publishes the error, with the path and\n"
          "SQLite's reason, before it exits: earlier commits stay intact.\n"
          "\n"
          "Options:\n"
          "  --db FILE          database file (default trackbench.db)\n"
          "  --domain N         DDS domain id (default 0)\n"
          "  --partition NAME   DDS partition of the bench (default " TB_DEFAULT_PARTITION ")\n"
          "  --insecure         DDS without security: development only (also TB_INSECURE=1)\n"
          "  --commit-ms MS     commit interval, 1..10000 ms (default 100)\n"
          "  --duration-s S     stop after S seconds (default: run until SIGINT/SIGTERM)\n"
          "  --quiet            no progress lines\n"
          "  --help, -h         this text\n"
          "  --version          the program's name and version\n"
          "\n"
          "export: writes one table of a recorded database (opened read-only, never\n"
          "created) as CSV: samples, status, alarms, gaps, run_control, runs,\n"
          "vehicle_params, slope_profiles, calibrations, simulator_truth, and the views\n"
          "with names and station time samples_named, status_named, alarms_named,\n"
          "gaps_named, run_control_named (docs/recorder.md). Exit 2 for a missing database.\n"
          "--format mcap: one run (default the latest) as MCAP for Foxglove: a channel per\n"
          "table and side, JSON with a JSON Schema, zstd chunks, log time = station time;\n"
          "--from-s/--to-s: a station-time window in seconds.\n"
          "\n"
          "Network settings come from Cyclone XML in CYCLONEDDS_URI (deploy/cyclonedds/).\n"
          "Exit status: 0 after --duration-s, 1 on errors, 2 on bad usage, 128+signal when\n"
          "stopped by a signal (everything received is committed first).\n");
}

/* export --format mcap: one run (the latest when --run is not given) into --out. */
static int export_mcap(tb_store *store, const char *run, const char *out_path, double from_s,
                       double to_s)
{
  char err[512] = "", latest[TB_STORE_ID_MAX];
  if (!run) {
    if (tb_store_latest_run(store, latest, sizeof latest) != TB_OK) {
      fprintf(stderr, "tb-recorder export: no run in this database\n");
      return 2;
    }
    run = latest;
  }
  uint64_t n = 0;
  int ret = tb_store_export_mcap(store, run, out_path, from_s, to_s, &n, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-recorder export: %s\n", err[0] ? err : tb_strerror(ret));
    return ret == TB_ENOENT ? 2 : 1;
  }
  fprintf(stderr, "tb-recorder export: run %s: %" PRIu64 " messages into %s\n", run, n, out_path);
  return 0;
}

static int cmd_export(int argc, char **argv)
{
  static const struct option longopts[] = {{"db", required_argument, NULL, 'd'},
                                           {"table", required_argument, NULL, 't'},
                                           {"run", required_argument, NULL, 'r'},
                                           {"side", required_argument, NULL, 's'},
                                           {"out", required_argument, NULL, 'o'},
                                           {"format", required_argument, NULL, 'f'},
                                           {"from-s", required_argument, NULL, 'F'},
                                           {"to-s", required_argument, NULL, 'T'},
                                           {"help", no_argument, NULL, 'h'},
                                           TB_SVC_OPTION_VERSION,
                                           {NULL, 0, NULL, 0}};
  const char *db = NULL, *table = NULL, *run = NULL, *out_path = NULL;
  int side = -1, c;
  bool mcap = false;
  double from_s = NAN, to_s = NAN;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case 'd': db = optarg; break;
    case 't': table = optarg; break;
    case 'r': run = optarg; break;
    case 's':
      if (tb_svc_name_find(TB_SVC_NAMES_SIDE, optarg, &side) != TB_OK) {
        fprintf(stderr, "tb-recorder: --side: '%s' is not left or right\n", optarg);
        return 2;
      }
      break;
    case 'o': out_path = optarg; break;
    case 'f':
      if (strcmp(optarg, "csv") != 0 && strcmp(optarg, "mcap") != 0) {
        fprintf(stderr, "tb-recorder export: --format: '%s' is not csv or mcap\n", optarg);
        return 2;
      }
      mcap = strcmp(optarg, "mcap") == 0;
      break;
    case 'F':
      if (tb_cli_double("tb-recorder", "--from-s", optarg, 0.0, 1e9, &from_s) != TB_OK)
        return 2;
      break;
    case 'T':
      if (tb_cli_double("tb-recorder", "--to-s", optarg, 0.0, 1e9, &to_s) != TB_OK)
        return 2;
      break;
    case 'h': usage(stdout); return 0;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version("tb-recorder");
    default: usage(stderr); return 2;
    }
  }
  if (!db || (!mcap && !table) || (mcap && !out_path)) {
    fprintf(stderr, "tb-recorder export: %s is required%s%s%s\n",
            !db    ? "--db"
            : mcap ? "--out FILE.mcap"
                   : "--table",
            !db || mcap ? "" : " (tables: ", !db || mcap ? "" : tb_store_export_table_names(),
            !db || mcap ? "" : ")");
    return 2;
  }
  if (mcap && (table || side >= 0)) {
    fprintf(stderr, "tb-recorder export: --format mcap writes every table of a run: no --table "
                    "or --side\n");
    return 2;
  }
  if (!isnan(from_s) && !isnan(to_s) && to_s < from_s) {
    fprintf(stderr, "tb-recorder export: --to-s %g is before --from-s %g\n", to_s, from_s);
    return 2;
  }
  /* Read-only, never created: a mistyped name is an error, not a new empty database. */
  if (access(db, F_OK) != 0) {
    fprintf(stderr, "tb-recorder export: --db %s: %s (give the database a recording wrote)\n", db,
            strerror(errno));
    return 2;
  }
  char err[512] = "";
  tb_store *store = NULL;
  int oret = tb_store_open_read(&store, db, err, sizeof err);
  if (oret != TB_OK) {
    fprintf(stderr, "tb-recorder export: %s\n", err);
    return oret == TB_EPARSE ? 2 : 1;
  }
  if (mcap) {
    int rc = export_mcap(store, run, out_path, from_s, to_s);
    tb_store_close(&store);
    return rc;
  }
  FILE *out = out_path ? fopen(out_path, "w") : stdout;
  if (!out) {
    fprintf(stderr, "tb-recorder: %s: %s\n", out_path, strerror(errno));
    tb_store_close(&store);
    return 1;
  }
  int ret = tb_store_export_csv(store, table, run, side, out, err, sizeof err);
  if (ret != TB_OK)
    fprintf(stderr, "tb-recorder export: %s\n", err[0] ? err : tb_strerror(ret));
  if (out != stdout && fclose(out) != 0 && ret == TB_OK) {
    fprintf(stderr, "tb-recorder: %s: %s\n", out_path, strerror(errno));
    ret = TB_EIO;
  }
  tb_store_close(&store);
  return ret == TB_OK ? 0 : ret == TB_EINVAL || ret == TB_ENOENT ? 2 : 1;
}

/* ---- signals: tb_svc's thread sigwait()s and triggers the waitset's guard condition --- */

static void wake_guard(void *arg, int signo)
{
  (void)signo;
  (void)dds_set_guardcondition(*(const dds_entity_t *)arg, true);
}

static int ensure_txn(struct recorder *r, bool *in_txn)
{
  if (*in_txn)
    return TB_OK;
  int ret = tb_store_begin(r->store);
  *in_txn = ret == TB_OK;
  r->oldest_uncommitted_ns = tb_mono_ns();
  return ret;
}

/* After a commit: every sample of each side's run below the tracker's next expected seq is
 * now in the database, or in a gaps row. */
static void note_commit(struct recorder *r)
{
  for (int k = 0; k < 2; k++) {
    const struct tb_store_side_state *s = &r->ingest.side[k];
    snprintf(r->committed[k].run_id, sizeof r->committed[k].run_id, "%s", s->run_id);
    r->committed[k].until_seq = s->seq.started ? s->seq.next_seq : 0;
  }
}

/* The recorder's own status (tb_recorder_status), after every commit and at 1 Hz: what it
 * holds, how far behind the stations it is (tbctl status), what is committed (the stations'
 * and tb-master's acknowledgement), and its error before it exits on one. */
static void publish_status(struct recorder *r, bool in_txn)
{
  static tb_RecorderStatus st;
  memset(&st, 0, sizeof st);
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  snprintf(st.recorder_id, sizeof st.recorder_id, "%.20s-%d", host, (int)getpid());
  const struct tb_store_side_state *side = r->ingest.side;
  int newest = side[1].newest_t_real_ns > side[0].newest_t_real_ns ? 1 : 0;
  snprintf(st.run_id, sizeof st.run_id, "%s", side[newest].run_id);
  int64_t now = tb_real_ns();
  for (int k = 0; k < 2; k++) {
    st.samples_stored[k] = side[k].stored;
    st.last_seq[k] = side[k].last_seq;
    st.newest_sample_age_ns[k] = side[k].newest_t_real_ns ? now - side[k].newest_t_real_ns : -1;
  }
  st.gaps = r->ingest.gap_rows;
  st.commit_lag_ns = in_txn ? tb_mono_ns() - r->oldest_uncommitted_ns : 0;
  snprintf(st.db_path, sizeof st.db_path, "%.127s", r->opt->db_path);
  st.state = r->error[0] ? tb_RECORDER_ERROR : tb_RECORDER_RECORDING;
  snprintf(st.error, sizeof st.error, "%s", r->error);
  for (int k = 0; k < 2; k++) {
    snprintf(st.side_run_id[k], sizeof st.side_run_id[k], "%s", r->committed[k].run_id);
    st.committed_until_seq[k] = r->committed[k].until_seq;
    /* gaps of the run as this process found them (a restarted recorder counts anew; the
     * gaps table has them all) */
    bool same = strcmp(side[k].run_id, r->committed[k].run_id) == 0;
    st.side_gaps[k] = same ? side[k].seq.gaps : 0;
    st.side_missing[k] = same ? side[k].seq.missing : 0;
  }
  dds_return_t rc = dds_write(r->status_writer, &st);
  if (rc != DDS_RETCODE_OK && !r->opt->quiet)
    fprintf(stderr, "tb-recorder: status: %s\n", dds_strretcode(rc));
}

/* What the ingest found, on stderr: every gap and late sample, resumes unless --quiet. */
static void ingest_event(void *arg, const struct tb_store_event *ev)
{
  const struct recorder *r = arg;
  const char *side = tb_svc_name(TB_SVC_NAMES_SIDE, ev->side);
  switch (ev->kind) {
  case TB_STORE_EV_RESUME:
    if (!r->opt->quiet)
      fprintf(stderr, "tb-recorder: resuming run %s side %s at seq %" PRIu64 "\n", ev->run_id, side,
              ev->from_seq);
    break;
  case TB_STORE_EV_GAP:
    fprintf(stderr, "tb-recorder: GAP run %s side %s: seq %" PRIu64 "..%" PRIu64 " missing\n",
            ev->run_id, side, ev->from_seq, ev->to_seq);
    break;
  case TB_STORE_EV_LATE:
    fprintf(stderr,
            "tb-recorder: LATE run %s side %s: seq %" PRIu64 "..%" PRIu64
            " arrived after a later one; stored, and out of the gaps table\n",
            ev->run_id, side, ev->from_seq, ev->to_seq);
    break;
  case TB_STORE_EV_BAD_SIDE:
    fprintf(stderr,
            "tb-recorder: a sample batch of run %s has side %" PRIu64
            " (not left or right): ignored\n",
            ev->run_id, ev->from_seq);
    break;
  }
}

/* Storing failed: the reason with the database's path and SQLite's (and errno's) words, on
 * stderr and in the status, which goes out before the recorder exits; the open batch is
 * rolled back, every earlier commit stays. */
static void fail_storing(struct recorder *r, int ret, const char *what, bool *in_txn)
{
  char why[128];
  if (ret == TB_EIO)
    tb_store_last_error(r->store, why, sizeof why);
  else
    snprintf(why, sizeof why, "%s", tb_strerror(ret));
  snprintf(r->error, sizeof r->error, "%.60s: %.12s: %.80s", r->opt->db_path, what, why);
  fprintf(stderr, "tb-recorder: storing failed: %s\n", r->error);
  if (*in_txn && tb_store_rollback(r->store) != TB_OK)
    fprintf(stderr, "tb-recorder: rollback failed\n");
  *in_txn = false;
  publish_status(r, false);
  /* the error reaches tb-master and the stations before this writer goes */
  (void)dds_wait_for_acks(r->status_writer, DDS_SECS(2));
}

static int store_batch(struct recorder *r, const tb_StationSampleBatch *b)
{
  unsigned inserted = 0;
  int ret = tb_store_ingest_batch(&r->ingest, b, tb_real_ns(), &inserted);
  r->rows_since_commit += inserted;
  return ret;
}

/* Take everything waiting on one reader and store it. */
static int drain(struct recorder *r, enum tb_topic topic, bool *in_txn)
{
  void *samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  int n;
  while ((n = dds_take(r->readers[topic], samples, infos, TAKE_MAX, TAKE_MAX)) > 0) {
    int ret = ensure_txn(r, in_txn);
    int64_t now = tb_real_ns();
    for (int i = 0; i < n && ret == TB_OK; i++) {
      if (!infos[i].valid_data)
        continue;
      switch (topic) {
      case TB_TOPIC_VEHICLE_PARAMS: ret = tb_store_add_vehicle(r->store, samples[i], now); break;
      case TB_TOPIC_SLOPE_PROFILE: ret = tb_store_add_profile(r->store, samples[i], now); break;
      case TB_TOPIC_RUN_CONTROL: ret = tb_store_add_run_control(r->store, samples[i], now); break;
      case TB_TOPIC_STATION_SAMPLES: ret = store_batch(r, samples[i]); break;
      case TB_TOPIC_STATION_STATUS: ret = tb_store_add_status(r->store, samples[i], now); break;
      case TB_TOPIC_BENCH_TRUTH: ret = tb_store_add_truth(r->store, samples[i], now); break;
      case TB_TOPIC_RECORDER_STATUS: /* its own (written, not stored) */
      case TB_TOPIC_LOCKSTEP_GRANT:  /* pacing of a lock-step test, not bench data */
      case TB_TOPIC_ESTOP:           /* its effect is in the stations' status and alarms */
      case TB_TOPIC_MASTER_CLAIM:    /* who runs the bench, not bench data */
      case TB_TOPIC_COUNT: break;
      }
      r->rows_since_commit++;
    }
    dds_return_loan(r->readers[topic], samples, n);
    if (ret != TB_OK)
      return ret;
  }
  return n < 0 ? TB_EIO : TB_OK;
}

static int create_readers(struct recorder *r)
{
  dds_entity_t sub = tb_topic_subscriber(r->participant, r->opt->partition);
  dds_entity_t pub = tb_topic_publisher(r->participant, r->opt->partition);
  if (sub < 0 || pub < 0)
    return TB_EIO;
  dds_qos_t *sq = tb_topic_qos(TB_TOPIC_RECORDER_STATUS);
  dds_entity_t st = tb_topic_create(r->participant, TB_TOPIC_RECORDER_STATUS);
  r->status_writer = sq && st > 0 ? dds_create_writer(pub, st, sq, NULL) : -1;
  dds_delete_qos(sq);
  if (r->status_writer < 0)
    return TB_EIO;
  for (int t = 0; t < TB_TOPIC_COUNT; t++) {
    if (t == TB_TOPIC_RECORDER_STATUS || t == TB_TOPIC_LOCKSTEP_GRANT || t == TB_TOPIC_ESTOP ||
        t == TB_TOPIC_MASTER_CLAIM)
      continue; /* not bench data; its own status is written. The simulator's truth is stored
                   in a table of its own (simulator_truth, absent on a real bench) */
    dds_entity_t topic = tb_topic_create(r->participant, (enum tb_topic)t);
    dds_qos_t *qos = tb_topic_qos((enum tb_topic)t);
    if (topic < 0 || !qos)
      return TB_EIO;
    /* The recorder keeps everything it has not yet stored: reliable back-pressure
     * rather than overwriting history. */
    if (t == TB_TOPIC_STATION_SAMPLES || t == TB_TOPIC_RUN_CONTROL || t == TB_TOPIC_BENCH_TRUTH)
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    r->readers[t] = dds_create_reader(sub, topic, qos, NULL);
    dds_delete_qos(qos);
    if (r->readers[t] < 0)
      return TB_EIO;
    dds_entity_t cond = dds_create_readcondition(r->readers[t], DDS_ANY_STATE);
    if (cond < 0 || dds_waitset_attach(r->waitset, cond, t) < 0)
      return TB_EIO;
  }
  return TB_OK;
}

static void progress(const struct recorder *r, double elapsed_s)
{
  const struct tb_store_side_state *s = r->ingest.side;
  fprintf(stderr,
          "tb-recorder: %.0f s: left %" PRIu64 " samples (%" PRIu64 " gaps, %" PRIu64
          " missing), right %" PRIu64 " samples (%" PRIu64 " gaps, %" PRIu64 " missing)\n",
          elapsed_s, s[0].stored, s[0].seq.gaps, s[0].seq.missing, s[1].stored, s[1].seq.gaps,
          s[1].seq.missing);
}

/* sig: the stop signal, written by tb_svc's signal thread and read here (atomic). */
static int record(const struct options *opt, struct tb_svc_sig *sig)
{
  struct recorder r = {.opt = opt};
  char err[512] = "";
  int ret = tb_store_open(&r.store, opt->db_path, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-recorder: %s\n", err);
    return 1;
  }
  tb_store_ingest_init(&r.ingest, r.store, ingest_event, &r);
  int exit_code = 1;
  r.participant = tb_topic_participant(opt->domain, "recorder");
  if (r.participant < 0) {
    fprintf(stderr, "tb-recorder: cannot create DDS participant on domain %d: %s\n",
            (int)opt->domain, dds_strretcode(r.participant));
    goto out_store;
  }
  r.guard = dds_create_guardcondition(r.participant);
  r.waitset = dds_create_waitset(r.participant);
  if (r.guard < 0 || r.waitset < 0 || dds_waitset_attach(r.waitset, r.guard, -1) < 0 ||
      create_readers(&r) != TB_OK) {
    fprintf(stderr, "tb-recorder: cannot set up DDS readers\n");
    goto out_dds;
  }
  int perr = 0;
  if (tb_svc_sig_start(sig, wake_guard, &r.guard, &perr) != TB_OK) {
    fprintf(stderr, "tb-recorder: pthread_create: %s\n", strerror(perr));
    goto out_dds;
  }
  if (!opt->quiet)
    fprintf(stderr, "tb-recorder: recording domain %d partition %s into %s\n", (int)opt->domain,
            opt->partition, opt->db_path);

  const int64_t t0 = tb_mono_ns();
  int64_t last_commit = t0, last_progress = t0, last_status = t0;
  bool in_txn = false;
  exit_code = 0;
  while (tb_svc_sig_signo(sig) == 0) {
    dds_attach_t triggered[TB_TOPIC_COUNT + 1];
    dds_return_t n =
        dds_waitset_wait(r.waitset, triggered, TB_TOPIC_COUNT + 1, DDS_MSECS(opt->commit_ms));
    if (n < 0) {
      fprintf(stderr, "tb-recorder: waitset: %s\n", dds_strretcode(n));
      exit_code = 1;
      break;
    }
    for (int t = 0; t < TB_TOPIC_COUNT && ret == TB_OK; t++)
      if (r.readers[t] > 0)
        ret = drain(&r, (enum tb_topic)t, &in_txn);
    int64_t now = tb_mono_ns();
    if (ret != TB_OK) {
      fail_storing(&r, ret, "insert", &in_txn);
      exit_code = 1;
      break;
    }
    bool committed = false;
    if (in_txn && now - last_commit >= (int64_t)opt->commit_ms * 1000000) {
      if ((ret = tb_store_commit(r.store)) != TB_OK) {
        fail_storing(&r, ret, "commit", &in_txn);
        exit_code = 1;
        break;
      }
      in_txn = false;
      last_commit = now;
      r.rows_since_commit = 0;
      note_commit(&r);
      committed = true;
    }
    if (committed || now - last_status >= 1000000000) {
      publish_status(&r, in_txn);
      last_status = now;
    }
    if (now - last_progress >= 1000000000) {
      if (!opt->quiet)
        progress(&r, (double)(now - t0) * 1e-9);
      last_progress = now;
    }
    if (opt->duration_s > 0 && (double)(now - t0) * 1e-9 >= opt->duration_s)
      break;
  }
  /* Stopped by a signal: what DDS has received (and acknowledged to the writers) but this
   * loop has not taken yet is stored too; it was lost before. */
  for (int t = 0; t < TB_TOPIC_COUNT && ret == TB_OK && exit_code == 0; t++)
    if (r.readers[t] > 0)
      ret = drain(&r, (enum tb_topic)t, &in_txn);
  if (ret != TB_OK && !r.error[0]) {
    fail_storing(&r, ret, "insert", &in_txn);
    exit_code = 1;
  }
  if (in_txn) {
    if ((ret = tb_store_commit(r.store)) != TB_OK) {
      fail_storing(&r, ret, "final commit", &in_txn);
      exit_code = 1;
    } else {
      in_txn = false;
      note_commit(&r);
      publish_status(&r, false);
    }
  }
  progress(&r, (double)(tb_mono_ns() - t0) * 1e-9);
  tb_svc_sig_stop(sig);
  exit_code = tb_svc_sig_exit_code(sig, exit_code); /* as can-utils: stopped by a signal */
out_dds:
  dds_delete(r.participant);
out_store:
  tb_store_close(&r.store);
  return exit_code;
}

int main(int argc, char **argv)
{
  if (argc > 1 && strcmp(argv[1], "export") == 0)
    return cmd_export(argc - 1, argv + 1);

  static const struct option longopts[] = {{"db", required_argument, NULL, 'd'},
                                           {"domain", required_argument, NULL, 'D'},
                                           {"partition", required_argument, NULL, 'p'},
                                           {"commit-ms", required_argument, NULL, 'c'},
                                           {"duration-s", required_argument, NULL, 't'},
                                           {"quiet", no_argument, NULL, 'q'},
                                           {"help", no_argument, NULL, 'h'},
                                           TB_SVC_OPTION_VERSION,
                                           TB_TOPIC_OPTION_INSECURE,
                                           {NULL, 0, NULL, 0}};
  struct options opt = {
      .db_path = "trackbench.db", .partition = TB_DEFAULT_PARTITION, .commit_ms = 100};
  int c;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case 'd': opt.db_path = optarg; break;
    case 'p': opt.partition = optarg; break;
    case 'D': {
      long v;
      if (tb_cli_long("tb-recorder", "--domain", optarg, 0, 230, &v) != TB_OK)
        return 2;
      opt.domain = (dds_domainid_t)v;
      break;
    }
    case 'c': {
      long v;
      if (tb_cli_long("tb-recorder", "--commit-ms", optarg, 1, 10000, &v) != TB_OK)
        return 2;
      opt.commit_ms = (int)v;
      break;
    }
    case 't':
      if (tb_cli_double("tb-recorder", "--duration-s", optarg, 1e-3, 1e7, &opt.duration_s) != TB_OK)
        return 2;
      break;
    case 'q': opt.quiet = 1; break;
    case 'h': usage(stdout); return 0;
    case TB_SVC_OPT_VERSION: return tb_svc_print_version("tb-recorder");
    case TB_TOPIC_OPT_INSECURE: tb_topic_set_insecure(); break;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "tb-recorder: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  /* Block the stop signals before any thread exists, so only the sigwait thread sees them. */
  static struct tb_svc_sig sig;
  int perr = 0;
  if (tb_svc_sig_block(&sig, &perr) != TB_OK) {
    fprintf(stderr, "tb-recorder: pthread_sigmask: %s\n", strerror(perr));
    return 1;
  }
  return record(&opt, &sig);
}
