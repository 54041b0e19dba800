/* SPDX-License-Identifier: Apache-2.0 */
/* tb_sth: the load station's account of its durable sample history (the batches its DDS
 * writer keeps for a restarted recorder) against the recorder's acknowledgement, and the
 * record-lost rule of ALARM_RECORD_LOST (docs/station.md). I/O-free. */
#ifndef TB_STATION_HISTORY_H
#define TB_STATION_HISTORY_H

#include <stdint.h>
#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TB_STH_ID_MAX 32

/** One batch written: which run (a generation number, +1 per new run id) and its samples. */
struct tb_sth_batch {
  uint32_t run_gen;
  uint32_t n;
  uint64_t first_seq;
};

/**
 * The writer keeps the last depth batches (KEEP_LAST depth, all runs of its side, one
 * instance). Caller-owned; ring holds depth entries, caller memory.
 */
struct tb_sth {
  struct tb_sth_batch *ring;
  uint32_t depth;
  uint64_t written; /**< batches written since the start */
  char run_id[TB_STH_ID_MAX + 1];
  uint32_t run_gen;
  uint64_t run_batches, run_samples; /**< of the current run */
};

/**
 * Start with an empty history of depth batches (>= 1) in ring. No allocation.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_sth_init(struct tb_sth *h, struct tb_sth_batch *ring, uint32_t depth);

/** A batch of n samples of run_id from first_seq went into the writer's history. No
 *  allocation; not for the control cycle (the writer thread calls it). */
void tb_sth_written(struct tb_sth *h, const char *run_id, uint64_t first_seq, uint32_t n);

/** The oldest seq of the current run still in the history (0 while none has left it). */
uint64_t tb_sth_first_seq(const struct tb_sth *h);

/** Samples the history holds when full, at the current run's mean batch size (0 before
 *  its first batch): the window a recorder can catch up from. */
uint64_t tb_sth_capacity(const struct tb_sth *h);

/** What the recorders said of this side's current run (tb::RecorderStatus). */
struct tb_sth_ack {
  int matched;              /**< a recorder is alive, or one has recorded this run */
  int reported;             /**< one reported this run (committed_until_seq is its) */
  uint64_t committed_until; /**< the best 1 + highest seq committed of this run */
  uint64_t gaps, missing;   /**< gaps it found in this run, samples in them */
  char recorder[TB_STH_ID_MAX + 1];
};

/**
 * The record-lost rule: with a matched recorder, samples that left the history before it
 * committed them (first_seq above committed_until), or a gap it reports in this run.
 * @param why receives e.g. "seq 0..8999 left the history uncommitted (recorder h-12)"
 * @return 1 when the record is lost, else 0. No allocation.
 */
int tb_sth_record_lost(const struct tb_sth *h, const struct tb_sth_ack *ack, char *why, size_t len);

#ifdef __cplusplus
}
#endif
#endif
