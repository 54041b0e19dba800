/* SPDX-License-Identifier: Apache-2.0 */
/* tb_stc_settings: the station-core part of a station file (deploy/stations/): rated speed,
 * physical inertia, the control section and the limits; shared by tb-station and tb-calib
 * so that a calibration runs with the station's own settings. */
#ifndef TB_STATION_FILE_H
#define TB_STATION_FILE_H

#include <stdbool.h>
#include <stddef.h>

#include "tb/config.h"
#include "tb/error.h"
#include "tb/station_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The keys of deploy/stations/station.yaml that set up tb_stc (sprocket side). */
struct tb_stc_settings {
  double rated_speed_rad_s;     /**< overspeed warns above, stops at 1.1x, trips at 1.2x */
  double physical_inertia_kgm2; /**< vehicle inertia physically on the shaft */
  /* control: */
  double q_tau_s;              /**< DOB filter time constant */
  double kp, ki;               /**< PI gains, N·m per rad/s and per rad */
  double nominal_inertia_kgm2; /**< DOB nominal inertia */
  double rate_limit_nm_s;      /**< command slew limit */
  double drive_lag_a2_s2;      /**< the drive's torque lag (eq. 39) */
  double drive_lag_a1_s;
  double drive_comp_tau_s;      /**< compensated lag; 0: no compensation */
  bool torque_ff;               /**< feed the measured driving torque forward */
  double torque_ff_lead_s;      /**< lead of that feedforward in inertia mode; 0: static */
  double torque_ff_lead_pole_s; /**< the lead's pole */
  double road_torque_ff_lead_s; /**< the lead in road-load mode; 0: static */
  double speed_filter_tau_s;    /**< the loop's speed filter 1/(tau s + 1)²; 0: none */
  /* limits: */
  double command_torque_nm;    /**< controller output limit */
  double torque_limit_nm;      /**< measured torque: controlled stop above, e-stop at 1.25x */
  double tracking_limit_rad_s; /**< tracking error: warn above half, stop after 0.5 s above */
  unsigned overrun_stop_count; /**< missed periods within overrun_window_s: controlled stop */
  double overrun_window_s;
  double inertia_min_kgm2, inertia_max_kgm2; /**< inertia mode's set points taken */
};

/** The defaults: the values written in deploy/stations/station.yaml (the loop's from
 * tb_stc_cfg_default, so that the two cannot differ; test_station_file checks the file).
 * Does not allocate. */
void tb_stc_settings_default(struct tb_stc_settings *s);

/**
 * Read rated_speed_rad_s, physical_inertia_kgm2, control: and limits: from a station file's
 * root mapping into *s (keys absent keep *s's values; unknown keys inside control: and
 * limits: are errors; the root's other keys are the caller's to check). rate_hz is the
 * control rate, for the range of drive_comp_tau_s. Errors go to the document's message
 * (FILE:LINE: field: problem). Does not allocate beyond the document. @return TB_OK or
 * TB_ERANGE / TB_EINVAL.
 */
TB_MUST_CHECK int tb_stc_settings_parse(tb_cfg_doc *doc, const tb_cfg_node *root, double rate_hz,
                                        struct tb_stc_settings *s);

/**
 * Load a station file's core settings (the other keys are not looked at; tb-station checks
 * them). The control rate is the file's control_rate_hz (1000 if absent). Allocates while
 * loading. @return TB_OK, or an error with err = "FILE:LINE: field: problem".
 */
TB_MUST_CHECK int tb_stc_settings_load(const char *path, struct tb_stc_settings *s, double *rate_hz,
                                       char *err, size_t err_len);

/**
 * The station core's configuration for a control period: tb_stc_cfg_default with these
 * settings. Does not validate (tb_stc_init does). Does not allocate.
 */
void tb_stc_settings_apply(const struct tb_stc_settings *s, double dt_s, struct tb_stc_cfg *cfg);

#ifdef __cplusplus
}
#endif
#endif
