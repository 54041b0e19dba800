/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cal: I/O-free inertia calibration (paper §4, eq. 44-48): two-torque inertia, the
 * deceleration check, the electrical-inertia calibration table and its correction. */
#ifndef TB_CALIB_H
#define TB_CALIB_H

/*
 * Everything takes caller-owned arrays and writes caller-owned structs. Nothing allocates,
 * does I/O or keeps state; the functions are offline analyses (O(n)), not for the control
 * cycle, and are safe from any thread on distinct outputs. Units: s, rad/s, rad/s², N·m,
 * kg·m². Return codes: TB_OK, TB_EINVAL (NULL, bad parameter), TB_ENOENT (a window holds
 * too few samples or is never crossed), TB_ERANGE (a division by a zero difference, or a
 * requested inertia outside a table), TB_ENOSPC (table full).
 */

#include <stdbool.h>
#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Samples of one acceleration (or deceleration) phase, parallel arrays of n entries. */
struct tb_cal_series {
  size_t n;
  const double *t_s;         /**< time, increasing */
  const double *speed_rad_s; /**< measured speed of the calibrated shaft */
  const double *torque_nm;   /**< torque into the calibrated inertia (NULL for a coast) */
};

/** One phase through the speed window [w_lo, w_hi]. */
struct tb_cal_phase {
  double accel_rad_s2; /**< α: least-squares slope of speed over time in the window */
  double torque_nm;    /**< mean torque in the window (NAN without torque) */
  /* Speed-weighted means (weights α dt = dω): (1/Δω)∫T dω and (1/Δω)∫α dω. A resistance
   * that depends on the speed alone has the same speed-weighted mean in every phase over
   * the same window, so eq. 47 on these cancels it exactly, however curved ω(t) is; the
   * time means cancel only a constant resistance. NAN when not computed. */
  double accel_sw_rad_s2;
  double torque_sw_nm;
  double t0_s, t1_s; /**< first and last sample used */
  double rms_resid_rad_s;
  size_t n;
};

/** Differentiator window for the speed-weighted means (tb_an_derivative). */
#define TB_CAL_SW_WINDOW_S 0.2

/**
 * Fit one phase: the samples from the first one with speed >= w_lo (a rise; on a fall,
 * the first <= w_hi) up to the first beyond the other end (noise back over the entry edge
 * does not end it), α by tb_an_lsq_line over
 * them and the torque mean. The paper's "stage of steady speed rise (r1..r2) rpm" (§4.1).
 * With scratch (s->n doubles of caller memory) and a torque series, also the speed-weighted
 * means (α from tb_an_derivative over TB_CAL_SW_WINDOW_S); scratch NULL leaves them NAN.
 * @param decel true for a falling speed (coast down from above w_hi to below w_lo)
 * @return TB_OK, TB_EINVAL (NULL, w_hi <= w_lo), TB_ENOENT (never in the window, or < 3
 *         samples in it), TB_ERANGE (no net speed change for the weights).
 */
TB_MUST_CHECK int tb_cal_phase_fit(const struct tb_cal_series *s, double w_lo_rad_s,
                                   double w_hi_rad_s, bool decel, double *scratch,
                                   struct tb_cal_phase *out);

/** Which means eq. 47 uses. */
enum tb_cal_means {
  TB_CAL_TIME_MEANS = 0, /**< the paper's: LSQ α and the time mean of T */
  TB_CAL_SPEED_MEANS = 1 /**< speed-weighted means (exact for any resistance R(ω)) */
};

/** Two-torque inertia result (eq. 45-47). */
struct tb_cal_inertia {
  double inertia_kgm2;   /**< J_s = (T1 − T2) / (α1 − α2), eq. 47 */
  double resistance1_nm; /**< T_d1 = T1 − J_s α1 (eq. 45) */
  double resistance2_nm; /**< T_d2 = T2 − J_s α2 (eq. 46); equal to T_d1 by construction */
  double reference_kgm2; /**< the value it is compared with (NAN when none) */
  double deviation;      /**< J_s / reference − 1, a fraction (NAN when no reference) */
};

/**
 * J_s from two phases with different driving torques over the same speed window,
 * eq. 47, on the means chosen. reference_kgm2 (> 0, or NAN for none) gives the deviation.
 * The resistances are T_k − J_s α_k on the same means.
 * @return TB_OK, TB_EINVAL (NULL, the means not computed), TB_ERANGE (α1 = α2 or T1 = T2).
 */
TB_MUST_CHECK int tb_cal_two_torque(const struct tb_cal_phase *p1, const struct tb_cal_phase *p2,
                                    enum tb_cal_means means, double reference_kgm2,
                                    struct tb_cal_inertia *out);

/** Deceleration check (§4.1: decelerations 0.24, 0.23, 0.23 rad/s² at three intervals). */
struct tb_cal_decel {
  double accel_rad_s2[8]; /**< α of each interval (negative while coasting) */
  size_t n_intervals;
  double mean_rad_s2;
  double spread;        /**< (max − min) / |mean| of the interval decelerations */
  double resistance_nm; /**< −J α_mean: the resistance torque while coasting */
  bool steady;          /**< spread <= tol */
};

/**
 * Split the coast-down through [w_lo, w_hi] into n_intervals equal speed intervals and fit
 * α in each (tb_cal_phase_fit with decel). The resistance counts as steady (the paper's
 * condition for eq. 47) when the spread is at most tol_rel.
 * @param inertia_kgm2 J_s from tb_cal_two_torque, for the resistance torque (> 0)
 * @return TB_OK, TB_EINVAL (NULL, n_intervals 0 or > 8, bad numbers), TB_ENOENT.
 */
TB_MUST_CHECK int tb_cal_decel_check(const struct tb_cal_series *coast, double w_lo_rad_s,
                                     double w_hi_rad_s, size_t n_intervals, double inertia_kgm2,
                                     double tol_rel, struct tb_cal_decel *out);

/* ---- electrical inertia and the calibration table (§4.3, eq. 48, Fig. 24, §5.1) -------- */

/** Points a table holds at most. */
#define TB_CAL_TABLE_MAX 64

/** One calibration point: an inertia set point and what the bench simulated. */
struct tb_cal_point {
  double setpoint_kgm2; /**< inertia input to the station (total at its shaft, J_ba + J_a) */
  double measured_kgm2; /**< J_s measured by eq. 47 */
};

/**
 * An electrical-inertia calibration (the deviation curve of Fig. 24): points sorted by set
 * point, strictly increasing in both set point and measured value (a monotone curve).
 */
struct tb_cal_table {
  char id[32];               /**< calibration id (VehicleParams.calibration_id), 1..31 chars */
  double basic_inertia_kgm2; /**< J_ba used (eq. 48), >= 0 */
  size_t n;
  struct tb_cal_point pt[TB_CAL_TABLE_MAX];
};

/** Empty table with an id (copied, cut at 31 characters) and J_ba. */
void tb_cal_table_init(struct tb_cal_table *t, const char *id, double basic_inertia_kgm2);

/**
 * Insert a point in set-point order. @return TB_OK, TB_EINVAL (NULL, values <= 0 or not
 * finite, a set point already present), TB_ENOSPC (full), TB_ERANGE (the curve would not be
 * increasing: a measured value not between its neighbours').
 */
TB_MUST_CHECK int tb_cal_table_add(struct tb_cal_table *t, double setpoint_kgm2,
                                   double measured_kgm2);

/** Check a whole table (as read from a file): ordering, values. @return TB_OK, TB_EINVAL. */
TB_MUST_CHECK int tb_cal_table_check(const struct tb_cal_table *t);

/**
 * Deviation of the electrical inertia at point i: (J_s − J_ba) / (set point − J_ba) − 1,
 * eq. 48 (J_a = J_s − J_ba). @return TB_OK, TB_EINVAL (i out of range, set point <= J_ba).
 */
TB_MUST_CHECK int tb_cal_table_deviation(const struct tb_cal_table *t, size_t i, double *deviation);

/**
 * The simulated inertia for an input set point: linear interpolation of measured against
 * set point. @return TB_OK, TB_EINVAL, TB_ERANGE (outside [first, last] set point).
 */
TB_MUST_CHECK int tb_cal_table_simulated(const struct tb_cal_table *t, double setpoint_kgm2,
                                         double *simulated_kgm2);

/**
 * Correction (§5.1, Table 1: 2723.6 requested gives an input of 2703.05): the set point x
 * whose simulated inertia is the requested one, by inverse linear interpolation of the
 * monotone curve. With one point the relative error of that point is used (x = requested ·
 * set point / measured). @return TB_OK, TB_EINVAL (NULL, empty table, requested <= 0),
 * TB_ERANGE (requested outside the measured range of a table of two or more points).
 */
TB_MUST_CHECK int tb_cal_table_correct(const struct tb_cal_table *t, double requested_kgm2,
                                       double *input_kgm2);

#ifdef __cplusplus
}
#endif
#endif
