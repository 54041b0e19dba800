/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_fault: the bench simulator's fault-injection schedule, as data. */
#ifndef TB_PLANT_FAULT_H
#define TB_PLANT_FAULT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"
#include "tb/signal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A schedule is a list of faults, each active from t_s for duration_s (0: until the end).
 * The plant applies the physical ones (stuck sensor, torque spike, drive fault: no motor
 * torque); the bench-simulator service applies the bus ones (frame drop, delayed frames,
 * silent node, bus-off) and sends the EMCY of a drive fault. Text form, one fault:
 *
 *   t=<s>:<kind>[:key=value]...
 *   kinds: frame-drop, frame-delay, stuck-sensor, silent-node, bus-off, drive-fault,
 *          torque-spike
 *   keys:  side=left|right|both (default both)   node=drive|torque|encoder|all (default all)
 *          dur=<s> (default 0: until the end)     rate=<0..1> (frame-drop)
 *          delay=<s> (frame-delay)                code=<0..0xffff> (drive-fault EMCY code)
 *          torque=<N*m> (torque-spike, on the sprocket side)
 *
 * e.g. "t=2.5:stuck-sensor:node=torque", "t=1:frame-drop:rate=0.2:node=drive:dur=3".
 */

/** The two load stations. */
enum tb_plant_side { TB_PLANT_LEFT = 0, TB_PLANT_RIGHT = 1 };
#define TB_PLANT_SIDES 2

enum tb_plant_fault_kind {
  TB_PLANT_FAULT_FRAME_DROP,
  TB_PLANT_FAULT_FRAME_DELAY,
  TB_PLANT_FAULT_STUCK_SENSOR,
  TB_PLANT_FAULT_SILENT_NODE,
  TB_PLANT_FAULT_BUS_OFF,
  TB_PLANT_FAULT_DRIVE_FAULT,
  TB_PLANT_FAULT_TORQUE_SPIKE,
  TB_PLANT_FAULT_KINDS
};

/** The CANopen nodes of one station's bus. */
enum tb_plant_node {
  TB_PLANT_NODE_ALL = 0,
  TB_PLANT_NODE_DRIVE = 1,
  TB_PLANT_NODE_TORQUE = 2,
  TB_PLANT_NODE_ENCODER = 3
};
#define TB_PLANT_NODES 4 /* index 0 unused in per-node arrays */

/** Side selector of a fault: -1 both, else enum tb_plant_side. */
#define TB_PLANT_BOTH (-1)

struct tb_plant_fault {
  double t_s;        /**< start, >= 0 */
  double duration_s; /**< >= 0; 0 means until the end of the run */
  enum tb_plant_fault_kind kind;
  int side; /**< TB_PLANT_BOTH, TB_PLANT_LEFT or TB_PLANT_RIGHT */
  enum tb_plant_node node;
  double rate;        /**< frame-drop probability, 0..1 */
  double delay_s;     /**< frame delay, 0..1 s */
  uint16_t emcy_code; /**< drive-fault EMCY error code (CiA 301), default 0x5000 */
  double torque_nm;   /**< torque-spike amplitude, |.| <= 1e6 */
};

#define TB_PLANT_FAULTS_MAX 32

struct tb_plant_faults {
  size_t n;
  struct tb_plant_fault item[TB_PLANT_FAULTS_MAX];
};

/** What is active now on one station (per-node arrays are indexed by enum tb_plant_node). */
struct tb_plant_fault_side {
  double drop_rate[TB_PLANT_NODES]; /**< largest active drop rate per node */
  double delay_s[TB_PLANT_NODES];   /**< largest active delay per node */
  bool silent[TB_PLANT_NODES];
  bool stuck[TB_PLANT_NODES]; /**< TORQUE and ENCODER are meaningful */
  bool bus_off;
  bool drive_fault;
  uint16_t emcy_code; /**< of the drive fault that started last */
  double spike_nm;    /**< sum of active torque spikes */
};

struct tb_plant_fault_state {
  unsigned n_active; /**< number of schedule entries active */
  struct tb_plant_fault_side side[TB_PLANT_SIDES];
};

/** Name of a kind as in the text form ("frame-drop", ...). Cycle-safe. */
const char *tb_plant_fault_kind_name(enum tb_plant_fault_kind kind);

/**
 * Parse one fault in the text form above. On failure writes a message naming the key and
 * value to err. Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (NULL argument), TB_EPARSE (bad text), TB_ERANGE (value out of range)
 */
TB_MUST_CHECK int tb_plant_fault_parse(const char *text, struct tb_plant_fault *out, char *err,
                                       size_t errlen);

/** Empty a schedule. Cycle-safe. */
void tb_plant_faults_clear(struct tb_plant_faults *s);

/**
 * Append a checked fault. Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (NULL, or a field out of range), TB_ENOSPC (schedule full)
 */
TB_MUST_CHECK int tb_plant_faults_add(struct tb_plant_faults *s, const struct tb_plant_fault *f);

/**
 * Parse and append a list of faults separated by ',' or ';'. Does not allocate.
 * @return as tb_plant_fault_parse, or TB_ENOSPC.
 */
TB_MUST_CHECK int tb_plant_faults_parse_list(struct tb_plant_faults *s, const char *text, char *err,
                                             size_t errlen);

/** True when f is active at t_s (t_s <= t < t_s + duration_s). Cycle-safe. */
bool tb_plant_fault_is_active(const struct tb_plant_fault *f, double t_s);

/** Which faults are active at t_s, summarised per side and node. Cycle-safe. */
void tb_plant_faults_eval(const struct tb_plant_faults *s, double t_s,
                          struct tb_plant_fault_state *out);

/**
 * Whether one frame of a node on a side is to be lost now: always while the node is silent
 * or the side's bus is off, otherwise with the node's active drop rate, drawn from rng (the
 * caller's seeded generator, so that a run repeats; nothing is drawn at rate 0). Nodes
 * outside DRIVE..ENCODER and sides outside left/right are never dropped. Cycle-safe.
 */
bool tb_plant_fault_drop_frame(const struct tb_plant_fault_state *st, int side,
                               enum tb_plant_node node, struct tb_sig_rng *rng);

/** Delay to add to a frame of a node now, in seconds (0 when none). Cycle-safe. */
double tb_plant_fault_frame_delay_s(const struct tb_plant_fault_state *st, int side,
                                    enum tb_plant_node node);

/**
 * Earliest start or end of a fault strictly after t_s, or INFINITY if none. Cycle-safe.
 */
double tb_plant_faults_next_change(const struct tb_plant_faults *s, double t_s);

#ifdef __cplusplus
}
#endif
#endif
