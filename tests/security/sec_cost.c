/* SPDX-License-Identifier: Apache-2.0 */
/* sec_cost: the cost of DDS Security on the station -> recorder path, as the real programs
 * make it: station sample batches on tb_station_samples with the station's QoS, written by a
 * "station-left" participant and taken by a "recorder" one, both from tb_topic_participant
 * (secured or, with TB_INSECURE=1, plain):
 *   sec_cost DOMAIN PARTITION pub RATE_HZ SECONDS   batches of RATE_HZ/100 samples at 100 Hz,
 *                                                   as a station; RATE_HZ 0: back to back
 *                                                   batches of 128 samples (throughput)
 *   sec_cost DOMAIN PARTITION sub SECONDS           takes them as they come (a waitset);
 *                                                   prints the latency of each batch (take
 *                                                   time minus the first sample's t_real_ns)
 *                                                   and the samples per second received
 * Benchmark helper of tests/security/bench_security_cost.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "tb/topics.h"

static int cmp_i64(const void *a, const void *b)
{
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

static int64_t real_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int run_pub(dds_entity_t pp, const char *part, int rate, double seconds)
{
  dds_entity_t pub = tb_topic_publisher(pp, part);
  dds_entity_t topic = tb_topic_create(pp, TB_TOPIC_STATION_SAMPLES);
  dds_qos_t *q = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  dds_entity_t w = dds_create_writer(pub, topic, q, NULL);
  dds_delete_qos(q);
  if (w < 0) {
    fprintf(stderr, "sec_cost: writer: %s\n", dds_strretcode(w));
    return 1;
  }
  for (int i = 0; i < 1000; i++) { /* the reader matched, so that nothing is sent unheard */
    dds_publication_matched_status_t m;
    if (dds_get_publication_matched_status(w, &m) == 0 && m.current_count > 0)
      break;
    dds_sleepfor(DDS_MSECS(10));
  }
  int per_batch = rate > 0 ? rate / TB_SAMPLE_BATCHES_PER_S : 128;
  static tb_StationSample s[128];
  tb_StationSampleBatch b = {.side = tb_SIDE_LEFT};
  snprintf(b.run_id, sizeof b.run_id, "cost");
  b.samples._buffer = s;
  b.samples._length = b.samples._maximum = (uint32_t)per_batch;
  uint64_t seq = 0;
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  int64_t end = real_ns() + (int64_t)(seconds * 1e9);
  while (real_ns() < end) {
    int64_t now = real_ns();
    for (int i = 0; i < per_batch; i++) {
      s[i].seq = seq++;
      s[i].t_real_ns = now;
    }
    dds_return_t r = dds_write(w, &b);
    if (r != DDS_RETCODE_OK) {
      fprintf(stderr, "sec_cost: write: %s\n", dds_strretcode(r));
      return 1;
    }
    if (rate > 0) {
      next.tv_nsec += 1000000000 / TB_SAMPLE_BATCHES_PER_S;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        next.tv_sec++;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    }
  }
  (void)dds_wait_for_acks(w, DDS_SECS(10));
  printf("published=%llu\n", (unsigned long long)seq);
  return 0;
}

static int run_sub(dds_entity_t pp, const char *part, double seconds)
{
  dds_entity_t sub = tb_topic_subscriber(pp, part);
  dds_entity_t topic = tb_topic_create(pp, TB_TOPIC_STATION_SAMPLES);
  dds_qos_t *q = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  dds_entity_t r = dds_create_reader(sub, topic, q, NULL);
  dds_delete_qos(q);
  if (r < 0) {
    fprintf(stderr, "sec_cost: reader: %s\n", dds_strretcode(r));
    return 1;
  }
  dds_entity_t ws = dds_create_waitset(pp);
  (void)dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
  size_t cap = 1 << 20, n_lat = 0;
  int64_t *lat = malloc(cap * sizeof *lat);
  if (!lat)
    return 1;
  uint64_t samples = 0;
  int64_t first = 0, last = 0, end = real_ns() + (int64_t)(seconds * 1e9);
  while (real_ns() < end) {
    (void)dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    void *buf[32] = {0};
    dds_sample_info_t info[32];
    int n = dds_take(r, buf, info, 32, 32);
    int64_t now = real_ns();
    for (int i = 0; i < n; i++) {
      const tb_StationSampleBatch *b = buf[i];
      if (!info[i].valid_data || b->samples._length == 0)
        continue;
      if (!first)
        first = now;
      last = now;
      samples += b->samples._length;
      if (n_lat < cap)
        lat[n_lat++] = now - b->samples._buffer[0].t_real_ns;
    }
    if (n > 0)
      (void)dds_return_loan(r, buf, n);
  }
  if (n_lat == 0) {
    printf("received=0\n");
    free(lat);
    return 1;
  }
  qsort(lat, n_lat, sizeof *lat, cmp_i64);
  double span_s = (double)(last - first) / 1e9;
  printf("received=%llu batches=%zu span_s=%.3f samples_per_s=%.0f latency_us_median=%.0f "
         "p99=%.0f max=%.0f\n",
         (unsigned long long)samples, n_lat, span_s, span_s > 0 ? (double)samples / span_s : 0.0,
         (double)lat[n_lat / 2] / 1e3, (double)lat[n_lat * 99 / 100] / 1e3,
         (double)lat[n_lat - 1] / 1e3);
  free(lat);
  return 0;
}

int main(int argc, char **argv)
{
  int is_pub = argc == 6 && strcmp(argv[3], "pub") == 0;
  int is_sub = argc == 5 && strcmp(argv[3], "sub") == 0;
  if (!is_pub && !is_sub) {
    fprintf(stderr, "usage: sec_cost DOMAIN PARTITION pub RATE_HZ SECONDS\n"
                    "       sec_cost DOMAIN PARTITION sub SECONDS\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IOLBF, 0);
  dds_entity_t pp =
      tb_topic_participant((dds_domainid_t)atoi(argv[1]), is_pub ? "station-left" : "recorder");
  if (pp < 0)
    return 1;
  int rc = is_pub ? run_pub(pp, argv[2], atoi(argv[4]), atof(argv[5]))
                  : run_sub(pp, argv[2], atof(argv[4]));
  dds_delete(pp);
  return rc;
}
