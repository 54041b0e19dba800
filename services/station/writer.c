/* SPDX-License-Identifier: Apache-2.0 */
/* The sample writer thread: drains the control thread's ring into StationSampleBatch
 * samples (rate/100 per batch, 100 batches/s) and writes every one of them to DDS. The
 * sample's wire form and the batch's rules are tb_wire's. */
#include <assert.h>
#include <stdio.h>
#include <time.h>

#include "station.h"
#include "tb/topics.h"
#include "tb/wire.h"

static int flush(struct station_writer_args *w, tb_StationSampleBatch *b)
{
  if (b->samples._length == 0)
    return 0;
  /* Reliable with a deep history: dds_write blocks (up to the reliability
   * max_blocking_time) rather than drop when a reader lags. */
  dds_return_t rc;
  while ((rc = dds_write(w->writer, b)) == DDS_RETCODE_TIMEOUT)
    if (atomic_load(&w->st->stop)) {
      fprintf(stderr, "tb-station: stopping with %u samples not written (a reader blocks)\n",
              b->samples._length);
      return -1;
    }
  if (rc != DDS_RETCODE_OK) {
    fprintf(stderr, "tb-station: writing samples: %s\n", dds_strretcode(rc));
    return -1;
  }
  atomic_fetch_add(&w->st->samples_published, b->samples._length);
  pthread_mutex_lock(&w->st->hist_lock);
  tb_sth_written(&w->st->hist, b->run_id, b->samples._buffer[0].seq, b->samples._length);
  pthread_mutex_unlock(&w->st->hist_lock);
  b->samples._length = 0;
  return 0;
}

/* TEST ONLY (--test-stall-writer-ms): the writer does nothing for ms milliseconds, as a
 * writer blocked on DDS would, while the control thread goes on filling the ring. */
static void test_stall(struct station *st, uint32_t ms)
{
  fprintf(stderr, "tb-station %s: TEST FAULT: the sample writer stalls for %u ms\n",
          st->cfg.side_name, ms);
  int64_t end = tb_mono_ns() + (int64_t)ms * 1000000;
  while (!atomic_load(&st->stop) && tb_mono_ns() < end) {
    struct timespec ts = {.tv_sec = 0, .tv_nsec = 10000000};
    nanosleep(&ts, NULL);
  }
}

void *station_writer_thread(void *arg)
{
  struct station_writer_args *w = arg;
  struct station *st = w->st;
  uint32_t per_batch = (uint32_t)(st->cfg.rate_hz / TB_SAMPLE_BATCHES_PER_S);
  if (per_batch < 1)
    per_batch = 1;
  if (per_batch > 128 || st->cfg.clock == CLOCK_LOCKSTEP)
    per_batch = 128; /* lock-step: full batches, flushed at every hold (docs/lockstep.md) */
  static tb_StationSample buf[128];
  tb_StationSampleBatch b;
  tb_wire_batch_init(&b, st->cfg.side, buf, per_batch);
  struct station_record r;
  int idle_ms = 0;
  uint32_t stall_ms = st->cfg.test_writer_stall_ms;
  for (;;) {
    bool stopping = atomic_load(&st->stop);
    bool got = false;
    while (tb_ring_pop(&st->sample_ring, &r) == TB_OK) {
      got = true;
      if (stall_ms > 0 && r.s.seq == 0) {
        test_stall(st, stall_ms);
        stall_ms = 0;
      }
      /* A new run (seq 0 or another run id) starts a new batch. */
      if (!tb_wire_batch_continues(&b, r.run_id, r.s.seq) && flush(w, &b) != 0)
        return NULL;
      const struct tb_wire_cycle_timing tm = {.t_mono_ns = r.t_mono_ns,
                                              .t_real_ns = r.t_real_ns,
                                              .cycle_time_ns = r.cycle_time_ns,
                                              .wakeup_latency_ns = r.wakeup_latency_ns};
      int ret = tb_wire_batch_add(&b, r.run_id, &r.s, &tm);
      assert(ret == TB_OK); /* flushed when full or of another run */
      (void)ret;
      if (tb_wire_batch_full(&b) && flush(w, &b) != 0)
        return NULL;
    }
    /* A lock-step hold: every sample before it goes out now, and the main thread is woken
     * to publish the status that tb-master waits for. */
    uint64_t hold = atomic_load(&st->hold_mark);
    if (hold != 0 && hold != atomic_load(&st->flushed_mark) &&
        tb_ring_count(&st->sample_ring) == 0) {
      if (flush(w, &b) != 0)
        return NULL;
      atomic_store(&st->flushed_mark, hold);
      dds_set_guardcondition(st->wake_guard, true);
    }
    if (got) {
      idle_ms = 0;
    } else if (b.samples._length > 0 && ++idle_ms >= 20) {
      /* The run has paused or ended: send what is there. */
      if (flush(w, &b) != 0)
        return NULL;
    }
    if (stopping && !got) {
      (void)flush(w, &b);
      return NULL;
    }
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_nsec += 1000000;
    if (until.tv_nsec >= 1000000000) {
      until.tv_sec++;
      until.tv_nsec -= 1000000000;
    }
    (void)sem_timedwait(&st->writer_sem, &until);
  }
}
