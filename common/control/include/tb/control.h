/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ctl: discrete control blocks and the 2-DOF speed loop (PI + disturbance observer) of a load
 * station. */
#ifndef TB_CONTROL_H
#define TB_CONTROL_H

#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Everything here is free of I/O and keeps its state in caller memory. Nothing allocates.
 * *_init functions precompute (matrix inversions, exponentials) and are not meant for the
 * control cycle; *_step and *_reset are cycle-safe (bounded time, no allocation, no I/O).
 * Times are seconds, speeds rad/s, torques N·m, all on the sprocket side of the station.
 */

/** Largest transfer-function order (degree of the denominator) supported. */
#define TB_CTL_MAX_ORDER 6

/* ---------------------------------------------------------------------------------------
 * Continuous transfer functions H(s) = num(s) / den(s), coefficients in ascending powers
 * of s: num[0] + num[1] s + ... The blocks require deg num <= deg den (proper).
 */
struct tb_ctl_tf {
  unsigned n_num;                   /**< number of numerator coefficients, 1..MAX_ORDER+1 */
  unsigned n_den;                   /**< number of denominator coefficients, 1..MAX_ORDER+1 */
  double num[TB_CTL_MAX_ORDER + 1]; /**< num[i] multiplies s^i */
  double den[TB_CTL_MAX_ORDER + 1]; /**< den[i] multiplies s^i; den[n_den-1] != 0 */
};

/**
 * Set *tf from coefficient arrays (ascending powers). Trailing zero coefficients are
 * dropped. Does not allocate.
 * @return TB_OK, or TB_EINVAL (NULL, empty, too long, non-finite, zero denominator or
 *         improper: deg num > deg den).
 */
TB_MUST_CHECK int tb_ctl_tf_set(struct tb_ctl_tf *tf, const double *num, unsigned n_num,
                                const double *den, unsigned n_den);

/**
 * *out = a · b (series connection). Does not allocate.
 * @return TB_OK or TB_EINVAL (NULL, or the product's order exceeds TB_CTL_MAX_ORDER).
 */
TB_MUST_CHECK int tb_ctl_tf_series(struct tb_ctl_tf *out, const struct tb_ctl_tf *a,
                                   const struct tb_ctl_tf *b);

/**
 * Binomial low-pass 1 / (tau_s·s + 1)^order, unity DC gain: the realisable DOB filter Q.
 * @return TB_OK or TB_EINVAL (order 1..TB_CTL_MAX_ORDER, tau_s > 0 finite).
 */
TB_MUST_CHECK int tb_ctl_tf_binomial(struct tb_ctl_tf *tf, unsigned order, double tau_s);

/** Frequency response H(jw) at w_rad_s: magnitude and phase (rad). Does not allocate. */
void tb_ctl_tf_freq(const struct tb_ctl_tf *tf, double w_rad_s, double *mag, double *phase_rad);

/* ---------------------------------------------------------------------------------------
 * Discrete block x[k+1] = Φ x[k] + Γ u[k], y[k] = C x[k] + D u[k], made from a
 * continuous tf by Tustin (optionally pre-warped) or zero-order hold.
 */
struct tb_ctl_dss {
  unsigned n;
  double phi[TB_CTL_MAX_ORDER][TB_CTL_MAX_ORDER];
  double gam[TB_CTL_MAX_ORDER];
  double c[TB_CTL_MAX_ORDER];
  double d;
  double xss[TB_CTL_MAX_ORDER]; /**< steady state per unit constant input */
  int has_ss;                   /**< 1 if (I − Φ) is invertible (no pole at z = 1) */
  double x[TB_CTL_MAX_ORDER];   /**< state */
};

/**
 * Tustin (bilinear) discretisation, s = k (z − 1)/(z + 1) with k = 2/dt_s, or with
 * pre-warping at prewarp_rad_s > 0: k = w / tan(w dt_s / 2), so that the discrete
 * frequency response equals the continuous one exactly at that frequency. State zeroed.
 * @return TB_OK, or TB_EINVAL (bad tf, dt_s <= 0, prewarp at or beyond Nyquist, or
 *         1 − A/k singular).
 */
TB_MUST_CHECK int tb_ctl_dss_init_tustin(struct tb_ctl_dss *blk, const struct tb_ctl_tf *tf,
                                         double dt_s, double prewarp_rad_s);

/**
 * Zero-order-hold discretisation: Φ = e^{A dt}, Γ = ∫₀^dt e^{Aτ} dτ B (exact for a
 * piecewise-constant input). State zeroed.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_ctl_dss_init_zoh(struct tb_ctl_dss *blk, const struct tb_ctl_tf *tf,
                                      double dt_s);

/** One sample: returns y[k] = C x + D u and advances x. Cycle-safe. */
double tb_ctl_dss_step(struct tb_ctl_dss *blk, double u);

/** y[k] = C x + D u for an input u, without advancing x. Cycle-safe. */
double tb_ctl_dss_output(const struct tb_ctl_dss *blk, double u);

/** Put the block at its steady state for a constant input u (zero state if it has a pole
 * at z = 1). Cycle-safe. */
void tb_ctl_dss_reset(struct tb_ctl_dss *blk, double u);

/* ---------------------------------------------------------------------------------------
 * PI controller u = kp e + ki ∫e dt with output limits and anti-windup by conditional
 * integration: the integrator does not move in the direction that deepens saturation.
 * The integral is advanced by backward Euler (I += ki e dt before the output is formed).
 */
struct tb_ctl_pi_cfg {
  double kp;    /**< proportional gain, >= 0, finite (output unit per error unit) */
  double ki;    /**< integral gain, >= 0, finite (output unit per error unit per s) */
  double u_min; /**< lower output limit, < u_max (may be -INFINITY) */
  double u_max; /**< upper output limit (may be +INFINITY) */
};

struct tb_ctl_pi {
  struct tb_ctl_pi_cfg cfg;
  double integ; /**< integrator state, output units */
};

/** Validate cfg and zero the integrator. @return TB_OK or TB_EINVAL. */
TB_MUST_CHECK int tb_ctl_pi_init(struct tb_ctl_pi *pi, const struct tb_ctl_pi_cfg *cfg);

/**
 * One step with error err over dt_s (> 0). *saturated (may be NULL) is set to -1, 0 or
 * +1 for the lower limit, none, the upper limit. Returns the limited output. Cycle-safe.
 */
double tb_ctl_pi_step(struct tb_ctl_pi *pi, double err, double dt_s, int *saturated);

/** Set the integrator so that the output is u with zero error (bumpless transfer). */
void tb_ctl_pi_reset(struct tb_ctl_pi *pi, double u);

/* ---------------------------------------------------------------------------------------
 * Rate limiter: the output moves towards the input by at most rate_max · dt per step.
 */
struct tb_ctl_rate {
  double rate_max; /**< > 0, output unit per second (INFINITY: no limit) */
  double y;        /**< last output */
};

/** @return TB_OK or TB_EINVAL (rate_max not > 0). Output starts at y0. */
TB_MUST_CHECK int tb_ctl_rate_init(struct tb_ctl_rate *r, double rate_max, double y0);

/** One step; *limited (may be NULL) set to 1 when the rate limit acted. Cycle-safe. */
double tb_ctl_rate_step(struct tb_ctl_rate *r, double u, double dt_s, int *limited);

/* ---------------------------------------------------------------------------------------
 * Nominal station model (paper eq. 39-41, torque-input form, sprocket side):
 *   motor  T_m = gain · u / (motor_a2_s2 s² + motor_a1_s s + 1)          (eq. 39)
 *   bench  ω   = (T_m + T_e) / (inertia_kgm2 s + damping_nms)            (eq. 40)
 *   G_n    = ω / u = G(s) J(s)                                           (eq. 41)
 * For the station's CiA 402 cyclic-synchronous-torque drive u is torque and gain = 1;
 * the paper's DC-motor form has u in volts and gain = 4798 N·m/V.
 */
struct tb_ctl_model {
  double motor_a2_s2;  /**< s² coefficient of the torque lag, >= 0 (paper 0.000743 s²) */
  double motor_a1_s;   /**< s coefficient of the torque lag, >= 0 (paper 0.00726 s) */
  double gain;         /**< command-to-torque DC gain, > 0 (1 for a torque command) */
  double inertia_kgm2; /**< bench inertia J, > 0 (paper 507 kg·m²) */
  double damping_nms;  /**< bench viscous friction B, >= 0, N·m·s/rad (paper 24) */
};

/** The paper's bench with a torque-commanded drive: 0.000743, 0.00726, 1, 507, 24. */
struct tb_ctl_model tb_ctl_model_station(void);

/** G_n(s) of eq. 41 for a model. @return TB_OK or TB_EINVAL. */
TB_MUST_CHECK int tb_ctl_model_tf(struct tb_ctl_tf *tf, const struct tb_ctl_model *m);

/* ---------------------------------------------------------------------------------------
 * Disturbance observer (paper Fig. 11), sampled: with Q(s) = 1/(q_tau_s s + 1)^q_order,
 *   d̂[k] = (Q G_n⁻¹)(z) ω[k] − Q(z) u[k − delay_samples]
 * both discretised by Tustin. Q G_n⁻¹ is one proper block (q_order >= relative degree of
 * G_n is required: 3 with a second-order lag, 2 with a first-order one, 1 with none; the
 * default is 4 for a faster noise roll-off). The nominal model need not equal the real
 * drive: the defaults damp its lag more, so that the DOB damps the drive. The applied
 * command is
 * u = u_c − d̂. The u fed back must be the one actually applied (after limits), so the
 * estimate stays right while the output saturates.
 */
struct tb_ctl_dob_cfg {
  struct tb_ctl_model model; /**< nominal plant */
  unsigned q_order;          /**< Q order, relative degree of G_n .. TB_CTL_MAX_ORDER */
  double q_tau_s;            /**< Q time constant, [dt_s/4, 10] s (−3 dB at
                                  sqrt(2^(1/q_order) − 1)/q_tau_s rad/s) */
  double dt_s;               /**< sample period, (0, 0.1] s */
  unsigned delay_samples;    /**< command-to-plant delay modelled in the Q·u path, 1..8 */
  int measured_input;        /**< 1: a measured torque T_e enters the plant beside the
                                  command (the driving torque on the torque meter) and is
                                  taken out of d̂ through Q·(motor lag)⁻¹, so that d̂ is only
                                  the unmeasured rest; 0: T_e is part of d̂ (paper Fig. 11) */
  double speed_filter_tau_s; /**< the speed the DOB is given has been through the loop's
speed filter F = 1/(tau s + 1)² (tb_ctl_2dof_cfg): the
command and measured-input paths get F too, so that they
still cancel for the nominal plant; 0: no filter */
};

#define TB_CTL_DOB_MAX_DELAY 8

struct tb_ctl_dob {
  struct tb_ctl_dob_cfg cfg;
  struct tb_ctl_dss q_ginv;            /**< Q G_n⁻¹ on the measured speed */
  struct tb_ctl_dss q;                 /**< Q (·F with a speed filter) on the delayed command */
  struct tb_ctl_dss q_laginv;          /**< Q·(motor lag)⁻¹ on the measured input */
  double u_hist[TB_CTL_DOB_MAX_DELAY]; /**< u_hist[i] = u[k − 1 − i] */
  double estimate;                     /**< last d̂, command units */
};

/**
 * Validate cfg (message "field: value ..." into msg if msg_len > 0, NUL-terminated)
 * and discretise. @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_ctl_dob_init(struct tb_ctl_dob *dob, const struct tb_ctl_dob_cfg *cfg,
                                  char *msg, size_t msg_len);

/** d̂[k] from the measured speed (advances the Q G_n⁻¹ and Q states). Cycle-safe. */
double tb_ctl_dob_estimate(struct tb_ctl_dob *dob, double speed_rad_s);

/** The same with the measured input torque T_e of this sample (cfg.measured_input 1):
 *  d̂ = Q G_n⁻¹ ω − Q u_delayed − Q (lag)⁻¹ T_e / gain. Cycle-safe. */
double tb_ctl_dob_estimate_measured(struct tb_ctl_dob *dob, double speed_rad_s,
                                    double torque_in_nm);

/** Record the command u[k] actually applied this sample. Cycle-safe. */
void tb_ctl_dob_commit(struct tb_ctl_dob *dob, double u);

/** Steady state at constant speed and command: d̂ = (B/gain)·speed − u (− T_e/gain with a
 * measured input T_e). Cycle-safe. */
void tb_ctl_dob_reset(struct tb_ctl_dob *dob, double speed_rad_s, double u);
void tb_ctl_dob_reset_measured(struct tb_ctl_dob *dob, double speed_rad_s, double u,
                               double torque_in_nm);

/* ---------------------------------------------------------------------------------------
 * 2-DOF speed loop of a load station (paper Fig. 11 plus an optional feedforward):
 *   u_c = C(e) + u_ff,  e = ω_target − ω,  C = PI (eq. 43 form)
 *   u   = limit(u_c − d̂)               with the DOB enabled, else limit(u_c)
 * Feedforward (beyond the paper) of the target acceleration through the nominal model:
 *   TB_CTL_FF_ACCEL:  u_ff = (J_n α_target + B_n ω_target) / gain
 *   TB_CTL_FF_SHAPED: the same through Q_ff(s)·(motor lag)⁻¹, Q_ff = 1/(ff_tau_s s + 1)²,
 *                     which also anticipates the motor's torque lag.
 * Measured-torque feedforward (torque_ff 1, beyond the paper): u_c also gets −T_e/gain, the
 * measured driving torque cancelled at once instead of through the DOB's Q lag, and the DOB
 * takes T_e as a measured input (dob.measured_input) so that it is not cancelled twice;
 * d̂ is then only what the meter does not see. With torque_ff 0 the DOB removes T_e as
 * part of the input-equivalent disturbance (paper Fig. 11).
 */
enum tb_ctl_ff { TB_CTL_FF_NONE = 0, TB_CTL_FF_ACCEL = 1, TB_CTL_FF_SHAPED = 2 };

struct tb_ctl_2dof_cfg {
  double dt_s;                  /**< control period, (0, 0.1] s (1e-3 for 1 kHz) */
  double kp;                    /**< PI proportional gain, command units per rad/s, >= 0 */
  double ki;                    /**< PI integral gain, command units per rad, >= 0 */
  double u_min;                 /**< command lower limit (N·m for a torque drive) */
  double u_max;                 /**< command upper limit, > u_min */
  double rate_max;              /**< command slew limit per s, > 0 (INFINITY: none) */
  int dob_enable;               /**< 1: PI + DOB (2-DOF), 0: PI alone (1-DOF) */
  struct tb_ctl_dob_cfg dob;    /**< DOB settings; dob.dt_s must equal dt_s */
  enum tb_ctl_ff ff;            /**< feedforward mode */
  double ff_tau_s;              /**< Q_ff time constant for TB_CTL_FF_SHAPED, > 0 */
  int torque_ff;                /**< 1: feed the measured driving torque forward (needs the
                                     DOB on; sets dob.measured_input) */
  double torque_ff_lead_s;      /**< lead of that feedforward, (1 + lead s)/(1 + pole s),
                                     making up for the meter-to-torque delay; [0, 0.1] s,
                                     0: static */
  double torque_ff_lead_pole_s; /**< the lead's pole, [dt_s/4, lead]; 0: lead/8 */
  double speed_filter_tau_s;    /**< speed estimate: the measured speed through
                                     F = 1/(tau s + 1)² before the PI and the DOB (which
                                     takes F into its model, dob.speed_filter_tau_s);
                                     [dt_s/4, 0.1] s, 0: none. For a noisy or coarse encoder,
                                     whose speed is a difference of angles (docs/control.md) */
};

/** The paper's outer controller C(s) = (0.4 s + 1.48)/s (eq. 43, V per rad/s) times the
 * eq. 39 gain 4798 N·m/V, for a drive that takes torque: the 1-DOF reference. */
#define TB_CTL_PAPER_KP (0.4 * 4798.0)
#define TB_CTL_PAPER_KI (1.48 * 4798.0)

/** Defaults for the station at dt_s: kp 8000 N·m per rad/s, ki 30000 N·m per rad, DOB on
 * with Q order 4, tau 5 ms, delay 1, nominal model = tb_ctl_model_station() with the
 * torque-lag damping raised to 0.7 (motor_a1_s = 1.4·sqrt(a2)), ff ACCEL (ff_tau_s 5 ms),
 * limits ±20000 N·m, rate 1e6 N·m/s. See docs/control.md for the reasons. */
struct tb_ctl_2dof_cfg tb_ctl_2dof_defaults(double dt_s);

struct tb_ctl_2dof_in {
  double speed_target_rad_s;  /**< ω_em from the vehicle model */
  double accel_target_rad_s2; /**< dω_em/dt from the vehicle model */
  double speed_rad_s;         /**< measured sprocket speed ω */
  double torque_drive_nm;     /**< measured driving torque T_e (used with torque_ff) */
  double dt_s;                /**< time since the last step, within ±50 % of cfg.dt_s */
};

#define TB_CTL_SAT_LOW  0x1u /**< command held at u_min */
#define TB_CTL_SAT_HIGH 0x2u /**< command held at u_max */
#define TB_CTL_SAT_RATE 0x4u /**< command slew-limited */

struct tb_ctl_2dof_out {
  double torque_cmd;   /**< command u to the drive (N·m for a torque drive) */
  double dob_estimate; /**< d̂, command units (0 with the DOB off) */
  double pi_out;       /**< PI part of u_c */
  double ff_out;       /**< feedforward part of u_c (with −T_e under torque_ff) */
  unsigned sat_flags;  /**< TB_CTL_SAT_* bits */
};

struct tb_ctl_2dof {
  struct tb_ctl_2dof_cfg cfg;
  double last_u, last_e, integ_before; /**< of the last step, for tb_ctl_2dof_amend */
  struct tb_ctl_pi pi;
  struct tb_ctl_dob dob;
  struct tb_ctl_rate rate;
  struct tb_ctl_dss ff_shape;     /**< Q_ff · motor-lag⁻¹ for TB_CTL_FF_SHAPED */
  struct tb_ctl_dss ff_lead;      /**< lead on the measured torque (torque_ff_lead_s > 0) */
  struct tb_ctl_dss speed_filter; /**< F on the measured speed (speed_filter_tau_s > 0) */
};

/**
 * Validate cfg and precompute. On TB_EINVAL msg (if msg_len > 0) says
 * "field: value is ...; allowed ...". Leaves the loop at rest (call reset before use).
 * Not cycle-safe (discretisation). @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_ctl_2dof_init(struct tb_ctl_2dof *c, const struct tb_ctl_2dof_cfg *cfg,
                                   char *msg, size_t msg_len);

/**
 * Bumpless (re)start at a steady operating point: speed speed_rad_s, command u_cmd
 * applied now, zero acceleration. The next step with a steady input returns u_cmd.
 * Cycle-safe.
 */
void tb_ctl_2dof_reset(struct tb_ctl_2dof *c, double speed_rad_s, double u_cmd);

/** The same with the driving torque measured now (bumpless with torque_ff). Cycle-safe. */
void tb_ctl_2dof_reset_measured(struct tb_ctl_2dof *c, double speed_rad_s, double u_cmd,
                                double torque_drive_nm);

/**
 * One control period. Cycle-safe.
 * @return TB_OK, or TB_EINVAL (NULL, non-finite input, dt_s outside ±50 % of cfg.dt_s);
 *         on error *out is untouched and the state does not advance.
 */
TB_MUST_CHECK int tb_ctl_2dof_step(struct tb_ctl_2dof *c, const struct tb_ctl_2dof_in *in,
                                   struct tb_ctl_2dof_out *out);

/**
 * The command of the last step was applied as u_applied instead (a limit after the loop,
 * e.g. the drive-lag compensation's command clamp): the DOB's record of the applied command
 * and the slew limiter take u_applied, and the PI's last integration is undone if the
 * change holds the command against the error (anti-windup). Cycle-safe.
 */
void tb_ctl_2dof_amend(struct tb_ctl_2dof *c, double u_applied);

/* ---------------------------------------------------------------------------------------
 * Calibration modes.
 * Inertia simulation (paper §4): the target follows J_sim dω/dt = T_measured − T_offset
 * (integrated by the controller each period) and is tracked by the same 2-DOF loop.
 */
struct tb_ctl_inertia {
  struct tb_ctl_2dof loop;
  double inertia_kgm2; /**< simulated inertia J_sim, > 0 */
  double speed_target_rad_s;
};

/** @return TB_OK or TB_EINVAL (inertia_kgm2 not > 0, or a bad loop cfg). */
TB_MUST_CHECK int tb_ctl_inertia_init(struct tb_ctl_inertia *c, const struct tb_ctl_2dof_cfg *cfg,
                                      double inertia_kgm2, char *msg, size_t msg_len);

/** Restart at the measured speed with command u_cmd (and the measured torque, for
 * torque_ff). Cycle-safe. */
void tb_ctl_inertia_reset(struct tb_ctl_inertia *c, double speed_rad_s, double u_cmd,
                          double torque_drive_nm);

/**
 * One period: α = (torque_drive_nm − torque_offset_nm)/J_sim, target += α dt (after the
 * loop step, so the target used is the one at the start of the period). Cycle-safe.
 * @return as tb_ctl_2dof_step.
 */
TB_MUST_CHECK int tb_ctl_inertia_step(struct tb_ctl_inertia *c, double speed_rad_s,
                                      double torque_drive_nm, double torque_offset_nm, double dt_s,
                                      struct tb_ctl_2dof_out *out);

/**
 * Torque control (calibration): the command is the request, limited to [u_min, u_max]
 * and slew-limited by r. Cycle-safe.
 */
double tb_ctl_torque_step(struct tb_ctl_rate *r, double request, double u_min, double u_max,
                          double dt_s, unsigned *sat_flags);

/* ---------------------------------------------------------------------------------------
 * Drive-lag compensation (beyond the paper): a pre-filter between the loop and the drive
 *   P(s) = (a2 s² + a1 s + 1) / (tau_s s + 1)²
 * whose numerator is the drive's torque lag (eq. 39 with unity gain). With P in front of
 * the drive, command to torque becomes 1/(tau_s s + 1)²: the drive's lightly damped
 * 5.8 Hz resonance (eq. 39: damping 0.13) is cancelled and replaced by a critically damped
 * lag of time constant tau_s. P's high-frequency gain is a2/tau_s² (46 for the paper's drive
 * at 4 ms): a step of the request gives a command spike of that many times the step, so
 * the command limit bounds how small tau_s can usefully be. The loop's DOB must then use
 * the compensated lag as its nominal motor model (tb_ctl_drive_comp_model).
 * Discretised by Tustin.
 */
struct tb_ctl_drive_comp_cfg {
  double drive_a2_s2; /**< the drive's s² lag coefficient, >= 0 (paper 0.000743 s²) */
  double drive_a1_s;  /**< the drive's s lag coefficient, >= 0 (paper 0.00726 s) */
  double tau_s;       /**< compensated lag time constant, [dt_s/2, 1] s; 0: compensation off */
};

struct tb_ctl_drive_comp {
  struct tb_ctl_drive_comp_cfg cfg;
  int on;                /**< 1 when tau_s > 0 */
  struct tb_ctl_dss blk; /**< P(z) */
};

/**
 * Validate and discretise at dt_s. msg ("drive_comp.tau_s: ...") as tb_ctl_dob_init.
 * Not cycle-safe. Does not allocate. @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_ctl_drive_comp_init(struct tb_ctl_drive_comp *dc,
                                         const struct tb_ctl_drive_comp_cfg *cfg, double dt_s,
                                         char *msg, size_t msg_len);

/** The command for the drive for the loop's request u this period (u itself when off).
 * Cycle-safe. */
double tb_ctl_drive_comp_step(struct tb_ctl_drive_comp *dc, double u);

/**
 * The same with the drive command held within [lo, hi]. When the limit acts, the request
 * that P would have turned into the held command is found from P's direct feedthrough
 * (u_eff = (y − C x)/D) and P advances with it, so that P's state stays consistent with
 * what the drive was sent; *u_eff (may be NULL) is that request (u when no limit acted),
 * to be told to the loop (tb_ctl_2dof_amend). Cycle-safe.
 */
double tb_ctl_drive_comp_step_limited(struct tb_ctl_drive_comp *dc, double u, double lo, double hi,
                                      double *u_eff);

/** Steady state for a constant request u (output u). Cycle-safe. */
void tb_ctl_drive_comp_reset(struct tb_ctl_drive_comp *dc, double u);

/**
 * The nominal motor lag the loop sees through the compensation: a2 = tau², a1 = 2 tau
 * (model unchanged when cfg->tau_s is 0). Use it for the DOB's model.
 */
void tb_ctl_drive_comp_model(const struct tb_ctl_drive_comp_cfg *cfg, struct tb_ctl_model *m);

/* ---------------------------------------------------------------------------------------
 * Stability margins of the station's road-load loop (issue 14, docs/control.md), broken at
 * the drive's input: L(e^{jωT}) such that the closed loop is 1 + L. The controller is
 * evaluated exactly as it runs (every Tustin block is its continuous tf at the warped
 * s = (2/T)(z − 1)/(z + 1); the PI's backward-Euler integral, the vehicle model's explicit
 * Euler step and the DOB's command delay as z-terms). The plant is the continuous two-mass
 * bench behind the zero-order hold, sampled at the period: its frequency response times the
 * hold's (1 − e^{−jωT})/(jωT), with a second such factor on the encoder's speed (a
 * difference of two angles); aliasing is left out, which holds for the modes here (at most
 * 60 Hz against the 500 Hz Nyquist frequency at 1 kHz). Backlash, saturation, the clutch
 * and the engine's torque curve are not in it: the robustness matrix (tests/robustness)
 * simulates those. Nothing here allocates; not meant for the cycle.
 */
struct tb_ctl_bench_plant {
  double gain;                   /**< drive's command-to-torque gain (1 nominal) */
  double a2_s2, a1_s;            /**< the drive's lag (eq. 39) */
  double bench_inertia_kgm2;     /**< J1: motor, reducer and bench, > 0 */
  double bench_damping_nms;      /**< B1, >= 0 */
  double shaft_stiffness_nm_rad; /**< 0: rigid shaft */
  double shaft_damping_nms_rad;  /**< with a compliant shaft */
  double load_inertia_kgm2;      /**< J2: sprocket side (sprocket, and the drivetrain through
                                      the engaged gear), >= 0 */
  double load_damping_nms;       /**< B2 (may be < 0: an engine on a rising torque curve) */
};

/** The road-load loop as the station core runs it. */
struct tb_ctl_road_loop {
  struct tb_ctl_2dof_cfg ctl;        /**< the loop, its DOB model as the core sets it */
  struct tb_ctl_drive_comp_cfg comp; /**< drive-lag compensation (tau_s 0: off) */
  double vehicle_inertia_kgm2;       /**< the J_e share the station simulates, > 0 */
};

/**
 * L(e^{jωT}) of the loop on a plant at w_rad_s (0 < w < π/T).
 * @return TB_OK or TB_EINVAL (NULL, a bad frequency, the shaped feedforward, which is not
 *         modelled here).
 */
TB_MUST_CHECK int tb_ctl_road_loop_response(const struct tb_ctl_road_loop *loop,
                                            const struct tb_ctl_bench_plant *plant, double w_rad_s,
                                            double *re, double *im);

struct tb_ctl_margins {
  double phase_margin_deg;      /**< smallest 180° − |∠L| where |L| = 1 */
  double phase_crossover_rad_s; /**< where (NAN: |L| never crosses 1) */
  double gain_margin_db;        /**< smallest |20 log10 |L|| where L crosses the negative real
                                     axis (upward and downward margins alike) */
  double gain_crossover_rad_s;  /**< where (NAN: no crossing) */
};

/**
 * Margins of a frequency response L(w) given by resp on n log-spaced frequencies from
 * w_min to w_max (crossings interpolated linearly between neighbours). A margin that does
 * not occur is INFINITY. @return TB_OK or TB_EINVAL (bad range, n < 16, resp failed).
 */
TB_MUST_CHECK int tb_ctl_margins_compute(int (*resp)(void *ctx, double w_rad_s, double *re,
                                                     double *im),
                                         void *ctx, double w_min_rad_s, double w_max_rad_s,
                                         unsigned n, struct tb_ctl_margins *out);

/** The margins of a road-load loop on a plant from 0.05 rad/s to 0.999 π/T, 4000 points. */
TB_MUST_CHECK int tb_ctl_road_loop_margins(const struct tb_ctl_road_loop *loop,
                                           const struct tb_ctl_bench_plant *plant,
                                           struct tb_ctl_margins *out);

#ifdef __cplusplus
}
#endif
#endif
