/* SPDX-License-Identifier: Apache-2.0 */
/* tb_station: the load station's state machine (idle → configured → ready → running →
 * stopping; fault; e-stop), driven by run control, drive state and the safety monitor. */
#ifndef TB_STATION_H
#define TB_STATION_H

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** States; numerically equal to tb::StationState. */
enum tb_st_state {
  TB_ST_IDLE = 0,       /**< no valid parameters; drive disabled */
  TB_ST_CONFIGURED = 1, /**< parameters valid; drive disabled */
  TB_ST_READY = 2,      /**< drive enabled (operation enabled), holding zero torque */
  TB_ST_RUNNING = 3,    /**< the commanded mode is active */
  TB_ST_STOPPING = 4,   /**< controlled stop: model speed and torque ramp to zero */
  TB_ST_FAULT = 5,      /**< stopped after a fault; needs a reset */
  TB_ST_ESTOP = 6,      /**< emergency stop: drive quick-stopped and disabled; needs a reset */
  TB_ST_COUNT
};

enum tb_st_event {
  TB_EV_CONFIGURE_OK,       /**< a configure command with valid parameters */
  TB_EV_CONFIGURE_REJECTED, /**< a configure command whose parameters were rejected */
  TB_EV_DRIVE_ENABLED,      /**< the drive reached operation enabled */
  TB_EV_DRIVE_DISABLED,     /**< the drive left operation enabled by itself */
  TB_EV_START,              /**< run-control start */
  TB_EV_STOP,               /**< run-control stop */
  TB_EV_STOP_DONE,          /**< the controlled-stop ramp has finished */
  TB_EV_FAULT_STOP,         /**< the safety monitor asks for a controlled stop */
  TB_EV_ESTOP,              /**< run-control e-stop or the safety monitor's e-stop */
  TB_EV_RESET,              /**< run-control reset, with every cause cleared */
  TB_EV_COUNT
};

/** What the station must do on a transition. */
enum tb_st_action {
  TB_ACT_NONE,
  TB_ACT_ENABLE_DRIVE,    /**< run the CiA 402 sequence to operation enabled */
  TB_ACT_START_CONTROL,   /**< reset the controller and model (bumpless) and run */
  TB_ACT_CONTROLLED_STOP, /**< begin the ramp down */
  TB_ACT_DISABLE_DRIVE,   /**< torque zero, then disable voltage */
  TB_ACT_QUICK_STOP       /**< CiA 402 quick stop, then disable */
};

struct tb_st_machine {
  enum tb_st_state state;
  int stop_is_fault; /**< the current STOPPING ends in FAULT rather than CONFIGURED */
};

void tb_st_init(struct tb_st_machine *m);

/**
 * Apply an event. Illegal events leave the state unchanged.
 * @param action what to do now (TB_ACT_NONE when nothing)
 * @return TB_OK or TB_ESTATE (not allowed in this state). Cycle-safe.
 */
TB_MUST_CHECK int tb_st_handle(struct tb_st_machine *m, enum tb_st_event ev,
                               enum tb_st_action *action);

/** Names for logs and status messages. */
const char *tb_st_state_name(enum tb_st_state s);
const char *tb_st_event_name(enum tb_st_event e);

#ifdef __cplusplus
}
#endif
#endif
