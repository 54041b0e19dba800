/* SPDX-License-Identifier: Apache-2.0 */
/* tb-benchsim's truth topic: the stepping loop fills a ring, a thread writes it to DDS. */
#ifndef TB_BSIM_TRUTH_H
#define TB_BSIM_TRUTH_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>

#include <dds/dds.h>

#include "tb/bsim.h"
#include "tb/error.h"
#include "tb/ring.h"
#include "tb/topics.h"

/** Truth samples per second of simulated time. */
#define TB_BSIM_TRUTH_HZ 100
/** Ring records: 10 s of truth at 100 Hz. */
#define TB_BSIM_TRUTH_RING 1024

/** Caller-owned publisher (large: keep it static). Fields are read after stop. */
struct tb_bsim_truth {
  tb_ring ring; /**< the loop pushes (tb_ring_push), the thread pops */
  tb_BenchTruth storage[TB_BSIM_TRUTH_RING];
  dds_entity_t participant, writer;
  pthread_t thread;
  atomic_bool stop;
  uint64_t written;      /**< samples written to DDS */
  uint64_t write_errors; /**< dds_write failures */
  /* Run control, followed so that the vehicle's driver starts with the run. */
  dds_entity_t run_reader;
  atomic_int run_state; /**< 1 running, 0 not (last start / stop / e-stop seen) */
  uint32_t last_seq;
  bool have_seq;
  /* tb-master's lock-step grant (docs/lockstep.md): a period is stepped only once the grant
   * covering it and every command it names are in, so that the driver starts with the run
   * at the same step on any machine. wake_fd (an eventfd) wakes the stepping loop. */
  dds_entity_t grant_reader, waitset;
  atomic_bool grant_seen, grant_alive;
  _Atomic uint64_t grant_until;
  _Atomic uint32_t grant_seq, cmd_seq;
  atomic_bool cmd_seen;
  int wake_fd;
  /* The stepping loop's sums since the last sample (tb_bsim_truth_accumulate). */
  double sum_shaft_nm[2], sum_motor_nm[2], sum_drive_nm[2];
  uint64_t sum_n;
};

/**
 * May the lock-step period after `steps` periods be stepped? True without a grant writer
 * (no tb-master: the stations are not paced either). Cycle-safe.
 */
bool tb_bsim_truth_gate_open(struct tb_bsim_truth *t, uint64_t steps);

/**
 * Create the participant, the tb_bench_truth writer in the partition (QoS from
 * tb_topics) and the writer thread. Messages go to stderr. Allocates; not cycle-safe.
 * @return TB_OK, TB_EINVAL, TB_EIO
 */
TB_MUST_CHECK int tb_bsim_truth_start(struct tb_bsim_truth *t, int domain, const char *partition);

/** Write what is left in the ring, end the thread, delete the participant. Safe to call
 *  on a publisher that was never started (zeroed). Not cycle-safe. */
void tb_bsim_truth_stop(struct tb_bsim_truth *t);

/** Add the last step's torques to the sums of the next sample. Cycle-safe. */
void tb_bsim_truth_accumulate(struct tb_bsim_truth *tp, const tb_bsim *sim);

/**
 * Fill one sample from the simulator's last step: speeds, temperatures, engine and energies
 * at that instant; shaft, motor and vehicle torques as the means of the steps accumulated
 * since the last sample (which this resets). vehicle_torque_nm is the vehicle's net driving
 * torque at the sprocket (tb_plant_truth.drive_torque_nm: after the gearbox's losses, less
 * the sprocket's friction). Does not allocate; cycle-safe.
 */
void tb_bsim_truth_fill(struct tb_bsim_truth *tp, const tb_bsim *sim, const char *bench_id,
                        tb_BenchTruth *t);

#endif
