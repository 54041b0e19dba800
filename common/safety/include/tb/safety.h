/* SPDX-License-Identifier: Apache-2.0 */
/* tb_safety: the load station's safety monitor, graded actions from per-cycle checks. */
#ifndef TB_SAFETY_H
#define TB_SAFETY_H

#include <stdbool.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Graded actions, in increasing order; numerically equal to tb::Severity. */
enum tb_safety_action {
  TB_SAFETY_NONE = 0,            /**< nothing to do (tb::SEV_INFO) */
  TB_SAFETY_WARN = 1,            /**< report, keep running */
  TB_SAFETY_CONTROLLED_STOP = 2, /**< ramp the model speed down, torque to zero, disable */
  TB_SAFETY_ESTOP = 3            /**< quick stop and disable the drive now */
};

/** What was found; numerically equal to tb::AlarmCode. */
enum tb_safety_alarm {
  TB_ALARM_NONE = 0,
  TB_ALARM_PARAM_REJECTED = 1,
  TB_ALARM_OVERSPEED = 2,
  TB_ALARM_OVERTORQUE = 3,
  TB_ALARM_TRACKING_ERROR = 4,
  TB_ALARM_SENSOR_IMPLAUSIBLE = 5,
  TB_ALARM_DRIVE_FAULT = 6,
  TB_ALARM_HEARTBEAT_LOST = 7,
  TB_ALARM_BUS_OFF = 8,
  TB_ALARM_CYCLE_OVERRUN = 9,
  TB_ALARM_MASTER_LOST = 10,
  TB_ALARM_RING_OVERFLOW = 11,
  TB_ALARM_STOP_TIMEOUT = 12, /**< a controlled stop did not finish in its time: e-stop */
  TB_ALARM_RECORD_LOST = 13,  /**< the recorder lost samples of this side (raised by the
                                   station's main thread, not by tb_safety: docs/station.md) */
  TB_ALARM_COUNT
};

/** Limits, all on the sprocket side. tb_safety_limits_default() fills sane values. */
struct tb_safety_limits {
  double warn_speed_rad_s;         /**< |ω| above: warn */
  double max_speed_rad_s;          /**< |ω| above: controlled stop */
  double trip_speed_rad_s;         /**< |ω| above: e-stop */
  double max_torque_nm;            /**< |T| above: controlled stop */
  double trip_torque_nm;           /**< |T| above: e-stop */
  double tracking_warn_rad_s;      /**< |ω_target − ω| above: warn */
  double tracking_max_rad_s;       /**< |ω_target − ω| above for tracking_hold_s: stop */
  double tracking_hold_s;          /**< how long the tracking error may stay above max */
  double max_accel_rad_s2;         /**< a speed change over plausibility_window_s implying
                                        more than this is implausible */
  double plausibility_window_s;    /**< the speed jump is judged over this window (0.02 s):
                                        an encoder's speed is a difference of angles, so one
                                        period's change carries its angle noise divided by
                                        the period (1e-4 rad of noise: 0.25 rad/s at 1 kHz);
                                        over the window the same jump limit holds, the noise
                                        is that of two samples; (0, 0.1] s */
  double max_torque_rate_nm_s;     /**< a torque jump implying more than this is implausible */
  double stuck_hold_s;             /**< a bit-identical reading for this long is stuck */
  double stuck_speed_change_rad_s; /**< the encoder counts as stuck only while the target
                                        speed moved by more than this (at rest or at a
                                        constant speed a noiseless encoder repeats its
                                        reading) */
  uint32_t debounce_cycles;        /**< over-limit checks must hold this many cycles */
  uint32_t overrun_stop_count;     /**< overruns within overrun_window_s: controlled stop */
  double overrun_window_s;         /**< window for counting overruns */
};

/** Everything the monitor looks at in one cycle. */
struct tb_safety_input {
  double dt_s;                 /**< control period */
  double speed_rad_s;          /**< measured sprocket speed */
  double torque_nm;            /**< measured shaft torque */
  double target_speed_rad_s;   /**< vehicle-model target speed */
  bool running;                /**< tracking checks and master loss only matter running */
  bool drive_fault;            /**< drive in fault or an EMCY received */
  bool heartbeat_lost;         /**< a node's heartbeat timed out */
  bool bus_off;                /**< CAN controller bus-off */
  bool master_alive;           /**< the scenario master's liveliness */
  uint32_t new_overruns;       /**< overruns since the previous cycle */
  uint32_t new_ring_overflows; /**< sample ring overflows since the previous cycle */
  bool stop_overdue;           /**< a controlled stop is taking longer than its budget */
  bool sensor_missing;         /**< no sensor reading has arrived yet: the readings are
                                    placeholders, the plausibility checks wait for the
                                    first real one (which becomes their reference) */
};

/** Most samples in the speed plausibility window (0.02 s at up to 6.4 kHz). */
#define TB_SAFETY_SPEED_WINDOW_MAX 128

/** Monitor state, caller memory. */
struct tb_safety {
  struct tb_safety_limits lim;
  bool have_prev;
  double prev_speed, prev_torque;
  double speed_hist[TB_SAFETY_SPEED_WINDOW_MAX]; /**< the last speeds, a ring */
  uint32_t speed_hist_head, speed_hist_n;
  double speed_same_s, torque_same_s;
  double speed_same_target; /**< target speed when the encoder reading last changed */
  double tracking_over_s;
  uint32_t over_speed_n, over_torque_n;
  double overrun_t[64];
  uint32_t overrun_head, overrun_n;
  double t_s;
  enum tb_safety_action latched[TB_ALARM_COUNT]; /**< highest action seen per alarm */
};

/** Result of one cycle. */
struct tb_safety_result {
  enum tb_safety_action action; /**< highest action latched so far */
  uint32_t raised_mask;         /**< alarms (1u << code) raised or escalated now */
};

/** Defaults scaled from the rated speed and torque (sprocket side). */
void tb_safety_limits_default(struct tb_safety_limits *lim, double rated_speed_rad_s,
                              double rated_torque_nm);

/**
 * Check limits for consistency (warn < max < trip, positive times, ...).
 * @param why  text naming the first bad field and its range (may be NULL)
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_safety_limits_check(const struct tb_safety_limits *lim, char *why,
                                         unsigned why_len);

/** Start a monitor. @return TB_OK or TB_EINVAL. Does not allocate. */
TB_MUST_CHECK int tb_safety_init(struct tb_safety *s, const struct tb_safety_limits *lim);

/** Run every check for one cycle. Cycle-safe: no allocation, no I/O. */
void tb_safety_step(struct tb_safety *s, const struct tb_safety_input *in,
                    struct tb_safety_result *out);

/** Latched action of one alarm (TB_SAFETY_NONE when not raised). */
enum tb_safety_action tb_safety_alarm_action(const struct tb_safety *s, enum tb_safety_alarm alarm);

/** Clear latched alarms (operator reset, once causes are gone). */
void tb_safety_reset(struct tb_safety *s);

/** Short name of an alarm code, e.g. "overspeed". */
const char *tb_safety_alarm_name(enum tb_safety_alarm alarm);

#ifdef __cplusplus
}
#endif
#endif
