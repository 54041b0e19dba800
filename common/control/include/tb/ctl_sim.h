/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ctl_sim: reference closed-loop simulations of a load station (paper Fig. 10-12) on CVODE. */
#ifndef TB_CTL_SIM_H
#define TB_CTL_SIM_H

#include <stdint.h>

#include "tb/control.h"
#include "tb/error.h"
#include "tb/signal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The loop: the vehicle model J_e dω_em/dt = T_e − c_road ω_em (paper eq. 6, road
 * resistance taken as linear in speed so that a mean driving torque gives a mean speed)
 * gives the target; the bench J dω/dt = T_m + T_e + T_load − B ω (eq. 40) with the motor
 * lag a2 T_m'' + a1 T_m' + T_m = gain · u (eq. 39) is integrated by CVODE (BDF).
 * T_e is the band-limited random driving torque (plus an optional ramp), measured
 * exactly; T_load is an unmeasured load step (a disturbance the vehicle model does not
 * know). All runs start at the equilibrium for the mean torque. These functions allocate
 * (CVODE) and are not cycle-safe; they are for offline reference runs and tests.
 */

/** Per-sample record for CSV output and custom metrics. */
struct tb_ctl_sim_sample {
  double t_s;
  double speed_target_rad_s; /**< ω_em (station vehicle model, or continuous in CT) */
  double speed_rad_s;        /**< true bench speed ω */
  double accel_target_rad_s2;
  double accel_rad_s2;    /**< true bench acceleration */
  double torque_drive_nm; /**< T_e */
  double torque_motor_nm; /**< T_m */
  double cmd;             /**< u (N·m for the torque drive, V in the paper's CT model) */
  double dob_estimate;    /**< d̂ (same unit as cmd) */
};

typedef void (*tb_ctl_sim_sample_fn)(const struct tb_ctl_sim_sample *s, void *user);

struct tb_ctl_sim_cfg {
  double duration_s;                 /**< simulated time, (0, 3600] */
  struct tb_ctl_model plant;         /**< the true bench (may differ from the controller's model) */
  double vehicle_inertia_kgm2;       /**< J_e, > 0 (paper 3180) */
  double speed0_rad_s;               /**< mean speed; c_road = torque.mean / speed0, > 0 */
  struct tb_sig_bandrand_cfg torque; /**< T_e(t); torque.mean > 0 */
  struct tb_sig_ramp_cfg torque_ramp; /**< added to T_e; v0 = v1 = 0 for none */
  double load_step_nm;                /**< unmeasured load torque step T_load */
  double load_step_t_s;               /**< time of the load step */
  double noise_speed_rad_s;           /**< std of the noise ξ on the measured speed, >= 0 */
  uint64_t noise_seed;                /**< seed of ξ */
  unsigned plant_delay_samples;       /**< transport delay command → drive, 0..8 samples */
  struct tb_ctl_2dof_cfg ctl;         /**< sampled controller (its dt_s is the sample period) */
  double metric_start_s;              /**< errors are accumulated from this time on, >= 0 */
  double resp_t0_s;                   /**< response-time event (§4.4) at this time, 0 for none */
  tb_ctl_sim_sample_fn on_sample;     /**< called every sample (NULL for none) */
  void *user;
};

struct tb_ctl_sim_result {
  double rms_error_rad_s;  /**< RMS of ω_em − ω over samples from metric_start_s */
  double max_error_rad_s;  /**< max |ω_em − ω| over the same */
  double mean_speed_rad_s; /**< mean ω_em over the same */
  double cmd_rms;          /**< RMS of u − mean(u) */
  double response_time_s;  /**< §4.4: from resp_t0_s until |α_r − α_t| <= 1 % |α_r|
                                holds for good (−1 if not settled 0.1 s before the end) */
  double response_first_s; /**< §4.4: from resp_t0_s until the 1 % band is first entered
                                (−1 if never) */
  long samples;
  long solver_steps;
};

/** A configuration with the paper's numbers at control rate rate_hz: nominal plant
 * (torque drive), J_e 3180 kg·m², 20 rad/s mean, T_e = 3000 N·m mean with 800 N·m RMS in
 * 0.05-2 Hz (64 sines, 0.5 s fade-in), 20 s, defaults of tb_ctl_2dof_defaults. */
struct tb_ctl_sim_cfg tb_ctl_sim_defaults(double rate_hz, uint64_t seed);

/**
 * Sampled controller (tb_ctl_2dof) at cfg->ctl.dt_s, plant integrated in continuous time
 * between samples with the command held. On TB_EINVAL msg says which field is wrong.
 * @return TB_OK, TB_EINVAL, TB_ENOMEM or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_ctl_sim_sampled(const struct tb_ctl_sim_cfg *cfg,
                                     struct tb_ctl_sim_result *res, char *msg, size_t msg_len);

/**
 * Continuous-time reference of paper Fig. 10/11 with the paper's own G (eq. 39 with the
 * 4798 N·m/V gain: the command is a voltage), J (eq. 40), Q (eq. 42) and C (eq. 43) in
 * the controller. cfg->plant is the true plant: set its gain to 4798 (times a perturbation)
 * for this model. dob selects 2-DOF (1) or PI alone (0).
 * cfg->ctl, noise and delay are ignored; samples are reported every output_dt_s.
 * @return as tb_ctl_sim_sampled.
 */
TB_MUST_CHECK int tb_ctl_sim_paper_ct(const struct tb_ctl_sim_cfg *cfg, int dob, double output_dt_s,
                                      struct tb_ctl_sim_result *res, char *msg, size_t msg_len);

#ifdef __cplusplus
}
#endif
#endif
