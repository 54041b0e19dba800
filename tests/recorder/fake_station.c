/* SPDX-License-Identifier: Apache-2.0 */
/* A stand-in station for recorder tests: publishes sample batches at a given rate with the
 * station's QoS, then waits until every reader has acknowledged them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "tb/topics.h"

int main(int argc, char **argv)
{
  if (argc != 7) {
    fprintf(stderr, "usage: fake_station DOMAIN PARTITION RUN_ID left|right RATE_HZ DURATION_S\n"
                    "Publishes RATE_HZ samples per second in 100 batches per second.\n");
    return 2;
  }
  dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char *partition = argv[2], *run_id = argv[3];
  tb_Side side = strcmp(argv[4], "right") == 0 ? tb_SIDE_RIGHT : tb_SIDE_LEFT;
  int rate = atoi(argv[5]);
  double duration = atof(argv[6]);
  int per_batch = rate / TB_SAMPLE_BATCHES_PER_S;
  if (per_batch < 1 || per_batch > 128 || duration <= 0) {
    fprintf(stderr, "fake_station: rate must be 100..12800 Hz, duration > 0\n");
    return 2;
  }
  dds_entity_t pp =
      tb_topic_participant(domain, side == tb_SIDE_LEFT ? "station-left" : "station-right");
  dds_entity_t pub = tb_topic_publisher(pp, partition);
  dds_entity_t topic = tb_topic_create(pp, TB_TOPIC_STATION_SAMPLES);
  dds_qos_t *qos = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  dds_entity_t w = dds_create_writer(pub, topic, qos, NULL);
  dds_delete_qos(qos);
  if (w < 0) {
    fprintf(stderr, "fake_station: cannot create writer: %s\n", dds_strretcode(w));
    return 1;
  }
  /* Like a real station, which writes samples only once a run has started (seconds after
   * discovery), wait until the recorder's reader has matched before the first write. */
  for (int i = 0; i < 1000; i++) {
    dds_publication_matched_status_t pm;
    if (dds_get_publication_matched_status(w, &pm) == DDS_RETCODE_OK && pm.current_count > 0)
      break;
    dds_sleepfor(DDS_MSECS(10));
  }
  static tb_StationSample buf[128];
  tb_StationSampleBatch b = {.side = side};
  snprintf(b.run_id, sizeof b.run_id, "%s", run_id);
  b.samples._buffer = buf;
  b.samples._maximum = (uint32_t)per_batch;
  uint64_t seq = 0;
  long batches = (long)(duration * TB_SAMPLE_BATCHES_PER_S);
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 0; k < batches; k++) {
    for (int i = 0; i < per_batch; i++, seq++)
      buf[i] = (tb_StationSample){.seq = seq,
                                  .speed_meas_rad_s = 1e-3 * (double)seq,
                                  .torque_meas_nm = 5928.03,
                                  .t_mono_ns = (int64_t)seq};
    b.samples._length = (uint32_t)per_batch;
    dds_return_t rc = dds_write(w, &b);
    if (rc != DDS_RETCODE_OK) {
      fprintf(stderr, "fake_station: write: %s\n", dds_strretcode(rc));
      return 1;
    }
    next.tv_nsec += 1000000000 / TB_SAMPLE_BATCHES_PER_S;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      next.tv_sec++;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
  }
  /* Stay until the recorder has everything: its history is in this writer. */
  dds_return_t rc = dds_wait_for_acks(w, DDS_SECS(30));
  printf("%llu\n", (unsigned long long)seq);
  dds_delete(pp);
  return rc == DDS_RETCODE_OK ? 0 : 1;
}
