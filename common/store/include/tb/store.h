/* SPDX-License-Identifier: Apache-2.0 */
/* tb_store: the recorder's SQLite database (runs, samples, status, alarms, parameters), the
 * ingest of sample batches (run changes, resume points, gaps) and the reader that tb-report
 * and tb-calib share, with one time axis: station time = seq / control rate. */
#ifndef TB_STORE_H
#define TB_STORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "tb.h" /* generated from idl/tb.idl */
#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Threads: a tb_store is used by one thread at a time (the recorder's main thread; the
 * reader's program). Nothing here is for the control cycle: every database call may block
 * on the disk. The tracker alone is I/O-free.
 */

/**
 * The samples table's columns after (run_id, side, seq), in table order, with their SQL and
 * C types: one list for the schema, the insert, the CSV export and tb_store_series. Each is
 * the field of tb::StationSample of the same name (idl/tb.idl states the units).
 */
#define TB_STORE_SAMPLE_COLUMNS(X)                                                                 \
  X(t_mono_ns, INTEGER, int64_t)                                                                   \
  X(t_real_ns, INTEGER, int64_t)                                                                   \
  X(torque_meas_nm, REAL, double)                                                                  \
  X(speed_meas_rad_s, REAL, double)                                                                \
  X(target_speed_rad_s, REAL, double)                                                              \
  X(target_accel_rad_s2, REAL, double)                                                             \
  X(torque_cmd_nm, REAL, double)                                                                   \
  X(dob_estimate_nm, REAL, double)                                                                 \
  X(distance_m, REAL, double)                                                                      \
  X(grade_rad, REAL, double)                                                                       \
  X(inclination_rad, REAL, double)                                                                 \
  X(road_torque_nm, REAL, double)                                                                  \
  X(cycle_time_ns, INTEGER, uint32_t)                                                              \
  X(wakeup_latency_ns, INTEGER, int32_t)

/** Ids as in the IDL (string<32> and the terminator); scenario names string<64>. */
#define TB_STORE_ID_MAX       33
#define TB_STORE_SCENARIO_MAX 65

/* ---- sequence gaps (no I/O) ---------------------------------------------------------- */

/** Expected next sequence number of one station's samples in one run. */
struct tb_seq_tracker {
  uint64_t next_seq;   /**< the sequence number expected next */
  bool started;        /**< false until the first sample (or a resume point) is seen */
  uint64_t gaps;       /**< gaps found */
  uint64_t missing;    /**< samples missing in those gaps */
  uint64_t duplicates; /**< samples below the expected point that were stored already */
  uint64_t late;       /**< samples below the expected point that were new: they came after
                            their gap had been counted (tb_seq_tracker_filled) */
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

/**
 * The sample that tb_seq_tracker_update just called a duplicate (-1) was new: it filled a
 * gap counted before. It moves from duplicates to late, and missing falls by one.
 * Cycle-safe, no allocation.
 */
void tb_seq_tracker_filled(struct tb_seq_tracker *t);

/* ---- the database -------------------------------------------------------------------- */

/**
 * The schema version, PRAGMA user_version of every database tb_store_open writes. Rule: a
 * change of the schema raises it by one and adds its step to store_schema_migrate
 * (src/schema.c), which runs when a writer opens an older database, in one transaction;
 * readers and writers refuse a newer one. 0: before versions (no lookups, views, indexes);
 * 1: the enum lookup tables, the *_named views (names, station time), per-run indexes.
 */
#define TB_STORE_SCHEMA_VERSION 1

typedef struct tb_store tb_store;

/**
 * Open or create the database at path (WAL journal, synchronous=NORMAL: every committed
 * transaction survives a kill -9 of the process). Creates the schema if missing.
 * Allocates; not cycle-safe. Errors are described in err (may be NULL).
 * @return TB_OK, TB_EINVAL, TB_EIO.
 */
TB_MUST_CHECK int tb_store_open(tb_store **out, const char *path, char *err, size_t err_len);

/**
 * Open an existing database read-only, for the reader functions below (tb-report, tb-calib);
 * the functions that write return TB_ESTATE on it. Creates nothing. Allocates.
 * err: "PATH: cannot open: ..." or "PATH: not a trackbench recorder database (...)".
 * @return TB_OK, TB_EINVAL (NULL), TB_EIO (cannot open), TB_EPARSE (no samples table).
 */
TB_MUST_CHECK int tb_store_open_read(tb_store **out, const char *path, char *err, size_t err_len);

/** Close, committing an open transaction; NULL-safe; clears *s. */
void tb_store_close(tb_store **s);

/** Begin / commit a batch transaction (inserts outside one run in autocommit). */
TB_MUST_CHECK int tb_store_begin(tb_store *s);
TB_MUST_CHECK int tb_store_commit(tb_store *s);
/** Give up the open transaction (after a failed insert or commit): what was committed before
 *  stays, nothing of the open batch does. NULL-safe; TB_OK when none was open. */
TB_MUST_CHECK int tb_store_rollback(tb_store *s);

/**
 * Why the last call that failed on the database failed: SQLite's message and, where the
 * operating system said why, errno's, e.g. "database or disk is full (errno 28: No space
 * left on device)". Call it right after the failed call. No allocation; NULL-safe.
 */
void tb_store_last_error(const tb_store *s, char *out, size_t len);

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
 * Write one table or view of one run as CSV with a header line.
 * @param table one of tb_store_export_table_names(): the tables, and the *_named views (names
 *        beside the enum numbers; samples_named has t_station_s). vehicle_params,
 *        slope_profiles and calibrations of a run are the rows it names; simulator_truth
 *        those received during the run.
 * @param run_id NULL for every run; side < 0 for both sides (samples, status, alarms, gaps)
 * @return TB_OK, TB_EINVAL (unknown table, err lists them), TB_ENOENT (not in this
 *         database, err says why), TB_EIO.
 */
TB_MUST_CHECK int tb_store_export_csv(tb_store *s, const char *table, const char *run_id, int side,
                                      FILE *out, char *err, size_t err_len);

/** The names tb_store_export_csv takes, comma-separated, for usage texts. */
const char *tb_store_export_table_names(void);

/**
 * Write one run as an MCAP file (docs/recorder.md, "MCAP for Foxglove"): a channel per table
 * and side (/left/samples, /right/samples, /left/status, /right/status, /alarms,
 * /run_control, /gaps, and /simulator_truth when the database has it), JSON messages with a
 * JSON Schema per type, the enums' names beside their numbers, zstd-compressed chunks with
 * message indexes and a summary. log_time = the run's START + station time (seq / control
 * rate; a row stamped on the wall clock takes the station time of its side's last sample
 * stamped at or before it); publish_time = the wall clock. A metadata record
 * "trackbench_run" holds the runs row and the time axis.
 * @param from_s, to_s station-time window in seconds (NAN: from the start / to the end)
 * @param messages set to the number of messages written (may be NULL)
 * Allocates; blocks on the disk; one read transaction.
 * @return TB_OK, TB_EINVAL, TB_ENOENT (no samples: no rate), TB_ENOMEM, TB_EIO (err says why).
 */
TB_MUST_CHECK int tb_store_export_mcap(tb_store *s, const char *run_id, const char *path,
                                       double from_s, double to_s, uint64_t *messages, char *err,
                                       size_t err_len);

/* ---- ingest: sample batches with run changes, resume points and gaps ----------------- */

/** What the ingest found, for the caller's log (the library prints nothing). */
enum tb_store_event_kind {
  TB_STORE_EV_RESUME,  /**< a run already in the database is taken up again (a restarted
                            recorder): the tracker expects from_seq next */
  TB_STORE_EV_GAP,     /**< seq from_seq..to_seq did not come before a later one: a gaps row */
  TB_STORE_EV_LATE,    /**< seq from_seq..to_seq came after their gap was counted: stored,
                            and the gaps rows that held them shrunk, split or deleted */
  TB_STORE_EV_BAD_SIDE /**< a batch whose side is not LEFT or RIGHT (from_seq: the value):
                            ignored (XCDR deserialisation cannot produce one) */
};

struct tb_store_event {
  enum tb_store_event_kind kind;
  const char *run_id; /**< the batch's run */
  int side;           /**< tb_Side of the batch */
  uint64_t from_seq, to_seq;
};

/** Called synchronously from tb_store_ingest_batch; the event is valid during the call. */
typedef void (*tb_store_event_fn)(void *arg, const struct tb_store_event *ev);

/** One side's run as the ingest follows it. */
struct tb_store_side_state {
  char run_id[TB_STORE_ID_MAX]; /**< the run of the last batch, "" before the first */
  struct tb_seq_tracker seq;    /**< gaps, duplicates and late samples of that run */
  uint64_t stored;              /**< rows of that run inserted since it was taken up */
  uint64_t last_seq;            /**< highest seq received of that run */
  int64_t newest_t_real_ns;     /**< t_real_ns of the sample with last_seq, 0 before one */
};

/** The ingest of a recorder: caller-owned, on a store opened with tb_store_open. */
struct tb_store_ingest {
  tb_store *store;
  struct tb_store_side_state side[2]; /**< indexed by tb_Side */
  uint64_t gap_rows;                  /**< gaps rows written */
  uint64_t ignored_batches;           /**< TB_STORE_EV_BAD_SIDE */
  tb_store_event_fn on_event;         /**< may be NULL */
  void *event_arg;
};

/** Start following both sides; on_event may be NULL. No allocation, no I/O. */
void tb_store_ingest_init(struct tb_store_ingest *in, tb_store *s, tb_store_event_fn on_event,
                          void *event_arg);

/**
 * Store one batch: a run id other than the side's last one takes that run up, resuming the
 * tracker after the highest seq stored (a restarted recorder: the stations' durable history
 * replays what it had, INSERT OR IGNORE keeps every sample once); every hole in the sequence
 * becomes a gaps row (rx_realtime_ns: when it was found); a new sample below the expected
 * point (an out-of-order batch) is stored, counted late, and taken out of the gaps rows.
 * Best inside tb_store_begin/commit. Does not allocate; blocks on the disk.
 * @param inserted set to the number of new sample rows (may be NULL)
 * @return TB_OK, TB_EINVAL (NULL), TB_ESTATE (read-only store), TB_EIO.
 */
TB_MUST_CHECK int tb_store_ingest_batch(struct tb_store_ingest *in, const tb_StationSampleBatch *b,
                                        int64_t rx_realtime_ns, unsigned *inserted);

/* ---- reader: runs and sample series for tb-report and tb-calib ---------------------- */

/** Where the control rate of a series' time axis came from. */
enum tb_store_rate_source {
  TB_STORE_RATE_NONE,   /**< none: rate_hz and every t_s are NAN */
  TB_STORE_RATE_CALLER, /**< the caller's rate_hz (tb-calib: --rate-hz or the station file) */
  TB_STORE_RATE_STATUS, /**< the station's status rows of the run: mean control_rate_hz > 0 */
  TB_STORE_RATE_STAMPS  /**< no status rows (a database made by a test): the rate the
                             monotonic stamps show, (seq_last - seq_first) / (t_last - t_first) */
};

/**
 * One station's samples of one run, ordered by seq, as heap arrays of n entries: seq, the
 * station time t_s and every column of TB_STORE_SAMPLE_COLUMNS under its own name.
 *
 * The time axis is station time, t_s = seq / rate_hz: the clock the station's vehicle model
 * and tb-master's durations run on, in real time and in lock-step (where wall time runs
 * faster or slower) alike. t_s = 0 is the station's run start (seq 0), also when the first
 * samples were lost. t_mono_ns and t_real_ns stay for judging the real-time rate.
 */
struct tb_store_series {
  size_t n;
  double rate_hz; /**< the control rate of t_s, NAN when none is known */
  enum tb_store_rate_source rate_source;
  uint64_t *seq;
  double *t_s; /**< seq / rate_hz */
#define TB_STORE_SERIES_ARRAY(name, sql_type, c_type) c_type *name;
  TB_STORE_SAMPLE_COLUMNS(TB_STORE_SERIES_ARRAY)
#undef TB_STORE_SERIES_ARRAY
};

/**
 * Read (run_id, side) into out, in one read transaction (a recorder may be writing).
 * rate_hz > 0 is the control rate to use (TB_STORE_RATE_CALLER); 0 or NAN takes the
 * recorded one (TB_STORE_RATE_STATUS, else TB_STORE_RATE_STAMPS). A run without samples of
 * that side gives TB_OK with n = 0. Allocates (free with tb_store_series_free); blocks on
 * the disk. NULL columns (not written by the recorder) read as 0.
 * @return TB_OK, TB_EINVAL (NULL, side not 0 or 1), TB_ENOMEM, TB_EIO (err says why).
 */
TB_MUST_CHECK int tb_store_read_series(tb_store *s, const char *run_id, int side, double rate_hz,
                                       struct tb_store_series *out, char *err, size_t err_len);

/**
 * Arrays for n samples, zeroed, rate NAN (for series a program derives, e.g. tb-report's
 * two sides joined). Allocates. @return TB_OK or TB_ENOMEM (out then holds nothing).
 */
TB_MUST_CHECK int tb_store_series_alloc(struct tb_store_series *out, size_t n);

/** Free the arrays; NULL-safe, clears *s. */
void tb_store_series_free(struct tb_store_series *s);

/** A run as the runs table and the samples table know it. */
struct tb_store_run {
  char run_id[TB_STORE_ID_MAX];
  char scenario[TB_STORE_SCENARIO_MAX]; /**< "" when unknown */
  char vehicle_id[TB_STORE_ID_MAX];
  char profile_id[TB_STORE_ID_MAX];
  char calibration_id[TB_STORE_ID_MAX];
  char end_command[16];           /**< "stop", "estop", "" while running or unknown */
  bool in_runs_table;             /**< false: samples only (no START was recorded) */
  bool started_known;             /**< started_realtime_ns is set */
  int64_t started_realtime_ns;    /**< the START command's issue time */
  double equivalent_inertia_kgm2; /**< of the parameters in force, NAN when none recorded */
  double sprocket_radius_m, slip_ratio, left_share; /**< likewise */
  uint64_t samples[2];                              /**< rows per side (indexed by tb_Side) */
};

/**
 * The run run_id: TB_OK with in_runs_table false and empty texts when only samples (or
 * nothing) name it. No allocation. @return TB_OK, TB_EINVAL, TB_EIO.
 */
TB_MUST_CHECK int tb_store_run_info(tb_store *s, const char *run_id, struct tb_store_run *out);

/**
 * The latest run: the latest START in the runs table, else the run with the newest sample.
 * @return TB_OK, TB_ENOENT (no runs), TB_EINVAL, TB_EIO.
 */
TB_MUST_CHECK int tb_store_latest_run(tb_store *s, char *run_id, size_t len);

/**
 * Every run, those of the runs table by start time, then those with samples only by id, as
 * one heap array of *n entries (free() it; NULL when none). Allocates.
 * @return TB_OK, TB_EINVAL, TB_ENOMEM, TB_EIO (err says why).
 */
TB_MUST_CHECK int tb_store_list_runs(tb_store *s, struct tb_store_run **runs, size_t *n, char *err,
                                     size_t err_len);

/** Rows of the gaps table for (run, side). @return TB_OK, TB_EINVAL, TB_EIO. */
TB_MUST_CHECK int tb_store_count_gaps(tb_store *s, const char *run_id, int side, uint64_t *count);

/* ---- the bench simulator's truth (tb_bench_truth): simulator_truth ------------------ */

/**
 * Store one tb::BenchTruth sample in the simulator_truth table (created at the first one;
 * its rows say source 'simulator': a real bench has no such table). Best inside
 * tb_store_begin/commit. Does not allocate; blocks on the disk.
 * @return TB_OK, TB_EINVAL (NULL), TB_ESTATE (read-only store), TB_EIO.
 */
TB_MUST_CHECK int tb_store_add_truth(tb_store *s, const tb_BenchTruth *t, int64_t rx_realtime_ns);

/** Truth rows as heap arrays of n entries, in the order received (indexed [side][row]). */
struct tb_store_truth {
  size_t n;
  int64_t *rx_realtime_ns; /**< when the recorder received the row (wall clock) */
  uint64_t *steps;         /**< control periods the simulator had stepped */
  double *sim_time_s;
  double *speed_rad_s[2];       /**< true sprocket-side speed */
  double *shaft_torque_nm[2];   /**< true torque at the torque meter */
  double *motor_torque_nm[2];   /**< load motor torque, sprocket side */
  double *vehicle_torque_nm[2]; /**< the vehicle's true driving torque at its sprocket */
  bool *drive_enabled[2];
  double *engine_speed_rad_s;
  int *gear;
};

/**
 * The truth rows received in [rx_from_ns, rx_to_ns] (CLOCK_REALTIME). A database without
 * the table (a real bench) gives TB_OK and n = 0. Allocates (free with
 * tb_store_truth_free); blocks on the disk. @return TB_OK, TB_EINVAL, TB_ENOMEM, TB_EIO.
 */
TB_MUST_CHECK int tb_store_read_truth(tb_store *s, int64_t rx_from_ns, int64_t rx_to_ns,
                                      struct tb_store_truth *out, char *err, size_t err_len);

/**
 * The parameters and the slope profile in force for a run, as the runs table holds them
 * (params_json: the tb::VehicleParams fields by name; profile_json: [[length_m, grade_rad],
 * ...]), as heap strings the caller frees; NULL where the run or the column has none;
 * *ended_realtime_ns: when its STOP or e-stop was issued, -1 while unknown. For the truth's
 * reference vehicle (tb-report). Allocates.
 * @return TB_OK, TB_EINVAL, TB_ENOMEM, TB_EIO.
 */
TB_MUST_CHECK int tb_store_run_json(tb_store *s, const char *run_id, char **params_json,
                                    char **profile_json, int64_t *ended_realtime_ns);

/** Free the arrays; NULL-safe, clears *t. */
void tb_store_truth_free(struct tb_store_truth *t);

/** The software version recorded in the runs table. */
#define TB_SOFTWARE_VERSION "trackbench 0.1.0"

#ifdef __cplusplus
}
#endif
#endif
