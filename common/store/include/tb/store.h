/* SPDX-License-Identifier: Apache-2.0 */
/* tb_store: the recorder's SQLite database (runs, samples, status, alarms, parameters)
 * and the per-station sequence-gap tracker. */
#ifndef TB_STORE_H
#define TB_STORE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "tb.h" /* generated from idl/tb.idl */
#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- sequence gaps (no I/O) ---------------------------------------------------------- */

/** Expected next sequence number of one station's samples in one run. */
struct tb_seq_tracker {
  uint64_t next_seq;   /**< the sequence number expected next */
  bool started;        /**< false until the first sample (or a resume point) is seen */
  uint64_t gaps;       /**< gaps found */
  uint64_t missing;    /**< samples missing in those gaps */
  uint64_t duplicates; /**< samples at or below the expected point (replays) */
};

/** Start a tracker; with resume, the next expected sequence number is resume_next_seq. */
void tb_seq_tracker_init(struct tb_seq_tracker *t, bool resume, uint64_t resume_next_seq);

/**
 * Account for one sample. Cycle-safe, no allocation.
 * @return 1 and the missing range [*gap_from, *gap_to] when seq skips ahead, 0 for the
 *         expected sample, -1 for a duplicate or late sample (seq below the expected).
 */
int tb_seq_tracker_update(struct tb_seq_tracker *t, uint64_t seq, uint64_t *gap_from,
                          uint64_t *gap_to);

/* ---- the database -------------------------------------------------------------------- */

typedef struct tb_store tb_store;

/**
 * Open or create the database at path (WAL journal, synchronous=NORMAL: every committed
 * transaction survives a kill -9 of the process). Creates the schema if missing.
 * Allocates; not cycle-safe. Errors are described in err (may be NULL).
 * @return TB_OK, TB_EINVAL, TB_EIO.
 */
TB_MUST_CHECK int tb_store_open(tb_store **out, const char *path, char *err, size_t err_len);

/** Close, committing an open transaction; NULL-safe; clears *s. */
void tb_store_close(tb_store **s);

/** Begin / commit a batch transaction (inserts outside one run in autocommit). */
TB_MUST_CHECK int tb_store_begin(tb_store *s);
TB_MUST_CHECK int tb_store_commit(tb_store *s);

/**
 * Insert a batch of samples; rows already present (same run, side, seq) are ignored.
 * @param inserted set to the number of new rows (may be NULL)
 */
TB_MUST_CHECK int tb_store_add_samples(tb_store *s, const tb_StationSampleBatch *b,
                                       unsigned *inserted);

/** Insert one status sample and its alarms (alarms de-duplicated by side, code, time). */
TB_MUST_CHECK int tb_store_add_status(tb_store *s, const tb_StationStatus *st,
                                      int64_t rx_realtime_ns);

/** Record the vehicle parameters / slope profile / run-control commands as received. */
TB_MUST_CHECK int tb_store_add_vehicle(tb_store *s, const tb_VehicleParams *v,
                                       int64_t rx_realtime_ns);
TB_MUST_CHECK int tb_store_add_profile(tb_store *s, const tb_SlopeProfile *p,
                                       int64_t rx_realtime_ns);
TB_MUST_CHECK int tb_store_add_run_control(tb_store *s, const tb_RunControl *rc,
                                           int64_t rx_realtime_ns);

/** Record a sequence gap found by the recorder. */
TB_MUST_CHECK int tb_store_add_gap(tb_store *s, const char *run_id, tb_Side side, uint64_t from_seq,
                                   uint64_t to_seq, int64_t rx_realtime_ns);

/** One calibration result (tb-calib; docs/calibration.md). NAN numbers are stored as NULL. */
struct tb_store_calibration {
  const char *calibration_id; /**< the calibration (VehicleParams.calibration_id), non-empty */
  const char *kind;           /**< "standard", "basic", "electrical", "response", ... */
  double setpoint_kgm2;       /**< inertia set point (electrical), else NAN */
  double measured_kgm2;       /**< J_s measured (eq. 47), NAN for response tests */
  double reference_kgm2;      /**< value compared with, NAN for none */
  double deviation;           /**< fraction (J / reference − 1, or J_a's for electrical) */
  const char *result_json;    /**< the whole result as JSON (may be NULL) */
  int64_t created_realtime_ns;
};

/**
 * Insert one row into the calibrations table (one per point of an electrical sweep).
 * Not cycle-safe. @return TB_OK, TB_EINVAL (NULL, empty id or kind), TB_EIO.
 */
TB_MUST_CHECK int tb_store_add_calibration(tb_store *s, const struct tb_store_calibration *c);

/**
 * The next sequence number after the highest stored for (run, side), for resuming a
 * tracker after a restart. @return TB_OK with *found false when nothing is stored.
 */
TB_MUST_CHECK int tb_store_resume_point(tb_store *s, const char *run_id, tb_Side side, bool *found,
                                        uint64_t *next_seq);

/** Count of stored samples for (run, side), side < 0 for both. */
TB_MUST_CHECK int tb_store_count_samples(tb_store *s, const char *run_id, int side,
                                         uint64_t *count);

/**
 * Write one table of one run as CSV with a header line.
 * @param table "samples", "status", "alarms", "gaps", "run_control" or "runs"
 * @param run_id NULL for every run; side < 0 for both sides (samples, status, alarms)
 */
TB_MUST_CHECK int tb_store_export_csv(tb_store *s, const char *table, const char *run_id, int side,
                                      FILE *out, char *err, size_t err_len);

/** The software version recorded in the runs table. */
#define TB_SOFTWARE_VERSION "trackbench 0.1.0"

#ifdef __cplusplus
}
#endif
#endif
