/* SPDX-License-Identifier: Apache-2.0 */
/* tb_calib_procs: the calibration procedures on the in-process rig (tb_calib_rig): the
 * two-torque inertia measurement (standard flywheel, basic inertia, electrical inertia;
 * paper §4.2-4.3, Fig. 15) and the response-time tests (§4.4). They run on simulated time
 * and allocate the rig's records; not for the control cycle. */
#ifndef TB_CALIB_PROCS_H
#define TB_CALIB_PROCS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/analysis.h"
#include "tb/calib.h"
#include "tb/station_file.h"

enum tb_cal_proc_kind { TB_CAL_PROC_STANDARD, TB_CAL_PROC_BASIC, TB_CAL_PROC_ELECTRICAL };

struct tb_cal_proc_cfg {
  enum tb_cal_proc_kind kind;
  const char *bench;
  double rate_hz;
  const struct tb_stc_settings *station; /* the stations' settings (tb/station_file.h) */
  double w_lo_rad_s, w_hi_rad_s;
  double torque1_nm, torque2_nm;
  double inertia_setpoint_kgm2; /* electrical: the right station's set point */
  double reference_kgm2;        /* what J_s is compared with (NAN: none) */
  bool coast;                   /* coast down after the second phase: deceleration check */
  double decel_tol_rel;
  double max_time_s;             /* simulated time limit of each phase */
  double plate_kgm2, gear_ratio; /* flywheel overrides (NAN: the bench file's) */
  enum tb_cal_means means;       /* for the result j (j_time is always the paper's) */
  bool aba; /* stages T1, T2, T1 again: phase 1 is the mean of both T1 runs, which cancels
               a resistance drifting linearly in time (the paper: T1, T2) */
};

struct tb_cal_proc_result {
  struct tb_cal_phase p1, p2;
  struct tb_cal_phase p1a, p1b; /* with aba: the two T1 runs p1 is the mean of */
  struct tb_cal_inertia j;      /* on the chosen means */
  struct tb_cal_inertia j_time; /* on the paper's time means, for comparison */
  bool decel_done;
  struct tb_cal_decel decel;
  double sim_time_s;
  double true_kgm2; /* the rig's true value: flywheel J_plates ratio², right bench inertia */
};

/**
 * Run one two-torque procedure: T1 up through the speed window, brake back, T2 up, then
 * (coast) coast down; res gets both phases, J on the chosen means and on the paper's time
 * means, and the rig's true value. Allocates (the rig). @return TB_OK, or TB_EINVAL /
 * TB_ENOMEM / a rig error with the reason in err (err_len bytes).
 */
int tb_cal_proc_two_torque(const struct tb_cal_proc_cfg *c, struct tb_cal_proc_result *res,
                           char *err, size_t err_len);

struct tb_cal_resp_cfg {
  const char *bench;
  double rate_hz;
  const struct tb_stc_settings *station; /* the stations' settings */
  double inertia_setpoint_kgm2;
  double torque1_nm, torque2_nm; /* step test: before and after the step */
  double spectrum_lo_nm, spectrum_hi_nm, spectrum_hold_s, spectrum_duration_s;
  uint64_t seed;
  double fit_window_s;        /* differentiator window for α_r */
  struct tb_an_resp_cfg cont; /* continuous test settings */
  const char *csv_path;       /* per-sample data of the continuous test (may be NULL) */
};

#define TB_CAL_RESP_BINS 20

struct tb_cal_resp_result {
  double step_t_s, step_accel_before, step_accel_after;
  double settle_cfr_s; /* α_r within ±10 % of its final value (40 CFR 1066.245) */
  int settle_cfr_ret;
  double respond_s;      /* first departure of α_r by the band */
  double settle_track_s; /* |α_r − α_t| within 10 % of the step of α_t */
  int settle_track_ret;
  struct tb_an_resp cont;
  uint32_t hist[TB_CAL_RESP_BINS];
  double accel_error_rms; /* RMS of α_r − α_t in the continuous test */
};

/**
 * Run the response-time tests: a torque step (settling by 40 CFR 1066.245 and by tracking)
 * and the continuous band-limited test (mean and maximum response time, histogram).
 * Allocates (the rig). @return TB_OK or an error with the reason in err.
 */
int tb_cal_proc_response(const struct tb_cal_resp_cfg *c, struct tb_cal_resp_result *res, char *err,
                         size_t err_len);

#endif
