/* SPDX-License-Identifier: Apache-2.0 */
/* tb_scn: scenario files (steps, criteria, report section) and the step sequencer of the
 * scenario master, as a pure state machine fed with station statuses and time. */
#ifndef TB_SCENARIO_H
#define TB_SCENARIO_H

/*
 * A scenario file (docs/scenarios.md, deploy/scenarios/) names a vehicle file and slope
 * profiles (files, or segments embedded in the scenario), the bench file the bench
 * simulator reads, the control rate, a list of steps with pass/fail criteria and a
 * report: section for tb-report. tb_scn_load() reads it with tb_config; every error is
 * "FILE:LINE: field: problem (allowed ...)".
 *
 * The sequencer (tb_scn_seq_*) runs the steps. It does no I/O and never reads a clock:
 * the master feeds it station statuses, samples, losses and the time, and publishes the
 * commands it returns. So every rule of docs/run-protocol.md is testable on simulated
 * time without DDS.
 *
 * Memory: struct tb_scn is large (profiles are held in full, about 200 KiB at the
 * maximum): caller-owned, no heap pointers. Loading allocates while parsing (libyaml) and
 * reads files; the sequencer allocates nothing and touches no file, but is not meant for
 * a control cycle (it formats messages).
 */

#include <limits.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"
#include "tb/vehicle.h"
#include "tb/vehicle_file.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TB_SCN_NAME_MAX       64 /**< scenario name, as RunControl.scenario string<64> */
#define TB_SCN_ID_MAX         32 /**< ids and step names, as string<32> */
#define TB_SCN_RUN_BASE_MAX   28 /**< base run id; each run adds "-rN" (N 1..99) */
#define TB_SCN_MAX_STEPS      64
#define TB_SCN_MAX_RUNS       99
#define TB_SCN_MAX_PROFILES   8
#define TB_SCN_MAX_WINDOWS    16
#define TB_SCN_MAX_THRESHOLDS 8
#define TB_SCN_PATH_MAX       1024
#define TB_SCN_MSG_MAX        256

enum tb_scn_kind {
  TB_SCN_CONFIGURE,      /**< publish vehicle + profile, CMD_CONFIGURE, wait configured */
  TB_SCN_WAIT_READY,     /**< wait until both stations are READY */
  TB_SCN_RUN,            /**< CMD_START, run for a time and/or a distance, CMD_STOP */
  TB_SCN_CHANGE_PROFILE, /**< between runs: publish another profile and configure again */
  TB_SCN_PAUSE,          /**< wait a time */
  TB_SCN_STOP,           /**< CMD_STOP, wait until no station runs */
  TB_SCN_KIND_COUNT
};

/** Station modes; numerically equal to tb::StationMode. */
enum tb_scn_mode {
  TB_SCN_MODE_OFF,
  TB_SCN_MODE_ROAD_LOAD,
  TB_SCN_MODE_TORQUE,
  TB_SCN_MODE_INERTIA
};

/** Alarm severities; numerically equal to tb::Severity. */
enum tb_scn_sev { TB_SCN_SEV_INFO, TB_SCN_SEV_WARN, TB_SCN_SEV_CONTROLLED_STOP, TB_SCN_SEV_ESTOP };

/** Station states; numerically equal to tb::StationState. */
enum tb_scn_state {
  TB_SCN_ST_IDLE,
  TB_SCN_ST_CONFIGURED,
  TB_SCN_ST_READY,
  TB_SCN_ST_RUNNING,
  TB_SCN_ST_STOPPING,
  TB_SCN_ST_FAULT,
  TB_SCN_ST_ESTOP,
  TB_SCN_ST_COUNT
};

/** Commands; numerically equal to tb::RunCommand. */
enum tb_scn_cmd_kind {
  TB_SCN_CMD_NONE,
  TB_SCN_CMD_CONFIGURE,
  TB_SCN_CMD_START,
  TB_SCN_CMD_STOP,
  TB_SCN_CMD_ESTOP,
  TB_SCN_CMD_RESET
};

/** What one station is asked to do in a run (tb::SideCommand). */
struct tb_scn_side {
  enum tb_scn_mode mode;
  double torque_setpoint_nm;    /**< MODE_TORQUE, -1e5..1e5 */
  double inertia_setpoint_kgm2; /**< MODE_INERTIA, 0..1e6 */
};

/** Pass/fail criteria of a run step. A value < 0 means "not checked". */
struct tb_scn_criteria {
  enum tb_scn_sev max_alarm_severity; /**< no alarm above this (default warn) */
  double running_within_s;            /**< both RUNNING within this after CMD_START (default 3) */
  double stopped_within_s;      /**< both CONFIGURED within this after CMD_STOP (default 15) */
  double min_sample_fraction;   /**< samples received ≥ this × rate × running time (0.95) */
  long max_missing_samples;     /**< sequence gaps in the samples received (default 0) */
  double max_speed_error_rad_s; /**< max |target − measured| speed (default: not checked) */
  double speed_error_skip_s;    /**< ignore the first seconds of a run for that (0) */
  double min_distance_m;        /**< distance reached at the end (default: not checked) */
  /* The torque command (issue 14), judged after command_skip_s (1 s) as tb-report does: */
  double max_command_limit_pct;  /**< cycles at ±command_limit_nm, % (0.1; < 0: not checked) */
  double max_command_chatter_nm; /**< RMS of command − its low-pass (500; < 0: not checked) */
  double command_limit_nm;       /**< the station's command limit (40000) */
  double command_skip_s;         /**< not judged in the run's first seconds (1) */
  double command_fc_hz;          /**< the low-pass's cut-off (20) */
  int command_verdict_fail;      /**< 1: beyond the limits fails the run; 0 (default): a
                                      warning in the verdict, until the loop is smooth */
};

struct tb_scn_step {
  enum tb_scn_kind kind;
  char name[TB_SCN_ID_MAX + 1]; /**< given, or "<kind>-<index>" */
  unsigned long line;           /**< line in the scenario file */
  int profile;                  /**< configure / change_profile: index into profiles */
  double timeout_s;             /**< configure, change_profile, wait_ready, stop; run: wall-clock
                                     limit from both RUNNING to the end condition */
  double duration_s;            /**< run: station time (samples / rate; 0: none); pause */
  double distance_m;            /**< run (0: no distance limit) */
  struct tb_scn_side side[2];   /**< run, indexed by tb::Side */
  struct tb_scn_criteria crit;  /**< run */
  int run_index;                /**< run: 1.. in file order (run id suffix), else 0 */
};

struct tb_scn_profile {
  char id[TB_SCN_ID_MAX + 1];    /**< profile_id on the wire */
  char path[TB_SCN_PATH_MAX];    /**< file it came from, "" when embedded */
  struct tb_veh_profile profile; /**< validated against the vehicle's contact length */
};

/** Analyses that tb-report runs on a recorded scenario (docs/scenarios.md). */
enum tb_scn_analysis {
  TB_SCN_AN_LOAD_TEST,
  TB_SCN_AN_ACCELERATION_BANDS,
  TB_SCN_AN_SLOPE_TEST,
  TB_SCN_AN_GEAR_SHIFT,
  TB_SCN_AN_COUNT
};

/** A window of one run that an analysis looks at. Unset numbers are NAN. */
struct tb_scn_window {
  char name[TB_SCN_ID_MAX + 1];
  int run_step;               /**< index into steps (a run step) */
  double from_s, to_s;        /**< time from run start */
  double from_m, to_m;        /**< distance on the profile */
  double min_speed_km_h;      /**< acceleration_bands */
  double max_speed_km_h;      /**< acceleration_bands */
  double expected_time_s;     /**< acceleration_bands: paper Table 2 */
  double expected_accel_m_s2; /**< acceleration_bands: paper Table 2 */
  double expected_torque_nm;  /**< load_test, slope_test */
};

struct tb_scn_threshold {
  const char *name; /**< static string: one of the allowed names of the analysis */
  double value;
};

struct tb_scn_report {
  int present;
  enum tb_scn_analysis analysis;
  size_t n_windows;
  struct tb_scn_window window[TB_SCN_MAX_WINDOWS];
  size_t n_thresholds;
  struct tb_scn_threshold threshold[TB_SCN_MAX_THRESHOLDS];
};

struct tb_scn {
  char name[TB_SCN_NAME_MAX + 1];
  char description[TB_SCN_MSG_MAX];
  char path[TB_SCN_PATH_MAX];         /**< the scenario file */
  char vehicle_path[TB_SCN_PATH_MAX]; /**< resolved against the scenario's folder */
  struct tb_veh_file vehicle;
  char bench_path[TB_SCN_PATH_MAX]; /**< resolved; "" when absent (read by the run script) */
  double control_rate_hz;           /**< 100..10000, a multiple of 100 (batches per s) */
  size_t n_profiles;
  struct tb_scn_profile profiles[TB_SCN_MAX_PROFILES];
  size_t n_steps;
  struct tb_scn_step steps[TB_SCN_MAX_STEPS];
  size_t n_runs;
  struct tb_scn_report report;
};

/**
 * Load a scenario file and the vehicle and profile files it names (relative paths are
 * taken from the scenario file's folder), and validate everything. Allocates while
 * parsing; reads files; not cycle-safe.
 * @param err receives "FILE:LINE: field: problem (allowed ...)" on failure
 * @return TB_OK, TB_EINVAL (NULL), TB_EIO, TB_EPARSE, TB_ERANGE or TB_ENOMEM.
 */
TB_MUST_CHECK int tb_scn_load(struct tb_scn *s, const char *path, char *err, size_t len);

/**
 * As tb_scn_load, from text; name stands for the file in messages and relative paths are
 * taken from base_dir ("." when NULL).
 */
TB_MUST_CHECK int tb_scn_parse(struct tb_scn *s, const char *name, const char *text,
                               size_t text_len, const char *base_dir, char *err, size_t len);

/** Names as in scenario files ("configure", "road_load", "load_test", ...). Never NULL. */
const char *tb_scn_kind_name(enum tb_scn_kind k);
const char *tb_scn_mode_name(enum tb_scn_mode m);
const char *tb_scn_state_name(enum tb_scn_state s);
const char *tb_scn_analysis_name(enum tb_scn_analysis a);
const char *tb_scn_sev_name(enum tb_scn_sev s);

/**
 * The run id of a run step: "<base>-r<run_index>" (at most 32 characters).
 * @return TB_OK, TB_EINVAL (NULL, not a run step) or TB_ENOSPC (base too long).
 */
TB_MUST_CHECK int tb_scn_run_id(const struct tb_scn *s, size_t step, const char *base, char *out,
                                size_t len);

/**
 * The default base run id: the first 12 characters of the name, '-' and the UTC time
 * "YYYYMMDDTHHMMSSZ" of realtime_s. No allocation.
 */
void tb_scn_default_run_base(const struct tb_scn *s, int64_t realtime_s, char *out, size_t len);

/* ------------------------------------------------------------------ the sequencer */

/** Protocol timing (docs/run-protocol.md, docs/topics.md). */
#define TB_SCN_STATUS_DEADLINE_NS 500000000LL
/** A station whose newest status is older than this is lost: the liveliness lease
 *  (TB_LIVELINESS_LEASE_NS, 3 s). A late status (deadline missed) on a loaded machine is
 *  not a loss yet. */
#define TB_SCN_STATUS_LOSS_NS   3000000000LL
#define TB_SCN_ABORT_TIMEOUT_NS 15000000000LL

/** What the master saw of one station in its latest status sample. */
struct tb_scn_status {
  enum tb_scn_state state;
  uint32_t command_seq;
  enum tb_scn_sev max_severity; /**< highest severity among active alarms, INFO if none */
  int n_alarms;
  int param_rejected; /**< an ALARM_PARAM_REJECTED is active */
  char run_id[TB_SCN_ID_MAX + 1];
  char message[TB_SCN_MSG_MAX];
  char alarm_text[TB_SCN_MSG_MAX]; /**< the most severe alarm, for the verdict */
  uint64_t samples_published;
  uint64_t run_samples;     /**< samples of run_id handed to its writer so far */
  uint64_t history_samples; /**< what its durable sample history holds when full, 0 unknown */
  int record_lost;          /**< an ALARM_RECORD_LOST is active */
  char record_text[TB_SCN_MSG_MAX]; /**< that alarm's text */
};

/**
 * What the master sees of the recorders (tb::RecorderStatus, docs/recorder.md), summed up
 * over every live one by tb-master: the most advanced for the record, any error.
 */
struct tb_scn_recorder {
  int present;                       /**< a live recorder's status is in hand */
  int error;                         /**< one reports RECORDER_ERROR */
  char id[TB_SCN_ID_MAX + 1];        /**< the recorder's id (host and pid) */
  char text[TB_SCN_MSG_MAX];         /**< the error, when error */
  char run_id[2][TB_SCN_ID_MAX + 1]; /**< per side: the run it records */
  uint64_t committed_until_seq[2];   /**< per side: 1 + the highest seq of run_id committed */
  uint64_t gaps[2], missing[2];      /**< per side: gaps found in run_id, samples in them */
};

/** A command the master must publish now (tb::RunControl). */
struct tb_scn_command {
  enum tb_scn_cmd_kind kind; /**< TB_SCN_CMD_NONE: nothing to publish */
  uint32_t seq;              /**< command_seq: larger for every new command */
  int profile;               /**< CONFIGURE: publish this profile (and the vehicle) first */
  char run_id[TB_SCN_ID_MAX + 1];
  struct tb_scn_side side[2];
};

enum tb_scn_result { TB_SCN_PENDING, TB_SCN_PASS, TB_SCN_FAIL, TB_SCN_NOT_RUN };

/** A station's torque command in a run (tb_scn_cmd_add); zeroed at the run's start. */
struct tb_scn_cmd_stats {
  uint64_t judged, at_limit; /**< cycles judged, cycles at the limit */
  double sum_sq;             /**< Σ (command − low-pass)² over the cycles judged */
  double x1, x2, y1, y2;     /**< the low-pass's state */
  int primed;
};

/**
 * Add one cycle's command (N·m at the sprocket) at station time t_s of a run at rate_hz,
 * with crit's limit, skip and cut-off. Cycle-safe, no allocation.
 */
void tb_scn_cmd_add(struct tb_scn_cmd_stats *c, const struct tb_scn_criteria *crit, double rate_hz,
                    double t_s, double cmd_nm);
/** RMS of command − low-pass over the cycles judged, N·m (0 before any). */
double tb_scn_cmd_chatter_nm(const struct tb_scn_cmd_stats *c);
/** Share of the cycles judged at the limit, % (0 before any). */
double tb_scn_cmd_limit_pct(const struct tb_scn_cmd_stats *c);

/** Figures of one run step, per side, for progress and the verdict. */
struct tb_scn_run_stats {
  uint64_t samples;  /**< samples received for the run */
  uint64_t missing;  /**< sequence numbers skipped */
  uint64_t expected; /**< rate × running time seen by the master */
  double max_speed_error_rad_s;
  double distance_m; /**< last distance received */
  enum tb_scn_sev max_severity;
  double running_s;            /**< time between both RUNNING and CMD_STOP */
  struct tb_scn_cmd_stats cmd; /**< the torque command (tb_scn_seq_command) */
};

struct tb_scn_step_result {
  enum tb_scn_result result;
  char reason[TB_SCN_MSG_MAX]; /**< why it failed ("" when it passed) */
  struct tb_scn_run_stats side[2];
  int64_t t_start_ns, t_end_ns;
};

enum tb_scn_phase {
  TB_SCN_PH_ENTER,    /**< the step has not issued its command yet */
  TB_SCN_PH_WAIT,     /**< waiting for the stations (configure, ready, start, stop, pause) */
  TB_SCN_PH_RUN,      /**< both stations running: watching the end condition */
  TB_SCN_PH_STOPPING, /**< CMD_STOP sent at the end of a run, waiting for CONFIGURED */
  TB_SCN_PH_ABORT,    /**< CMD_STOP sent after a failure, waiting for both to stop */
  TB_SCN_PH_DONE
};

/** The sequencer: caller-owned, initialised by tb_scn_seq_init; no heap. */
struct tb_scn_seq {
  const struct tb_scn *scn;
  char run_base[TB_SCN_RUN_BASE_MAX + 1];
  size_t step;
  enum tb_scn_phase phase;
  int64_t t_phase_ns;   /**< when the current phase began */
  int64_t t_running_ns; /**< when both stations were first seen RUNNING */
  int64_t t_stop_ns;    /**< when CMD_STOP of the run was sent */
  uint32_t seq;         /**< command_seq of the last command */
  char run_id[TB_SCN_ID_MAX + 1];
  int64_t started_ns;
  struct {
    int present;          /**< a status has been seen */
    int lost;             /**< deadline or liveliness lost */
    int lockstep;         /**< its samples show a lock-step clock (the rate is not judged) */
    int64_t t_status_ns;  /**< when the latest status arrived */
    int64_t t_running_ns; /**< when it was first seen RUNNING in this run */
    struct tb_scn_status st;
    uint64_t next_seq; /**< next sample seq expected in this run */
    uint64_t stop_seq; /**< next_seq when CMD_STOP of the run went out */
    int have_state;    /**< prev_state is valid */
    enum tb_scn_state prev_state;
  } station[2];
  int64_t t_progress_ns; /**< last periodic progress line */
  int aborting_signal;   /**< tb_scn_seq_abort was called */
  char abort_reason[TB_SCN_MSG_MAX];
  char pending[4 * TB_SCN_MSG_MAX];  /**< progress lines gathered since the last step call */
  char progress[4 * TB_SCN_MSG_MAX]; /**< progress lines of the last call, '\n'-separated */
  struct tb_scn_step_result results[TB_SCN_MAX_STEPS];
  int verdict_pass;
  /* The record is part of the run (tb_scn_seq_require_record): */
  int record_required;
  int recorder_seen; /**< a recorder has been present */
  struct tb_scn_recorder recorder;
};

/**
 * Start a sequencer on a loaded scenario. run_base (≤ 28 characters, a valid id) names
 * the runs. first_seq is the command_seq of the first command minus one: give a value
 * above any command_seq already in the stations (e.g. from the durable run-control
 * topic, or the time) so that the first command is seen as new. No allocation.
 * @return TB_OK, TB_EINVAL or TB_ERANGE (bad run_base).
 */
TB_MUST_CHECK int tb_scn_seq_init(struct tb_scn_seq *q, const struct tb_scn *s,
                                  const char *run_base, uint32_t first_seq, int64_t now_ns);

/** A station's status arrived at now_ns. side 0 left, 1 right; others are ignored. */
void tb_scn_seq_status(struct tb_scn_seq *q, int side, const struct tb_scn_status *st,
                       int64_t now_ns);

/**
 * A run-control command_seq seen on the bus (another writer's, e.g. tbctl): the next
 * command is numbered above it. Statuses do this by themselves. No allocation.
 */
void tb_scn_seq_observe_command(struct tb_scn_seq *q, uint32_t command_seq);

/**
 * Make the record part of every run (tb-master does unless --no-record): a run does not
 * start without a live recorder, and fails when the recorder goes, reports an error or a gap
 * in the run, lags a station by more than half the station's sample history
 * (history_samples, counted in samples: the same in lock-step and on the wall clock), or a
 * station raises ALARM_RECORD_LOST. Off after tb_scn_seq_init. No allocation.
 */
void tb_scn_seq_require_record(struct tb_scn_seq *q, int required);

/** The recorders as they are now (present 0: none is alive). No allocation. */
void tb_scn_seq_recorder(struct tb_scn_seq *q, const struct tb_scn_recorder *r, int64_t now_ns);

/** The station's status deadline was missed or its liveliness lost. */
void tb_scn_seq_lost(struct tb_scn_seq *q, int side, int64_t now_ns);

/**
 * Whether a station runs on a lock-step clock (tb-station --clock lockstep: its samples
 * carry a wake-up latency of exactly 0). Its station time is its cycle count and not the
 * wall clock, so min_sample_fraction is not judged for it; continuity still is.
 */
void tb_scn_seq_lockstep(struct tb_scn_seq *q, int side, int lockstep);

/**
 * One sample of a station: counted, and checked against the criteria, only when run_id
 * is that of the run in progress. seq_no from 0 at the run start.
 */
void tb_scn_seq_sample(struct tb_scn_seq *q, int side, const char *run_id, uint64_t seq_no,
                       double target_speed_rad_s, double speed_meas_rad_s, double distance_m);

/**
 * The torque command of the sample just given to tb_scn_seq_sample (same side, run and
 * seq_no; a repeat or a sample after CMD_STOP is not counted). No allocation.
 */
void tb_scn_seq_command(struct tb_scn_seq *q, int side, const char *run_id, uint64_t seq_no,
                        double torque_cmd_nm);

/** Stop at once (a signal, an operator): controlled stop of both stations, then fail. */
void tb_scn_seq_abort(struct tb_scn_seq *q, const char *reason, int64_t now_ns);

/**
 * Advance on time now_ns and give the command to publish now (kind NONE when none).
 * Call it after every status or sample batch and at least every 100 ms.
 * *progress is set to a progress line when something happened, else NULL (it points
 * into q and stays valid until the next call).
 * @return 1 while the scenario goes on, 0 when it has ended (tb_scn_seq_passed()).
 */
int tb_scn_seq_step(struct tb_scn_seq *q, int64_t now_ns, struct tb_scn_command *cmd,
                    const char **progress);

/** 1 when every step passed (valid once tb_scn_seq_step returned 0). */
int tb_scn_seq_passed(const struct tb_scn_seq *q);

#ifdef __cplusplus
}
#endif
#endif
