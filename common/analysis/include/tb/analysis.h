/* SPDX-License-Identifier: Apache-2.0 */
/* tb_an: I/O-free run analysis over sample arrays (paper §4.4, §5.1-5.4): slopes, windows,
 * load-simulation error, slope test, acceleration bands, gear shifts, response time. */
#ifndef TB_ANALYSIS_H
#define TB_ANALYSIS_H

/*
 * Everything here takes arrays that the caller owns and writes results into structs or
 * buffers that the caller owns. Nothing allocates, nothing does I/O, nothing keeps state
 * between calls; every function is safe to call from any thread on distinct outputs. The
 * functions are O(n) (one or two passes) unless stated, so they may be called in a
 * calibration loop, but they are offline analyses: none is meant for a control cycle.
 *
 * Time arrays are in seconds, strictly increasing. Sign conventions are those of
 * docs/vehicle.md: speeds and driving torques positive forwards, road torque positive
 * when it opposes forward motion, so that a steady run has T_drive = J_e α + T_road.
 *
 * Return codes: TB_OK, TB_EINVAL (NULL pointer, n too small, bad parameter),
 * TB_ENOENT (a window holds too few samples), TB_ENOSPC (an output buffer is full; what
 * fits is written and the count says how many were found in all), TB_ERANGE (a relative
 * error whose reference is 0), TB_ETIMEDOUT (a response that had not settled by the end).
 */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** 1 m/s in km/h. */
#define TB_AN_KMH_PER_M_S 3.6

/** A time window [t0_s, t1_s] (both ends included). */
struct tb_an_window {
  double t0_s;
  double t1_s;
};

/**
 * One station's samples, or the whole vehicle's (speeds averaged over the two sides,
 * torques summed), as parallel arrays of n entries. Only the arrays a function names must
 * be non-NULL.
 */
struct tb_an_series {
  size_t n;
  const double *t_s;                 /**< time since run start, s, increasing */
  const double *speed_rad_s;         /**< measured sprocket speed ω_r */
  const double *target_speed_rad_s;  /**< vehicle-model speed ω_em */
  const double *target_accel_rad_s2; /**< vehicle-model acceleration α_t */
  const double *torque_meas_nm;      /**< measured driving torque (torque meter) */
  const double *road_torque_nm;      /**< road resistance torque T = T_f + T_s + T_w */
  const double *distance_m;          /**< distance travelled, non-decreasing */
};

/* ---- least squares and windows -------------------------------------------------------- */

/** A fitted line y = intercept + slope·(x − x_ref). */
struct tb_an_line {
  double slope;     /**< dy/dx, e.g. rad/s² for speed over time */
  double intercept; /**< y at x_ref */
  double x_ref;     /**< the mean of x (the fit is centred there for accuracy) */
  double rms_resid; /**< root-mean-square residual, units of y */
  size_t n;         /**< points used */
};

/**
 * Ordinary least-squares line through (x[i], y[i]), i in [i0, i1):
 * slope = Σ(x−x̄)(y−ȳ) / Σ(x−x̄)². Two passes (centred sums), so a 1000 s run at 5 kHz
 * loses no digits. Used for every "acceleration of a window" (§5.1 Table 1, §5.2 α).
 * @return TB_OK, TB_EINVAL (NULL, i1 − i0 < 2 or all x equal).
 */
TB_MUST_CHECK int tb_an_lsq_line(const double *x, const double *y, size_t i0, size_t i1,
                                 struct tb_an_line *out);

/**
 * The index range [*i0, *i1) of the samples with t0_s <= t[i] <= t1_s (binary search,
 * O(log n)). @return TB_OK, TB_EINVAL (NULL, t1_s < t0_s), TB_ENOENT (empty range).
 */
TB_MUST_CHECK int tb_an_window_index(const double *t_s, size_t n, struct tb_an_window w, size_t *i0,
                                     size_t *i1);

/**
 * The time window in which the distance goes from d0_m to d1_m: t0 is the time of the
 * first sample with distance >= d0_m, t1 that of the last sample with distance <= d1_m.
 * @return TB_OK, TB_EINVAL (NULL, d1_m < d0_m), TB_ENOENT (the run never covers it).
 */
TB_MUST_CHECK int tb_an_window_by_distance(const double *t_s, const double *distance_m, size_t n,
                                           double d0_m, double d1_m, struct tb_an_window *out);

/**
 * The window in which y rises from y_lo to y_hi (an acceleration band given by speeds, as
 * Table 2's "minimum" and "maximum speed"): t1 is the first sample with y >= y_hi, t0 the
 * last sample before it with y <= y_lo. Search starts at t_from_s (to find later bands).
 * @return TB_OK, TB_EINVAL (NULL, y_hi <= y_lo), TB_ENOENT (never reached).
 */
TB_MUST_CHECK int tb_an_window_by_rise(const double *t_s, const double *y, size_t n,
                                       double t_from_s, double y_lo, double y_hi,
                                       struct tb_an_window *out);

/**
 * Local derivative dy/dt at every sample: the least-squares slope over the samples with
 * |t[j] − t[i]| <= window_s / 2 (centred; a first-order Savitzky-Golay differentiator
 * on uneven time). It has no phase lag on ramps and its noise gain for white noise of
 * std σ at rate f is about σ·sqrt(12 / (f·window_s³)). Near the ends the window is cut
 * to what exists. This is the measured-acceleration estimate α_r used by the response
 * time (§4.4) and the band detector. out may not alias t or y. O(n) with running sums.
 * @return TB_OK, TB_EINVAL (NULL, n < 2, window_s <= 0).
 */
TB_MUST_CHECK int tb_an_derivative(const double *t_s, const double *y, size_t n, double window_s,
                                   double *out);

/** Settings for tb_an_detect_accel(). */
struct tb_an_detect_cfg {
  double fit_window_s;   /**< window of the local slope (tb_an_derivative), > 0 */
  double min_accel;      /**< a stretch is accelerating while the slope exceeds this, > 0 */
  double min_duration_s; /**< shorter stretches are dropped, >= 0 */
  double steady_tol_rel; /**< 0: whole stretches; > 0: keep only the longest part whose
                              local slope is within ±tol·a of the stretch's level a */
};

/**
 * Accelerating stretches of y(t) (e.g. the vehicle speed): maximal runs of samples whose
 * local slope exceeds min_accel. The level a of a stretch is the mean local slope of its
 * samples at or above the stretch's mean; each edge is then moved to where the local
 * slope crosses a/2, which for a ramp between constant stretches is the ramp's corner
 * (the centred slope is exactly a/2 there). With steady_tol_rel > 0 the stretch is cut to
 * its longest part with |slope − a| <= tol·a ("steady acceleration", §4.4 / Table 1).
 * slope_buf: n doubles of caller scratch (the local slope is left there).
 * @param count set to the number of stretches found (may exceed cap: TB_ENOSPC)
 */
TB_MUST_CHECK int tb_an_detect_accel(const double *t_s, const double *y, size_t n,
                                     const struct tb_an_detect_cfg *cfg, double *slope_buf,
                                     struct tb_an_window *out, size_t cap, size_t *count);

/* ---- load simulation error (§5.1 Table 1, §5.2) ---------------------------------------- */

/** Load test result in one window, for the vehicle or one side. */
struct tb_an_load {
  double accel_rad_s2;          /**< ᾱ: mean α of the measured sprocket speed (Δω/Δt) */
  double accel_lsq_rad_s2;      /**< LSQ slope of the same speed: ᾱ when α is uniform */
  double inertia_kgm2;          /**< J used (whole vehicle's J_e, or one side's share) */
  double inertia_torque_nm;     /**< J α */
  double road_torque_nm;        /**< mean road resistance torque */
  double theoretical_torque_nm; /**< T_th = J α + mean road torque */
  double measured_torque_nm;    /**< mean measured driving torque */
  double deviation;             /**< |T_meas − T_th| / |T_th| (a fraction; Table 1 in %) */
  size_t n;                     /**< samples in the window */
};

/**
 * Load-simulation error in window w (paper §5.2: T = J α + T_road, 2723.6·0.63 + 4204 =
 * 5928.03 Nm against a measured 5957.2 Nm, 0.49 %; Table 1). Needs t_s, speed_rad_s,
 * torque_meas_nm, road_torque_nm. For the paper's form pass the vehicle series (torques
 * summed over the sides) and the whole J_e; per side pass the side's series and its share.
 * The torques are means over w and α is the mean α over w, Δω/Δt between the window's
 * edges (ω at each edge from an LSQ line through the edge's 5 % of the samples), so T_th is
 * the mean of J α + T_road for any α(t); the LSQ slope, equal to it under the paper's uniform
 * acceleration, weights the middle of w and is given for comparison. Does not allocate.
 * @return TB_OK, TB_EINVAL (NULL, inertia <= 0), TB_ENOENT (< 2 samples in w),
 *         TB_ERANGE (T_th is 0, so no relative deviation).
 */
TB_MUST_CHECK int tb_an_load_test(const struct tb_an_series *s, double inertia_kgm2,
                                  struct tb_an_window w, struct tb_an_load *out);

/* ---- slope test (§5.3) ----------------------------------------------------------------- */

/** Slope test result over one window, or the total over all windows. */
struct tb_an_slope {
  double road_torque_nm;     /**< mean road resistance torque (slope + rolling + air) */
  double measured_torque_nm; /**< mean measured load (driving torque) */
  double inertia_torque_nm;  /**< J_e ᾱ, ᾱ = Δω/Δt over the window (total: weighted mean) */
  double deviation;          /**< paper form |T_meas − T_road| / |T_road| */
  double deviation_inertia;  /**< |T_meas − (T_road + J α)| / |T_road + J α| */
  double duration_s;         /**< window length (sum for the total) */
  size_t n;
};

/**
 * Slope test (§5.3: average road resistance 11 528 Nm against an average load of
 * 11 573 Nm, 0.39 %). For each window the means are taken; the total weights each
 * window's means by its duration (the paper averages over "five simulated areas"). The
 * paper's form compares the load with the road torque alone, which holds only at steady
 * speed; deviation_inertia compares it with T_road + J_e α, the load the bench should
 * produce while the speed changes; ᾱ is Δω/Δt between the means of the window's first and
 * last 1 % of samples, the mean of α for any shape of α(t) (the driving torque may ramp
 * inside a window, where an LSQ slope would be wrong).
 * Needs t_s, speed_rad_s, torque_meas_nm, road_torque_nm of the vehicle series.
 * @param per_window n_windows results (may be NULL)
 * @return TB_OK, TB_EINVAL, TB_ENOENT (a window with < 2 samples), TB_ERANGE (zero road torque).
 */
TB_MUST_CHECK int tb_an_slope_test(const struct tb_an_series *s, double inertia_kgm2,
                                   const struct tb_an_window *windows, size_t n_windows,
                                   struct tb_an_slope *per_window, struct tb_an_slope *total);

/* ---- acceleration bands (§5.4 Table 2) ------------------------------------------------- */

/** One row of Table 2. */
struct tb_an_band {
  struct tb_an_window window;
  double min_speed_kmh;  /**< minimum vehicle speed v = ω R (1 − δ) in the window */
  double max_speed_kmh;  /**< maximum vehicle speed */
  double accel_time_s;   /**< t1 − t0 */
  double avg_accel_m_s2; /**< (v_max − v_min) / accel_time, as Table 2 */
  double lsq_accel_m_s2; /**< LSQ slope of v over the window, for comparison */
};

/**
 * Table 2 row for window w from the vehicle speed series (t_s, speed_rad_s): v = ω R (1−δ)
 * (paper eq. 5), row 1 of Table 2 is 3.32 → 9.08 km/h in 5.15 s, 0.31 m/s².
 * @return TB_OK, TB_EINVAL (NULL, radius <= 0, slip outside 0..<1), TB_ENOENT.
 */
TB_MUST_CHECK int tb_an_band(const struct tb_an_series *s, double sprocket_radius_m,
                             double slip_ratio, struct tb_an_window w, struct tb_an_band *out);

/* ---- gear shifts (§5.2) ---------------------------------------------------------------- */

/** Speed tracking during and after one shift. */
struct tb_an_shift {
  double t_shift_s;       /**< start of the shift */
  double max_error_kmh;   /**< max |v_target − v_meas| in [t_shift, t_end] */
  double t_max_error_s;   /**< when it occurred */
  double converge_time_s; /**< from t_shift until |error| stays <= tol to t_end */
  bool converged;         /**< false: still above tol at t_end */
};

/**
 * Maximum speed error of one gear shift and its convergence (§5.2: "the maximum speed
 * error is controlled within 2 km/h ... the speed error converges rapidly"). Error e =
 * (ω_em − ω_r)·R(1−δ)·3.6 in km/h over [t_shift_s, t_end_s]; converge_time is the time
 * from t_shift to the first sample after which |e| <= tol_kmh up to t_end (0 if |e| never
 * exceeds tol). Needs t_s, speed_rad_s, target_speed_rad_s.
 * @return TB_OK, TB_EINVAL, TB_ENOENT.
 */
TB_MUST_CHECK int tb_an_gear_shift(const struct tb_an_series *s, double sprocket_radius_m,
                                   double slip_ratio, double t_shift_s, double t_end_s,
                                   double tol_kmh, struct tb_an_shift *out);

/**
 * Gear shift starts from the target acceleration: a shift releases the power, so α_t
 * falls from above +accel_on to below −decel_threshold (§5.2, Figure 29c). Each such fall
 * is reported at the first sample below −decel_threshold; a new one needs α_t back above
 * accel_on first and at least min_gap_s after the last.
 * @param count set to the number found (may exceed cap: TB_ENOSPC)
 */
TB_MUST_CHECK int tb_an_detect_shifts(const double *t_s, const double *target_accel_rad_s2,
                                      size_t n, double accel_on, double decel_threshold,
                                      double min_gap_s, double *t_out, size_t cap, size_t *count);

/* ---- response time (§4.4, 40 CFR 1066.245) --------------------------------------------- */

/**
 * Settling time of y after a step at t_step_s: the time from t_step_s to the first sample
 * after which |y − y_final| <= band up to the last sample (n), with band =
 * max(band_rel·|y_final|, band_abs). With band_rel = 0.1 and band_abs = 0 this is the
 * settling response time t_s of 40 CFR 1066.245 (no result more than 10 % above or below
 * the final equilibrium value; < 100 ms required); the paper's step test (§4.4: step at
 * 20.950 s, stable at 21.022 s, 72 ms) uses the same rule on the measured acceleration.
 * @param t_respond_s set to the delay until |y − y(t_step)| first exceeds band (may be NULL;
 *        the paper's 2 ms "starts to respond")
 *        or NAN when it never does
 * @return TB_OK, TB_EINVAL, TB_ENOENT (no sample at or after t_step), TB_ERANGE (band is 0),
 *         TB_ETIMEDOUT (still outside the band at the last sample; *t_settle_s is then the
 *         time to that sample).
 */
TB_MUST_CHECK int tb_an_settling_time(const double *t_s, const double *y, size_t n, double t_step_s,
                                      double y_final, double band_rel, double band_abs,
                                      double *t_settle_s, double *t_respond_s);

/**
 * Mean of y over the last tail_s seconds of the samples (the "final equilibrium value").
 * @return TB_OK, TB_EINVAL, TB_ENOENT.
 */
TB_MUST_CHECK int tb_an_tail_mean(const double *t_s, const double *y, size_t n, double tail_s,
                                  double *out);

/**
 * The step of a target: the sample i >= 1 with the largest |y[i] − y[i−1]|; *t_step_s is
 * the time of sample i (the first sample that carries the new value) and *size is
 * y[i] − y[i−1] (may be NULL). @return TB_OK, TB_EINVAL (NULL, n < 2).
 */
TB_MUST_CHECK int tb_an_find_step(const double *t_s, const double *y, size_t n, double *t_step_s,
                                  double *size);

/** Settings for the continuous response-time test. */
struct tb_an_resp_cfg {
  double tol_rel;     /**< |α_r − α_t| / |α_r| below this ends an event; paper 0.01 */
  double event_delta; /**< an event starts where α_t moved by more than this, rad/s² */
  double min_accel;   /**< events with |α_t(t0)| below this are skipped, rad/s² */
  double max_time_s;  /**< an event not resolved within this is counted unresolved */
  double hist_bin_s;  /**< histogram bin width (Figure 27), > 0 */
};

/** One event of the continuous response-time test. */
struct tb_an_resp_event {
  double t0_s;          /**< event start */
  double target_rad_s2; /**< α_t(t0), held */
  double response_s;    /**< response time, NAN when unresolved or superseded */
  bool superseded;      /**< the target turned back before α_r reached it */
  bool truncated;       /**< the data ended before it was resolved or timed out */
};

/** Continuous response-time statistics. */
struct tb_an_resp {
  size_t events;     /**< events evaluated */
  size_t unresolved; /**< events that did not meet the tolerance within max_time_s */
  size_t superseded; /**< events whose target turned back first (not failures) */
  size_t truncated;  /**< events cut by the end of the data (not failures) */
  double mean_s;     /**< (1/m) Σ t_i over resolved events (paper: 25.40 ms) */
  double max_s;      /**< slowest resolved event (paper: 68 ms) */
};

/**
 * Continuous response time (§4.4, Figure 26): at each event time t0 (where the target
 * acceleration α_t has moved by more than event_delta since the last event) the target
 * α_t(t0) is held and the response time is the first τ >= 0 with |α_r(t0+τ) − α_t(t0)| <
 * tol·|α_r(t0+τ)|, or where α_r crosses α_t(t0) between two samples (the paper's logical
 * judgment at the sampling step Δt). α_r: measured acceleration from tb_an_derivative(),
 * α_t: target acceleration, both at t_s. A new event starts only after the last one ended.
 * When α_t(t0) is a peak, α_r (delayed, and smoothed by the differentiator) may never
 * reach it: once α_t has turned back towards α_r by more than event_delta the event is
 * counted as superseded (not resolved, not unresolved) and a new event starts there. On a
 * monotone ramp the target keeps moving away from α_r, so delayed events still resolve.
 * An event that the end of the data cuts short is counted as truncated.
 * @param events_out every evaluated event in order, resolved or not (may be NULL;
 *        cap_events entries, the rest are counted but not stored)
 * @param hist histogram of resolved times, hist[k] counts [k·bin, (k+1)·bin), the last
 *        bin also takes everything above (may be NULL with n_bins 0)
 * @return TB_OK, TB_EINVAL.
 */
TB_MUST_CHECK int tb_an_response_continuous(const double *t_s, const double *accel_meas_rad_s2,
                                            const double *accel_target_rad_s2, size_t n,
                                            const struct tb_an_resp_cfg *cfg,
                                            struct tb_an_resp_event *events_out, size_t cap_events,
                                            uint32_t *hist, size_t n_bins, struct tb_an_resp *out);

/* ---- tracking and sampling ------------------------------------------------------------- */

/** Statistics of e = ω_em − ω_r. */
struct tb_an_tracking {
  double mean_rad_s;
  double rms_rad_s;
  double max_abs_rad_s;
  double t_max_abs_s;
  size_t n;
};

/**
 * Tracking error of target against measured speed over [i0, i1) (whole run: 0, n).
 * Needs t_s, speed_rad_s, target_speed_rad_s. @return TB_OK, TB_EINVAL, TB_ENOENT.
 */
TB_MUST_CHECK int tb_an_tracking(const struct tb_an_series *s, size_t i0, size_t i1,
                                 struct tb_an_tracking *out);

/** Sample-rate and continuity check of one station's samples. */
struct tb_an_sampling {
  size_t count;           /**< samples present */
  double duration_s;      /**< last − first time */
  double expected;        /**< duration × rate + 1 */
  double rate_hz;         /**< measured (count − 1) / duration */
  uint64_t seq_missing;   /**< sequence numbers skipped */
  uint64_t seq_gaps;      /**< places where the sequence skips */
  uint64_t seq_disorder;  /**< sequence numbers not above the previous one */
  uint64_t time_disorder; /**< times not above the previous one */
  double max_interval_s;  /**< longest time between two samples */
};

/**
 * Sample count against duration × rate, and sequence continuity (the recorder's gap
 * rule: every cycle is numbered, no holes). seq and t_ns in stored order.
 * @param rate_hz nominal control rate, > 0
 * @return TB_OK, TB_EINVAL (NULL, n < 2, rate <= 0).
 */
TB_MUST_CHECK int tb_an_sampling(const uint64_t *seq, const int64_t *t_ns, size_t n, double rate_hz,
                                 struct tb_an_sampling *out);

/** Mean of y over [i0, i1). @return TB_OK, TB_EINVAL, TB_ENOENT (empty). */
TB_MUST_CHECK int tb_an_mean(const double *y, size_t i0, size_t i1, double *out);

/* ---------------------------------------------------------------- the two sides agree */

/**
 * Limits for tb_an_sides_agree. The distance limit is the larger of max_distance_m and
 * max_distance_rel × the distance travelled; the cycle limit the larger of max_cycles and
 * max_cycles_rel × the larger count.
 */
struct tb_an_sides_limits {
  double max_distance_m;   /**< default 1 m */
  double max_distance_rel; /**< default 0.02 */
  double max_cycles;       /**< default 100 (one lock-step grant) */
  double max_cycles_rel;   /**< default 0.01 */
};

/** Defaults (issue 16): 1 m or 2 %, 100 cycles or 1 %. */
void tb_an_sides_limits_default(struct tb_an_sides_limits *l);

/** How far apart the two stations' records of one run are. */
struct tb_an_sides {
  size_t cycles[2];          /**< samples of the left and the right side */
  size_t common;             /**< cycles (sequence numbers) present on both */
  double distance_end_m[2];  /**< each side's last distance */
  double worst_distance_m;   /**< largest |s_left − s_right| on the common cycles */
  uint64_t worst_seq;        /**< where */
  double travelled_m;        /**< largest distance from the start on either side */
  double allowed_distance_m; /**< the limit that applied */
  double allowed_cycles;     /**< the limit that applied to |cycles[0] − cycles[1]| */
  bool distance_ok, cycles_ok, agree;
};

/**
 * Do the left and the right station of a run describe one vehicle? Compares the distances
 * on the cycles present on both (sequence numbers increasing on each side) and the cycle
 * counts. A run whose halves diverged (issue 16: 244.9 m against 570.5 m, 187 792 against
 * 180 135 cycles) does not agree. No allocation.
 * @return TB_OK, TB_EINVAL (NULL) or TB_ENOENT (a side has no samples; out has the counts).
 */
TB_MUST_CHECK int tb_an_sides_agree(const uint64_t *seq_l, const double *dist_l, size_t n_l,
                                    const uint64_t *seq_r, const double *dist_r, size_t n_r,
                                    const struct tb_an_sides_limits *lim, struct tb_an_sides *out);

/**
 * Zero-phase low-pass: a 2nd-order Butterworth (bilinear, cut-off pre-warped) run forward
 * and backward over x (n values at dt_s), into y (n values; y may not alias x). The gain is
 * 1 / (1 + r^4), r = tan(pi f dt) / tan(pi fc dt), with no phase lag, so x - y holds what
 * lies above fc_hz: the command's chatter (tb-report, tb_robust). No allocation;
 * cycle-safe (but not causal: for recorded data).
 */
void tb_an_lowpass_zero_phase(const double *x, double *y, size_t n, double fc_hz, double dt_s);

#ifdef __cplusplus
}
#endif
#endif
