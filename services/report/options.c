/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: command line (windows, thresholds, settings) with range-checked numbers. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"
#include "tb/cli.h"
#include "tb/svc.h"

static const char usage_text[] =
    "Usage: tb-report --db FILE [--run ID | --latest] [--analysis LIST] [--scenario FILE]\n"
    "                 [WINDOWS] [THRESHOLDS] [SETTINGS] [--json] [--out DIR]\n"
    "\n"
    "Reads one run from a tb-recorder database and prints the paper-style results\n"
    "(Lv et al. 2019): the load test (§5.2, Table 1), the slope test (§5.3), the\n"
    "acceleration bands (§5.4, Table 2), gear shifts (§5.2) and the response time (§4.4,\n"
    "40 CFR 1066.245), with the sampling and speed-tracking checks. docs/report.md.\n"
    "\n"
    "  --db FILE              recorder database (required)\n"
    "  --run ID | --latest    the run (default: the latest)\n"
    "  --list                 list the runs of the database (with --json as JSON) and exit\n"
    "  --analysis LIST        comma list of load_test, slope_test, acceleration_bands,\n"
    "                         gear_shift, response_time, all (default all)\n"
    "  --scenario FILE        windows and thresholds from the scenario's report: section\n"
    "                         (options given here take precedence)\n"
    "  --json                 machine-readable results on stdout\n"
    "  --out DIR              write PNG plots (gnuplot), their data and script into DIR\n"
    "  --help, -h             this text\n"
    "  --version              the program's name and version\n"
    "\n"
    "Vehicle (default: the run's recorded parameters):\n"
    "  --inertia-kgm2 J       whole-vehicle equivalent inertia J_e\n"
    "  --radius-m R           sprocket radius     --slip D   slip ratio, 0..0.99\n"
    "  --left-share F         left share of J_e and road load, 0..1\n"
    "  --rate-hz F            nominal control rate (default: the stations' status)\n"
    "\n"
    "Windows (T in s from run start, D in m, V in km/h; repeat options to add more):\n"
    "  --load-window T0:T1    load test window (default: longest steady acceleration)\n"
    "  --slope-window T0:T1   slope-test area     --slope-distance D0:D1  area by distance\n"
    "                         (default: each stretch of constant grade, 0.5 s trimmed)\n"
    "  --band-window T0:T1    acceleration band   --band-speed V0:V1  band by speeds\n"
    "                         (default: every accelerating stretch)\n"
    "  --shift T0[:T1]        gear shift starting at T0, judged until T1\n"
    "                         (default: detected from the target acceleration)\n"
    "  --shift-range T0:T1    judge only the detected shifts that start in this range\n"
    "  --step-time T          response step test at T (default: the largest target step)\n"
    "\n"
    "Thresholds (defaults from the paper):\n"
    "  --max-load-error-pct P     load test deviation (1)\n"
    "  --max-slope-error-pct P    slope test deviation (1)\n"
    "  --max-shift-error-kmh V    speed error during a shift (2)\n"
    "  --max-shift-settle-s S     time until the shift error converges (no limit)\n"
    "  --max-settle-s S           step settling time, ±10 % rule of 40 CFR 1066.245 (0.1)\n"
    "  --max-response-s S         slowest continuous response event (0.1)\n"
    "  --max-unresolved-pct P     continuous events never resolved (1)\n"
    "  --max-band-time-error-pct P, --max-band-accel-error-pct P\n"
    "                             bands against expected Table 2 values (5)\n"
    "  --max-rate-error-pct P     samples against duration x rate, real time (0.1; missed\n"
    "                             control periods, overruns, count against it)\n"
    "  --max-truth-load-error-pct P   simulator truth: true driving torque against\n"
    "                             J_e alpha_true + T_road(true state) (0.5)\n"
    "  --max-truth-speed-error-pct P  simulator truth: RMS of the true speed against a\n"
    "                             reference vehicle driven by the true torque (1)\n"
    "  --max-command-limit-pct P  torque command at its limit, share of cycles (0.1)\n"
    "  --max-command-chatter-nm T RMS of the command minus its low-pass (500)\n"
    "  --command-verdict fail|warn  whether the command's limits fail the run (warn)\n"
    "  --command-limit-nm T       the command's limit at the sprocket (40000)\n"
    "  --command-skip-s S         the command is judged after this (1)\n"
    "  --command-fc-hz F          cut-off of the chatter's low-pass (20)\n"
    "  --truth-horizon-s S        the truth's reference vehicle starts again from the true\n"
    "                             speed and distance every S seconds (5)\n"
    "  --truth-skip-s S           its speed error counts after S seconds of the run (1)\n"
    "\n"
    "Settings:\n"
    "  --fit-window-s S       sliding LSQ window of the acceleration estimate (0.2)\n"
    "  --min-accel A          accelerating above this, rad/s^2 (0.02)\n"
    "  --min-band-s S         shortest band (1)\n"
    "  --shift-tol-kmh V      converged when the speed error stays below this (0.5)\n"
    "  --shift-window-s S     a detected shift is judged for this long (5)\n"
    "  --step-min-rad-s W     smallest target jump taken as a step (0.5)\n"
    "  --step-window-s S      step test looks this long after the step (1)\n"
    "  --resp-fit-window-s S  window of the measured acceleration for the response time\n"
    "                         (0.01; the §4.4 times are tens of ms)\n"
    "  --resp-tol F           continuous test: |a_r - a_t| / |a_r| below this (0.01)\n"
    "  --event-delta A        continuous test: new event when a_t moved by this (0.05)\n"
    "  --resp-max-s S         continuous test: unresolved after this (0.5)\n"
    "  --hist-bin-s S         response-time histogram bin (0.005)\n"
    "\n"
    "Exit status: 0 when every analysis run passes its thresholds, 1 when one fails (or\n"
    "an analysis asked for by --analysis cannot be evaluated), 2 on bad input.\n";

void rep_usage(FILE *f)
{
  fputs(usage_text, f);
}

void rep_opts_defaults(struct rep_opts *o)
{
  memset(o, 0, sizeof *o);
  for (int a = 0; a < REP_N_ANALYSES; a++)
    o->want[a] = true;
  o->inertia_kgm2 = o->radius_m = o->slip = o->left_share = o->rate_hz = NAN;
  o->load_expected_nm = o->slope_expected_nm = NAN;
  o->step_time_s = NAN;
  o->max_load_dev = 0.01;  /* §5.2: "controlled within 1 %" */
  o->max_slope_dev = 0.01; /* §5.3 reports 0.39 % */
  o->max_shift_kmh = 2.0;  /* §5.2: "within 2 km/h" */
  o->max_shift_settle_s = INFINITY;
  o->max_settle_s = 0.1; /* 40 CFR 1066.245: < 100 ms */
  o->max_resp_s = 0.1;   /* §4.4: 68 ms maximum observed */
  o->max_unresolved = 0.01;
  o->max_band_time_dev = o->max_band_accel_dev = 0.05;
  o->max_rate_dev = 1e-3; /* the clocks' rate difference; missed periods count against it */
  o->fit_window_s = 0.2;
  o->min_accel = 0.02;
  o->min_band_s = 1.0;
  o->shift_tol_kmh = 0.5;
  o->shift_window_s = 5.0;
  o->step_min_rad_s = 0.5;
  o->step_window_s = 1.0;
  o->resp_fit_window_s = 0.01;
  o->resp_tol = 0.01; /* §4.4: 1 % */
  o->event_delta = 0.05;
  o->resp_max_s = 0.5;
  o->hist_bin_s = 0.005;
  o->command_limit_nm = 40000.0;      /* deploy/stations/station.yaml limits.command_torque_nm */
  o->max_command_limit_share = 0.001; /* issue 14: at the limit in at most 0.1 % of cycles */
  o->max_chatter_nm = 500.0;          /* issue 14: RMS of command − its 20 Hz low-pass */
  o->command_skip_s = 1.0;            /* after the first second of the run */
  o->command_fc_hz = 20.0;
  o->command_verdict_fail = false; /* a warning until the loop is smooth (issue 14 item 2) */
  o->max_truth_load_dev = 0.005;   /* issue 14: the truthful load error below 0.5 % */
  o->max_truth_speed_dev = 0.01;   /* §5.3 (grade breaks, 155 s) gives 0.55 %: docs/report.md */
  o->truth_horizon_s = 5.0;        /* longer than the paper's 4 s load window */
  o->truth_skip_s = 1.0;           /* as the master's speed_error_skip_s of the paper scenarios */
}

/* A number through tb_cli, with tb-report's messages (not a number; below or above). */
static int number(const char *opt, const char *text, double min, double max, double *out)
{
  double v = NAN;
  int ret = tb_cli_parse_double(text, min, max, &v);
  if (ret == TB_EPARSE) {
    fprintf(stderr, "tb-report: --%s: '%s' is not a number (allowed %g..%g)\n", opt, text, min,
            max);
    return -1;
  }
  if (ret != TB_OK) {
    fprintf(stderr, "tb-report: --%s: %g is %s %g (allowed %g..%g)\n", opt, v,
            v < min ? "below" : "above", v < min ? min : max, min, max);
    return -1;
  }
  *out = v;
  return 0;
}

/* "A:B" with min <= A < B <= max; with optional_b, "A" alone gives B = NAN. */
static int pair(const char *opt, const char *text, double min, double max, bool optional_b,
                double *a, double *b)
{
  char buf[128];
  snprintf(buf, sizeof buf, "%s", text);
  char *colon = strchr(buf, ':');
  if (!colon && !optional_b) {
    fprintf(stderr, "tb-report: --%s: '%s' is not FROM:TO\n", opt, text);
    return -1;
  }
  if (colon)
    *colon = '\0';
  if (number(opt, buf, min, max, a) < 0)
    return -1;
  *b = NAN;
  if (colon) {
    if (number(opt, colon + 1, min, max, b) < 0)
      return -1;
    if (!(*b > *a)) {
      fprintf(stderr, "tb-report: --%s: '%s': the end %g is not after the start %g\n", opt, text,
              *b, *a);
      return -1;
    }
  }
  return 0;
}

static const char *const analysis_names[REP_N_ANALYSES] = {[REP_LOAD_TEST] = "load_test",
                                                           [REP_SLOPE_TEST] = "slope_test",
                                                           [REP_BANDS] = "acceleration_bands",
                                                           [REP_GEAR_SHIFT] = "gear_shift",
                                                           [REP_RESPONSE] = "response_time"};

const char *rep_analysis_name(enum rep_analysis a)
{
  return a < REP_N_ANALYSES ? analysis_names[a] : "?";
}

static int parse_analyses(struct rep_opts *o, const char *text, bool *first)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s", text);
  if (*first) {
    for (int a = 0; a < REP_N_ANALYSES; a++)
      o->want[a] = false;
    *first = false;
  }
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (strcmp(tok, "all") == 0) {
      for (int a = 0; a < REP_N_ANALYSES; a++)
        o->want[a] = true;
      continue;
    }
    int found = -1;
    for (int a = 0; a < REP_N_ANALYSES; a++)
      if (strcmp(tok, analysis_names[a]) == 0)
        found = a;
    if (found < 0) {
      fprintf(stderr,
              "tb-report: --analysis: '%s' is not one of load_test, slope_test, "
              "acceleration_bands, gear_shift, response_time, all\n",
              tok);
      return -1;
    }
    o->want[found] = true;
    o->explicit_analysis = true;
  }
  return 0;
}

static int room(const char *opt, size_t n)
{
  if (n >= REP_MAX_WINDOWS) {
    fprintf(stderr, "tb-report: --%s: more than %d windows\n", opt, REP_MAX_WINDOWS);
    return -1;
  }
  return 0;
}

enum {
  O_DB = 256,
  O_RUN,
  O_LATEST,
  O_LIST,
  O_ANALYSIS,
  O_SCENARIO,
  O_JSON,
  O_OUT,
  O_HELP,
  O_INERTIA,
  O_RADIUS,
  O_SLIP,
  O_SHARE,
  O_RATE,
  O_LOAD_W,
  O_SLOPE_W,
  O_SLOPE_D,
  O_BAND_W,
  O_BAND_V,
  O_SHIFT,
  O_SHIFT_RANGE,
  O_STEP_T,
  O_CMD_VERDICT,
  O_NUM_FIRST /* numeric settings from here on, in the table below */
};

struct num_opt {
  const char *name;
  double min, max, scale;
  size_t offset;
};

#define NUM(name, field, min, max, scale)                                                          \
  {                                                                                                \
    name, min, max, scale, offsetof(struct rep_opts, field)                                        \
  }
static const struct num_opt num_opts[] = {
    NUM("max-load-error-pct", max_load_dev, 0, 100, 0.01),
    NUM("max-slope-error-pct", max_slope_dev, 0, 100, 0.01),
    NUM("max-shift-error-kmh", max_shift_kmh, 0, 100, 1),
    NUM("max-shift-settle-s", max_shift_settle_s, 0, 3600, 1),
    NUM("max-settle-s", max_settle_s, 0, 60, 1),
    NUM("max-response-s", max_resp_s, 0, 60, 1),
    NUM("max-unresolved-pct", max_unresolved, 0, 100, 0.01),
    NUM("max-band-time-error-pct", max_band_time_dev, 0, 100, 0.01),
    NUM("max-band-accel-error-pct", max_band_accel_dev, 0, 100, 0.01),
    NUM("max-rate-error-pct", max_rate_dev, 0, 100, 0.01),
    NUM("fit-window-s", fit_window_s, 1e-4, 60, 1),
    NUM("min-accel", min_accel, 1e-6, 1000, 1),
    NUM("min-band-s", min_band_s, 0, 3600, 1),
    NUM("shift-tol-kmh", shift_tol_kmh, 1e-3, 100, 1),
    NUM("shift-window-s", shift_window_s, 0.01, 3600, 1),
    NUM("step-min-rad-s", step_min_rad_s, 1e-6, 1000, 1),
    NUM("step-window-s", step_window_s, 0.001, 3600, 1),
    NUM("resp-fit-window-s", resp_fit_window_s, 1e-5, 10, 1),
    NUM("resp-tol", resp_tol, 1e-6, 1, 1),
    NUM("event-delta", event_delta, 1e-6, 1000, 1),
    NUM("resp-max-s", resp_max_s, 1e-4, 60, 1),
    NUM("hist-bin-s", hist_bin_s, 1e-5, 10, 1),
    NUM("command-limit-nm", command_limit_nm, 1, 1e7, 1),
    NUM("max-command-limit-pct", max_command_limit_share, 0, 100, 0.01),
    NUM("max-command-chatter-nm", max_chatter_nm, 0, 1e7, 1),
    NUM("command-skip-s", command_skip_s, 0, 3600, 1),
    NUM("command-fc-hz", command_fc_hz, 0.01, 1000, 1),
    NUM("max-truth-load-error-pct", max_truth_load_dev, 0, 100, 0.01),
    NUM("max-truth-speed-error-pct", max_truth_speed_dev, 0, 100, 0.01),
    NUM("truth-horizon-s", truth_horizon_s, 0.1, 1e6, 1),
    NUM("truth-skip-s", truth_skip_s, 0, 3600, 1),
};
#define N_NUM (sizeof num_opts / sizeof num_opts[0])

bool rep_opts_given(const struct rep_opts *o, const char *name)
{
  for (size_t i = 0; i < N_NUM; i++)
    if (strcmp(num_opts[i].name, name) == 0)
      return (o->num_set >> i) & 1UL;
  return false;
}

int rep_opts_parse(struct rep_opts *o, int argc, char **argv)
{
  static const struct option base[] = {
      {"db", required_argument, NULL, O_DB},
      {"run", required_argument, NULL, O_RUN},
      {"latest", no_argument, NULL, O_LATEST},
      {"list", no_argument, NULL, O_LIST},
      {"analysis", required_argument, NULL, O_ANALYSIS},
      {"scenario", required_argument, NULL, O_SCENARIO},
      {"json", no_argument, NULL, O_JSON},
      {"out", required_argument, NULL, O_OUT},
      {"help", no_argument, NULL, O_HELP},
      {"inertia-kgm2", required_argument, NULL, O_INERTIA},
      {"radius-m", required_argument, NULL, O_RADIUS},
      {"slip", required_argument, NULL, O_SLIP},
      {"left-share", required_argument, NULL, O_SHARE},
      {"rate-hz", required_argument, NULL, O_RATE},
      {"load-window", required_argument, NULL, O_LOAD_W},
      {"slope-window", required_argument, NULL, O_SLOPE_W},
      {"slope-distance", required_argument, NULL, O_SLOPE_D},
      {"band-window", required_argument, NULL, O_BAND_W},
      {"band-speed", required_argument, NULL, O_BAND_V},
      {"shift", required_argument, NULL, O_SHIFT},
      {"shift-range", required_argument, NULL, O_SHIFT_RANGE},
      {"step-time", required_argument, NULL, O_STEP_T},
      {"command-verdict", required_argument, NULL, O_CMD_VERDICT},
      TB_SVC_OPTION_VERSION,
  };
  enum { N_BASE = sizeof base / sizeof base[0] };
  struct option longopts[N_BASE + N_NUM + 1];
  memcpy(longopts, base, sizeof base);
  for (size_t i = 0; i < N_NUM; i++)
    longopts[N_BASE + i] =
        (struct option){num_opts[i].name, required_argument, NULL, O_NUM_FIRST + (int)i};
  longopts[N_BASE + N_NUM] = (struct option){0};

  bool first_analysis = true, latest = false;
  double a, b;
  int c;
  opterr = 0;
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
    switch (c) {
    case O_DB: o->db_path = optarg; break;
    case O_RUN: o->run_id = optarg; break;
    case O_LATEST: latest = true; break;
    case O_LIST: o->list = true; break;
    case O_ANALYSIS:
      if (parse_analyses(o, optarg, &first_analysis) < 0)
        return -1;
      break;
    case O_SCENARIO: o->scenario_path = optarg; break;
    case O_JSON: o->json = true; break;
    case O_OUT: o->out_dir = optarg; break;
    case 'h':
    case O_HELP: rep_usage(stdout); return 1;
    case TB_SVC_OPT_VERSION: (void)tb_svc_print_version("tb-report"); return 1;
    case O_INERTIA:
      if (number("inertia-kgm2", optarg, 1e-6, 1e7, &o->inertia_kgm2) < 0)
        return -1;
      break;
    case O_RADIUS:
      if (number("radius-m", optarg, 1e-3, 10, &o->radius_m) < 0)
        return -1;
      break;
    case O_SLIP:
      if (number("slip", optarg, 0, 0.99, &o->slip) < 0)
        return -1;
      break;
    case O_SHARE:
      if (number("left-share", optarg, 0, 1, &o->left_share) < 0)
        return -1;
      break;
    case O_RATE:
      if (number("rate-hz", optarg, 1, 1e6, &o->rate_hz) < 0)
        return -1;
      break;
    case O_LOAD_W:
      if (pair("load-window", optarg, 0, 1e6, false, &o->load_window.t0_s, &o->load_window.t1_s) <
          0)
        return -1;
      o->have_load_window = true;
      break;
    case O_SLOPE_W:
      if (room("slope-window", o->n_slope_t) < 0 ||
          pair("slope-window", optarg, 0, 1e6, false, &a, &b) < 0)
        return -1;
      o->slope_t[o->n_slope_t++] = (struct tb_an_window){a, b};
      break;
    case O_SLOPE_D:
      if (room("slope-distance", o->n_slope_d) < 0 ||
          pair("slope-distance", optarg, 0, 1e7, false, &a, &b) < 0)
        return -1;
      o->slope_d[o->n_slope_d][0] = a;
      o->slope_d[o->n_slope_d++][1] = b;
      break;
    case O_BAND_W:
      if (room("band-window", o->n_band_t) < 0 ||
          pair("band-window", optarg, 0, 1e6, false, &a, &b) < 0)
        return -1;
      o->band_t[o->n_band_t++] = (struct tb_an_window){a, b};
      break;
    case O_BAND_V:
      if (room("band-speed", o->n_band_v) < 0 ||
          pair("band-speed", optarg, 0, 500, false, &a, &b) < 0)
        return -1;
      o->band_v[o->n_band_v++] = (struct rep_speed_band){a, b, NAN, NAN};
      break;
    case O_SHIFT:
      if (room("shift", o->n_shift) < 0 || pair("shift", optarg, 0, 1e6, true, &a, &b) < 0)
        return -1;
      o->shift[o->n_shift++] = (struct tb_an_window){a, b};
      break;
    case O_SHIFT_RANGE:
      if (room("shift-range", o->n_shift_range) < 0 ||
          pair("shift-range", optarg, 0, 1e6, false, &a, &b) < 0)
        return -1;
      o->shift_range[o->n_shift_range++] = (struct tb_an_window){a, b};
      break;
    case O_STEP_T:
      if (number("step-time", optarg, 0, 1e6, &o->step_time_s) < 0)
        return -1;
      break;
    case O_CMD_VERDICT:
      if (strcmp(optarg, "fail") != 0 && strcmp(optarg, "warn") != 0) {
        fprintf(stderr, "tb-report: --command-verdict: '%s' is not fail or warn\n", optarg);
        return -1;
      }
      o->command_verdict_fail = strcmp(optarg, "fail") == 0;
      break;
    default:
      if (c >= O_NUM_FIRST && c < O_NUM_FIRST + (int)N_NUM) {
        const struct num_opt *n = &num_opts[c - O_NUM_FIRST];
        double v;
        if (number(n->name, optarg, n->min, n->max, &v) < 0)
          return -1;
        *(double *)(void *)((char *)o + n->offset) = v * n->scale;
        o->num_set |= 1UL << (c - O_NUM_FIRST);
        break;
      }
      if (optopt)
        fprintf(stderr, "tb-report: option needs a value or is unknown: %s\n", argv[optind - 1]);
      else
        fprintf(stderr, "tb-report: unknown option '%s' (see --help)\n", argv[optind - 1]);
      return -1;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "tb-report: unexpected argument '%s' (see --help)\n", argv[optind]);
    return -1;
  }
  if (!o->db_path) {
    fprintf(stderr, "tb-report: --db FILE is required (see --help)\n");
    return -1;
  }
  if (latest && o->run_id) {
    fprintf(stderr, "tb-report: --run and --latest exclude each other\n");
    return -1;
  }
  return 0;
}
