/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cal_rig: the calibration rig in one process: the bench simulator's physics (tb_plant)
 * and a station control core (tb_stc) per side in lock-step, without CAN or DDS. */
#ifndef TB_CALIB_RIG_H
#define TB_CALIB_RIG_H

#include <stdbool.h>
#include <stddef.h>

#include "tb/error.h"
#include "tb/plant.h"
#include "tb/station_core.h"
#include "tb/station_file.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Time is simulated: tb_cal_rig_step advances the plant by one control period, whatever the
 * wall clock does, so a procedure gives the same figures on an idle and a loaded machine.
 * One thread per rig. The command of a cycle reaches the drive in the next period, as it
 * would over CAN. All torques and speeds are on the sprocket side.
 */

/** Changes to the bench file's flywheel (NAN: keep the file's value). */
struct tb_cal_rig_overrides {
  double plate_kgm2; /**< flywheel plates, 50..1000 */
  double gear_ratio; /**< flywheel gearbox, >= 1 */
};

/** Recorded samples of one side (heap arrays of cap entries, n of them filled). */
struct tb_cal_rig_rec {
  size_t n, cap;
  double *t_s;                 /**< simulated time of the cycle (plant time) */
  double *speed_rad_s;         /**< encoder */
  double *torque_meas_nm;      /**< torque meter */
  double *target_accel_rad_s2; /**< the station's target acceleration, NAN unpowered */
  double *torque_cmd_nm;       /**< the station's command, 0 unpowered */
};

/** A rig: caller-owned, tb_cal_rig_open / tb_cal_rig_close. */
struct tb_cal_rig {
  tb_plant *plant;
  struct tb_plant_cfg pcfg;
  struct tb_stc core[TB_PLANT_SIDES];
  struct tb_stc_vehicle veh[TB_PLANT_SIDES];
  bool active[TB_PLANT_SIDES];   /**< a station runs this side (present and powered) */
  double dt_s;                   /**< control period */
  double cmd_nm[TB_PLANT_SIDES]; /**< last command (applied one period late, as over CAN) */
  struct tb_plant_inputs in;
  struct tb_plant_outputs out;
  struct tb_stc_in sin[TB_PLANT_SIDES];
  struct tb_cal_rig_rec rec[TB_PLANT_SIDES];
};

/**
 * Load the bench file (a flywheel or back-to-back rig), create the plant and a station core
 * per present, powered side (both with the same station settings, as two tb-station
 * processes with one file), configured with a flat-road vehicle (unused by the torque and
 * inertia modes) and brought to READY; the record then starts empty.
 * @param rate_hz control rate, > 0
 * @param ov may be NULL
 * @param cap samples recorded per side (further ones are not recorded)
 * Allocates; not cycle-safe. err says what is wrong ("FILE: rig: vehicle is not a
 * calibration rig ...").
 * @return TB_OK, TB_EINVAL, TB_ENOMEM or the plant's or station's error.
 */
TB_MUST_CHECK int tb_cal_rig_open(struct tb_cal_rig *r, const char *bench_path, double rate_hz,
                                  const struct tb_stc_settings *station,
                                  const struct tb_cal_rig_overrides *ov, size_t cap, char *err,
                                  size_t err_len);

/** Free what tb_cal_rig_open allocated (after a successful open only). */
void tb_cal_rig_close(struct tb_cal_rig *r);

/**
 * Start a side in torque (torque_nm, N·m) or inertia (inertia_kgm2, kg·m²) mode.
 * @return TB_OK, TB_EINVAL (no powered station there), TB_ESTATE (refused; err says why).
 */
TB_MUST_CHECK int tb_cal_rig_start(struct tb_cal_rig *r, int side, enum tb_stc_mode mode,
                                   double torque_nm, double inertia_kgm2, char *err,
                                   size_t err_len);

/** Change a running torque-mode side's set point, N·m (slewed by the station core). */
void tb_cal_rig_set_torque(struct tb_cal_rig *r, int side, double torque_nm);

/**
 * One control period: stations, plant, record. No allocation.
 * @return TB_OK, TB_EFAULT (a station stopped on an alarm: err names it), or the core's or
 * plant's error.
 */
TB_MUST_CHECK int tb_cal_rig_step(struct tb_cal_rig *r, char *err, size_t err_len);

/** Measured speed of a side (encoder), rad/s. */
double tb_cal_rig_speed(const struct tb_cal_rig *r, int side);

#ifdef __cplusplus
}
#endif
#endif
