/* SPDX-License-Identifier: Apache-2.0 */
/* tb_bsim: the bench simulator's core (plant + CANopen devices + bus faults), I/O-free. */
#ifndef TB_BSIM_H
#define TB_BSIM_H

#include <linux/can.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/canopen.h"
#include "tb/error.h"
#include "tb/plant.h"
#include "tb/plant_clock.h"
#include "tb/plant_fault.h"
#include "tb/signal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * One simulated bench: the tb_plant physics and, on each side that has a bus, a CiA 402
 * drive node and a torque-meter/encoder node (tb_co_drive, tb_co_sensor). Frames come in
 * with tb_bsim_rx and go out of tb_bsim_poll_tx; the caller moves them (tb_can in
 * tb-benchsim, an in-memory bus in the unit tests). docs/benchsim.md has the timing.
 *
 * Per control period (CiA 301 synchronous PDOs): the SYNC makes the devices take the last
 * RPDO; tb_bsim_step advances the plant by one period with that command; the devices then
 * latch the new sensor values and their TPDO1s are queued. Lock-step: tb_bsim_step_due()
 * is true once every side with a bus has delivered its SYNC for this period; frames that
 * come on a side after its SYNC wait in a backlog until the step (so the two stations stay
 * in step), up to TB_BSIM_AHEAD_MAX SYNCs: beyond that a station's SYNCs are ignored. Real time:
 * steps come from the phase-locked clock (tb_bsim_next_tick_ns), and a side whose SYNC is missing
 * is stepped anyway and counted.
 *
 * Times: now_ns is CLOCK_MONOTONIC in real time and ignored in lock-step, where the
 * devices run on simulated time (epoch_ns + steps * period), so that runs repeat.
 * Nothing here allocates except tb_bsim_create; every other function is cycle-safe.
 */

/** Frames waiting to go out per side (delayed frames included). */
#define TB_BSIM_OUTBOX 256
/** Frames held per side in lock-step between a side's SYNC and the step. */
#define TB_BSIM_BACKLOG 256
/** Lock-step: SYNCs held per side for a station that runs ahead (its own timeouts). */
#define TB_BSIM_AHEAD_MAX 64

struct tb_bsim_cfg {
  struct tb_plant_cfg plant;     /**< the bench (tb_plant_bench_load) */
  struct tb_plant_faults faults; /**< fault schedule (bench file + --faults) */
  bool bus[TB_PLANT_SIDES];      /**< side has a bus (and its two devices) */
  uint8_t drive_node;            /**< 1..127, default 5 */
  uint8_t sensor_node;           /**< 1..127, != drive_node, default 6 */
  int64_t period_ns;             /**< control period, 10 us .. 1 s */
  enum tb_plant_clock_mode clock;
  int64_t phase_ns;           /**< real time: step this long after SYNC, 0..period */
  uint64_t seed;              /**< frame-fault decisions (drop rate) */
  double rated_torque_nm;     /**< drive's 0x6076 until the master writes it, > 0 */
  int64_t quick_stop_ramp_ns; /**< drive quick stop / fault reaction ramp, >= 0 */
  int64_t epoch_ns;           /**< lock-step device time at simulated time 0 */
  bool driver_with_run;       /**< the vehicle driver's scripts start with the run
                                   (tb_bsim_driver_run); false: on plant time */
};

/** Counters of one side (readable). */
struct tb_bsim_side_stats {
  uint64_t rx_frames;        /**< frames handed to tb_bsim_rx */
  uint64_t syncs;            /**< SYNC frames received */
  uint64_t steps_no_sync;    /**< real time: steps taken without this side's SYNC */
  uint64_t extra_syncs;      /**< real time: more than one SYNC in one period */
  uint64_t answered_at_sync; /**< real time, the side the clock does not follow: SYNCs whose
                                  TPDOs went out at once (the last step's values) */
  uint64_t tx_frames;        /**< frames given out by tb_bsim_poll_tx */
  uint64_t dropped;          /**< frames lost to frame-drop, silent-node, bus-off */
  uint64_t delayed;          /**< frames held back by frame-delay */
  uint64_t rx_bus_off;       /**< frames not heard by the devices because the bus was off */
  uint64_t backlog_full;     /**< lock-step: frames lost because the backlog was full */
  uint64_t syncs_ignored;    /**< lock-step: SYNCs of a station TB_BSIM_AHEAD_MAX ahead */
  uint64_t rpdo_replaced;    /**< lock-step: held RPDO1s replaced by a newer one */
  uint64_t outbox_full;      /**< frames lost because the outbox was full */
  uint64_t drive_faults;     /**< drive faults raised (EMCY sent) */
  uint64_t range_clamped;    /**< actual values clamped to their object range */
};

struct tb_bsim_stats {
  uint64_t steps;
  double sim_time_s;
  struct tb_bsim_side_stats side[TB_PLANT_SIDES];
  uint64_t overruns;              /**< real time: periods skipped (late wake-up) */
  int64_t phase_error_ns;         /**< real time: last SYNC phase error */
  bool locked;                    /**< real time: clock locked to SYNC now (8 SYNCs in a row
                                       within a tenth of a period) */
  uint64_t phase_syncs;           /**< real time: reference SYNCs since the first lock */
  double mean_abs_phase_error_ns; /**< real time: mean |error| over those SYNCs */
  int64_t max_phase_error_ns;     /**< real time: largest |error| over those SYNCs */
  uint64_t phase_outliers;        /**< real time: of those, |error| above a tenth of the period */
  int ref_side;                   /**< real time: side whose SYNC the clock follows (-1 none) */
  unsigned faults_active;         /**< schedule entries active now */
};

typedef struct tb_bsim tb_bsim;

/**
 * Check cfg and create the simulator (plant at t = 0, devices in boot-up). The plant's
 * drive_fault_torque_off is forced to false: the drive node's fault reaction owns the
 * torque. Allocates; not cycle-safe.
 * @param err "field: value: allowed range" or the plant's message on failure
 * @return TB_OK, TB_EINVAL, TB_ENOMEM, TB_ESOLVER
 */
TB_MUST_CHECK int tb_bsim_create(tb_bsim **out, const struct tb_bsim_cfg *cfg, char *err,
                                 size_t errlen);

/** Free and clear *s; NULL and *s == NULL are accepted. */
void tb_bsim_destroy(tb_bsim **s);

/**
 * A frame was received on a side's bus at now_ns. Error frames are ignored (the caller
 * follows its own bus state). Lock-step: frames after the side's SYNC wait for the step
 * (up to TB_BSIM_AHEAD_MAX SYNCs; see the counters syncs_ignored, rpdo_replaced).
 * Cycle-safe.
 * @return 1 when a SYNC was taken now, 0 otherwise (also when held), TB_EINVAL (NULL,
 *         side without bus)
 */
TB_MUST_CHECK int tb_bsim_rx(tb_bsim *s, int side, const struct can_frame *f, int64_t now_ns);

/** Lock-step: every side with a bus has its SYNC for this period. Real time: false. */
bool tb_bsim_step_due(const tb_bsim *s);

/**
 * Real time: the time of the next step (CLOCK_MONOTONIC ns); TB_EAGAIN before the first
 * SYNC and in lock-step.
 */
TB_MUST_CHECK int tb_bsim_next_tick_ns(const tb_bsim *s, int64_t *next_ns);

/**
 * Advance the bench by one period: faults at the period start (drive fault -> EMCY and
 * fault reaction), the plant step with the drives' commands, the devices' actual values,
 * the TPDO1s owed since the SYNCs, then (lock-step) the frames held in the backlog.
 * @return TB_OK, TB_EINVAL, TB_ESOLVER (plant)
 */
TB_MUST_CHECK int tb_bsim_step(tb_bsim *s, int64_t now_ns);

/**
 * Let the devices run to now_ns (heartbeats; real time only, lock-step devices move with
 * the steps). Cycle-safe. @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_bsim_tick(tb_bsim *s, int64_t now_ns);

/**
 * Take the frames of a side that are due now (delayed frames when their delay has
 * passed: simulated time in lock-step), in order, into out. *n gets the count.
 * @return TB_OK or TB_EINVAL
 */
TB_MUST_CHECK int tb_bsim_poll_tx(tb_bsim *s, int side, int64_t now_ns, struct can_frame *out,
                                  size_t max, size_t *n);

/** Whether a side's bus is off now (bus-off fault): the caller makes its node bus-off. */
bool tb_bsim_bus_off(const tb_bsim *s, int side);

/** Outputs of the last plant step (zeros before the first). */
const struct tb_plant_outputs *tb_bsim_outputs(const tb_bsim *s);

/** Inputs used in the last plant step. */
const struct tb_plant_inputs *tb_bsim_inputs(const tb_bsim *s);

/** Counters. */
void tb_bsim_stats(const tb_bsim *s, struct tb_bsim_stats *st);

/** A side's drive node (read only: state, statusword). */
const struct tb_co_drive *tb_bsim_drive(const tb_bsim *s, int side);

/** The configuration in force. */
const struct tb_bsim_cfg *tb_bsim_config(const tb_bsim *s);

/**
 * The run has started (running true) or ended: with cfg.driver_with_run the driver's
 * throttle, gear and speed scripts are evaluated at the time since the start; before the
 * first run they hold their t = 0 values, after a run the values they had when it ended
 * (the driver does not shift down at speed when the stop comes). Cycle-safe.
 */
void tb_bsim_driver_run(tb_bsim *s, bool running);

#ifdef __cplusplus
}
#endif
#endif
