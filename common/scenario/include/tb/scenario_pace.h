/* SPDX-License-Identifier: Apache-2.0 */
/* tb-master's lock-step pacing: when both stations say they are paced, the master grants
 * station time in steps, decides only when both hold at the grant with every sample in,
 * and runs its sequencer on station time (docs/lockstep.md). Pure logic: no DDS, no clock. */
#ifndef TB_SCENARIO_PACE_H
#define TB_SCENARIO_PACE_H

#include <stdint.h>

#include "tb/error.h"
#include "tb/scenario.h"

/** What one station's latest status says about pacing. */
struct tb_scn_pace_side {
  int seen;             /**< a status has come */
  int paced;            /**< it runs lock-step cycles only as granted */
  int held;             /**< it has run every granted cycle and waits */
  uint64_t cycle;       /**< SYNC cycles run */
  uint64_t run_samples; /**< samples of run_id it has handed to DDS */
  char run_id[TB_SCN_ID_MAX + 1];
};

/** The pacer: caller-owned, set up by tb_scn_pace_init; no heap. */
struct tb_scn_pace {
  int active;             /**< lock-step pacing in force (both sides paced, none lost) */
  int ended;              /**< pacing was given up (a station lost, a stall): wall clock */
  uint64_t granted;       /**< until_cycle of the newest grant */
  uint64_t grant_cycles;  /**< cycles per grant */
  int64_t period_ns;      /**< one control period */
  int64_t offset_ns;      /**< sequencer clock = offset + station time (or + wall time) */
  int64_t last_sync_wall; /**< wall time of the last sync point (stall detection) */
  uint64_t last_cycle;    /**< station time of the last sync point, cycles */
  int need_grant;         /**< pacing began with the stations apart: publish `granted` now */
  int both_paced;         /**< both sides have been seen paced */
  int64_t paced_since_ns; /**< wall time of that */
  struct tb_scn_pace_side side[2];
  struct {
    char run_id[TB_SCN_ID_MAX + 1];
    uint64_t next;                 /**< highest seq + 1 received of run_id */
  } rx[2];                         /**< the samples received, per side */
  char own_run[TB_SCN_ID_MAX + 1]; /**< the run this master started last: the only one whose
                                        samples a sync point waits for */
};

/**
 * Set up a pacer for a control rate (1..100000 Hz) and a grant of grant_s seconds of station
 * time (at least one cycle). Starts inactive, on the wall clock. No allocation, cycle-safe.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_scn_pace_init(struct tb_scn_pace *p, double rate_hz, double grant_s);

/** How long both sides may be paced without both holding before the pacer takes them for
 * free-running stations (tb_scn_pace_poll). */
#define TB_SCN_PACE_HOLD_WAIT_NS 3000000000LL

/**
 * A station's status. Activates pacing (sequencer clock continuous across the switch) once
 * both sides are paced and both hold, unless pacing has ended; the order in which their
 * statuses come does not matter. Held at one cycle, they are at a sync point at once; held
 * apart, need_grant asks for a grant up to the later one. wall_ns: the caller's clock.
 */
void tb_scn_pace_status(struct tb_scn_pace *p, int side, const struct tb_scn_pace_side *s,
                        int64_t wall_ns);

/** The master has started run_id: sync points wait for its samples (not for an earlier
 * master's runs, whose history may be gone). Cycle-safe. */
void tb_scn_pace_run(struct tb_scn_pace *p, const char *run_id);

/** A sample received (any run: the newest run's count matters). Cycle-safe. */
void tb_scn_pace_sample(struct tb_scn_pace *p, int side, const char *run_id, uint64_t seq);

/** Both paced, not both holding for TB_SCN_PACE_HOLD_WAIT_NS: free-running stations; pacing
 * begins with a grant a grant's length ahead (need_grant). Call every loop. */
void tb_scn_pace_poll(struct tb_scn_pace *p, int64_t wall_ns);

/** Both sides seen and paced, pacing about to begin: the master must neither decide nor free
 * a station meanwhile. */
int tb_scn_pace_waiting(const struct tb_scn_pace *p);

/**
 * Is this a sync point? Both sides held at or past the newest grant, and every sample they
 * reported handed over for their run has been received (whatever the sequencer does with
 * it). On 1, *cycle is the station time in cycles (the later side's: two stations on one
 * simulator hold at the same cycle, on two simulators they may not).
 */
int tb_scn_pace_ready(const struct tb_scn_pace *p, uint64_t *cycle);

/** The sequencer's clock: station time while active, wall time otherwise (continuous). */
int64_t tb_scn_pace_now(const struct tb_scn_pace *p, uint64_t cycle, int64_t wall_ns);

/** Record a sync point at cycle and return the next grant's until_cycle. */
uint64_t tb_scn_pace_grant(struct tb_scn_pace *p, uint64_t cycle, int64_t wall_ns);

/**
 * Give pacing up (a station lost, no sync for too long): the clock goes on from the last
 * station time on the wall clock, and the stations are freed (grant of UINT64_MAX).
 */
void tb_scn_pace_end(struct tb_scn_pace *p, int64_t wall_ns);

#endif
