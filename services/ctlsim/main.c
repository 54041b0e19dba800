/* SPDX-License-Identifier: Apache-2.0 */
/* tb-ctlsim: compares PI alone and PI + DOB load control (paper Fig. 12) and reports metrics. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <jansson.h>

#include "tb/cli.h"
#include "tb/control.h"
#include "tb/ctl_sim.h"
#include "tb/error.h"
#include "tb/svc.h"

enum { EXIT_USAGE = 2 };

struct opts {
  double rate_hz;
  double duration_s;
  uint64_t seed;
  const char *csv;
  const char *png;
  int json;
  int robust;
  double noise_rad_s;
  unsigned delay_samples;
  double torque_rms_nm;
  double torque_bw_hz;
};

/* Cases drawn in Fig. 12 style; the first two are the paper's continuous-time model. */
enum { C_CT_PI, C_CT_DOB, C_PI, C_DOB, C_DOB_FF, C_DOB_SHAPED, N_CASES };
static const char *const case_key[N_CASES] = {"ct_pi",  "ct_pi_dob", "pi",
                                              "pi_dob", "pi_dob_ff", "pi_dob_ff_shaped"};
static const char *const case_title[N_CASES] = {
    "continuous, paper G/J/C, PI alone (1-DOF)",
    "continuous, paper G/J/C/Q, PI + DOB (2-DOF)",
    "sampled, paper C alone (1-DOF)",
    "sampled, paper C + DOB (Q 4th order, 5 ms)",
    "sampled, tuned PI + damped-model DOB + feedforward J_n*alpha (default)",
    "sampled, as default with the feedforward shaped through the inverted lag"};

struct series {
  long n, cap;
  double *t, *target, *speed, *torque, *cmd;
};

static void on_sample(const struct tb_ctl_sim_sample *s, void *user)
{
  struct series *se = user;
  if (se->n >= se->cap)
    return;
  se->t[se->n] = s->t_s;
  se->target[se->n] = s->speed_target_rad_s;
  se->speed[se->n] = s->speed_rad_s;
  se->torque[se->n] = s->torque_drive_nm;
  se->cmd[se->n] = s->cmd;
  se->n++;
}

static int series_alloc(struct series *se, long cap)
{
  memset(se, 0, sizeof *se);
  se->cap = cap;
  se->t = calloc((size_t)cap, sizeof(double));
  se->target = calloc((size_t)cap, sizeof(double));
  se->speed = calloc((size_t)cap, sizeof(double));
  se->torque = calloc((size_t)cap, sizeof(double));
  se->cmd = calloc((size_t)cap, sizeof(double));
  return se->t && se->target && se->speed && se->torque && se->cmd ? TB_OK : TB_ENOMEM;
}

static void series_free(struct series *se)
{
  free(se->t);
  free(se->target);
  free(se->speed);
  free(se->torque);
  free(se->cmd);
  memset(se, 0, sizeof *se);
}

static void usage(FILE *f)
{
  fprintf(f, "usage: tb-ctlsim [options]\n"
             "Runs the load-simulation control loop of paper Fig. 10-12 (vehicle J_e 3180 kg m^2,\n"
             "band-limited random driving torque) and compares PI alone with PI + disturbance\n"
             "observer: the paper's continuous-time model (CVODE) and the sampled controller of\n"
             "the station on a continuous plant. Prints RMS and maximum speed deviation.\n"
             "\n"
             "  --rate-hz HZ        control rate, 100..20000 (default 1000)\n"
             "  --duration-s S      simulated time, 1..600 (default 20)\n"
             "  --seed N            seed of the random torque, 0..2^63-1 (default 1); same seed,\n"
             "                      same output\n"
             "  --noise-rad-s X     RMS noise on the measured speed, 0..1 (default 0)\n"
             "  --delay-samples N   unmodelled command delay to the drive, 0..8 (default 0)\n"
             "  --torque-rms-nm X   RMS of the random driving torque, 0..10000 (default 800)\n"
             "  --torque-bw-hz F    its highest frequency, 0.1..50 (default 2)\n"
             "  --no-robust         skip the runs over the paper's plant uncertainty\n"
             "  --csv FILE          write the time series of every case\n"
             "  --png FILE          draw the Fig. 12 comparison with gnuplot\n"
             "  --json              machine-readable output on stdout\n"
             "  --help, -h          this text\n"
             "  --version           the program's name and version\n");
}

/* A number through tb_cli, with tb-ctlsim's messages (not a number; outside the range). */
static int parse_double(const char *opt, const char *s, double lo, double hi, double *out)
{
  double v = NAN;
  const int ret = tb_cli_parse_double(s, lo, hi, &v);
  if (ret == TB_EPARSE) {
    fprintf(stderr, "tb-ctlsim: %s: '%s' is not a number\n", opt, s);
    return TB_EINVAL;
  }
  if (ret != TB_OK) {
    fprintf(stderr, "tb-ctlsim: %s: %g is outside the allowed range [%g, %g]\n", opt, v, lo, hi);
    return TB_EINVAL;
  }
  *out = v;
  return TB_OK;
}

static int parse_args(int argc, char **argv, struct opts *o)
{
  enum {
    O_RATE = 256,
    O_DUR,
    O_SEED,
    O_CSV,
    O_PNG,
    O_JSON,
    O_NOROB,
    O_NOISE,
    O_DELAY,
    O_TRMS,
    O_TBW,
    O_HELP
  };
  static const struct option lo[] = {{"rate-hz", required_argument, NULL, O_RATE},
                                     {"duration-s", required_argument, NULL, O_DUR},
                                     {"seed", required_argument, NULL, O_SEED},
                                     {"csv", required_argument, NULL, O_CSV},
                                     {"png", required_argument, NULL, O_PNG},
                                     {"json", no_argument, NULL, O_JSON},
                                     {"no-robust", no_argument, NULL, O_NOROB},
                                     {"noise-rad-s", required_argument, NULL, O_NOISE},
                                     {"delay-samples", required_argument, NULL, O_DELAY},
                                     {"torque-rms-nm", required_argument, NULL, O_TRMS},
                                     {"torque-bw-hz", required_argument, NULL, O_TBW},
                                     {"help", no_argument, NULL, O_HELP},
                                     TB_SVC_OPTION_VERSION,
                                     {NULL, 0, NULL, 0}};
  *o = (struct opts){.rate_hz = 1000.0,
                     .duration_s = 20.0,
                     .seed = 1,
                     .robust = 1,
                     .torque_rms_nm = 800.0,
                     .torque_bw_hz = 2.0};
  opterr = 0;
  int c;
  double v;
  while ((c = getopt_long(argc, argv, "h", lo, NULL)) != -1) {
    switch (c) {
    case O_RATE:
      if (parse_double("--rate-hz", optarg, 100.0, 20000.0, &o->rate_hz) != TB_OK)
        return TB_EINVAL;
      break;
    case O_DUR:
      if (parse_double("--duration-s", optarg, 1.0, 600.0, &o->duration_s) != TB_OK)
        return TB_EINVAL;
      break;
    case O_SEED: {
      uint64_t s = 0; /* at most INT64_MAX: JSON integers are signed 64-bit */
      const int ret = tb_cli_parse_u64(optarg, 0, (uint64_t)INT64_MAX, &s);
      if (ret == TB_EPARSE) {
        fprintf(stderr, "tb-ctlsim: --seed: '%s' is not a non-negative integer\n", optarg);
        return TB_EINVAL;
      }
      if (ret != TB_OK) {
        fprintf(stderr, "tb-ctlsim: --seed: %llu is outside the allowed range [0, %lld]\n",
                (unsigned long long)s, (long long)INT64_MAX);
        return TB_EINVAL;
      }
      o->seed = s;
      break;
    }
    case O_CSV: o->csv = optarg; break;
    case O_PNG: o->png = optarg; break;
    case O_JSON: o->json = 1; break;
    case O_NOROB: o->robust = 0; break;
    case O_NOISE:
      if (parse_double("--noise-rad-s", optarg, 0.0, 1.0, &o->noise_rad_s) != TB_OK)
        return TB_EINVAL;
      break;
    case O_DELAY:
      if (parse_double("--delay-samples", optarg, 0.0, 8.0, &v) != TB_OK)
        return TB_EINVAL;
      if (v != floor(v)) {
        fprintf(stderr, "tb-ctlsim: --delay-samples: %g is not a whole number\n", v);
        return TB_EINVAL;
      }
      o->delay_samples = (unsigned)v;
      break;
    case O_TRMS:
      if (parse_double("--torque-rms-nm", optarg, 0.0, 10000.0, &o->torque_rms_nm) != TB_OK)
        return TB_EINVAL;
      break;
    case O_TBW:
      if (parse_double("--torque-bw-hz", optarg, 0.1, 50.0, &o->torque_bw_hz) != TB_OK)
        return TB_EINVAL;
      break;
    case 'h':
    case O_HELP: usage(stdout); exit(0);
    case TB_SVC_OPT_VERSION: exit(tb_svc_print_version("tb-ctlsim"));
    default:
      fprintf(stderr, "tb-ctlsim: unknown or incomplete option '%s' (see --help)\n",
              argv[optind - 1]);
      return TB_EINVAL;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "tb-ctlsim: unexpected argument '%s' (see --help)\n", argv[optind]);
    return TB_EINVAL;
  }
  return TB_OK;
}

static struct tb_ctl_sim_cfg base_cfg(const struct opts *o)
{
  struct tb_ctl_sim_cfg c = tb_ctl_sim_defaults(o->rate_hz, o->seed);
  c.duration_s = o->duration_s;
  c.noise_speed_rad_s = o->noise_rad_s;
  c.plant_delay_samples = o->delay_samples;
  c.torque.rms = o->torque_rms_nm;
  c.torque.bandwidth_hz = o->torque_bw_hz;
  return c;
}

static void set_case(struct tb_ctl_sim_cfg *c, int k)
{
  c->ctl.dob_enable = k != C_PI;
  if (k == C_PI || k == C_DOB) { /* the paper's structure and C, with a realisable Q */
    c->ctl.kp = TB_CTL_PAPER_KP;
    c->ctl.ki = TB_CTL_PAPER_KI;
    c->ctl.dob.model = tb_ctl_model_station();
  }
  c->ctl.ff = k == C_DOB_SHAPED ? TB_CTL_FF_SHAPED
              : k == C_DOB_FF   ? TB_CTL_FF_ACCEL
                                : TB_CTL_FF_NONE;
}

static int run_case(const struct opts *o, int k, struct series *se, struct tb_ctl_sim_result *r)
{
  struct tb_ctl_sim_cfg c = base_cfg(o);
  c.on_sample = se ? on_sample : NULL;
  c.user = se;
  char msg[200];
  int ret;
  if (k == C_CT_PI || k == C_CT_DOB) {
    c.plant.gain = 4798.0; /* the paper's G: the command is a voltage */
    ret = tb_ctl_sim_paper_ct(&c, k == C_CT_DOB, 1.0 / o->rate_hz, r, msg, sizeof msg);
  } else {
    set_case(&c, k);
    ret = tb_ctl_sim_sampled(&c, r, msg, sizeof msg);
  }
  if (ret != TB_OK)
    fprintf(stderr, "tb-ctlsim: %s: %s (%s)\n", case_key[k], msg[0] ? msg : "failed",
            tb_strerror(ret));
  return ret;
}

/* Worst case over the 8 corners of the paper's Δ(s): gain ±30 %, inertia ±10 %, friction
 * 0.4-2x, for PI alone and the default 2-DOF loop. */
struct robust {
  double worst_rms[2], worst_max[2], worst_ratio;
};

static int run_robust(const struct opts *o, struct robust *rb)
{
  static const double g[2] = {0.7, 1.3}, j[2] = {0.9, 1.1}, b[2] = {0.4, 2.0};
  memset(rb, 0, sizeof *rb);
  for (int k = 0; k < 8; k++) {
    struct tb_ctl_sim_result r[2];
    for (int m = 0; m < 2; m++) {
      struct tb_ctl_sim_cfg c = base_cfg(o);
      c.plant.gain *= g[k & 1];
      c.plant.inertia_kgm2 *= j[(k >> 1) & 1];
      c.plant.damping_nms *= b[(k >> 2) & 1];
      set_case(&c, m == 0 ? C_PI : C_DOB_FF);
      char msg[200];
      const int ret = tb_ctl_sim_sampled(&c, &r[m], msg, sizeof msg);
      if (ret != TB_OK) {
        fprintf(stderr, "tb-ctlsim: robust corner %d: %s (%s)\n", k, msg, tb_strerror(ret));
        return ret;
      }
      rb->worst_rms[m] = fmax(rb->worst_rms[m], r[m].rms_error_rad_s);
      rb->worst_max[m] = fmax(rb->worst_max[m], r[m].max_error_rad_s);
    }
    rb->worst_ratio = fmax(rb->worst_ratio, r[1].rms_error_rad_s / r[0].rms_error_rad_s);
  }
  return TB_OK;
}

/* Command noise of the default loop per Q time constant: RMS of u(noisy) − u(clean) with
 * 1 mrad/s RMS speed noise, and the resulting speed deviation. */
#define N_QTAU 4
static const double qtaus[N_QTAU] = {0.010, 0.005, 0.0035, 0.0025};
struct noise_row {
  double q_tau_s, cmd_noise_nm, rms_error_rad_s;
};

static int run_noise(const struct opts *o, struct noise_row *rows)
{
  const long cap = lround(2.0 * o->rate_hz) + 2;
  struct series a, b;
  int ret = series_alloc(&a, cap);
  if (ret == TB_OK)
    ret = series_alloc(&b, cap);
  for (int i = 0; ret == TB_OK && i < N_QTAU; i++) {
    struct tb_ctl_sim_cfg c = base_cfg(o);
    c.duration_s = 2.0;
    c.ctl.dob.q_tau_s = qtaus[i];
    struct tb_ctl_sim_result r;
    char msg[200];
    a.n = b.n = 0;
    c.on_sample = on_sample;
    c.noise_speed_rad_s = 0.0;
    c.user = &a;
    ret = tb_ctl_sim_sampled(&c, &r, msg, sizeof msg);
    if (ret != TB_OK)
      break;
    c.noise_speed_rad_s = 0.001;
    c.user = &b;
    ret = tb_ctl_sim_sampled(&c, &r, msg, sizeof msg);
    if (ret != TB_OK)
      break;
    double s = 0.0;
    for (long k = 0; k < a.n && k < b.n; k++)
      s += (a.cmd[k] - b.cmd[k]) * (a.cmd[k] - b.cmd[k]);
    rows[i] =
        (struct noise_row){qtaus[i], sqrt(s / (double)(a.n > 0 ? a.n : 1)), r.rms_error_rad_s};
  }
  if (ret != TB_OK)
    fprintf(stderr, "tb-ctlsim: noise study failed (%s)\n", tb_strerror(ret));
  series_free(&a);
  series_free(&b);
  return ret;
}

/* Paper §4.4 response time: a driving-torque change at t0 on a steady run; time until
 * |α_r − α_t| < 1 % |α_r| for good. A 1000 N·m step and a 1000 N·m ramp over 50 ms. */
/* resp[0..1]: step first entry, settled; resp[2..3]: ramp first entry, settled (s). */
static int run_response(const struct opts *o, double *resp)
{
  for (int i = 0; i < 2; i++) {
    struct tb_ctl_sim_cfg c = base_cfg(o);
    c.duration_s = 3.0;
    c.torque.rms = 0.0;
    c.resp_t0_s = 0.5;
    c.torque_ramp =
        (struct tb_sig_ramp_cfg){.t0_s = 0.5, .t1_s = i == 0 ? 0.5 : 0.55, .v0 = 0.0, .v1 = 1000.0};
    set_case(&c, C_DOB_FF);
    struct tb_ctl_sim_result r;
    char msg[200];
    const int ret = tb_ctl_sim_sampled(&c, &r, msg, sizeof msg);
    if (ret != TB_OK) {
      fprintf(stderr, "tb-ctlsim: response time: %s (%s)\n", msg, tb_strerror(ret));
      return ret;
    }
    resp[2 * i] = r.response_first_s;
    resp[2 * i + 1] = r.response_time_s;
  }
  return TB_OK;
}

static int write_csv(const char *path, struct series *se)
{
  FILE *f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "tb-ctlsim: %s: cannot open for writing: %s\n", path, strerror(errno));
    return TB_EIO;
  }
  fprintf(f, "t_s,target_ct_rad_s,target_rad_s,torque_drive_nm");
  for (int k = 0; k < N_CASES; k++)
    fprintf(f, ",speed_%s_rad_s", case_key[k]);
  fprintf(f, ",cmd_pi_nm,cmd_pi_dob_ff_nm\n");
  long n = se[0].n;
  for (int k = 1; k < N_CASES; k++)
    n = se[k].n < n ? se[k].n : n;
  for (long i = 0; i < n; i++) {
    fprintf(f, "%.6f,%.9g,%.9g,%.9g", se[C_PI].t[i], se[C_CT_PI].target[i], se[C_PI].target[i],
            se[C_PI].torque[i]);
    for (int k = 0; k < N_CASES; k++)
      fprintf(f, ",%.9g", se[k].speed[i]);
    fprintf(f, ",%.9g,%.9g\n", se[C_PI].cmd[i], se[C_DOB_FF].cmd[i]);
  }
  if (fclose(f) != 0) {
    fprintf(stderr, "tb-ctlsim: %s: write failed: %s\n", path, strerror(errno));
    return TB_EIO;
  }
  return TB_OK;
}

/* gnuplot reads the script on stdin; the data come from the CSV. Paths are quoted for
 * gnuplot's single-quoted strings (a ' in a path is refused rather than escaped). */
static int draw_png(const char *png, const char *csv)
{
  if (strchr(png, '\'') || strchr(csv, '\'')) {
    fprintf(stderr, "tb-ctlsim: --png/--csv: paths with a single quote are not supported\n");
    return TB_EINVAL;
  }
  FILE *g = popen("gnuplot", "w");
  if (!g) {
    fprintf(stderr, "tb-ctlsim: cannot run gnuplot: %s\n", strerror(errno));
    return TB_EIO;
  }
  fprintf(g,
          "set terminal pngcairo size 1200,900 noenhanced\n"
          "set output '%s'\n"
          "set datafile separator ','\n"
          "set key autotitle columnhead\n"
          "set multiplot layout 3,1 title 'Speed response under a random driving torque (cf. "
          "paper Fig. 12)'\n"
          "set grid\n"
          "set ylabel 'T_e [N m]'\n"
          "plot '%s' using 1:4 with lines lw 1 lc rgb '#444444' title 'driving torque T_e'\n"
          "set ylabel 'speed [rad/s]'\n"
          "plot '%s' using 1:3 with lines lw 2 lc rgb 'black' title 'target (vehicle model)', "
          "'' using 1:7 with lines lc rgb '#d62728' title 'PI alone (sampled)', "
          "'' using 1:9 with lines lc rgb '#1f77b4' title 'PI + DOB + ff (sampled)'\n"
          "set ylabel 'target - speed [rad/s]'\n"
          "set xlabel 'time [s]'\n"
          "plot '%s' using 1:($2-$5) with lines lc rgb '#ff9896' title 'PI alone (continuous, "
          "paper)', "
          "'' using 1:($2-$6) with lines lc rgb '#9467bd' title 'PI + DOB, paper Q (continuous)', "
          "'' using 1:($3-$7) with lines lc rgb '#d62728' title 'PI alone (sampled)', "
          "'' using 1:($3-$8) with lines lc rgb '#2ca02c' title 'PI + DOB (sampled)', "
          "'' using 1:($3-$9) with lines lc rgb '#1f77b4' title 'PI + DOB + ff (sampled)'\n"
          "unset multiplot\n",
          png, csv, csv, csv);
  const int st = pclose(g);
  if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    fprintf(stderr, "tb-ctlsim: gnuplot failed (status %d)\n", st);
    return TB_EIO;
  }
  return TB_OK;
}

static void print_text(const struct opts *o, const struct tb_ctl_sim_result *r,
                       const struct robust *rb, const struct noise_row *nr, const double *resp)
{
  printf("tb-ctlsim: %.0f Hz, %.1f s, seed %llu, J_e 3180 kg m^2, mean speed %.2f rad/s\n",
         o->rate_hz, o->duration_s, (unsigned long long)o->seed, r[C_PI].mean_speed_rad_s);
  printf("%-18s %14s %14s %9s  %s\n", "case", "rms [rad/s]", "max [rad/s]", "rms [%]",
         "description");
  for (int k = 0; k < N_CASES; k++)
    printf("%-18s %14.6f %14.6f %9.4f  %s\n", case_key[k], r[k].rms_error_rad_s,
           r[k].max_error_rad_s, 100.0 * r[k].rms_error_rad_s / r[k].mean_speed_rad_s,
           case_title[k]);
  printf("2-DOF / PI rms ratio (sampled): %.3f\n",
         r[C_DOB_FF].rms_error_rad_s / r[C_PI].rms_error_rad_s);
  if (o->robust)
    printf("worst over gain +-30 %%, inertia +-10 %%, friction 0.4-2x: PI rms %.6f max %.6f, "
           "2-DOF rms %.6f max %.6f rad/s, worst ratio %.3f\n",
           rb->worst_rms[0], rb->worst_max[0], rb->worst_rms[1], rb->worst_max[1], rb->worst_ratio);
  printf("Q time constant vs command noise (default loop, 1 mrad/s speed noise, 4th-order Q):\n");
  for (int i = 0; i < N_QTAU; i++)
    printf("  tau %5.1f ms: command noise %9.2f N m rms, speed deviation %.6f rad/s rms\n",
           1e3 * nr[i].q_tau_s, nr[i].cmd_noise_nm, nr[i].rms_error_rad_s);
  printf("response time (paper 4.4, |a_r - a_t| < 1 %% |a_r|), first entry / settled: "
         "1000 N m torque step %.1f / %.1f ms, 50 ms ramp %.1f / %.1f ms\n",
         1e3 * resp[0], 1e3 * resp[1], 1e3 * resp[2], 1e3 * resp[3]);
}

/* JSON through jansson; returns TB_ENOMEM if a node cannot be built. */
static int print_json(const struct opts *o, const struct tb_ctl_sim_result *r,
                      const struct robust *rb, const struct noise_row *nr, const double *resp)
{
  json_t *root = json_pack("{s:f, s:f, s:I, s:f, s:I, s:f}", "rate_hz", o->rate_hz, "duration_s",
                           o->duration_s, "seed", (json_int_t)o->seed, "noise_rad_s",
                           o->noise_rad_s, "delay_samples", (json_int_t)o->delay_samples,
                           "mean_speed_rad_s", r[C_PI].mean_speed_rad_s);
  json_t *ctl = json_object();
  if (!root || !ctl || json_object_set_new(root, "controllers", ctl) != 0)
    goto fail;
  for (int k = 0; k < N_CASES; k++) {
    json_t *c = json_pack("{s:f, s:f, s:f, s:s}", "rms_error_rad_s", r[k].rms_error_rad_s,
                          "max_error_rad_s", r[k].max_error_rad_s, "rms_error_pct",
                          100.0 * r[k].rms_error_rad_s / r[k].mean_speed_rad_s, "description",
                          case_title[k]);
    if (!c || json_object_set_new(ctl, case_key[k], c) != 0)
      goto fail;
  }
  if (o->robust) {
    json_t *rob = json_pack("{s:{s:f, s:f}, s:{s:f, s:f}, s:f}", "pi", "rms_error_rad_s",
                            rb->worst_rms[0], "max_error_rad_s", rb->worst_max[0], "pi_dob_ff",
                            "rms_error_rad_s", rb->worst_rms[1], "max_error_rad_s",
                            rb->worst_max[1], "worst_ratio", rb->worst_ratio);
    if (!rob || json_object_set_new(root, "robust", rob) != 0)
      goto fail;
  }
  json_t *noise = json_array();
  if (!noise || json_object_set_new(root, "noise", noise) != 0)
    goto fail;
  for (int i = 0; i < N_QTAU; i++) {
    json_t *row = json_pack("{s:f, s:f, s:f}", "q_tau_s", nr[i].q_tau_s, "cmd_noise_nm",
                            nr[i].cmd_noise_nm, "rms_error_rad_s", nr[i].rms_error_rad_s);
    if (!row || json_array_append_new(noise, row) != 0)
      goto fail;
  }
  json_t *rt = json_pack("{s:f, s:f, s:f, s:f}", "step_first", resp[0], "step_settled", resp[1],
                         "ramp_50ms_first", resp[2], "ramp_50ms_settled", resp[3]);
  if (!rt || json_object_set_new(root, "response_time_s", rt) != 0)
    goto fail;
  if (json_dumpf(root, stdout, JSON_INDENT(1) | JSON_REAL_PRECISION(17)) != 0)
    goto fail;
  putchar('\n');
  json_decref(root);
  return TB_OK;
fail:
  json_decref(root);
  fprintf(stderr, "tb-ctlsim: cannot build the JSON output\n");
  return TB_ENOMEM;
}

int main(int argc, char **argv)
{
  struct opts o;
  if (parse_args(argc, argv, &o) != TB_OK)
    return EXIT_USAGE;
  int ret = TB_OK;
  struct series se[N_CASES];
  memset(se, 0, sizeof se);
  const int keep = o.csv || o.png;
  const long cap = lround(o.duration_s * o.rate_hz) + 2;
  char tmpcsv[] = "/tmp/tb-ctlsim-XXXXXX.csv";
  const char *csv = o.csv;
  struct tb_ctl_sim_result r[N_CASES];
  struct robust rb = {0};
  struct noise_row nr[N_QTAU];
  double resp[4] = {-1.0, -1.0, -1.0, -1.0};

  for (int k = 0; keep && k < N_CASES; k++) {
    ret = series_alloc(&se[k], cap);
    if (ret != TB_OK) {
      fprintf(stderr, "tb-ctlsim: out of memory\n");
      goto free_series;
    }
  }
  for (int k = 0; k < N_CASES; k++) {
    ret = run_case(&o, k, keep ? &se[k] : NULL, &r[k]);
    if (ret != TB_OK)
      goto free_series;
  }
  if (o.robust && (ret = run_robust(&o, &rb)) != TB_OK)
    goto free_series;
  if ((ret = run_noise(&o, nr)) != TB_OK)
    goto free_series;
  if ((ret = run_response(&o, resp)) != TB_OK)
    goto free_series;

  if (o.png && !o.csv) {
    const int fd = mkstemps(tmpcsv, 4);
    if (fd < 0) {
      fprintf(stderr, "tb-ctlsim: cannot create a temporary CSV: %s\n", strerror(errno));
      ret = TB_EIO;
      goto free_series;
    }
    close(fd);
    csv = tmpcsv;
  }
  if (csv && (ret = write_csv(csv, se)) != TB_OK)
    goto remove_tmp;
  if (o.png && (ret = draw_png(o.png, csv)) != TB_OK)
    goto remove_tmp;

  if (o.json)
    ret = print_json(&o, r, &rb, nr, resp);
  else
    print_text(&o, r, &rb, nr, resp);

remove_tmp:
  if (csv == tmpcsv)
    unlink(tmpcsv);
free_series:
  for (int k = 0; k < N_CASES; k++)
    series_free(&se[k]);
  return ret == TB_OK ? 0 : 1;
}
