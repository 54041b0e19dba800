/* SPDX-License-Identifier: Apache-2.0 */
/* tb_hull: one rigid hull on two tracks: longitudinal, yaw and pitch, driven by both sprockets. */
#ifndef TB_HULL_H
#define TB_HULL_H

/*
 * The coupled vehicle model of issue 16 (docs/vehicle.md, "The coupled hull"). Where the
 * paper's model (tb_veh_model) runs one half-vehicle per station, this is the whole vehicle:
 * both sprocket torques act on one hull through the two tracks.
 *
 *   J_s dω_k/dt = T_k − R F_k                                  (each side k = L, R)
 *   m dv/dt     = F_L + F_R − F_fL − F_fR − m g sin θ − F_w(v)
 *   I_z dr/dt   = (B/2)(F_R − F_L) − (B/2)(F_fR − F_fL) − M_r
 *   I_y dq/dt   = k_θ (γ(s) − θ) − c_θ q,   dθ/dt = q,   ds/dt = v,   dψ/dt = r
 *
 * Track thrust F_k from the slip i_k with the shear-displacement law of Janosi and Hanamoto
 * (τ = τ_max (1 − e^(−j/K))) integrated over a contact of length L with j = i x:
 *   F_k = μ W_k sgn(i) [1 − K/(|i| L) (1 − e^(−|i| L/K))]          (Wong, eq. for tracks)
 * so |F_k| < μ W_k: the adhesion limit. W_k is the normal load on track k, with the lateral
 * load transfer m v r h_c / B of a turn. Skid-steer turning resistance (Wong, uniform
 * pressure) M_r = μ_t W L / 4 with μ_t = μ_max / (0.925 + 0.15 ρ/B), ρ = |v / r| the turn
 * radius (the empirical fit of Kitano and Jyozaki that Wong gives). Rolling resistance per
 * track F_fk = (f_0 + f_1 |v_k|) W_k against its ground speed v_k = v ∓ r B/2.
 * Pitch: the hull's inclination θ follows the geometric inclination γ(s) of tb_veh_profile_pose
 * through its pitch stiffness and damping (track and suspension) with its own pitch inertia,
 * so that a crest is a rotation of the hull, not a one-cycle step of the grade load.
 *
 * traction RIGID ties the tracks to the ground (no slip): v = R (ω_L + ω_R)/2 and
 * r = R (ω_R − ω_L)/B; with equal torques on a straight road this is exactly the paper's
 * J_e dω/dt = T_e − T_road. SHEAR is the slip model above.
 *
 * Signs: x forwards, yaw (ψ, r) positive to the left (counter-clockwise seen from above), so
 * in a left turn the right track is the outer one. Torques positive forwards.
 * Only tb_hull_init allocates (the integrator); step, reset and the helpers are cycle-safe.
 */

#include <stddef.h>

#include "tb/error.h"
#include "tb/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Which vehicle model a station runs (vehicle file `model:`). */
enum tb_veh_kind {
  TB_VEH_PER_SIDE = 0, /**< the paper's: each station its share of the vehicle (tb_veh_model) */
  TB_VEH_HULL = 1      /**< the coupled hull, both torques on one body (tb_hull) */
};

enum tb_hull_traction {
  TB_HULL_TRACTION_RIGID = 0, /**< no slip: the tracks roll on the ground */
  TB_HULL_TRACTION_SHEAR = 1  /**< slip, Janosi-Hanamoto shear, adhesion limit */
};

/** Parameters of the coupled hull. veh carries what the per-side model has too. */
struct tb_hull_params {
  struct tb_veh_params veh; /**< m, R, J_e (whole vehicle, slip 0), road load, g, contact;
                                 veh.slip_ratio must be 0 (slip is a result here) */
  enum tb_hull_traction traction;
  double track_gauge_m;           /**< B, between the track centre lines, 0.5..10 */
  double yaw_inertia_kgm2;        /**< I_z about the vertical through the centroid, 1..1e8 */
  double pitch_inertia_kgm2;      /**< I_y about the transverse axis, 1..1e8 */
  double pitch_stiffness_nm_rad;  /**< k_θ of track and suspension, 1..1e10 */
  double pitch_damping_nms_rad;   /**< c_θ, 0..1e9 */
  double adhesion_coeff;          /**< μ: τ_max = μ p (cohesion 0), 0.05..2 (SHEAR) */
  double shear_modulus_m;         /**< K of Janosi-Hanamoto, 0.001..0.5 m (SHEAR) */
  double lateral_coeff_max;       /**< μ_max of the turning resistance, 0..2 */
  double rolling_speed_coeff_s_m; /**< f_1 in f = f_0 + f_1 |v|, 0..0.1 s/m */
  double speed_eps_m_s;           /**< regularisation of sgn(v) and of the slip at rest:
                                       tanh(v/ε), slip u / max(|ωR|, |v|, ε); 1e-4..1 */
};

/** Defaults: veh from tb_veh_params_default, SHEAR, μ 0.8, K 0.025 m, ε 0.01 m/s; the
 * geometry and inertias 0 (they must be given). Cycle-safe. */
void tb_hull_params_default(struct tb_hull_params *p);

/**
 * Check parameters: veh with tb_veh_params_validate, then the hull's own fields ("hull.
 * track_gauge_m: 0.1 is below 0.5 (allowed 0.5..10)"), and that J_e exceeds the hull's
 * translation m R² (the rest is the tracks' and wheels' inertia, J_s each side).
 * @return TB_OK, TB_EINVAL (NULL) or TB_ERANGE. Cycle-safe.
 */
TB_MUST_CHECK int tb_hull_params_validate(const struct tb_hull_params *p, char *msg, size_t len);

/** J_s: the inertia at one sprocket of what turns with it, (J_e − m R²)/2. Cycle-safe. */
double tb_hull_side_inertia_kgm2(const struct tb_hull_params *p);

/**
 * Janosi-Hanamoto thrust over the contact as a fraction of the adhesion limit:
 * sgn(i) [1 − K/(|i| L)(1 − e^(−|i| L/K))], odd in i, 0 at 0, → ±1. Cycle-safe.
 */
double tb_hull_thrust_ratio(double slip, double contact_length_m, double shear_modulus_m);

/** Lateral resistance coefficient at turn radius radius_m (≥ 0; 0 is a pivot turn). */
double tb_hull_lateral_coeff(const struct tb_hull_params *p, double radius_m);

/** Output of one hull step (state at the end of the step). */
struct tb_hull_out {
  double t_s;
  double omega_rad_s[2];  /**< sprocket speeds, [0] left, [1] right: the stations' targets */
  double alpha_rad_s2[2]; /**< their accelerations at the end of the step */
  double speed_m_s;       /**< hull speed v along its axis */
  double yaw_rate_rad_s;  /**< r, + to the left */
  double heading_rad;     /**< ψ */
  double x_m, y_m;        /**< plan position (horizontal) */
  double distance_m;      /**< s, along the path */
  double grade_rad;       /**< road grade under s */
  double gamma_rad;       /**< geometric inclination γ(s) of the contact (tb_veh_profile_pose) */
  double pitch_rad;       /**< θ, the hull's inclination (the grade load uses it) */
  double pitch_rate_rad_s;
  double slip[2];           /**< i_k (0 for RIGID) */
  double thrust_n[2];       /**< F_k, the ground's force on track k */
  double normal_n[2];       /**< W_k */
  double rolling_n[2];      /**< F_fk */
  double turn_moment_nm;    /**< M_r, + against a left turn */
  double slope_n, air_n;    /**< m g sin θ, F_w */
  double road_torque_nm[2]; /**< what the ground asks of sprocket k: T_k − J_s α_k (RIGID: the
                                 generalised resistance on that sprocket) */
  double work_in_j;         /**< ∫ (T_L ω_L + T_R ω_R) dt since init/reset */
  double dissipated_j;      /**< ∫ slip, rolling, air and turning losses dt */
  double potential_j;       /**< ∫ m g sin θ v dt */
  double kinetic_j;         /**< ½ m v² + ½ I_z r² + ½ J_s (ω_L² + ω_R²) (+ ½ I_y q²) */
};

struct tb_ode;

/** The hull. Caller-owned; the fields are private. */
struct tb_hull {
  struct tb_hull_params p;
  const struct tb_veh_profile *profile;
  struct tb_veh_contact contact;
  double j_side_kgm2;
  struct tb_ode *ode;
  double torque_nm[2]; /* inputs held over the current step */
  double t_s;
  double y[13];
  size_t hint;
};

/**
 * Set up on profile (which must outlive the hull) at distance s0_m with speed speed0_m_s,
 * straight ahead, the tracks rolling without slip, pitched at γ(s0). Validates params and
 * profile (msg names the first problem). Allocates: call before the cycle.
 * @return TB_OK, TB_EINVAL, TB_ERANGE, TB_ENOMEM or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_hull_init(struct tb_hull *h, const struct tb_hull_params *p,
                               const struct tb_veh_profile *profile, double s0_m, double speed0_m_s,
                               char *msg, size_t len);

/**
 * Advance by dt_s (0..10 s) with the sprocket torques torque_left_nm and torque_right_nm
 * held (zero-order hold). Pure: the same inputs from the same state give the same output bit
 * for bit, so two stations that step it with the same torques agree exactly.
 * Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (bad dt or a torque not finite) or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_hull_step(struct tb_hull *h, double dt_s, double torque_left_nm,
                               double torque_right_nm, struct tb_hull_out *out);

/** The outputs of the current state (inputs as last held) without stepping. Cycle-safe. */
void tb_hull_peek(struct tb_hull *h, struct tb_hull_out *out);

/** Back to (s0_m, speed0_m_s) straight ahead, time 0, energies 0. Cycle-safe. */
TB_MUST_CHECK int tb_hull_reset(struct tb_hull *h, double s0_m, double speed0_m_s);

/** Free the integrator; a zeroed or finalised hull is accepted. */
void tb_hull_fini(struct tb_hull *h);

#ifdef __cplusplus
}
#endif
#endif
