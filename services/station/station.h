/* SPDX-License-Identifier: Apache-2.0 */
/* tb-station internals: the configuration, and what the main, control and sample-writer
 * threads share (a command ring, a status snapshot, the sample ring). */
#ifndef TB_STATION_SERVICE_H
#define TB_STATION_SERVICE_H

#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include <dds/dds.h>

#include "tb.h"
#include "tb/can.h"
#include "tb/canopen.h"
#include "tb/ring.h"
#include "tb/rt.h"
#include "tb/station_core.h"
#include "tb/station_cycle.h"
#include "tb/station_file.h"
#include "tb/station_history.h"

/** Copy text, truncated to cap - 1 bytes and always terminated. */
static inline void copy_text(char *dst, size_t cap, const char *src)
{
  size_t n = strnlen(src, cap - 1);
  memcpy(dst, src, n);
  dst[n] = '\0';
}

enum station_clock { CLOCK_REALTIME_MODE, CLOCK_LOCKSTEP };

/** Everything from the station file and the command line. */
struct station_config {
  tb_Side side;
  const char *side_name;
  double rate_hz;
  enum station_clock clock;
  char can_spec[2][128]; /* per side */
  double bitrate_bps;
  uint8_t master_node, drive_node, sensor_node;
  uint16_t master_hb_ms, drive_hb_ms, sensor_hb_ms, hb_timeout_ms;
  double rated_torque_nm;      /* motor side */
  double gear_ratio;           /* motor : sprocket */
  struct tb_stc_settings core; /* rated speed, control and limits (tb/station_file.h) */
  struct tb_rt_cfg rt;
  dds_domainid_t domain;
  const char *partition;
  double duration_s; /* 0: until a signal */
  bool quiet;
  /* TEST ONLY (--test-stall-writer-ms, refused without --allow-test-faults): the sample
   * writer sleeps this long when it takes the first sample of the first run, so that the
   * sample ring overflows (tests/station, case ring-overflow). 0: never. */
  uint32_t test_writer_stall_ms;
  /* Lock-step only: true (default, --lockstep-pace master) runs SYNC cycles only as far as
   * tb-master's tb::LockstepGrant allows (docs/lockstep.md); false (free) runs them at once. */
  bool lockstep_paced;
  /* Batches the sample writer keeps for a restarted recorder (--sample-history-batches;
   * default TB_SAMPLE_HISTORY_S * TB_SAMPLE_BATCHES_PER_S, 10 s on the wall clock). */
  uint32_t sample_history_batches;
};

/** Commands from the main thread to the control thread. */
enum station_cmd_kind { CMD_CONFIGURE, CMD_REJECT, CMD_START, CMD_STOP, CMD_ESTOP, CMD_RESET };

struct station_cmd {
  enum station_cmd_kind kind;
  uint32_t command_seq;
  int slot; /* CMD_CONFIGURE: the prepared vehicle */
  enum tb_stc_mode mode;
  double torque_nm, inertia_kgm2;
  char run_id[33];
  char text[160]; /* CMD_REJECT: why */
};

/** Control-thread record handed to the writer thread. */
struct station_record {
  struct tb_stc_sample s;
  char run_id[33];
  int64_t t_mono_ns, t_real_ns;
  uint32_t cycle_time_ns;
  int32_t wakeup_latency_ns;
};

/** Snapshot of the control thread for status publishing (seqlock). */
struct station_snapshot {
  enum tb_st_state state;
  enum tb_stc_mode mode;
  uint32_t command_seq;
  char run_id[33];
  char message[128];
  enum tb_safety_action alarm_action[TB_ALARM_COUNT];
  int64_t alarm_t_real_ns[TB_ALARM_COUNT];
  uint64_t cycles, overruns;
  int64_t latency_p99_ns, latency_max_ns;
  uint32_t cycle_time_max_ns;
  uint64_t ring_overflows;
  struct tb_can_stats can;
  bool vehicle_slot_in_use[2];
  uint64_t lockstep_timeouts;
  uint64_t call_errors;    /* CANopen/ring calls that failed (tb_stc_cycle.call_errors) */
  bool bus_running;        /* the CANopen start-up is through (READY=1 to systemd) */
  bool setpoint_rejected;  /* the last start's set point was out of range (message) */
  bool lockstep_held;      /* waiting for the next grant, every granted cycle run */
  uint64_t lockstep_cycle; /* SYNC cycles run */
  uint64_t run_samples;    /* samples of run_id pushed to the ring */
  bool finished;           /* the control thread has ended */
};

struct station {
  struct station_config cfg;
  struct tb_stc core;
  struct tb_stc_vehicle vehicle[2];
  struct tb_co_master co;
  struct tb_stc_cycle cyc; /* the control cycle over core and co (control thread) */
  tb_can *can;

  tb_ring cmd_ring; /* main → control */
  struct station_cmd cmd_storage[16];
  tb_ring sample_ring; /* control → writer */
  struct station_record *sample_storage;

  _Atomic uint32_t snap_seq; /* odd while being written */
  struct station_snapshot snap;

  _Atomic bool stop;         /* every thread ends */
  _Atomic bool master_alive; /* the master's liveliness, from the main thread */
  _Atomic bool master_seen;  /* a master has been alive since the start */
  _Atomic uint64_t samples_published;
  /* Lock-step pacing: the grant (main thread → control thread, posted on grant_sem), the
   * hold the control thread is in (cycle + 1, 0 when running; posted on writer_sem so that
   * the writer flushes), and the hold the writer has flushed (the main thread then publishes
   * the status at once; wake_guard wakes it). */
  _Atomic uint64_t grant_until;
  sem_t grant_sem, writer_sem;
  _Atomic uint64_t hold_mark, flushed_mark;
  dds_entity_t wake_guard;
  /* The sample writer's durable history (writer thread → main thread, under hist_lock):
   * what has left it, against the recorder's acknowledgement (ALARM_RECORD_LOST). */
  pthread_mutex_t hist_lock;
  struct tb_sth hist;
  struct tb_sth_batch *hist_ring;
};

/* station_config.c */
int station_config_load(struct station_config *cfg, const char *path, char *err, size_t len);

/* control.c */
int station_control_setup(struct station *st, char *err, size_t len);
void *station_control_thread(void *arg);
void station_snapshot_read(struct station *st, struct station_snapshot *out);

/* writer.c */
void *station_writer_thread(void *arg);
struct station_writer_args {
  struct station *st;
  dds_entity_t writer;
};

#endif
