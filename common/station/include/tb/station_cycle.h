/* SPDX-License-Identifier: Apache-2.0 */
/* tb_stc_cycle: one control cycle of a load station, from the CANopen master's view of its
 * bus to the drive's command, the frames to send and the sample (docs/station.md). The
 * mapping of CANopen status to the core's inputs and the fault policy live here; the
 * service keeps only pacing (real time or lock-step), threads and I/O. I/O-free: frames in,
 * frames out, time as an argument, so unit tests drive it on an in-memory bus. */
#ifndef TB_STATION_CYCLE_H
#define TB_STATION_CYCLE_H

#include <linux/can.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/canopen.h"
#include "tb/error.h"
#include "tb/station_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Frames one cycle may send (RPDO, SYNC, heartbeat, NMT, SDO). */
#define TB_STC_CYCLE_FRAMES_MAX 32
/** Run ids, as in tb::RunControl (32 characters and the terminator). */
#define TB_STC_RUN_ID_MAX 33

/** A run-control command for the cycle (docs/run-protocol.md). */
enum tb_stc_cmd_kind {
  TB_STC_CMD_CONFIGURE, /**< take `vehicle` (prepared outside the cycle) */
  TB_STC_CMD_REJECT,    /**< parameters refused: stay idle with `text` */
  TB_STC_CMD_START,     /**< `mode` with its set points, samples under `run_id` */
  TB_STC_CMD_STOP,      /**< controlled stop */
  TB_STC_CMD_ESTOP,     /**< quick stop and disable */
  TB_STC_CMD_RESET      /**< leave FAULT/ESTOP when no cause is left; drive fault reset */
};

struct tb_stc_command {
  enum tb_stc_cmd_kind kind;
  uint32_t command_seq;
  struct tb_stc_vehicle *vehicle; /**< CONFIGURE: must stay valid while configured */
  enum tb_stc_mode mode;
  double torque_nm, inertia_kgm2;
  char run_id[TB_STC_RUN_ID_MAX];
  char text[160]; /**< REJECT: why */
};

/** What the cycle cannot see itself: the service's threads and the CAN layer. */
struct tb_stc_cycle_in {
  bool master_alive;           /**< the scenario master's liveliness */
  bool bus_off;                /**< the CAN layer reports bus-off (refused sends, errors) */
  uint32_t new_overruns;       /**< control periods missed since the last cycle */
  uint32_t new_ring_overflows; /**< samples the writer lost since the last cycle */
  bool peer_valid;             /**< hull: the other station's values of the previous cycle */
  double peer_torque_nm;       /**< hull: its torque meter then */
  double peer_speed_rad_s;     /**< hull: its encoder then */
};

struct tb_stc_cycle_out {
  struct tb_stc_out core;                           /**< command, state, sample, alarms */
  struct can_frame frames[TB_STC_CYCLE_FRAMES_MAX]; /**< to send, in this order */
  size_t n_frames;
  bool sync_sent;                /**< a SYNC is among the frames (bus running) */
  struct tb_co_master_status co; /**< the bus as the cycle saw it */
};

/** One station's cycle: caller-owned, tb_stc_cycle_init; no heap. */
struct tb_stc_cycle {
  struct tb_stc *core;
  struct tb_co_master *co;
  double dt_s;
  int64_t t_co_ns;                        /**< CANopen time of the current cycle */
  uint32_t command_taken;                 /**< command_seq of the last command applied */
  char run_id[TB_STC_RUN_ID_MAX];         /**< the run of the samples */
  int64_t alarm_stamp_ns[TB_ALARM_COUNT]; /**< when each alarm was last raised (stamp_ns) */
  uint64_t cycles;
  uint64_t call_errors; /**< CANopen calls that failed (their effects reach the safety
                             monitor; counted so that the status can show them) */
};

/**
 * Bind a station core (tb_stc_init done) to its bus's CANopen master (tb_co_master_init
 * done). dt_s: the control period. No allocation; not cycle-safe.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_stc_cycle_init(struct tb_stc_cycle *c, struct tb_stc *core,
                                    struct tb_co_master *co, double dt_s);

/**
 * A frame received from the bus since the last cycle, at CANopen time t_co_ns (that of the
 * cycle about to run). Lock-step step markers are not CANopen and are ignored here (the
 * service's pacing counts them). Does not allocate; cycle-safe.
 */
void tb_stc_cycle_rx(struct tb_stc_cycle *c, const struct can_frame *f, int64_t t_co_ns);

/**
 * One cycle at CANopen time t_co_ns: the bus status becomes the core's inputs (the fault
 * policy: drive fault = drive EMCY, drive state, sensor EMCY or a failed start-up; lost
 * heartbeat = either node's), then cmds (n of them, in order) are applied, the core steps
 * (safety, state machine, model, controller), and the drive request, the torque command and
 * the bus's frames (RPDO, SYNC, heartbeat) are produced. stamp_ns: the caller's clock for
 * the alarm time stamps. A refused command leaves its reason in core->msg.
 * @return TB_OK; a core error has e-stopped the core (out->core.drive is QUICK_STOP).
 * Does not allocate; cycle-safe.
 */
int tb_stc_cycle_step(struct tb_stc_cycle *c, int64_t t_co_ns, int64_t stamp_ns,
                      const struct tb_stc_cycle_in *in, const struct tb_stc_command *cmds, size_t n,
                      struct tb_stc_cycle_out *out);

/**
 * Leaving the drive safe at shutdown: zero torque, drive disabled; call for three periods
 * with stop_bus false, then once with stop_bus true (the bus goes to pre-operational).
 * Frames to send go to out->frames. Does not allocate; cycle-safe.
 */
void tb_stc_cycle_wind_down(struct tb_stc_cycle *c, int64_t t_co_ns, bool stop_bus,
                            struct tb_stc_cycle_out *out);

#ifdef __cplusplus
}
#endif

#endif
