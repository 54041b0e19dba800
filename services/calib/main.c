/* SPDX-License-Identifier: Apache-2.0 */
/* tb-calib: inertia calibration (paper §4, §5.1) on the simulated rigs: standard, basic and
 * electrical inertia, the correction of a requested inertia, and the response-time tests. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <jansson.h>

#include "tb/calib_procs.h"
#include "tb/calib.h"
#include "tb/calib_file.h"
#include "tb/cli.h"
#include "tb/store.h"
#include "tb/svc.h"

enum { EXIT_FAIL = 1, EXIT_USAGE = 2 };
#define RPM (M_PI / 30.0)

static void usage(FILE *f)
{
  fprintf(
      f,
      "Usage: tb-calib COMMAND [options]\n"
      "       tb-calib --help | -h | --version\n"
      "Inertia calibration of the load bench (Lv et al. 2019, §4 and §5.1) on the simulated\n"
      "rigs: the bench simulator's physics (tb_plant, a deploy/benches file) and the station's\n"
      "control core (tb_stc) run in-process in lock-step (docs/calibration.md).\n"
      "\n"
      "Commands:\n"
      "  standard    flywheel rig, left station in torque control: J_s of the flywheel box by\n"
      "              two torques over one speed window (eq. 45-47), deceleration check\n"
      "  basic       back-to-back rig, right end unpowered: the basic inertia J_ba (Fig. 20)\n"
      "  electrical  back-to-back rig, right station in inertia mode: J_s measured for each set\n"
      "              point, J_a = J_s - J_ba (eq. 48), the deviation curve (Fig. 24) as a table\n"
      "  correct     the input inertia that gives a requested one through a table (Table 1)\n"
      "  response    step and continuous response time of the inertia simulation (§4.4)\n"
      "\n"
      "Common options:\n"
      "  --bench FILE          rig file (deploy/benches/...); required except for correct\n"
      "  --station FILE        the stations' file (deploy/stations/station.yaml): control and\n"
      "                        limits of both ends; default: that file's values, built in\n"
      "  --rate-hz N           control rate, 100..5000 (the station file's, else 1000)\n"
      "  --dob-q-tau-s S       station DOB filter time constant (the station file's)\n"
      "  --id ID               calibration id stored with the results (cal-<kind>-<UTC time>)\n"
      "  --db FILE             store the results in this recorder database (calibrations table)\n"
      "  --json                results as JSON on stdout\n"
      "  --max-dev-pct P       pass limit of |deviation| (standard, basic 0.5; electrical 1.0)\n"
      "Two-torque options (standard, basic, electrical):\n"
      "  --window-rpm LO:HI    speed window r1..r2 (150:200)\n"
      "  --torque1-nm T --torque2-nm T   driving torques (standard 3140.09, 3674.7; basic 1500,\n"
      "                        1620: the paper's); electrical: from --accel1/--accel2\n"
      "  --reference-kgm2 J    compare with J (default: the rig's true value)\n"
      "  --means speed|time    eq. 47 on speed-weighted means (default: cancels any R(w)) or\n"
      "                        on the paper's LSQ slope and time-mean torque (both reported)\n"
      "  --sequence aba|ab     stages T1, T2, T1 (default: phase 1 is the mean of both T1\n"
      "                        runs, which cancels a resistance drifting linearly in time) or\n"
      "                        the paper's T1, T2\n"
      "  --no-coast            skip the coast-down deceleration check\n"
      "  --decel-tol-pct P     deceleration spread counted as steady resistance (10)\n"
      "  --max-time-s S        simulated time limit of each phase (300)\n"
      "standard:    --plate-kgm2 J (50..1000) --gear-ratio R (>= 1): override the bench file\n"
      "electrical:  --basic-kgm2 J (required: J_ba from 'basic'), --setpoints J,J,... (total\n"
      "             inertia at the shaft, 1200,1500,2000,3000,5000,10000,20000,30000), --accel1 A\n"
      "             --accel2 A (0.8, 1.0 rad/s^2), --table-out FILE (calibration table YAML)\n"
      "correct:     --table FILE --inertia-kgm2 J\n"
      "response:    --inertia-kgm2 J (2227.84), --torque1-nm/--torque2-nm (step, 2000 -> 3000),\n"
      "             --spectrum-nm LO:HI (1000:4000) --hold-s S (0.5) --duration-s S (20)\n"
      "             --seed N (1) --fit-window-s S (0.02) --tol-pct P (1) --event-delta A (0.05)\n"
      "             --min-accel A (0.1) --max-response-s S (0.1) --csv FILE --plot FILE.png\n"
      "Exit status: 0 pass, 1 a result outside its limit, 2 bad usage or input.\n");
}

struct opts {
  const char *runs[2];
  size_t n_runs;
  int side;
  int aba; /* --sequence aba */
  double torque_sign;
  const char *cmd, *bench, *id, *db, *table, *table_out, *csv, *plot;
  const char *station;
  struct tb_stc_settings st;
  double rate_hz, q_tau_s, max_dev_pct, w_lo, w_hi, t1, t2, reference, decel_tol_pct, max_time_s;
  double plate, ratio, basic, accel1, accel2, inertia, spec_lo, spec_hi, hold_s, duration_s;
  double fit_window_s, tol_pct, event_delta, min_accel, max_response_s;
  unsigned long long seed;
  double setpoints[TB_CAL_TABLE_MAX];
  size_t n_setpoints;
  int json, coast;
  enum tb_cal_means means;
  char id_buf[32];
};

static int bad(const char *opt, const char *val, const char *allowed)
{
  fprintf(stderr, "tb-calib: %s: '%s' (allowed %s)\n", opt, val, allowed);
  return EXIT_USAGE;
}

static int num(const char *opt, const char *s, double lo, double hi, double *out)
{
  return tb_cli_double("tb-calib", opt, s, lo, hi, out) == TB_OK ? 0 : EXIT_USAGE;
}

static int pair(const char *opt, const char *s, double lo, double hi, double *a, double *b)
{
  char buf[64];
  snprintf(buf, sizeof buf, "%s", s);
  char *colon = strchr(buf, ':');
  if (!colon)
    return bad(opt, s, "LO:HI");
  *colon = '\0';
  if (num(opt, buf, lo, hi, a) || num(opt, colon + 1, lo, hi, b))
    return EXIT_USAGE;
  if (!(*b > *a))
    return bad(opt, s, "LO:HI with HI above LO");
  return 0;
}

/* The defaults of every option (the paper's values where it gives them). */
static void opts_default(struct opts *o)
{
  *o = (struct opts){.rate_hz = NAN,
                     .q_tau_s = NAN,
                     .max_dev_pct = NAN,
                     .w_lo = 150,
                     .w_hi = 200,
                     .t1 = NAN,
                     .t2 = NAN,
                     .reference = NAN,
                     .decel_tol_pct = 10,
                     .max_time_s = 300,
                     .plate = NAN,
                     .ratio = NAN,
                     .basic = NAN,
                     .accel1 = 0.8,
                     .accel2 = 1.0,
                     .inertia = NAN,
                     .spec_lo = 1000,
                     .spec_hi = 4000,
                     .hold_s = 0.5,
                     .duration_s = 20,
                     .fit_window_s = 0.02,
                     .tol_pct = 1,
                     .event_delta = 0.05,
                     .min_accel = 0.1,
                     .max_response_s = 0.1,
                     .seed = 1,
                     .coast = 1,
                     .means = TB_CAL_SPEED_MEANS,
                     .aba = 1,
                     .side = 1,
                     .torque_sign = 1.0};
}

static const struct option long_opts[] = {{"bench", 1, 0, 'b'},
                                          {"station", 1, 0, 'K'},
                                          {"rate-hz", 1, 0, 'r'},
                                          {"dob-q-tau-s", 1, 0, 'q'},
                                          {"id", 1, 0, 'i'},
                                          {"db", 1, 0, 'd'},
                                          {"json", 0, 0, 'j'},
                                          {"max-dev-pct", 1, 0, 'm'},
                                          {"window-rpm", 1, 0, 'w'},
                                          {"torque1-nm", 1, 0, '1'},
                                          {"torque2-nm", 1, 0, '2'},
                                          {"reference-kgm2", 1, 0, 'R'},
                                          {"no-coast", 0, 0, 'C'},
                                          {"decel-tol-pct", 1, 0, 'D'},
                                          {"max-time-s", 1, 0, 'T'},
                                          {"plate-kgm2", 1, 0, 'p'},
                                          {"gear-ratio", 1, 0, 'g'},
                                          {"basic-kgm2", 1, 0, 'B'},
                                          {"setpoints", 1, 0, 'S'},
                                          {"accel1", 1, 0, 'a'},
                                          {"accel2", 1, 0, 'A'},
                                          {"table-out", 1, 0, 'o'},
                                          {"table", 1, 0, 't'},
                                          {"inertia-kgm2", 1, 0, 'J'},
                                          {"spectrum-nm", 1, 0, 's'},
                                          {"hold-s", 1, 0, 'H'},
                                          {"duration-s", 1, 0, 'u'},
                                          {"seed", 1, 0, 'e'},
                                          {"fit-window-s", 1, 0, 'f'},
                                          {"tol-pct", 1, 0, 'l'},
                                          {"event-delta", 1, 0, 'E'},
                                          {"min-accel", 1, 0, 'M'},
                                          {"max-response-s", 1, 0, 'x'},
                                          {"csv", 1, 0, 'c'},
                                          {"plot", 1, 0, 'P'},
                                          {"means", 1, 0, 'N'},
                                          {"sequence", 1, 0, 'Q'},
                                          {"run", 1, 0, 'U'},
                                          {"side", 1, 0, 'W'},
                                          {"torque-sign", 1, 0, 'G'},
                                          {"help", 0, 0, 'h'},
                                          {0, 0, 0, 0}};

/* --setpoints J1,J2,...: at most TB_CAL_TABLE_MAX inertias. */
static int parse_setpoints(const char *arg, struct opts *o)
{
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", arg);
  o->n_setpoints = 0;
  int r = 0;
  double v;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok && r == 0;
       tok = strtok_r(NULL, ",", &save)) {
    if (o->n_setpoints >= TB_CAL_TABLE_MAX)
      r = bad("--setpoints", arg, "at most 64 values");
    else if ((r = num("--setpoints", tok, 1, 1e6, &v)) == 0)
      o->setpoints[o->n_setpoints++] = v;
  }
  return r;
}

/* One option of getopt_long (c, with optarg) into o. @return 0, EXIT_USAGE after a
 * message, or -1 after --help. */
static int parse_option(int c, struct opts *o)
{
  int r = 0;
  double v;
  switch (c) {
  case 'b': o->bench = optarg; break;
  case 'K': o->station = optarg; break;
  case 'r': r = num("--rate-hz", optarg, 100, 5000, &o->rate_hz); break;
  case 'q': r = num("--dob-q-tau-s", optarg, 1e-4, 1.0, &o->q_tau_s); break;
  case 'i':
    if (!*optarg || strlen(optarg) > 31 || strpbrk(optarg, " \t\n"))
      r = bad("--id", optarg, "1..31 printable characters, no spaces");
    o->id = optarg;
    break;
  case 'd': o->db = optarg; break;
  case 'j': o->json = 1; break;
  case 'm': r = num("--max-dev-pct", optarg, 0, 100, &o->max_dev_pct); break;
  case 'w': r = pair("--window-rpm", optarg, 1, 3000, &o->w_lo, &o->w_hi); break;
  case '1': r = num("--torque1-nm", optarg, -40000, 40000, &o->t1); break;
  case '2': r = num("--torque2-nm", optarg, -40000, 40000, &o->t2); break;
  case 'R': r = num("--reference-kgm2", optarg, 1, 1e6, &o->reference); break;
  case 'C': o->coast = 0; break;
  case 'D': r = num("--decel-tol-pct", optarg, 0, 1000, &o->decel_tol_pct); break;
  case 'T': r = num("--max-time-s", optarg, 1, 1e5, &o->max_time_s); break;
  case 'p': r = num("--plate-kgm2", optarg, 50, 1000, &o->plate); break;
  case 'g': r = num("--gear-ratio", optarg, 1, 100, &o->ratio); break;
  case 'B': r = num("--basic-kgm2", optarg, 1, 1e5, &o->basic); break;
  case 'S': r = parse_setpoints(optarg, o); break;
  case 'a': r = num("--accel1", optarg, 0.01, 20, &o->accel1); break;
  case 'A': r = num("--accel2", optarg, 0.01, 20, &o->accel2); break;
  case 'o': o->table_out = optarg; break;
  case 't': o->table = optarg; break;
  case 'J': r = num("--inertia-kgm2", optarg, 1, 1e6, &o->inertia); break;
  case 's': r = pair("--spectrum-nm", optarg, -40000, 40000, &o->spec_lo, &o->spec_hi); break;
  case 'H': r = num("--hold-s", optarg, 0.001, 100, &o->hold_s); break;
  case 'u': r = num("--duration-s", optarg, 1, 3600, &o->duration_s); break;
  case 'e':
    r = num("--seed", optarg, 0, 1e15, &v);
    o->seed = (unsigned long long)v;
    break;
  case 'f': r = num("--fit-window-s", optarg, 0.002, 1, &o->fit_window_s); break;
  case 'l': r = num("--tol-pct", optarg, 0.01, 100, &o->tol_pct); break;
  case 'E': r = num("--event-delta", optarg, 1e-4, 100, &o->event_delta); break;
  case 'M': r = num("--min-accel", optarg, 0, 100, &o->min_accel); break;
  case 'x': r = num("--max-response-s", optarg, 0.001, 10, &o->max_response_s); break;
  case 'c': o->csv = optarg; break;
  case 'P': o->plot = optarg; break;
  case 'U':
    if (o->n_runs >= 2)
      r = bad("--run", optarg, "exactly two runs");
    else
      o->runs[o->n_runs++] = optarg;
    break;
  case 'W':
    if (strcmp(optarg, "left") == 0 || strcmp(optarg, "right") == 0)
      o->side = strcmp(optarg, "right") == 0;
    else
      r = bad("--side", optarg, "left, right");
    break;
  case 'G':
    if (strcmp(optarg, "1") == 0 || strcmp(optarg, "-1") == 0)
      o->torque_sign = optarg[0] == '-' ? -1.0 : 1.0;
    else
      r = bad("--torque-sign", optarg, "1, -1");
    break;
  case 'Q':
    if (strcmp(optarg, "aba") == 0 || strcmp(optarg, "ab") == 0)
      o->aba = strcmp(optarg, "aba") == 0;
    else
      r = bad("--sequence", optarg, "aba, ab");
    break;
  case 'N':
    if (strcmp(optarg, "speed") == 0)
      o->means = TB_CAL_SPEED_MEANS;
    else if (strcmp(optarg, "time") == 0)
      o->means = TB_CAL_TIME_MEANS;
    else
      r = bad("--means", optarg, "speed, time");
    break;
  case 'h': usage(stdout); return -1;
  default: usage(stderr); return EXIT_USAGE;
  }
  return r;
}

/* What the command needs, the station settings (file, then the command line) and the run
 * id. @return 0 or EXIT_USAGE after a message. */
static int complete_options(struct opts *o)
{
  bool corr = strcmp(o->cmd, "correct") == 0, an = strcmp(o->cmd, "analyse") == 0;
  if (an && (!o->db || o->n_runs != 2)) {
    fprintf(stderr, "tb-calib analyse: --db FILE and two --run ID are required\n");
    return EXIT_USAGE;
  }
  if (!corr && !an && !o->bench) {
    fprintf(stderr, "tb-calib %s: --bench FILE is required\n", o->cmd);
    return EXIT_USAGE;
  }
  if (corr && (!o->table || isnan(o->inertia))) {
    fprintf(stderr, "tb-calib correct: --table FILE and --inertia-kgm2 J are required\n");
    return EXIT_USAGE;
  }
  if (strcmp(o->cmd, "electrical") == 0 && isnan(o->basic)) {
    fprintf(stderr, "tb-calib electrical: --basic-kgm2 J is required (the basic inertia from "
                    "'tb-calib basic', eq. 48)\n");
    return EXIT_USAGE;
  }
  /* The stations' settings: the file's, or its defaults; then the command line. */
  tb_stc_settings_default(&o->st);
  double file_rate = 1000.0;
  if (o->station) {
    char err[320];
    if (tb_stc_settings_load(o->station, &o->st, &file_rate, err, sizeof err) != TB_OK) {
      fprintf(stderr, "tb-calib: %s\n", err);
      return EXIT_USAGE;
    }
  }
  if (isnan(o->rate_hz))
    o->rate_hz = file_rate;
  if (!isnan(o->q_tau_s))
    o->st.q_tau_s = o->q_tau_s;
  if (!o->id) {
    char stamp[20];
    time_t now = time(NULL);
    struct tm tmv;
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", gmtime_r(&now, &tmv));
    snprintf(o->id_buf, sizeof o->id_buf, "cal-%.4s-%s", o->cmd, stamp);
    o->id = o->id_buf;
  }
  return 0;
}

static int parse(int argc, char **argv, struct opts *o)
{
  opts_default(o);
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
    usage(stdout);
    return -1;
  }
  if (strcmp(argv[1], "--version") == 0) {
    (void)tb_svc_print_version("tb-calib");
    return -1;
  }
  o->cmd = argv[1];
  static const char *const cmds[] = {"standard", "basic",    "electrical",
                                     "correct",  "response", "analyse"};
  int known = 0;
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
    known |= strcmp(o->cmd, cmds[i]) == 0;
  if (!known)
    return bad("command", o->cmd, "standard, basic, electrical, correct, response, analyse");
  optind = 2;
  int c, r = 0;
  while (r == 0 && (c = getopt_long(argc, argv, "h", long_opts, NULL)) != -1)
    r = parse_option(c, o);
  if (r)
    return r;
  if (optind < argc)
    return bad("argument", argv[optind], "options only");
  return complete_options(o);
}

/* Store rows; returns 0 or EXIT_USAGE after a message. */
static int store_rows(const struct opts *o, const struct tb_store_calibration *rows, size_t n)
{
  if (!o->db)
    return 0;
  char err[256] = "";
  tb_store *s = NULL;
  if (tb_store_open(&s, o->db, err, sizeof err) != TB_OK) {
    fprintf(stderr, "tb-calib: %s\n", err);
    return EXIT_USAGE;
  }
  int ret = tb_store_begin(s);
  for (size_t i = 0; i < n && ret == TB_OK; i++)
    ret = tb_store_add_calibration(s, &rows[i]);
  if (ret == TB_OK)
    ret = tb_store_commit(s);
  tb_store_close(&s);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-calib: %s: cannot store the calibration: %s\n", o->db, tb_strerror(ret));
    return EXIT_USAGE;
  }
  return 0;
}

static json_t *num_or_null(double v)
{
  return isfinite(v) ? json_real(v) : json_null();
}

static json_t *phase_json(const struct tb_cal_phase *p)
{
  return json_pack("{s:f,s:f,s:o,s:o,s:f,s:f,s:f,s:I}", "torque_nm", p->torque_nm, "accel_rad_s2",
                   p->accel_rad_s2, "torque_speed_mean_nm", num_or_null(p->torque_sw_nm),
                   "accel_speed_mean_rad_s2", num_or_null(p->accel_sw_rad_s2), "t0_s", p->t0_s,
                   "t1_s", p->t1_s, "rms_resid_rad_s", p->rms_resid_rad_s, "samples",
                   (json_int_t)p->n);
}

static void emit(const struct opts *o, json_t *j)
{
  if (!j) {
    fprintf(stderr, "tb-calib: no JSON output: a result is not a finite number\n");
    return;
  }
  if (o->json) {
    json_dumpf(j, stdout, JSON_INDENT(2) | JSON_REAL_PRECISION(10));
    fputc('\n', stdout);
  }
}

static int cmd_two_torque(const struct opts *o, enum tb_cal_proc_kind kind)
{
  struct tb_cal_proc_cfg c = {
      .kind = kind,
      .bench = o->bench,
      .rate_hz = o->rate_hz,
      .station = &o->st,
      .w_lo_rad_s = o->w_lo * RPM,
      .w_hi_rad_s = o->w_hi * RPM,
      .torque1_nm = isnan(o->t1) ? (kind == TB_CAL_PROC_STANDARD ? 3140.09 : 1500.0) : o->t1,
      .torque2_nm = isnan(o->t2) ? (kind == TB_CAL_PROC_STANDARD ? 3674.7 : 1620.0) : o->t2,
      .reference_kgm2 = o->reference,
      .coast = o->coast != 0,
      .decel_tol_rel = o->decel_tol_pct / 100.0,
      .max_time_s = o->max_time_s,
      .plate_kgm2 = o->plate,
      .gear_ratio = o->ratio,
      .means = o->means,
      .aba = o->aba != 0};
  char err[512] = "";
  struct tb_cal_proc_result res;
  /* The reference defaults to the rig's true value, known only once the rig is loaded:
   * run with NAN and compute the deviation here. */
  int ret = tb_cal_proc_two_torque(&c, &res, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "tb-calib %s: %s\n", o->cmd, err);
    return EXIT_USAGE;
  }
  double ref = isnan(o->reference) ? res.true_kgm2 : o->reference;
  double dev = res.j.inertia_kgm2 / ref - 1.0;
  double lim = isnan(o->max_dev_pct) ? 0.5 : o->max_dev_pct;
  /* The steady-resistance condition matters for the paper's time means only. */
  bool pass = fabs(100.0 * dev) <= lim &&
              (o->means == TB_CAL_SPEED_MEANS || !res.decel_done || res.decel.steady);
  double dev_time = res.j_time.inertia_kgm2 / ref - 1.0;
  json_t *j =
      json_pack("{s:s,s:s,s:s,s:[f,f],s:[o,o],s:f,s:f,s:f,s:f,s:[f,f],s:f,s:b}", "kind", o->cmd,
                "calibration_id", o->id, "bench", o->bench, "window_rad_s", c.w_lo_rad_s,
                c.w_hi_rad_s, "phases", phase_json(&res.p1), phase_json(&res.p2), "inertia_kgm2",
                res.j.inertia_kgm2, "reference_kgm2", ref, "deviation_pct", 100.0 * dev,
                "max_deviation_pct", lim, "resistance_nm", res.j.resistance1_nm,
                res.j.resistance2_nm, "sim_time_s", res.sim_time_s, "pass", pass);
  json_object_set_new(j, "means", json_string(o->means == TB_CAL_SPEED_MEANS ? "speed" : "time"));
  json_object_set_new(j, "sequence", json_string(o->aba ? "aba" : "ab"));
  if (o->aba)
    json_object_set_new(j, "phase1_runs",
                        json_pack("[o,o]", phase_json(&res.p1a), phase_json(&res.p1b)));
  json_object_set_new(j, "time_means",
                      json_pack("{s:f,s:f}", "inertia_kgm2", res.j_time.inertia_kgm2,
                                "deviation_pct", 100.0 * dev_time));
  if (res.decel_done) {
    json_t *a = json_array();
    for (size_t k = 0; k < res.decel.n_intervals; k++)
      json_array_append_new(a, json_real(res.decel.accel_rad_s2[k]));
    json_object_set_new(j, "decel",
                        json_pack("{s:o,s:f,s:f,s:f,s:b}", "accel_rad_s2", a, "spread_pct",
                                  100.0 * res.decel.spread, "resistance_nm",
                                  res.decel.resistance_nm, "tol_pct", o->decel_tol_pct, "steady",
                                  res.decel.steady));
  } else {
    json_object_set_new(j, "decel", json_null());
  }
  emit(o, j);
  if (!o->json) {
    printf("%s inertia (%s): T1 %.2f N·m at %.4f rad/s², T2 %.2f N·m at %.4f rad/s² over "
           "%.0f..%.0f rpm\n",
           o->cmd, o->bench, res.p1.torque_nm, res.p1.accel_rad_s2, res.p2.torque_nm,
           res.p2.accel_rad_s2, o->w_lo, o->w_hi);
    printf("  J_s = (T1 - T2) / (a1 - a2) = %.2f kg·m² against %.2f: %+.3f %% (limit %.2f %%; "
           "%s means; the paper's time means give %.2f, %+.3f %%)\n",
           res.j.inertia_kgm2, ref, 100.0 * dev, lim,
           o->means == TB_CAL_SPEED_MEANS ? "speed" : "time", res.j_time.inertia_kgm2,
           100.0 * dev_time);
    if (res.decel_done)
      printf("  deceleration check: %.4f %.4f %.4f rad/s², spread %.1f %% (%s)\n",
             res.decel.accel_rad_s2[0], res.decel.accel_rad_s2[1], res.decel.accel_rad_s2[2],
             100.0 * res.decel.spread, res.decel.steady ? "steady" : "NOT steady");
    printf("  %s\n", pass ? "PASS" : "FAIL");
  }
  char *text = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(10));
  struct tb_store_calibration row = {.calibration_id = o->id,
                                     .kind = o->cmd,
                                     .setpoint_kgm2 = NAN,
                                     .measured_kgm2 = res.j.inertia_kgm2,
                                     .reference_kgm2 = ref,
                                     .deviation = dev,
                                     .result_json = text,
                                     .created_realtime_ns = tb_real_ns()};
  int rc = store_rows(o, &row, 1);
  free(text);
  json_decref(j);
  return rc ? rc : pass ? 0 : EXIT_FAIL;
}

static int cmd_electrical(const struct opts *o)
{
  static const double def[] = {1200, 1500, 2000, 3000, 5000, 10000, 20000, 30000};
  size_t n = o->n_setpoints ? o->n_setpoints : sizeof def / sizeof def[0];
  const double *sp = o->n_setpoints ? o->setpoints : def;
  double lim = isnan(o->max_dev_pct) ? 1.0 : o->max_dev_pct;
  struct tb_cal_table table;
  tb_cal_table_init(&table, o->id, o->basic);
  json_t *pts = json_array();
  struct tb_store_calibration rows[TB_CAL_TABLE_MAX];
  char *texts[TB_CAL_TABLE_MAX] = {0};
  double worst = 0.0;
  int rc = 0;
  if (!o->json)
    printf("electrical inertia (%s), J_ba %.2f kg·m², window %.0f..%.0f rpm\n", o->bench, o->basic,
           o->w_lo, o->w_hi);
  for (size_t i = 0; i < n && rc == 0; i++) {
    if (!(sp[i] > o->basic)) {
      fprintf(stderr, "tb-calib electrical: --setpoints: %g is not above --basic-kgm2 %g\n", sp[i],
              o->basic);
      rc = EXIT_USAGE;
      break;
    }
    /* Torques for the two accelerations, with the left bench's inertia and viscous
     * resistance at the window's middle (an estimate: only the accelerations depend on it). */
    double wm = 0.5 * (o->w_lo + o->w_hi) * RPM, extra = 507.0;
    double res_nm = 24.0 * wm;
    struct tb_cal_proc_cfg c = {.kind = TB_CAL_PROC_ELECTRICAL,
                                .bench = o->bench,
                                .rate_hz = o->rate_hz,
                                .station = &o->st,
                                .w_lo_rad_s = o->w_lo * RPM,
                                .w_hi_rad_s = o->w_hi * RPM,
                                .torque1_nm = (sp[i] + extra) * o->accel1 + res_nm,
                                .torque2_nm = (sp[i] + extra) * o->accel2 + res_nm,
                                .inertia_setpoint_kgm2 = sp[i],
                                .reference_kgm2 = sp[i],
                                .coast = false,
                                .max_time_s = o->max_time_s,
                                .plate_kgm2 = NAN,
                                .gear_ratio = NAN,
                                .means = o->means,
                                .aba = o->aba != 0};
    char err[512] = "";
    struct tb_cal_proc_result res;
    if (tb_cal_proc_two_torque(&c, &res, err, sizeof err) != TB_OK) {
      fprintf(stderr, "tb-calib electrical: set point %g kg·m²: %s\n", sp[i], err);
      rc = EXIT_USAGE;
      break;
    }
    double js = res.j.inertia_kgm2, ja = js - o->basic, ja_req = sp[i] - o->basic;
    double dev = ja / ja_req - 1.0; /* eq. 48 */
    worst = fmax(worst, fabs(dev));
    if (tb_cal_table_add(&table, sp[i], js) != TB_OK) {
      fprintf(stderr,
              "tb-calib electrical: set point %g kg·m²: measured %g does not continue an "
              "increasing curve (or a repeated set point)\n",
              sp[i], js);
      rc = EXIT_FAIL;
    }
    json_t *p = json_pack("{s:f,s:f,s:f,s:f,s:f,s:f,s:f,s:[o,o]}", "setpoint_kgm2", sp[i],
                          "electrical_setpoint_kgm2", ja_req, "measured_kgm2", js,
                          "electrical_measured_kgm2", ja, "deviation_pct", 100.0 * dev,
                          "total_deviation_pct", 100.0 * (js / sp[i] - 1.0), "sim_time_s",
                          res.sim_time_s, "phases", phase_json(&res.p1), phase_json(&res.p2));
    texts[i] = json_dumps(p, JSON_COMPACT | JSON_REAL_PRECISION(10));
    json_array_append_new(pts, p);
    rows[i] = (struct tb_store_calibration){.calibration_id = o->id,
                                            .kind = "electrical",
                                            .setpoint_kgm2 = sp[i],
                                            .measured_kgm2 = js,
                                            .reference_kgm2 = sp[i],
                                            .deviation = dev,
                                            .result_json = texts[i],
                                            .created_realtime_ns = tb_real_ns()};
    if (!o->json)
      printf("  set point %9.2f (J_a %9.2f): J_s %9.2f, J_a %9.2f, deviation %+.3f %%\n", sp[i],
             ja_req, js, ja, 100.0 * dev);
  }
  bool pass = rc == 0 && 100.0 * worst <= lim;
  if (rc == 0 && o->table_out) {
    FILE *f = fopen(o->table_out, "w");
    if (!f || tb_cal_table_write(&table, f) != TB_OK) {
      fprintf(stderr, "tb-calib electrical: %s: cannot write the table: %s\n", o->table_out,
              strerror(errno));
      rc = EXIT_USAGE;
    }
    if (f && fclose(f) != 0 && rc == 0) {
      fprintf(stderr, "tb-calib electrical: %s: write failed\n", o->table_out);
      rc = EXIT_USAGE;
    }
  }
  json_t *j = json_pack("{s:s,s:s,s:s,s:f,s:[f,f],s:o,s:f,s:f,s:o,s:b}", "kind", "electrical",
                        "calibration_id", o->id, "bench", o->bench, "basic_inertia_kgm2", o->basic,
                        "window_rad_s", o->w_lo * RPM, o->w_hi * RPM, "points", pts,
                        "max_abs_deviation_pct", 100.0 * worst, "max_deviation_pct", lim, "table",
                        o->table_out ? json_string(o->table_out) : json_null(), "pass", pass);
  if (rc == 0)
    emit(o, j);
  if (!o->json && rc == 0)
    printf("  max |deviation| %.3f %% (limit %.2f %%): %s\n", 100.0 * worst, lim,
           pass ? "PASS" : "FAIL");
  if (rc == 0)
    rc = store_rows(o, rows, n);
  for (size_t i = 0; i < n; i++)
    free(texts[i]);
  json_decref(j);
  return rc ? rc : pass ? 0 : EXIT_FAIL;
}

static int cmd_correct(const struct opts *o)
{
  struct tb_cal_table t;
  char err[512] = "";
  if (tb_cal_table_load(o->table, &t, err, sizeof err) != TB_OK) {
    fprintf(stderr, "tb-calib correct: %s\n", err);
    return EXIT_USAGE;
  }
  double input = NAN, before = NAN;
  int ret = tb_cal_table_correct(&t, o->inertia, &input);
  if (ret != TB_OK) {
    fprintf(stderr,
            "tb-calib correct: --inertia-kgm2: %g is outside the table %s (measured %g..%g)\n",
            o->inertia, o->table, t.pt[0].measured_kgm2, t.pt[t.n - 1].measured_kgm2);
    return EXIT_USAGE;
  }
  if (tb_cal_table_simulated(&t, o->inertia, &before) != TB_OK)
    before = NAN;
  json_t *j = json_pack("{s:s,s:s,s:f,s:f,s:o,s:o}", "calibration_id", t.id, "table", o->table,
                        "requested_kgm2", o->inertia, "input_kgm2", input,
                        "simulated_uncorrected_kgm2", num_or_null(before), "error_uncorrected_pct",
                        num_or_null(100.0 * (before / o->inertia - 1.0)));
  emit(o, j);
  if (!o->json)
    printf("calibration %s: requested %.2f kg·m² -> input %.2f kg·m² (uncorrected the bench "
           "would simulate %.2f, %+.3f %%)\n",
           t.id, o->inertia, input, before, 100.0 * (before / o->inertia - 1.0));
  json_decref(j);
  return 0;
}

static int write_plot(const struct opts *o, const struct tb_cal_resp_result *r, double bin_s)
{
  char dat[512], gp[512];
  snprintf(dat, sizeof dat, "%s.dat", o->plot);
  snprintf(gp, sizeof gp, "%s.gp", o->plot);
  FILE *f = fopen(dat, "w");
  if (!f)
    return -1;
  for (size_t k = 0; k < TB_CAL_RESP_BINS; k++)
    fprintf(f, "%.4f %u\n", 1e3 * bin_s * ((double)k + 0.5), r->hist[k]);
  fclose(f);
  f = fopen(gp, "w");
  if (!f)
    return -1;
  fprintf(f,
          "set terminal pngcairo size 800,500\nset output '%s'\n"
          "set title 'Response time of the inertia simulation (paper Fig. 27): mean %.1f ms, "
          "max %.1f ms'\nset xlabel 'response time / ms'\nset ylabel 'events'\n"
          "set style fill solid 0.6\nset boxwidth %.4f\nplot '%s' using 1:2 with boxes lc "
          "rgb 'gray' notitle\n",
          o->plot, 1e3 * r->cont.mean_s, 1e3 * r->cont.max_s, 1e3 * bin_s * 0.9, dat);
  fclose(f);
  char cmd[1200];
  snprintf(cmd, sizeof cmd, "gnuplot '%s' 2>/dev/null", gp);
  return system(cmd);
}

static int cmd_response(const struct opts *o)
{
  struct tb_cal_resp_cfg c = {.bench = o->bench,
                              .rate_hz = o->rate_hz,
                              .station = &o->st,
                              .inertia_setpoint_kgm2 = isnan(o->inertia) ? 2227.84 : o->inertia,
                              .torque1_nm = isnan(o->t1) ? 2000.0 : o->t1,
                              .torque2_nm = isnan(o->t2) ? 3000.0 : o->t2,
                              .spectrum_lo_nm = o->spec_lo,
                              .spectrum_hi_nm = o->spec_hi,
                              .spectrum_hold_s = o->hold_s,
                              .spectrum_duration_s = o->duration_s,
                              .seed = o->seed,
                              .fit_window_s = o->fit_window_s,
                              .cont = {.tol_rel = o->tol_pct / 100.0,
                                       .event_delta = o->event_delta,
                                       .min_accel = o->min_accel,
                                       .max_time_s = o->max_response_s,
                                       .hist_bin_s = o->max_response_s / TB_CAL_RESP_BINS},
                              .csv_path = o->csv};
  struct tb_cal_resp_result r;
  char err[512] = "";
  if (tb_cal_proc_response(&c, &r, err, sizeof err) != TB_OK) {
    fprintf(stderr, "tb-calib response: %s\n", err);
    return EXIT_USAGE;
  }
  bool cfr_ok = r.settle_cfr_ret == TB_OK && r.settle_cfr_s < 0.1;
  bool cont_ok = r.cont.events > r.cont.unresolved && r.cont.max_s <= o->max_response_s;
  json_t *h = json_array();
  for (size_t k = 0; k < TB_CAL_RESP_BINS; k++)
    json_array_append_new(h, json_integer(r.hist[k]));
  json_t *j = json_pack(
      "{s:s,s:s,s:s,s:f,s:{s:f,s:f,s:f,s:o,s:b,s:o,s:f,s:b,s:o,s:b},"
      "s:{s:I,s:I,s:I,s:I,s:o,s:o,s:f,s:f,s:f,s:{s:f,s:o},s:b},s:{s:f,s:f},s:b}",
      "kind", "response", "calibration_id", o->id, "bench", o->bench, "inertia_setpoint_kgm2",
      c.inertia_setpoint_kgm2, "step", "t_step_s", r.step_t_s, "accel_before_rad_s2",
      r.step_accel_before, "accel_after_rad_s2", r.step_accel_after, "settle_s",
      num_or_null(r.settle_cfr_s), "settled", r.settle_cfr_ret == TB_OK, "respond_s",
      num_or_null(r.respond_s), "limit_s", 0.1, "pass", cfr_ok, "tracking_settle_s",
      num_or_null(r.settle_track_s), "tracking_settled", r.settle_track_ret == TB_OK, "continuous",
      "events", (json_int_t)r.cont.events, "unresolved", (json_int_t)r.cont.unresolved,
      "superseded", (json_int_t)r.cont.superseded, "truncated", (json_int_t)r.cont.truncated,
      "mean_s", num_or_null(r.cont.mean_s), "max_s", num_or_null(r.cont.max_s), "limit_s",
      o->max_response_s, "accel_error_rms_rad_s2", r.accel_error_rms, "fit_window_s",
      o->fit_window_s, "histogram", "bin_s", c.cont.hist_bin_s, "counts", h, "pass", cont_ok,
      "goals", "mean_s", 0.010, "max_s", 0.030, "pass", cfr_ok && cont_ok);
  emit(o, j);
  if (!o->json) {
    printf("response (%s, J %.2f kg·m²)\n", o->bench, c.inertia_setpoint_kgm2);
    printf("  step at %.3f s: alpha %.4f -> %.4f rad/s²; within ±10 %% of the final value after "
           "%.1f ms%s (40 CFR 1066.245: < 100 ms): %s\n",
           r.step_t_s, r.step_accel_before, r.step_accel_after, 1e3 * r.settle_cfr_s,
           r.settle_cfr_ret == TB_OK ? "" : " (not settled)", cfr_ok ? "PASS" : "FAIL");
    printf("  |alpha_r - alpha_t| within 10 %% of the step after %.1f ms\n",
           1e3 * r.settle_track_s);
    printf("  continuous: %zu events, %zu unresolved, %zu superseded; mean %.2f ms, max %.2f ms "
           "(limit %.0f ms; goals 10 / 30 ms, paper 25.40 / 68 ms); alpha error rms %.4f rad/s²\n",
           r.cont.events, r.cont.unresolved, r.cont.superseded, 1e3 * r.cont.mean_s,
           1e3 * r.cont.max_s, 1e3 * o->max_response_s, r.accel_error_rms);
  }
  if (o->plot && write_plot(o, &r, c.cont.hist_bin_s) != 0)
    fprintf(stderr, "tb-calib response: %s: gnuplot failed (data in %s.dat)\n", o->plot, o->plot);
  char *text = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(10));
  struct tb_store_calibration row = {.calibration_id = o->id,
                                     .kind = "response",
                                     .setpoint_kgm2 = c.inertia_setpoint_kgm2,
                                     .measured_kgm2 = NAN,
                                     .reference_kgm2 = NAN,
                                     .deviation = NAN,
                                     .result_json = text,
                                     .created_realtime_ns = tb_real_ns()};
  int rc = store_rows(o, &row, 1);
  free(text);
  json_decref(j);
  return rc ? rc : (cfr_ok && cont_ok) ? 0 : EXIT_FAIL;
}

static int cmd_analyse(const struct opts *o)
{
  struct tb_store_series ds[2] = {{0}};
  struct tb_cal_phase ph[2];
  char err[512] = "";
  int rc = 0;
  double lo = o->w_lo * RPM, hi = o->w_hi * RPM;
  tb_store *db = NULL;
  if (tb_store_open_read(&db, o->db, err, sizeof err) != TB_OK) {
    fprintf(stderr, "tb-calib analyse: %s\n", err);
    return EXIT_USAGE;
  }
  for (int k = 0; k < 2 && rc == 0; k++) {
    /* Station time at the calibration's control rate (tb_store: t = seq / rate). */
    if (tb_store_read_series(db, o->runs[k], o->side, o->rate_hz, &ds[k], err, sizeof err) !=
            TB_OK ||
        ds[k].n == 0) {
      if (ds[k].n == 0 && !err[0])
        snprintf(err, sizeof err, "%s: run '%s' has no samples of the %s side", o->db, o->runs[k],
                 o->side ? "right" : "left");
      fprintf(stderr, "tb-calib analyse: %s\n", err);
      rc = EXIT_USAGE;
      break;
    }
    for (size_t i = 0; i < ds[k].n; i++) /* the torque into the calibrated inertia */
      ds[k].torque_meas_nm[i] *= o->torque_sign;
    double *scratch = malloc(ds[k].n * sizeof *scratch);
    struct tb_cal_series s = {.n = ds[k].n,
                              .t_s = ds[k].t_s,
                              .speed_rad_s = ds[k].speed_meas_rad_s,
                              .torque_nm = ds[k].torque_meas_nm};
    int ret = scratch ? tb_cal_phase_fit(&s, lo, hi, false, scratch, &ph[k]) : TB_ENOMEM;
    free(scratch);
    if (ret != TB_OK) {
      fprintf(stderr,
              "tb-calib analyse: run '%s': %s (does its speed rise through %.0f..%.0f "
              "rpm?)\n",
              o->runs[k], tb_strerror(ret), o->w_lo, o->w_hi);
      rc = EXIT_USAGE;
    }
  }
  struct tb_cal_inertia j, jt;
  if (rc == 0 &&
      (tb_cal_two_torque(&ph[0], &ph[1], o->means, o->reference, &j) != TB_OK ||
       tb_cal_two_torque(&ph[0], &ph[1], TB_CAL_TIME_MEANS, o->reference, &jt) != TB_OK)) {
    fprintf(stderr, "tb-calib analyse: the two runs give no inertia (equal torques or "
                    "accelerations)\n");
    rc = EXIT_USAGE;
  }
  if (rc == 0) {
    double lim = isnan(o->max_dev_pct) ? 1.0 : o->max_dev_pct;
    bool pass = isnan(o->reference) || fabs(100.0 * j.deviation) <= lim;
    json_t *js =
        json_pack("{s:s,s:s,s:[s,s],s:s,s:[f,f],s:[o,o],s:f,s:o,s:o,s:s,s:f,s:b}", "kind",
                  "analyse", "db", o->db, "runs", o->runs[0], o->runs[1], "side",
                  o->side ? "right" : "left", "window_rad_s", lo, hi, "phases", phase_json(&ph[0]),
                  phase_json(&ph[1]), "inertia_kgm2", j.inertia_kgm2, "reference_kgm2",
                  num_or_null(o->reference), "deviation_pct", num_or_null(100.0 * j.deviation),
                  "means", o->means == TB_CAL_SPEED_MEANS ? "speed" : "time",
                  "time_means_inertia_kgm2", jt.inertia_kgm2, "pass", pass);
    emit(o, js);
    json_decref(js);
    if (!o->json)
      printf("analyse %s: runs %s, %s (%s side): J_s %.2f kg·m² (time means %.2f)%s\n", o->db,
             o->runs[0], o->runs[1], o->side ? "right" : "left", j.inertia_kgm2, jt.inertia_kgm2,
             isnan(o->reference) ? ""
             : pass              ? ": PASS"
                                 : ": FAIL");
    rc = pass ? 0 : EXIT_FAIL;
  }
  tb_store_series_free(&ds[0]);
  tb_store_series_free(&ds[1]);
  tb_store_close(&db);
  return rc;
}

int main(int argc, char **argv)
{
  struct opts o;
  int r = parse(argc, argv, &o);
  if (r)
    return r < 0 ? 0 : r;
  if (strcmp(o.cmd, "standard") == 0)
    return cmd_two_torque(&o, TB_CAL_PROC_STANDARD);
  if (strcmp(o.cmd, "basic") == 0)
    return cmd_two_torque(&o, TB_CAL_PROC_BASIC);
  if (strcmp(o.cmd, "electrical") == 0)
    return cmd_electrical(&o);
  if (strcmp(o.cmd, "correct") == 0)
    return cmd_correct(&o);
  if (strcmp(o.cmd, "analyse") == 0)
    return cmd_analyse(&o);
  return cmd_response(&o);
}
