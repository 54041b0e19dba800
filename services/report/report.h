/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report internals: options, one run loaded from the recorder database, results. */
#ifndef TB_REPORT_H
#define TB_REPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "tb/analysis.h"
#include "tb/store.h"

#define REP_MAX_WINDOWS 64
#define REP_HIST_BINS   20

/* exit statuses */
#define REP_EXIT_PASS 0
#define REP_EXIT_FAIL 1
#define REP_EXIT_BAD  2

enum rep_analysis {
  REP_LOAD_TEST,
  REP_SLOPE_TEST,
  REP_BANDS,
  REP_GEAR_SHIFT,
  REP_RESPONSE,
  REP_N_ANALYSES
};

/** A band given by speeds (km/h), optionally with Table 2's expected time and accel. */
struct rep_speed_band {
  double min_kmh, max_kmh;
  double expected_time_s, expected_accel_m_s2; /* NAN when not given */
};

struct rep_opts {
  const char *db_path;
  const char *run_id; /* NULL: the latest run */
  const char *scenario_path;
  const char *out_dir; /* NULL: no plots */
  bool json;
  bool list; /* --list: print the runs and exit */
  bool want[REP_N_ANALYSES];
  bool explicit_analysis; /* --analysis named them (not "all") */
  unsigned long num_set;  /* bit i: numeric setting i of the option table was given */

  /* vehicle parameters overriding the run's params_json (NAN: take the run's) */
  double inertia_kgm2, radius_m, slip, left_share, rate_hz;

  /* windows (time since run start, s; distance, m) */
  bool have_load_window;
  struct tb_an_window load_window;
  double load_expected_nm; /* NAN */
  size_t n_slope_t, n_slope_d;
  struct tb_an_window slope_t[REP_MAX_WINDOWS];
  double slope_d[REP_MAX_WINDOWS][2];
  double slope_expected_nm; /* NAN */
  size_t n_band_t, n_band_v;
  struct tb_an_window band_t[REP_MAX_WINDOWS];
  struct rep_speed_band band_v[REP_MAX_WINDOWS];
  size_t n_shift;
  struct tb_an_window shift[REP_MAX_WINDOWS]; /* t0: shift start, t1: end of its window */
  size_t n_shift_range;
  struct tb_an_window shift_range[REP_MAX_WINDOWS]; /* detected shifts are kept in these */
  double step_time_s;                               /* NAN: find the target step */

  /* thresholds */
  double max_load_dev, max_slope_dev, max_shift_kmh, max_shift_settle_s, max_settle_s, max_resp_s,
      max_unresolved, max_band_time_dev, max_band_accel_dev;
  double max_rate_dev; /* sample count against duration × rate (real-time runs) */
  /* analysis settings */
  double fit_window_s, min_accel, min_band_s, shift_tol_kmh, shift_window_s, step_min_rad_s,
      step_window_s, resp_fit_window_s, resp_tol, event_delta, resp_max_s, hist_bin_s;

  /* the torque command (issue 14): limit, share of cycles at it, chatter above fc */
  double command_limit_nm, max_command_limit_share, max_chatter_nm, command_skip_s, command_fc_hz;
  bool command_verdict_fail; /* --command-verdict fail: a command over its limits fails */
  /* the simulator's truth: load deviation and reference-vehicle speed error (fractions) */
  double max_truth_load_dev, max_truth_speed_dev;
  double truth_horizon_s; /* the reference vehicle restarts from the true state this often */
  double truth_skip_s;    /* the speed error counts after this (the run's start) */
};

/** One recorded run: its runs row, both sides' samples on station time (tb_store_series,
 * t_s = seq / control rate) and the vehicle's. */
struct rep_run {
  char run_id[64];
  struct tb_store_run info; /* scenario, vehicle, end command, parameters (NAN when none) */
  bool lockstep[2];         /* every sample has wake-up latency 0: the station ran lock-step */
  double rate_hz[2];        /* from status, NAN when none */
  uint64_t gap_rows[2];     /* rows of the gaps table */
  struct tb_store_series side[2];
  struct tb_store_series veh; /* both sides joined on seq (speeds averaged, torques summed);
                                 a copy of one side if only one */
  double *veh_torque_side[2]; /* each side's measured torque at veh's cycles, for plots */
  int n_sides;
  struct tb_store_truth truth;      /* simulator_truth rows around the run (n = 0: none) */
  char *params_json, *profile_json; /* the run's, for the truth's reference vehicle */
  int64_t ended_realtime_ns;        /* its STOP's issue time, -1 when unknown */
};

/** The truthful figures (truth.c, docs/report.md "The simulator's truth"). */
struct rep_truth {
  bool evaluated, pass;
  char reason[160]; /* why not evaluated */
  size_t rows;      /* truth rows read around the run */
  int64_t c0_steps; /* simulator step of the run's cycle 0 */
  double t_end_s;   /* the run's end on station time (its STOP) */
  double align_rms_rad_s;
  char window_name[48];
  struct tb_an_window window;
  double inertia_kgm2, alpha_rad_s2, drive_nm, shaft_nm, road_nm, theoretical_nm;
  double load_deviation; /* (T_drive,true − T_th) / |T_th| */
  double work_drive_j, work_road_j, energy_deviation;
  double speed_rms_rad_s, speed_mean_rad_s, speed_max_rad_s, speed_error_rms; /* fraction */
};

struct rep_command_side {
  bool evaluated;
  uint64_t judged, at_limit;
  double limit_share, chatter_nm, rms_nm;
};

/** The torque command judged (command.c): worst side. */
struct rep_command {
  bool evaluated, pass;
  struct rep_command_side side[2];
  double limit_share, chatter_nm;
};

enum rep_state { REP_NOT_RUN = 0, REP_DONE, REP_SKIPPED };

struct rep_results {
  bool pass;
  char note[160];                                  /* e.g. only one side recorded */
  double inertia_kgm2, radius_m, slip, left_share; /* in force for the analyses */
  struct tb_an_sampling sampling[2];
  bool sampling_ok[2], sampling_pass;
  bool sampling_lockstep[2]; /* a lock-step run: the rate is not judged */
  struct tb_an_sides sides;  /* the two stations on one vehicle (issue 16, sides.c) */
  bool sides_checked;        /* both sides recorded and compared */
  struct tb_an_tracking tracking;
  double kmh_per_rad_s;

  enum rep_state state[REP_N_ANALYSES];
  char reason[REP_N_ANALYSES][160];
  bool an_pass[REP_N_ANALYSES];

  struct tb_an_window load_w;
  struct tb_an_load load, load_side[2];
  bool load_side_ok[2];

  size_t n_slope;
  struct tb_an_window slope_w[REP_MAX_WINDOWS];
  struct tb_an_slope slope[REP_MAX_WINDOWS], slope_total;

  size_t n_bands;
  struct tb_an_band band[REP_MAX_WINDOWS];
  double band_expected_time[REP_MAX_WINDOWS], band_expected_accel[REP_MAX_WINDOWS];

  size_t n_shifts;
  struct tb_an_shift shift[REP_MAX_WINDOWS];
  struct tb_an_window shift_w[REP_MAX_WINDOWS];
  double shift_max_kmh, shift_max_settle_s;

  bool have_step;
  double step_t_s, step_size, step_final, step_settle_s, step_respond_s, step_settle_cfr_s;
  bool step_settled;
  struct tb_an_resp cont;
  double accel_err_rms; /* RMS of α_r − α_t over the run: differentiator noise + errors */
  uint32_t hist[REP_HIST_BINS];
  double hist_bin_s;

  struct rep_truth truth;
  struct rep_command command;
};

/* options.c */
/* Whether the numeric option NAME ("max-load-error-pct") was given on the command line. */
bool rep_opts_given(const struct rep_opts *o, const char *name);
void rep_opts_defaults(struct rep_opts *o);
/* Parses argv; returns 0 to go on, 1 after --help or --version (exit 0), -1 on bad usage
 * (printed). */
int rep_opts_parse(struct rep_opts *o, int argc, char **argv);
void rep_usage(FILE *f);
/* Takes windows and thresholds from the scenario's report: section for run_id; the
 * command line keeps precedence. Returns 0 or -1 (message printed). */
int rep_scenario_apply(struct rep_opts *o, const char *run_id);

/* rundata.c: returns 0, or -1 with the reason in err */
int rep_run_load(struct rep_run *r, const char *db_path, const char *run_id, char *err, size_t len);
void rep_run_free(struct rep_run *r);
void rep_series_view(const struct tb_store_series *s, struct tb_an_series *v);
/* The runs of a database, oldest first, as text or JSON. 0, or -1 with the reason in err. */
int rep_list_runs(const char *db_path, bool json, FILE *out, char *err, size_t len);

/* analyze.c: returns 0, or -1 on bad input (message in err) */
int rep_analyze(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res,
                char *err, size_t len);

/* truth.c: the truth rows and the run's parameters (0, or -1 with the reason in err); the
 * truthful figures; rep_truth_free is called by rep_run_free */
int rep_truth_load(tb_store *st, struct rep_run *r, char *err, size_t len);
void rep_truth_free(struct rep_run *r);
void rep_truth_analyze(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res);

/* command.c */
void rep_command_analyze(const struct rep_opts *o, const struct rep_run *r,
                         struct rep_results *res);

/* output.c */
void rep_print_text(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res);
void rep_print_json(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res);
const char *rep_analysis_name(enum rep_analysis a);

/* plot.c: data and gnuplot script in dir, then gnuplot; 0 or -1 (message in err) */
int rep_plot(const char *dir, const struct rep_run *r, const struct rep_results *res, char *err,
             size_t len);

#endif
