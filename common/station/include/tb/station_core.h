/* SPDX-License-Identifier: Apache-2.0 */
/* tb_stc: one load station's control cycle without I/O: state machine, safety monitor,
 * vehicle model, 2-DOF controller and the calibration modes, composed. */
#ifndef TB_STATION_CORE_H
#define TB_STATION_CORE_H

#include <stdbool.h>
#include <stdint.h>

#include "tb/control.h"
#include "tb/error.h"
#include "tb/hull.h"
#include "tb/safety.h"
#include "tb/station.h"
#include "tb/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Threads: the control thread owns a tb_stc and calls tb_stc_step every cycle and the
 * tb_stc_cmd_* functions between cycles. A vehicle (tb_stc_vehicle) is prepared by another
 * thread (it allocates the model's integrator) while the core does not use it, then
 * handed over by tb_stc_cmd_configure; see services/station.
 * All torques and speeds are on the sprocket side; torque commands have the sign of the
 * vehicle's driving torque (positive drives forward).
 */

/** Station modes; numerically equal to tb::StationMode. */
enum tb_stc_mode { TB_STC_OFF = 0, TB_STC_ROAD_LOAD = 1, TB_STC_TORQUE = 2, TB_STC_INERTIA = 3 };

/** What the drive should do (maps onto tb_co_master_request). */
enum tb_stc_drive {
  TB_STC_DRIVE_DISABLE = 0,
  TB_STC_DRIVE_ENABLE = 1,
  TB_STC_DRIVE_QUICK_STOP = 2
};

struct tb_stc_cfg {
  double dt_s;                    /**< control period */
  struct tb_ctl_2dof_cfg ctl;     /**< speed loop (tb_ctl_2dof_defaults(dt_s) is a start) */
  struct tb_safety_limits limits; /**< safety limits */
  double stop_decel_rad_s2;       /**< controlled stop: target speed ramp, > 0 */
  double stop_torque_rate_nm_s;   /**< controlled stop: torque ramp to zero, > 0 */
  double stop_speed_eps_rad_s;    /**< |ω| below this counts as stopped, > 0 */
  double stop_margin_s;           /**< a controlled stop may take its ramps' time (the larger
                                       of target and measured speed over stop_decel, the
                                       command over the torque rate) plus
                                       this; beyond it: ALARM_STOP_TIMEOUT, e-stop; > 0 */
  double torque_mode_rate_nm_s;   /**< torque mode: setpoint slew limit, > 0 */
  double inertia_min_kgm2;        /**< inertia mode: the smallest set point taken, > 0 */
  double inertia_max_kgm2;        /**< inertia mode: the largest set point taken */
  double physical_inertia_kgm2;   /**< inertia of the vehicle side physically on this
                                       shaft (its sprocket, ...), taken off the simulated
                                       share of J_e; >= 0 */
  double road_torque_ff_lead_s;   /**< the measured-torque lead in road-load mode (ctl's
                                       torque_ff_lead_s is the inertia mode's): the vehicle's
                                       drivetrain behind the meter makes a lead there unstable
                                       on a warm bench (docs/control.md); 0: static */
  struct tb_ctl_drive_comp_cfg drive_comp; /**< drive-lag compensation of every mode's
                                                command (tau_s 0: off); when on, the DOB's
                                                nominal motor lag is the compensated one */
};

/** A configured vehicle for one side: prepared outside the cycle. */
struct tb_stc_vehicle {
  struct tb_veh_params params;
  struct tb_veh_profile profile;
  struct tb_veh_model model; /**< initialised by tb_stc_vehicle_prepare */
  double share;              /**< this side's share of J_e and of the road load */
  bool ready;
  enum tb_veh_kind kind; /**< TB_VEH_HULL: the coupled hull below runs instead of model */
  struct tb_hull hull;   /**< initialised by tb_stc_vehicle_prepare_hull */
  int side;              /**< hull: 0 this station drives the left sprocket, 1 the right */
};

/** Measurements and communication health for one cycle. */
struct tb_stc_in {
  double dt_s;
  double speed_rad_s;  /**< encoder, sprocket side */
  double torque_nm;    /**< torque meter: the vehicle's driving torque on this side */
  bool drive_enabled;  /**< drive in operation enabled */
  bool drive_fault;    /**< drive fault state or an EMCY */
  bool heartbeat_lost; /**< a node's heartbeat timed out */
  bool bus_off;
  bool master_alive; /**< scenario master's liveliness */
  uint32_t new_overruns;
  uint32_t new_ring_overflows;
  bool sensor_missing; /**< no sensor reading received yet (the values are placeholders):
                            no plausibility check on them, and no start */
  /* The other station's measurements of the previous cycle, for the coupled hull (both
   * stations step their copy with both torques of cycle k - 1; docs/vehicle.md). */
  bool peer_valid;         /**< peer_* are the other side's values of the previous cycle */
  double peer_torque_nm;   /**< its torque meter */
  double peer_speed_rad_s; /**< its encoder */
};

/** One cycle's record (the station turns it into a tb::StationSample). */
struct tb_stc_sample {
  uint64_t seq; /**< numbered from 0 at every start; counts only running/stopping cycles */
  double torque_meas_nm, speed_meas_rad_s;
  double target_speed_rad_s, target_accel_rad_s2;
  double torque_cmd_nm, dob_estimate_nm;
  double distance_m, grade_rad, inclination_rad, road_torque_nm;
};

struct tb_stc_out {
  double torque_cmd_nm;    /**< to the drive (after the drive-lag compensation) */
  enum tb_stc_drive drive; /**< what the drive should do */
  bool record;             /**< sample is part of the run (running or stopping) */
  struct tb_stc_sample sample;
  uint32_t raised_alarms; /**< (1 << tb_safety_alarm) raised this cycle */
  enum tb_st_state state; /**< state after this cycle */
};

struct tb_stc {
  struct tb_stc_cfg cfg;
  struct tb_st_machine sm;
  struct tb_safety safety;
  struct tb_ctl_2dof loop;
  struct tb_ctl_inertia inertia;
  struct tb_ctl_rate torque_rate;
  struct tb_ctl_drive_comp drive_comp;
  struct tb_stc_vehicle *veh; /**< in force; NULL when not configured */
  enum tb_stc_mode mode;
  double torque_setpoint_nm, inertia_setpoint_kgm2;
  double target_speed_rad_s, target_accel_rad_s2, last_cmd_nm;
  double last_torque_nm;   /**< torque meter of the last cycle (bumpless start; the hull's
                                own input) */
  double last_speed_rad_s; /**< encoder of the last cycle (the hull's start) */
  bool hull_fresh;         /**< hull: reset it in the first running cycle */
  bool sensor_missing;     /**< of the last cycle: a start is refused */
  struct tb_veh_out vout;
  uint64_t seq;
  bool stop_torque_phase;
  double stop_elapsed_s, stop_budget_s; /**< time in STOPPING and what it may take (< 0: not
                                             stopping) */
  bool want_enable;       /**< the drive is to be enabled (from configure until a stop) */
  bool setpoint_rejected; /**< the last start named a set point out of range (msg says
                               which); cleared by the next configure or start */
  char msg[160];          /**< last rejection or fault text */
};

/**
 * Check cfg, set up the loop. Not cycle-safe (discretisation). msg names a bad field.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_stc_init(struct tb_stc *c, const struct tb_stc_cfg *cfg, char *msg,
                              size_t len);

/** Defaults for a control period, a rated sprocket speed and torque. */
void tb_stc_cfg_default(struct tb_stc_cfg *cfg, double dt_s, double rated_speed_rad_s,
                        double rated_torque_nm);

/**
 * Prepare a vehicle: validate, copy, initialise the model for this side's share (less the
 * physically present inertia). Allocates (integrator): outside the cycle, on a vehicle the
 * core does not use. msg names the bad field ("vehicle_params.mass_kg: ...").
 * @return TB_OK or the tb_veh_model_init error.
 */
TB_MUST_CHECK int tb_stc_vehicle_prepare(struct tb_stc_vehicle *v, const struct tb_stc_cfg *cfg,
                                         const struct tb_veh_params *p,
                                         const struct tb_veh_profile *profile, double share,
                                         char *msg, size_t len);

/**
 * Prepare the vehicle a configure step needs where the run's mode does not use the model
 * (torque, inertia: calibration rigs, tests): the paper's 30 t vehicle on a flat road, share
 * 0.5. As tb_stc_vehicle_prepare otherwise (allocates; outside the cycle).
 */
TB_MUST_CHECK int tb_stc_vehicle_prepare_flat(struct tb_stc_vehicle *v,
                                              const struct tb_stc_cfg *cfg, char *msg, size_t len);
/**
 * Prepare the coupled hull for one station: side 0 drives the left sprocket, 1 the right.
 * Both stations must prepare the same params and profile, so that their copies are one
 * hull. The physical inertia on this shaft (cfg) is taken off each side's J_s, so both
 * stations' cfg must give the same. Allocates (integrator): outside the cycle.
 * @return TB_OK or the tb_hull_init error (msg names the field).
 */
TB_MUST_CHECK int tb_stc_vehicle_prepare_hull(struct tb_stc_vehicle *v,
                                              const struct tb_stc_cfg *cfg,
                                              const struct tb_hull_params *p,
                                              const struct tb_veh_profile *profile, int side,
                                              char *msg, size_t len);
void tb_stc_vehicle_release(struct tb_stc_vehicle *v);

/* Commands (between cycles, from the control thread). TB_ESTATE when the state machine
 * refuses them. Cycle-safe. */
TB_MUST_CHECK int tb_stc_cmd_configure(struct tb_stc *c, struct tb_stc_vehicle *v);
TB_MUST_CHECK int tb_stc_cmd_reject(struct tb_stc *c, const char *why);
TB_MUST_CHECK int tb_stc_cmd_start(struct tb_stc *c, enum tb_stc_mode mode, double torque_nm,
                                   double inertia_kgm2, double speed_rad_s);
TB_MUST_CHECK int tb_stc_cmd_stop(struct tb_stc *c);
TB_MUST_CHECK int tb_stc_cmd_estop(struct tb_stc *c);
/** Reset from fault / e-stop: refused (TB_ESTATE) while a cause is still present. */
TB_MUST_CHECK int tb_stc_cmd_reset(struct tb_stc *c, const struct tb_stc_in *now);

/** One control cycle. Cycle-safe: no allocation, no I/O. @return TB_OK or TB_ESOLVER. */
TB_MUST_CHECK int tb_stc_step(struct tb_stc *c, const struct tb_stc_in *in, struct tb_stc_out *out);

/** The vehicle in force (NULL when none): the caller may release the previous one. */
const struct tb_stc_vehicle *tb_stc_vehicle_in_force(const struct tb_stc *c);

#ifdef __cplusplus
}
#endif
#endif
