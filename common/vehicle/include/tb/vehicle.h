/* SPDX-License-Identifier: Apache-2.0 */
/* tb_veh: tracked-vehicle physics at the drive sprocket: inertia, road load, slope, dynamics. */
#ifndef TB_VEHICLE_H
#define TB_VEHICLE_H

/*
 * Everything here is free of I/O. Equations follow Lv et al. 2019 (Appl. Sci. 9, 2527),
 * sections 2.1-2.2, with the corrections listed in docs/vehicle.md.
 *
 * Sign conventions (the paper's eq. (1) has every torque on one side; here):
 *   J_e dω/dt = T_e - T_road,   T_road = T_s + T_f + T_w
 * T_e is the driving torque at the sprockets, positive forwards. T_s is positive uphill in
 * the direction of travel (it brakes the vehicle going up). T_f and T_w oppose the motion:
 * positive while moving forwards, negative while reversing. ω is the sprocket speed
 * (positive forwards), v = ω R (1 - δ) the body speed (eq. 9).
 *
 * Allocation and cycle safety are stated per function. Only tb_veh_model_init allocates.
 */

#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- equivalent inertia */

/**
 * A group of identical wheels (road wheels, idlers, support rollers or drive wheels).
 * Its own inertia is inertia_kgm2 if > 0, else that of an annulus of mass_kg between
 * inner_radius_m and outer_radius_m: J = m (R1² + R2²) / 2 (0 inner radius: solid disc;
 * equal radii: thin ring). The track drives the wheel at rolling_radius_m (its speed
 * relative to the hull is ω_d R there), so the wheel turns at ω_d R / r_roll and adds
 * count·J·(R / r_roll)² to J_e. rolling_radius_m 0 means outer_radius_m. For the drive
 * wheels the rolling radius is the sprocket radius R itself, whatever is given.
 * The wheels' translation is part of the body mass (see tb_veh_build.mass_kg).
 */
struct tb_veh_wheel {
  unsigned count;          /**< number on the whole vehicle (both sides), 0..64 */
  double inertia_kgm2;     /**< own-axle inertia of one wheel, 0 to compute it, 0..1e4 */
  double mass_kg;          /**< one wheel, 0..5000 (used when inertia_kgm2 is 0) */
  double outer_radius_m;   /**< 0..3 */
  double inner_radius_m;   /**< 0..outer_radius_m */
  double rolling_radius_m; /**< where the track drives it, 0 for outer_radius_m, 0..3 */
};

/**
 * The track of the whole vehicle (both tracks together) in four parts (paper Fig. 6):
 * the upper run moves at v + ω_d R, the lower run at v - ω_d R = -δ ω_d R, the front run
 * descends from the idler to the ground at front_angle_rad to the ground, the rear run
 * climbs from the ground to the sprocket at rear_angle_rad.
 */
struct tb_veh_track {
  double upper_mass_kg;   /**< 0..20000 */
  double lower_mass_kg;   /**< 0..20000 */
  double front_mass_kg;   /**< 0..20000 */
  double rear_mass_kg;    /**< 0..20000 */
  double front_angle_rad; /**< α, 0..π/2 */
  double rear_angle_rad;  /**< β, 0..π/2 */
};

/** What the equivalent inertia is computed from. */
struct tb_veh_build {
  double mass_kg;           /**< whole vehicle m, including tracks, 100..500000 */
  double sprocket_radius_m; /**< effective drive-wheel radius R, 0.05..3 */
  struct tb_veh_track track;
  struct tb_veh_wheel road_wheels;
  struct tb_veh_wheel idlers;
  struct tb_veh_wheel support_rollers;
  struct tb_veh_wheel drive_wheels;
};

/** J_e and its parts, each referred to the sprocket, kg·m². */
struct tb_veh_inertia {
  double body_kgm2;            /**< m_v R² (1-δ)², m_v = m - track mass (eq. 11) */
  double track_upper_kgm2;     /**< m_up R² (2-δ)² (eq. 18) */
  double track_lower_kgm2;     /**< m_lo R² δ² (eq. 25) */
  double track_front_kgm2;     /**< m_f R² [(1-δ)² + 1 - 2(1-δ) cos α] (eq. 24) */
  double track_rear_kgm2;      /**< m_r R² [(1-δ)² + 1 - 2(1-δ) cos β] (eq. 26) */
  double road_wheels_kgm2;     /**< n J (R/r)², J of an annulus (eq. 29-31 corrected) */
  double idlers_kgm2;          /**< (eq. 32, generalised) */
  double support_rollers_kgm2; /**< (eq. 33, generalised) */
  double drive_wheels_kgm2;    /**< n J_d (in eq. 7, missing from eq. 34) */
  double total_kgm2;           /**< J_e, the sum (eq. 8 / 34) */
};

/**
 * Own-axle inertia of one wheel of a group (inertia_kgm2, or the annulus).
 * Cycle-safe, no allocation. Assumes a valid wheel.
 */
double tb_veh_wheel_inertia(const struct tb_veh_wheel *w);

/**
 * Check a build description. On failure writes "field: value is below/above ...
 * (allowed a..b)" into msg (may be NULL) and returns TB_ERANGE (TB_EINVAL for NULL b).
 * Field names are those of the YAML vehicle file ("track.upper_mass_kg").
 */
TB_MUST_CHECK int tb_veh_build_validate(const struct tb_veh_build *b, char *msg, size_t len);

/**
 * Equivalent inertia at the sprocket for slip ratio slip (δ, 0..0.99), paper eq. (7)-(34)
 * corrected: ½ J_e ω_d² is the kinetic energy of all parts. Cycle-safe, no allocation.
 * @return TB_OK, TB_EINVAL (NULL) or TB_ERANGE (invalid build or slip).
 */
TB_MUST_CHECK int tb_veh_equivalent_inertia(const struct tb_veh_build *b, double slip,
                                            struct tb_veh_inertia *out);

/* ---------------------------------------------------------------- road load */

enum tb_veh_road_model {
  TB_VEH_ROAD_PHYSICAL = 0, /**< rolling resistance f and air drag ½ ρ C_D A v² */
  TB_VEH_ROAD_COASTDOWN = 1 /**< F = A + B v + C v² (replaces rolling and air; slope stays) */
};

/** Model parameters, one field per field of tb::VehicleParams (idl/tb.idl). */
struct tb_veh_params {
  double mass_kg;                 /**< m, 100..500000 */
  double sprocket_radius_m;       /**< R, 0.05..3 */
  double equivalent_inertia_kgm2; /**< J_e of the whole vehicle, 1..1e6 */
  double slip_ratio;              /**< δ, 0..0.99: v = ω R (1-δ) */
  enum tb_veh_road_model road_load_model;
  double rolling_resistance_coeff; /**< f, 0..1 */
  double drag_coefficient;         /**< C_D, 0..5 */
  double frontal_area_m2;          /**< A, 0..100 */
  double air_density_kg_m3;        /**< ρ, 0..5 (1.2258 gives the paper's 21.15) */
  double coastdown_a_n;            /**< A, 0..1e6 */
  double coastdown_b_n_per_m_s;    /**< B, 0..1e6 */
  double coastdown_c_n_per_m2_s2;  /**< C, 0..1e5 */
  double gravity_m_s2;             /**< g, 1..20 */
  double contact_length_m;         /**< L, track ground contact length, 0.1..20 */
  double centroid_height_m;        /**< h_c above the ground contact line, 0..5 */
  double centroid_offset_m;        /**< l_d, centroid ahead of the contact centre, |l_d| < L/2 */
};

/** Defaults: g = 9.81, ρ = 1.2258, everything else 0, physical model. Cycle-safe. */
void tb_veh_params_default(struct tb_veh_params *p);

/**
 * Check parameters. On failure writes the first bad field with its allowed range into msg
 * ("slip_ratio: 1.5 is above 0.99 (allowed 0..0.99)"; msg may be NULL) and returns
 * TB_ERANGE; TB_EINVAL for NULL p. Cycle-safe, no allocation.
 */
TB_MUST_CHECK int tb_veh_params_validate(const struct tb_veh_params *p, char *msg, size_t len);

/**
 * The constant K of T_w = R C_D A V² / K with V in km/h (paper eq. 4):
 * K = 2 · 3.6² / ρ; ρ = 1.2258 kg/m³ gives 21.15 (the paper prints 21.45).
 * Cycle-safe.
 */
double tb_veh_air_kmh_constant(double air_density_kg_m3);

/** Road torque at the sprockets, N·m (signs: see the top of this file). */
struct tb_veh_road_load {
  double slope_nm;   /**< T_s = R m g sin γ */
  double rolling_nm; /**< T_f = sgn(v) R m g f cos γ (physical) or sgn(v) R A (coastdown) */
  double air_nm;     /**< T_w = sgn(v) R ½ ρ C_D A v² (physical) or R (B v + sgn(v) C v²) */
  double total_nm;   /**< T_s + T_f + T_w */
};

/**
 * Road load for body speed speed_m_s on inclination gamma_rad. At exactly zero speed the
 * rolling part is 0 here (static friction is the model's business, see tb_veh_model_step).
 * Cycle-safe, no allocation. Assumes valid params.
 */
void tb_veh_road_load(const struct tb_veh_params *p, double gamma_rad, double speed_m_s,
                      struct tb_veh_road_load *out);

/** Largest rolling-resistance (static friction) torque at inclination gamma_rad, ≥ 0. */
double tb_veh_rolling_limit_nm(const struct tb_veh_params *p, double gamma_rad);

/* ---------------------------------------------------------------- slope profile */

#define TB_VEH_MAX_SEGMENTS 512

/** One straight piece of road (tb::SlopeSegment). */
struct tb_veh_segment {
  double length_m;  /**< along the road surface, 0.01..1e6 */
  double grade_rad; /**< + uphill in the direction of travel, -π/3..π/3 */
};

/**
 * A road of segments travelled from its start, with the positions of the breaks
 * precomputed. The first segment extends backwards and the last forwards without end.
 * Caller-owned, about 24 KiB, no heap. Read-only after init: one profile may be shared
 * by several models (each keeps its own lookup hint).
 */
struct tb_veh_profile {
  size_t n;
  struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS];
  double start_m[TB_VEH_MAX_SEGMENTS]; /**< road distance where segment i starts */
  double x_m[TB_VEH_MAX_SEGMENTS];     /**< horizontal position of that start */
  double y_m[TB_VEH_MAX_SEGMENTS];     /**< height of that start */
};

/**
 * Fill a profile from n (1..512) segments. Writes "segments[i].length_m: ..." to msg on a
 * bad segment. No allocation; not meant for the cycle (O(n)).
 * @return TB_OK, TB_EINVAL (NULL) or TB_ERANGE.
 */
TB_MUST_CHECK int tb_veh_profile_init(struct tb_veh_profile *p, const struct tb_veh_segment *seg,
                                      size_t n, char *msg, size_t len);

/**
 * Check that a profile suits a vehicle's contact length: every segment but the first and
 * the last must be at least contact_length_m long (so that the track spans at most one
 * grade break). Writes the offending segment to msg. Not for the cycle (O(n)).
 * @return TB_OK, TB_EINVAL or TB_ERANGE.
 */
TB_MUST_CHECK int tb_veh_profile_check(const struct tb_veh_profile *p, double contact_length_m,
                                       char *msg, size_t len);

/** The ground contact of the track, from tb_veh_params. */
struct tb_veh_contact {
  double length_m;          /**< L */
  double centroid_height_m; /**< h_c */
  double centroid_offset_m; /**< l_d, + towards the front */
};

/** Where the vehicle is on the profile. */
struct tb_veh_pose {
  double grade_rad; /**< grade of the road under the reference point s */
  double gamma_rad; /**< inclination of the hull (of its ground contact line) */
  int stage;        /**< 0 on one segment, 1 spanning a concave break (a sag), 2 on a crest
                         before tipping, 3 on a crest after tipping */
};

/**
 * Grade and hull inclination at road distance s_m (the reference point is the middle of
 * the contact: the rear end of the contact is at s - L/2 along the road; see
 * docs/vehicle.md). A sag: the straight contact rests on both sides of the break (chord).
 * A crest: the contact lies on the segment before it until the centroid (l_d, h_c) is
 * above the crest, then tips onto the segment after it. hint (may be NULL) remembers the
 * last segment: amortised O(1) for a vehicle that moves steadily, O(log n) after a jump.
 * Cycle-safe, no allocation. Assumes a profile that passed tb_veh_profile_check.
 */
void tb_veh_profile_pose(const struct tb_veh_profile *p, const struct tb_veh_contact *c, double s_m,
                         size_t *hint, struct tb_veh_pose *out);

/** Index of the segment that contains road distance s_m (hint as above). Cycle-safe. */
size_t tb_veh_profile_find(const struct tb_veh_profile *p, double s_m, size_t *hint);

/* ---------------------------------------------------------------- dynamics */

/** Output of one model step. */
struct tb_veh_out {
  double t_s;          /**< model time at the end of the step */
  double omega_rad_s;  /**< target sprocket speed ω */
  double alpha_rad_s2; /**< target sprocket acceleration dω/dt at the end of the step */
  double speed_m_s;    /**< body speed v = ω R (1-δ) */
  double distance_m;   /**< s, road distance travelled (may decrease when reversing) */
  double grade_rad;    /**< road grade under s */
  double gamma_rad;    /**< hull inclination γ(s) */
  double slope_nm;     /**< this instance's share of T_s */
  double rolling_nm;   /**< share of T_f (at rest: the static friction actually acting) */
  double air_nm;       /**< share of T_w */
  double road_nm;      /**< share of the whole road torque */
  int at_rest;         /**< 1 when held by static friction during this step */
};

struct tb_ode;

/** One vehicle model instance (one per load station side). Caller-owned; opaque inside. */
struct tb_veh_model {
  struct tb_veh_params p;
  const struct tb_veh_profile *profile;
  struct tb_veh_contact contact;
  double share;
  struct tb_ode *ode;
  double torque_nm; /* input held over the current step */
  double t_s;
  double y[2]; /* s_m, omega_rad_s */
  double dir;  /* sign of ω frozen over a step, for friction and drag */
  size_t hint;
  int at_rest;
};

/**
 * Set up a model on the given profile (which must outlive it), starting at distance s0_m
 * with sprocket speed omega0_rad_s. share (0 < share ≤ 1) is the fraction of J_e and of
 * the road load this instance carries (1 for the whole vehicle, left_share or
 * 1 - left_share for one station). Validates params and profile, writing the first problem
 * to msg. Allocates (the ODE integrator): call before the cycle starts.
 * @return TB_OK, TB_EINVAL, TB_ERANGE (bad params, profile or share), TB_ENOMEM,
 *         TB_ESOLVER.
 */
TB_MUST_CHECK int tb_veh_model_init(struct tb_veh_model *m, const struct tb_veh_params *p,
                                    const struct tb_veh_profile *profile, double share, double s0_m,
                                    double omega0_rad_s, char *msg, size_t len);

/**
 * Advance by dt_s with this side's driving torque torque_in_nm held constant
 * (zero-order hold), integrating J_e·share·dω/dt = T_e - share·T_road(γ(s), v) and
 * ds/dt = v with CVODE (tb_ode). Static friction: a vehicle at rest stays at rest while
 * |T_e - share·(T_s + T_w)| ≤ share·R m g f cos γ; a moving one that would reverse within
 * the step stops at ω = 0 instead (rolling resistance never pushes it backwards). It may
 * move backwards when the slope or a negative T_e overcomes static friction.
 * Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (dt_s not in (0, 10] or torque not finite), TB_ESOLVER.
 */
TB_MUST_CHECK int tb_veh_model_step(struct tb_veh_model *m, double dt_s, double torque_in_nm,
                                    struct tb_veh_out *out);

/** Put the model back at (s0_m, omega0_rad_s), time 0. No allocation; cycle-safe. */
TB_MUST_CHECK int tb_veh_model_reset(struct tb_veh_model *m, double s0_m, double omega0_rad_s);

/** Free the integrator. NULL and a zeroed or already finalised model are accepted. */
void tb_veh_model_fini(struct tb_veh_model *m);

#ifdef __cplusplus
}
#endif
#endif
