/* SPDX-License-Identifier: Apache-2.0 */
/* tb-calib's in-process rig: the bench simulator's physics (tb_plant) and the station's
 * control core (tb_stc) in lock-step, without CAN or DDS. */
#ifndef TB_CALIB_RIG_H
#define TB_CALIB_RIG_H

#include <stdbool.h>
#include <stddef.h>

#include "tb/plant.h"
#include "tb/station_core.h"
#include "tb/station_file.h"

/** Changes to the bench file's flywheel (NAN: keep the file's value). */
struct rig_overrides {
  double plate_kgm2; /**< flywheel plates, 50..1000 */
  double gear_ratio; /**< flywheel gearbox, >= 1 */
};

/** Recorded samples of one side (heap arrays of cap entries). */
struct rig_rec {
  size_t n, cap;
  double *t_s, *speed_rad_s, *torque_meas_nm, *target_accel_rad_s2, *torque_cmd_nm;
};

struct rig {
  tb_plant *plant;
  struct tb_plant_cfg pcfg;
  struct tb_stc core[TB_PLANT_SIDES];
  struct tb_stc_vehicle veh[TB_PLANT_SIDES];
  bool active[TB_PLANT_SIDES]; /* a station runs this side (present and powered) */
  double dt_s;
  double cmd_nm[TB_PLANT_SIDES]; /* last command (applied one period late, as over CAN) */
  struct tb_plant_inputs in;
  struct tb_plant_outputs out;
  struct tb_stc_in sin[TB_PLANT_SIDES];
  struct rig_rec rec[TB_PLANT_SIDES];
};

/**
 * Load the bench file, create the plant and a station core per present, powered side
 * (both with the same station settings, as two tb-station processes with one file),
 * configured with a flat-road vehicle (unused by the torque and inertia modes) and brought
 * to READY. cap: samples recorded per side. Allocates. @return TB_OK or an error (err).
 */
int rig_open(struct rig *r, const char *bench_path, double rate_hz,
             const struct tb_stc_settings *station, const struct rig_overrides *ov, size_t cap,
             char *err, size_t err_len);
void rig_close(struct rig *r);

/** Start a side in torque (setpoint N·m) or inertia (J kg·m²) mode. */
int rig_start(struct rig *r, int side, enum tb_stc_mode mode, double torque_nm, double inertia_kgm2,
              char *err, size_t err_len);

/** Change a running torque-mode side's set point (slewed by the station core). */
void rig_set_torque(struct rig *r, int side, double torque_nm);

/** One period: stations, plant, record. @return TB_OK or an error (err). */
int rig_step(struct rig *r, char *err, size_t err_len);

/** Measured speed of a side (encoder). */
double rig_speed(const struct rig *r, int side);

#endif
