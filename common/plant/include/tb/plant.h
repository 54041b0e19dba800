/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant: I/O-free physics of the load bench, its rigs, the tested vehicle and sensors. */
#ifndef TB_PLANT_H
#define TB_PLANT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"
#include "tb/plant_fault.h"
#include "tb/signal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The plant is one bench: two load stations (left, right), each a load motor whose torque
 * follows paper eq. 39 with unity DC gain, a reducer, a bench body (inertia and friction of
 * eq. 40, referred to the sprocket side), a shaft (rigid, or with stiffness, damping and
 * backlash), and the torque meter and encoder on the sprocket side of that shaft. What is on
 * the far side of the shaft is chosen by the rig (paper Fig. 13, 14, 20 and the vehicle
 * bench). docs/plant.md states every equation and simplification.
 *
 * All torques, speeds and inertias of a station are referred to its sprocket side, except
 * the motor command and motor torque, which are at the motor shaft (the reducer multiplies
 * them by its ratio). Positive speed is forward; positive shaft torque drives the bench.
 */

/* enum tb_plant_side (TB_PLANT_LEFT, TB_PLANT_RIGHT) and TB_PLANT_SIDES: tb/plant_fault.h */

/** Which mechanical arrangement the bench is in. */
enum tb_plant_rig {
  TB_PLANT_RIG_VEHICLE,     /**< both stations on the sprockets of the tested vehicle */
  TB_PLANT_RIG_FLYWHEEL,    /**< left station drives the standard flywheel box (Fig. 14) */
  TB_PLANT_RIG_BACK_TO_BACK /**< left and right motors on one shaft (Fig. 13; Fig. 20 with
                                 the right station unpowered) */
};

/** What drives the vehicle's sprockets in TB_PLANT_RIG_VEHICLE. */
enum tb_plant_drive {
  TB_PLANT_DRIVE_ENGINE, /**< engine, clutch, gearbox, equal-torque differential */
  TB_PLANT_DRIVE_TORQUE  /**< plain torque source per sprocket (inputs.drive_torque_nm) */
};

/** What the vehicle's driver follows (TB_PLANT_DRIVE_ENGINE). */
enum tb_plant_driver {
  TB_PLANT_DRIVER_THROTTLE, /**< inputs.throttle (0..1) and inputs.gear as given */
  TB_PLANT_DRIVER_SPEED     /**< PI on sprocket speed to inputs.target_speed_rad_s, with
                                 automatic shifting on engine speed */
};

/** Where a plain torque source (TB_PLANT_DRIVE_TORQUE) takes its value, from tb_signal. */
enum tb_plant_source_kind {
  TB_PLANT_SOURCE_INPUT,   /**< inputs.drive_torque_nm, held over the step */
  TB_PLANT_SOURCE_STEP,    /**< tb_sig_step_value(step, t), t the step start (a jump) */
  TB_PLANT_SOURCE_RAMP,    /**< tb_sig_ramp_value(ramp, t) */
  TB_PLANT_SOURCE_BANDRAND /**< band-limited random torque of paper Fig. 12 */
};

struct tb_plant_torque_source {
  enum tb_plant_source_kind kind;
  struct tb_sig_step_cfg step;         /**< N*m */
  struct tb_sig_ramp_cfg ramp;         /**< N*m */
  struct tb_sig_bandrand_cfg bandrand; /**< N*m */
};

#define TB_PLANT_SCRIPT_MAX 64
#define TB_PLANT_RUN_TRACES 8 /**< most per-run speed traces of a bench */

/** Values against time: linear between points (throttle, speed) or held from each (gear).
 * Before the first point the first value holds, after the last the last. */
struct tb_plant_script {
  size_t n;                          /**< 0: absent (the inputs are used), 1..MAX */
  double t_s[TB_PLANT_SCRIPT_MAX];   /**< increasing, >= 0 */
  double value[TB_PLANT_SCRIPT_MAX]; /**< throttle 0..1, gear 1..n_gears, or speed rad/s */
};

#define TB_PLANT_CURVE_MAX 16
#define TB_PLANT_GEARS_MAX 8

/** A curve y(x), piecewise linear through n points with increasing x, held at the ends. */
struct tb_plant_curve {
  size_t n; /**< 0 (curve absent: y = 0) or 2..TB_PLANT_CURVE_MAX */
  double x[TB_PLANT_CURVE_MAX];
  double y[TB_PLANT_CURVE_MAX];
};

/** Friction of one body: B w + Tc tanh(w / w_eps) + sign(w) curve(|w|) (N*m, sprocket side). */
struct tb_plant_friction {
  double viscous_nms_rad;      /**< B, >= 0 (eq. 40: 24 for the bench) */
  double coulomb_nm;           /**< Tc, >= 0 */
  double coulomb_eps_rad_s;    /**< smoothing speed of the Coulomb term, > 0 */
  struct tb_plant_curve curve; /**< extra friction vs |speed| (rad/s -> N*m, y >= 0) */
};

/** Temperature drift of a station: the plant's Delta(s) (docs/plant.md). */
struct tb_plant_thermal {
  double capacity_j_k;     /**< heat capacity, 0 disables drift (temperature constant) */
  double conductance_w_k;  /**< heat loss to ambient, >= 0 */
  double ambient_c;        /**< ambient temperature */
  double initial_c;        /**< temperature at t = 0 */
  double ref_c;            /**< temperature at which the scales below are 1 */
  double friction_per_k;   /**< friction scale 1 + k (T - ref), clamped to 0.4..2 */
  double motor_gain_per_k; /**< motor gain scale 1 + k (T - ref), clamped to 0.7..1.3 */
};

/** One sensor's errors and frame timing. */
struct tb_plant_sensor {
  double noise_sd;         /**< Gaussian noise standard deviation (N*m or rad), >= 0 */
  double offset;           /**< added offset (N*m or rad) */
  double gain_error;       /**< reading = (1 + gain_error) true + offset + noise, |.| < 0.5 */
  double lsb;              /**< torque quantisation step in N*m (torque meter), >= 0, 0: none */
  uint32_t counts_per_rev; /**< encoder counts per revolution (encoder), >= 1 */
  double frame_period_s;   /**< sample-and-hold period, > 0 */
  double phase_s;          /**< samples at k * frame_period_s + phase_s, 0 <= phase < period */
};

/** One load station. */
struct tb_plant_station {
  bool present; /**< false: no station on this side (flywheel rig, right) */
  bool powered; /**< false: drive powered off, motor torque is 0 (Fig. 20) */
  /* Load motor, eq. 39 with unity DC gain: Tm / Tcmd = K / (a2 s^2 + a1 s + 1). */
  double motor_a2_s2;         /**< 0.000743 */
  double motor_a1_s;          /**< 0.00726 */
  double motor_gain;          /**< K, nominal 1 (drift scales it) */
  double motor_torque_max_nm; /**< command clamp at the motor shaft, > 0 */
  /* Reducer between motor and bench: sprocket-side torque = ratio Tm less the mesh loss. */
  double reducer_ratio;      /**< motor speed / sprocket-side speed, > 0 */
  double reducer_efficiency; /**< 0 < eff <= 1: loss (1 - eff) |T| against the motion */
  /* Bench body, eq. 40: J = 507, B = 24 (sprocket side). */
  double bench_inertia_kgm2; /**< true inertia of motor + reducer + bench, > 0 */
  struct tb_plant_friction bench_friction;
  /* Shaft between bench and sprocket side; stiffness 0 makes it rigid. */
  double shaft_stiffness_nm_rad; /**< >= 0 */
  double shaft_damping_nms_rad;  /**< >= 0 (compliant shaft only) */
  double shaft_backlash_rad;     /**< total free play, >= 0 (compliant shaft only) */
  struct tb_plant_thermal thermal;
  struct tb_plant_sensor torque_meter; /**< on the sprocket side of the shaft */
  struct tb_plant_sensor encoder;      /**< on the sprocket side of the shaft */
};

/** Standard flywheel box (Fig. 14): plates through a gearbox of ratio 1:ratio. */
struct tb_plant_flywheel {
  double plate_inertia_kgm2;         /**< 50..1000 */
  double gear_ratio;                 /**< 2.36 or 6.48 (any value >= 1); J_eq = J_plates ratio^2 */
  struct tb_plant_friction friction; /**< bearing friction, sprocket side */
};

/** The tested vehicle (TB_PLANT_RIG_VEHICLE). */
struct tb_plant_vehicle {
  enum tb_plant_drive drive;
  enum tb_plant_driver driver;
  double sprocket_inertia_kgm2; /**< per side: sprocket + final drive, > 0 */
  struct tb_plant_friction sprocket_friction;
  /* Engine: T = throttle * full_load(w) - drag, with an idle governor. */
  double engine_inertia_kgm2;         /**< > 0 */
  struct tb_plant_curve full_load_nm; /**< full-load torque vs engine speed (rad/s) */
  double engine_drag_nms_rad;         /**< viscous engine drag, >= 0 */
  double idle_speed_rad_s;            /**< governor holds at least this speed, >= 0 */
  double idle_gain_per_rad_s;         /**< governor throttle per rad/s below idle, >= 0 */
  double max_speed_rad_s;             /**< throttle cut above this engine speed, > idle */
  double initial_engine_speed_rad_s;
  /* Gearbox and final drive: sprocket speed = engine-side speed / (gear * final). */
  size_t n_gears;                        /**< 1..TB_PLANT_GEARS_MAX */
  double gear_ratio[TB_PLANT_GEARS_MAX]; /**< gear 1..n_gears, each > 0 */
  size_t initial_gear;                   /**< gear engaged at t = 0, 1..n_gears */
  double final_drive_ratio;              /**< > 0 */
  double gearbox_efficiency;             /**< 0 < eff <= 1: loss (1 - eff) |T| against the motion */
  /* Friction clutch: T = capacity * tanh(slip / slip_ref). */
  double clutch_capacity_nm;    /**< engaged capacity, > 0 */
  double clutch_slip_ref_rad_s; /**< > 0; small values make a stiff locked clutch */
  double shift_release_s;       /**< capacity ramps to 0 (torque interruption), > 0 */
  double shift_pause_s;         /**< time in neutral, >= 0 */
  double shift_engage_s;        /**< capacity ramps back to full, > 0 */
  /* Speed driver (TB_PLANT_DRIVER_SPEED). */
  double driver_kp_per_rad_s; /**< throttle per rad/s of sprocket speed error */
  double driver_ki_per_rad;   /**< throttle per rad of integrated error */
  double brake_max_nm;        /**< service brake of the speed driver at each sprocket, >= 0
                                   (0: no brake); the driver brakes when its throttle
                                   demand goes below zero */
  double upshift_rad_s;       /**< engine speed for an upshift */
  double downshift_rad_s;     /**< engine speed for a downshift, < upshift */
  /* Scripts: when present they replace the matching inputs, so that a bench file alone can
   * drive a run. Read at each step start. */
  struct tb_plant_script throttle_script; /**< throttle, linear (DRIVER_THROTTLE) */
  struct tb_plant_script gear_script;     /**< gear, held from each time (DRIVER_THROTTLE) */
  struct tb_plant_script speed_trace;     /**< target sprocket speed, linear (DRIVER_SPEED) */
  size_t n_run_traces;                    /**< speed traces per run, 0..TB_PLANT_RUN_TRACES */
  struct tb_plant_script run_traces[TB_PLANT_RUN_TRACES]; /**< run k (inputs.script_run) uses trace
                                             k mod n, in place of speed_trace */
  /* Plain torque sources on the sprockets (TB_PLANT_DRIVE_TORQUE), evaluated in continuous
   * time inside the integration. */
  struct tb_plant_torque_source source[TB_PLANT_SIDES];
};

/** How the plant integrates its equations (docs/plant.md, "Integration"). */
enum tb_plant_solver {
  TB_PLANT_SOLVER_DIRK, /**< default: a one-step implicit Runge-Kutta method (tb_ode
                             TB_ODE_DIRK); a held input that changes at a step boundary
                             needs no restart */
  TB_PLANT_SOLVER_BDF   /**< CVODE BDF restarted at every change of a held input (the
                             earlier solver, kept as a reference for comparisons) */
};

/** A whole bench. Fill with tb_plant_cfg_default(), then change what differs. */
struct tb_plant_cfg {
  enum tb_plant_rig rig;
  struct tb_plant_station station[TB_PLANT_SIDES];
  struct tb_plant_flywheel flywheel;
  struct tb_plant_vehicle vehicle;
  double initial_speed_rad_s;  /**< every body at t = 0, sprocket side */
  uint64_t seed;               /**< sensor noise seed: same seed and inputs, same outputs */
  bool drive_fault_torque_off; /**< true (default): a drive fault removes the motor torque at
                                    once; false: the caller's drive model (tb_co_drive) does
                                    its fault reaction and the plant only reports the fault */
  double rtol;                 /**< solver relative and absolute tolerance (default 1e-8; the
                                    earlier BDF used 1e-7) */
  enum tb_plant_solver solver; /**< integration method (default TB_PLANT_SOLVER_DIRK) */
};

/** Inputs held constant over one tb_plant_step (zero-order hold of the control period). */
struct tb_plant_inputs {
  double motor_cmd_nm[TB_PLANT_SIDES];    /**< load motor torque command, motor shaft (CST) */
  bool drive_enabled[TB_PLANT_SIDES];     /**< drive in Operation Enabled; false: no torque */
  double throttle;                        /**< 0..1 (DRIVER_THROTTLE) */
  int gear;                               /**< 1..n_gears (DRIVER_THROTTLE); a change shifts */
  double target_speed_rad_s;              /**< sprocket speed target (DRIVER_SPEED) */
  double drive_torque_nm[TB_PLANT_SIDES]; /**< sprocket torque (DRIVE_TORQUE) */
  bool script_clock;    /**< evaluate the driver's scripts at script_time_s, not plant time */
  double script_time_s; /**< script time when script_clock (e.g. time since the run began) */
  unsigned script_run;  /**< which run this is (0, 1, ...): selects a per-run speed trace */
};

/** Sensor readings of one station, as the devices would send them. */
struct tb_plant_reading {
  double torque_nm;      /**< torque meter, sample-and-hold */
  int64_t encoder_count; /**< encoder position in counts, sample-and-hold */
  double position_rad;   /**< encoder_count converted to rad */
  double speed_rad_s;    /**< from the last two encoder samples */
  double torque_time_s;  /**< time of the torque sample */
  double encoder_time_s; /**< time of the encoder sample */
  bool torque_new;       /**< a torque sample was taken during the last step */
  bool encoder_new;      /**< an encoder sample was taken during the last step */
};

/** True physical state of one station (for tests and the truth topic). */
struct tb_plant_truth {
  double motor_torque_nm; /**< at the motor shaft */
  double shaft_torque_nm; /**< torque the sprocket side applies to the bench */
  double bench_speed_rad_s;
  double bench_position_rad; /**< bench side of the shaft (the drive's own encoder / ratio) */
  double load_speed_rad_s;   /**< sprocket side of the shaft */
  double load_position_rad;
  double temperature_c;
  double friction_scale;
  double motor_gain_scale;
  double drive_torque_nm; /**< vehicle rig: the vehicle's net driving torque at this sprocket
                               (driveline output after the gearbox's losses, with the brake,
                               less the sprocket's own friction): eq. 6's T_e, 0 otherwise */
};

struct tb_plant_outputs {
  double t_s;
  struct tb_plant_reading reading[TB_PLANT_SIDES];
  struct tb_plant_truth truth[TB_PLANT_SIDES];
  double engine_speed_rad_s;
  double engine_torque_nm;
  double clutch_torque_nm;
  double throttle; /**< throttle actually applied (driver, governor) */
  int gear;        /**< engaged gear, 0 while in neutral during a shift */
  bool shifting;
  double energy_in_j;         /**< work by motors, engine, torque sources and spikes */
  double energy_dissipated_j; /**< friction, damping, clutch slip, reducer/gearbox losses */
  double energy_stored_j;     /**< kinetic + shaft elastic energy, minus its value at t = 0 */
  struct tb_plant_fault_state faults; /**< faults active during the last step */
};

typedef struct tb_plant tb_plant;

/**
 * Fill cfg with the defaults of a rig: the paper's eq. 39-40 station, the 400 kg*m^2 plate
 * at 1:2.36, and a 30 t tracked vehicle with a diesel engine and a six-speed gearbox.
 * Does not allocate; cycle-safe. @return TB_OK or TB_EINVAL (NULL cfg, unknown rig).
 */
TB_MUST_CHECK int tb_plant_cfg_default(struct tb_plant_cfg *cfg, enum tb_plant_rig rig);

/**
 * Check a configuration. On failure writes "field: value: allowed range" to err (if not
 * NULL). Does not allocate; cycle-safe. @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_plant_cfg_check(const struct tb_plant_cfg *cfg, char *err, size_t errlen);

/**
 * Equivalent inertia on the sprocket side of the left shaft, excluding the left bench:
 * flywheel J_plates ratio^2, the right bench in back-to-back, the sprocket in the vehicle.
 * Cycle-safe.
 */
double tb_plant_load_inertia_kgm2(const struct tb_plant_cfg *cfg);

/**
 * Create a plant at t = 0 with the configuration copied in and a fault schedule (may be
 * NULL; copied). Allocates (the plant and its SUNDIALS integrator); not cycle-safe.
 * @return TB_OK, TB_EINVAL (bad cfg; message in err), TB_ENOMEM, TB_ESOLVER.
 */
TB_MUST_CHECK int tb_plant_create(tb_plant **out, const struct tb_plant_cfg *cfg,
                                  const struct tb_plant_faults *faults, char *err, size_t errlen);

/**
 * Advance by dt_s with the inputs held, sampling sensors at their frame instants in the
 * step, and fill out. Faults, gear changes and step sources take effect at step
 * boundaries; time is kept in whole nanoseconds, so 1000 steps of 1 ms end at exactly 1 s.
 * Does not allocate; cycle-safe.
 * @param dt_s control period, 1e-6..1 s, rounded to whole nanoseconds
 * @return TB_OK, TB_EINVAL (bad argument or input out of range), TB_ESOLVER.
 */
TB_MUST_CHECK int tb_plant_step(tb_plant *p, double dt_s, const struct tb_plant_inputs *in,
                                struct tb_plant_outputs *out);

/** Current simulated time in seconds. Cycle-safe. */
double tb_plant_time(const tb_plant *p);

/** Internal solver steps taken since creation (for benchmarks and diagnostics). Cycle-safe. */
long tb_plant_solver_steps(const tb_plant *p);

/** The solver's work since creation (for benchmarks and diagnostics). */
struct tb_plant_solver_stats {
  long steps;      /**< internal steps */
  long rhs_evals;  /**< evaluations of the model's right-hand side, Jacobians included */
  long jac_evals;  /**< Jacobian evaluations */
  long lin_setups; /**< factorisations of the Newton matrix */
  long restarts;   /**< restarts at held-input changes (TB_PLANT_SOLVER_BDF only) */
};

/** Fill st with the solver's work counters. Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (NULL argument) or TB_ESOLVER. */
TB_MUST_CHECK int tb_plant_solver_stats(const tb_plant *p, struct tb_plant_solver_stats *st);

/** The configuration in force (read only). Cycle-safe. */
const struct tb_plant_cfg *tb_plant_config(const tb_plant *p);

/** Free a plant and clear *p; NULL and *p == NULL are accepted. */
void tb_plant_destroy(tb_plant **p);

/** Text name of a rig ("vehicle", "flywheel", "back-to-back"). Cycle-safe. */
const char *tb_plant_rig_name(enum tb_plant_rig rig);

/** Text name of a solver ("dirk", "bdf"), as in bench files. Cycle-safe. */
const char *tb_plant_solver_name(enum tb_plant_solver solver);

#ifdef __cplusplus
}
#endif
#endif
