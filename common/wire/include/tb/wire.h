/* SPDX-License-Identifier: Apache-2.0 */
/* tb_wire: conversions between the DDS wire types (idl/tb.idl) and the library structs,
 * with validation, so that the master and the stations agree field by field: vehicle
 * parameters, slope profiles, a station's samples and its status. */
#ifndef TB_WIRE_H
#define TB_WIRE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb.h" /* generated from idl/tb.idl */
#include "tb/can.h"
#include "tb/error.h"
#include "tb/safety.h"
#include "tb/station.h"
#include "tb/station_core.h"
#include "tb/station_cycle.h" /* TB_STC_RUN_ID_MAX */
#include "tb/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Library parameters into a DDS sample. vehicle_id and calibration_id are copied
 * (truncated to the IDL bound, which tb_wire_id_check rejects beforehand).
 * No allocation; cycle-safe.
 */
void tb_wire_vehicle_to_dds(const struct tb_veh_params *p, double left_share,
                            const char *vehicle_id, const char *calibration_id,
                            tb_VehicleParams *out);

/**
 * A received DDS sample into library parameters, validated. A bad value gives TB_ERANGE
 * and msg says "vehicle_params.FIELD: value ... (allowed ...)": a station never runs on
 * invalid parameters. No allocation.
 * @param left_share set to the sample's left_share (validated 0.001..0.999)
 */
TB_MUST_CHECK int tb_wire_vehicle_from_dds(const tb_VehicleParams *in, struct tb_veh_params *p,
                                           double *left_share, char *msg, size_t len);

/**
 * Profile segments into a DDS sample whose segment buffer the caller provides
 * (TB_VEH_MAX_SEGMENTS entries). No allocation.
 */
void tb_wire_profile_to_dds(const struct tb_veh_profile *p, const char *profile_id,
                            tb_SlopeSegment *buf, tb_SlopeProfile *out);

/**
 * A received profile into a library profile, validated (tb_veh_profile_init), and
 * checked against the vehicle's contact length when contact_length_m > 0.
 * msg says "slope_profile.segments[i].FIELD: ...". No allocation.
 */
TB_MUST_CHECK int tb_wire_profile_from_dds(const tb_SlopeProfile *in, double contact_length_m,
                                           struct tb_veh_profile *p, char *msg, size_t len);

/** An id fits a 32-character IDL string and is printable ASCII without spaces. */
TB_MUST_CHECK int tb_wire_id_check(const char *id, char *msg, size_t len);

/* ---- a station's samples (tb::StationSample, tb::StationSampleBatch) ---------------- */

/** What the control thread knows of a cycle beside the core's record (tb_stc_sample). */
struct tb_wire_cycle_timing {
  int64_t t_mono_ns;         /**< CLOCK_MONOTONIC at cycle start */
  int64_t t_real_ns;         /**< CLOCK_REALTIME at cycle start */
  uint32_t cycle_time_ns;    /**< time spent in the cycle */
  int32_t wakeup_latency_ns; /**< wake-up minus planned start (0 in lock-step) */
};

/** A cycle's record and timing into a DDS sample, every field. No allocation; cycle-safe. */
void tb_wire_sample_to_dds(const struct tb_stc_sample *s, const struct tb_wire_cycle_timing *tm,
                           tb_StationSample *out);

/** A DDS sample back into a record and its timing (tm may be NULL). No allocation. */
void tb_wire_sample_from_dds(const tb_StationSample *in, struct tb_stc_sample *s,
                             struct tb_wire_cycle_timing *tm);

/**
 * An empty batch of side over the caller's buffer of cap samples (1..128, the IDL bound;
 * larger is taken as 128). No allocation.
 */
void tb_wire_batch_init(tb_StationSampleBatch *b, tb_Side side, tb_StationSample *buf,
                        uint32_t cap);

/**
 * Whether a sample of run_id with seq may join b: b is empty, or it holds samples of
 * run_id and seq is not 0 (a run that starts again starts a batch of its own: the
 * recorder reads one run and one start per batch). Room is not looked at (tb_wire_batch_full).
 * No allocation; cycle-safe.
 */
bool tb_wire_batch_continues(const tb_StationSampleBatch *b, const char *run_id, uint64_t seq);

/** Whether b holds as many samples as its buffer. */
bool tb_wire_batch_full(const tb_StationSampleBatch *b);

/**
 * Append a sample of run_id (the batch takes the run id) to b.
 * @return TB_OK, TB_ENOSPC (full), TB_ESTATE (!tb_wire_batch_continues: send b first).
 * No allocation; cycle-safe.
 */
TB_MUST_CHECK int tb_wire_batch_add(tb_StationSampleBatch *b, const char *run_id,
                                    const struct tb_stc_sample *s,
                                    const struct tb_wire_cycle_timing *tm);

/* ---- a station's status (tb::StationStatus) ----------------------------------------- */

/** The IDL bound of StationStatus.alarms. */
#define TB_WIRE_STATUS_ALARMS_MAX 16

/**
 * A station's status as its threads know it: the control thread's snapshot (state, mode,
 * the alarm latch, loop and CAN statistics) and what the main and writer threads add (the
 * rejection time, samples published, the pacing). Library types only.
 */
struct tb_wire_status {
  tb_Side side;
  enum tb_st_state state;
  enum tb_stc_mode mode;
  uint32_t command_seq;           /**< last run-control command taken */
  char run_id[TB_STC_RUN_ID_MAX]; /**< "" when none */
  char message[128];              /**< e.g. why parameters were rejected */
  bool setpoint_rejected;         /**< the last start's set point was out of range:
                                       ALARM_PARAM_REJECTED with the message, stamped
                                       now_real_ns */
  int64_t now_real_ns;            /**< CLOCK_REALTIME of this status */
  int64_t reject_t_real_ns;       /**< when the last parameters were rejected, 0: never;
                                       an IDLE station with a message then shows
                                       ALARM_PARAM_REJECTED with that message */
  enum tb_safety_action alarm_action[TB_ALARM_COUNT]; /**< the latch: > NONE is active */
  int64_t alarm_t_real_ns[TB_ALARM_COUNT];            /**< when each was raised */
  double control_rate_hz;
  uint64_t cycles, overruns;
  int64_t latency_p99_ns, latency_max_ns; /**< wake-up latency (IDL long: clamped to 32 bits) */
  uint32_t cycle_time_max_ns;
  uint64_t samples_published; /**< by the writer thread */
  uint64_t ring_overflows;
  struct tb_can_stats can; /**< tb_can_stats of the station's bus */
  bool lockstep_paced;     /**< runs lock-step cycles only as tb-master grants */
  bool lockstep_held;      /**< has run every granted cycle and waits */
  uint64_t lockstep_cycle; /**< SYNC cycles run */
  uint64_t run_samples;    /**< samples of run_id handed to the writer */
};

/**
 * Status into a DDS sample whose alarm sequence uses the caller's buffer of cap entries
 * (TB_WIRE_STATUS_ALARMS_MAX is enough): ALARM_PARAM_REJECTED first when it applies, then
 * every latched alarm in code order, severity = its action, text = its name. can_drops
 * counts every frame lost: tx_dropped + rx_overflow_drops + rx_lost. No allocation;
 * cycle-safe. @return TB_OK, TB_EINVAL (NULL), TB_ENOSPC (more alarms than cap: the first
 * cap are sent).
 */
TB_MUST_CHECK int tb_wire_status_to_dds(const struct tb_wire_status *in, tb_Alarm *alarms,
                                        uint32_t cap, tb_StationStatus *out);

#ifdef __cplusplus
}
#endif
#endif
