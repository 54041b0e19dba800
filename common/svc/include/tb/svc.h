/* SPDX-License-Identifier: Apache-2.0 */
/* tb_svc: the plumbing every trackbench program shares (as can-utils' lib.c): the stop-signal
 * thread and the 128 + signo exit code, clocks, JSON strings through jansson, the names of
 * the wire enums, --version and an error-message helper. */
#ifndef TB_SVC_H
#define TB_SVC_H

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "tb/error.h"
#include "tb/rt.h" /* the clocks: tb_mono_ns(), tb_real_ns() (one copy, in tb_rt) */

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Nothing here is for the control cycle except the clocks of tb/rt.h. Only tb_svc_json_str
 * allocates (jansson).
 */

/* ---- stop signals (can-utils candump.c, Cyclone DDS: no DDS call in a handler) ---------
 *
 * main() calls tb_svc_sig_block() before any thread exists (DDS participants start threads),
 * so that SIGINT and SIGTERM stay blocked in every thread. Then either
 *   - tb_svc_sig_start(): one thread sigwait()s, records the first stop signal and calls
 *     notify (e.g. dds_set_guardcondition on the waitset's guard), then ends; the program
 *     polls tb_svc_sig_signo() and calls tb_svc_sig_stop() before it exits; or
 *   - tb_svc_sig_fd(): a signalfd for a loop that waits in poll(), read with
 *     tb_svc_sig_fd_read().
 * A signal that came exits with 128 + signo (tb_svc_sig_exit_code), as a shell reports it.
 */
struct tb_svc_sig {
  sigset_t set;        /**< SIGINT and SIGTERM */
  pthread_t thread;    /**< the sigwait thread, once started */
  bool started;        /**< the thread runs (or ran) and must be joined */
  atomic_bool closing; /**< tb_svc_sig_stop() has begun: what wakes the thread is no stop */
  atomic_int signo;    /**< the stop signal taken, 0 while none came */
  void (*notify)(void *arg, int signo); /**< called in the signal thread; may be NULL */
  void *arg;
};

/**
 * Block SIGINT and SIGTERM in the calling thread (and so in every thread it creates later)
 * and clear s. Call it from main() before any thread exists. No allocation.
 * @param err the pthread_sigmask() error on failure (may be NULL)
 * @return TB_OK, TB_EINVAL (s NULL) or TB_EIO.
 */
TB_MUST_CHECK int tb_svc_sig_block(struct tb_svc_sig *s, int *err);

/**
 * Start the thread that waits for the first stop signal. It stores the signal (atomically:
 * any thread may read it with tb_svc_sig_signo()), calls notify(arg, signo) if notify is not
 * NULL, and ends; later stop signals stay blocked. notify must not block for long.
 * @param err the pthread_create() error on failure (may be NULL)
 * @return TB_OK, TB_EINVAL (s NULL or already started) or TB_EIO.
 */
TB_MUST_CHECK int tb_svc_sig_start(struct tb_svc_sig *s, void (*notify)(void *arg, int signo),
                                   void *arg, int *err);

/**
 * End the signal thread: wake it (a SIGTERM sent to that thread alone, which it does not
 * count as a stop) and join it. A stop signal that comes after this call began is not
 * recorded. Safe to call when the thread never started or has already ended.
 */
void tb_svc_sig_stop(struct tb_svc_sig *s);

/** The stop signal taken (SIGINT or SIGTERM), 0 while none came. Any thread. */
int tb_svc_sig_signo(struct tb_svc_sig *s);

/** Take the recorded signal: returns it and clears it (0 if none came). Later stop signals
 * are not seen: the thread took one and ended. */
int tb_svc_sig_take(struct tb_svc_sig *s);

/** The exit status: 128 + signo when a stop signal came and code is 0, else code. */
int tb_svc_sig_exit_code(struct tb_svc_sig *s, int code);

/**
 * A non-blocking, close-on-exec signalfd for s->set (after tb_svc_sig_block), for a loop
 * that waits in poll() for its descriptors and the stop signals in one place.
 * @param fd the descriptor (the caller closes it)
 * @param err errno on failure (may be NULL)
 * @return TB_OK, TB_EINVAL or TB_EIO.
 */
TB_MUST_CHECK int tb_svc_sig_fd(struct tb_svc_sig *s, int *fd, int *err);

/** Read one signal from a tb_svc_sig_fd() descriptor that poll() reported readable; it is
 * recorded as the signal thread would record it. @return the signal, or 0 when none was there. */
int tb_svc_sig_fd_read(struct tb_svc_sig *s, int fd);

/* ---- JSON ------------------------------------------------------------------------------ */

/**
 * Write text to out as one JSON string, quotes included, as jansson encodes it: `"` and `\`
 * and the control characters escaped (\n, \t, \u001b, ...), the rest of UTF-8 as it is. A
 * byte that is not part of a valid UTF-8 sequence is written as U+FFFD (jansson refuses
 * such strings). NULL is written as "". Allocates (jansson); not cycle-safe.
 * @return TB_OK, TB_ENOMEM or TB_EIO (the stream failed). Printers that check the stream
 * once at the end (ferror, fflush) may ignore it: the function is not TB_MUST_CHECK.
 */
int tb_svc_json_str(FILE *out, const char *text);

/* ---- names of the wire enums (idl/tb.idl), one table each ------------------------------
 *
 * Indexed by the IDL values. The library enums that carry the same values (tb_st_state,
 * tb_stc_mode, tb_safety_alarm, tb_safety_action, tb_scn_state, tb_scn_mode, tb_scn_sev,
 * tb_scn_cmd_kind) are checked equal to the IDL ones at compile time (src/names.c).
 */
enum tb_svc_names {
  TB_SVC_NAMES_SIDE,     /**< tb::Side: "left", "right" */
  TB_SVC_NAMES_STATE,    /**< tb::StationState: "idle", "configured", ..., "estop" */
  TB_SVC_NAMES_MODE,     /**< tb::StationMode: "off", "road_load", "torque", "inertia" */
  TB_SVC_NAMES_SEVERITY, /**< tb::Severity: "info", "warn", "controlled_stop", "estop" */
  TB_SVC_NAMES_ALARM,    /**< tb::AlarmCode after "ALARM_": "NONE", "PARAM_REJECTED", ... */
  TB_SVC_NAMES_COMMAND,  /**< tb::RunCommand: "idle", "configure", ..., "reset" */
  TB_SVC_NAMES_COUNT
};

/** The name of value in table; "?" for a value outside the table (a newer peer, a bad
 * sample). Static strings; no allocation. */
const char *tb_svc_name(enum tb_svc_names table, int value);

/** How many values table has (the IDL enum's last value + 1); 0 for no such table. */
int tb_svc_name_count(enum tb_svc_names table);

/** The value whose name is name (exact, case-sensitive).
 * @return TB_OK with *value set, TB_ENOENT (no such name) or TB_EINVAL. */
TB_MUST_CHECK int tb_svc_name_find(enum tb_svc_names table, const char *name, int *value);

/* ---- --version ---------------------------------------------------------------------------
 *
 * Every program has --version (and --help/-h) in its getopt_long table:
 *   static const struct option longopts[] = {..., TB_SVC_OPTION_VERSION, {NULL, 0, NULL, 0}};
 *   case TB_SVC_OPT_VERSION: return tb_svc_print_version("tb-master");
 */

/** getopt_long's value for --version: above every character and every option enum. */
#define TB_SVC_OPT_VERSION 0x10000
#define TB_SVC_OPTION_VERSION                                                                      \
  {                                                                                                \
    "version", no_argument, NULL, TB_SVC_OPT_VERSION                                               \
  }

/** The trackbench version, "MAJOR.MINOR.PATCH" from CMake's project(VERSION). */
const char *tb_svc_version(void);

/** Print "PROG VERSION" and a newline on stdout. @return 0, the exit status to return. */
int tb_svc_print_version(const char *prog);

/* ---- error messages ------------------------------------------------------------------- */

/**
 * Format a message into err (when err is not NULL and len > 0; always NUL-terminated,
 * truncated to fit) and return ret, for `return tb_svc_fail(err, len, TB_EINVAL, "...", ...)`.
 * No allocation; not for the control cycle (vsnprintf).
 */
int tb_svc_fail(char *err, size_t len, int ret, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#ifdef __cplusplus
}
#endif
#endif
