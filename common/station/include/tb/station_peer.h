/* SPDX-License-Identifier: Apache-2.0 */
/* tb_stc_peer: the other station's torque and speed per cycle, for the coupled hull. */
#ifndef TB_STATION_PEER_H
#define TB_STATION_PEER_H

/*
 * Both stations step one hull with both sides' readings of cycle k − 1 (docs/vehicle.md,
 * "The two stations and one hull"). Each station sends its (cycle, torque, speed) every
 * cycle; this keeps the other side's latest values, indexed by cycle, and answers for the
 * cycle the core needs:
 *
 * - lock-step: only the exact cycle will do. Until it is in, the answer is WAIT and the
 *   control thread holds (no station time passes), so the hull's inputs do not depend on
 *   when a value arrived: the run stays deterministic.
 * - real time: the exact cycle is FRESH; otherwise the newest older value is HELD (zero-order
 *   hold, its age in cycles reported) for up to max_late_cycles; beyond, LOST: the core stops
 *   the run (peer_valid false).
 *
 * No I/O, no allocation; put and get are cycle-safe. One writer and one reader: the caller
 * serialises them (the station puts from its control thread, draining what the receiving
 * thread handed over through a tb_ring).
 */

#include <stdbool.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TB_STC_PEER_SLOTS 64 /**< cycles kept: more than any hold in real time */

enum tb_stc_peer_state {
  TB_STC_PEER_FRESH = 0, /**< the value of the cycle asked for */
  TB_STC_PEER_HELD = 1,  /**< real time: an older value, within max_late_cycles */
  TB_STC_PEER_WAIT = 2,  /**< lock-step: not in yet; ask again */
  TB_STC_PEER_LOST = 3   /**< nothing usable: the run must stop */
};

struct tb_stc_peer_cfg {
  bool lockstep;            /**< exact cycles only (WAIT instead of HELD) */
  uint32_t max_late_cycles; /**< real time: how old a held value may be, 0..TB_STC_PEER_SLOTS-1 */
};

struct tb_stc_peer {
  struct tb_stc_peer_cfg cfg;
  struct {
    uint64_t cycle;
    double torque_nm, speed_rad_s;
    bool used;
  } slot[TB_STC_PEER_SLOTS];
  uint64_t newest;    /**< the highest cycle put */
  bool any;           /**< something was put since init/reset */
  uint64_t held;      /**< real time: answers that were HELD */
  uint32_t worst_age; /**< real time: the largest age of a HELD answer */
};

/** Set up (and check cfg). @return TB_OK or TB_EINVAL. Cycle-safe. */
TB_MUST_CHECK int tb_stc_peer_init(struct tb_stc_peer *p, const struct tb_stc_peer_cfg *cfg);

/** Forget every value (a new run). Cycle-safe. */
void tb_stc_peer_reset(struct tb_stc_peer *p);

/**
 * The other side's readings of cycle. A cycle older than the newest by TB_STC_PEER_SLOTS or
 * more is dropped (TB_ERANGE); a repeated cycle overwrites. @return TB_OK, TB_EINVAL (not
 * finite) or TB_ERANGE. Cycle-safe.
 */
TB_MUST_CHECK int tb_stc_peer_put(struct tb_stc_peer *p, uint64_t cycle, double torque_nm,
                                  double speed_rad_s);

/**
 * What to use for cycle: FRESH or HELD fill torque_nm, speed_rad_s and age_cycles (0 when
 * fresh); WAIT and LOST leave them. Cycle-safe.
 */
enum tb_stc_peer_state tb_stc_peer_get(struct tb_stc_peer *p, uint64_t cycle, double *torque_nm,
                                       double *speed_rad_s, uint32_t *age_cycles);

#ifdef __cplusplus
}
#endif
#endif
