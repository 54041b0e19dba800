/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_topics: every type is written in XCDR1, arrives intact, and the durable
 * topics reach a reader that joins late. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tb/topics.h"

static dds_entity_t participant;

static int setup(void **state)
{
  (void)state;
  /* Loopback-only Cyclone configuration from the source tree, a domain of our own. */
  const char *src = getenv("TB_SOURCE_DIR");
  if (src) {
    char uri[1024];
    snprintf(uri, sizeof uri, "file://%s/deploy/cyclonedds/loopback.xml", src);
    setenv("CYCLONEDDS_URI", uri, 1);
  }
  dds_domainid_t domain = (dds_domainid_t)(1 + getpid() % 200);
  participant = dds_create_participant(domain, NULL, NULL);
  return participant > 0 ? 0 : -1;
}

static int teardown(void **state)
{
  (void)state;
  return dds_delete(participant) == DDS_RETCODE_OK ? 0 : -1;
}

static void test_names_and_descriptors(void **state)
{
  (void)state;
  for (int t = 0; t < TB_TOPIC_COUNT; t++) {
    assert_non_null(tb_topic_name((enum tb_topic)t));
    assert_non_null(tb_topic_descriptor((enum tb_topic)t));
    /* Type names are tb::Name, as other vendors' tools expect. */
    assert_true(strncmp(tb_topic_descriptor((enum tb_topic)t)->m_typename, "tb::", 4) == 0);
    for (int u = t + 1; u < TB_TOPIC_COUNT; u++)
      assert_string_not_equal(tb_topic_name((enum tb_topic)t), tb_topic_name((enum tb_topic)u));
  }
  assert_null(tb_topic_name(TB_TOPIC_COUNT));
  assert_null(tb_topic_qos(TB_TOPIC_COUNT));
  assert_true(tb_topic_create(participant, TB_TOPIC_COUNT) < 0);
}

/* Every QoS asks for XCDR1 only; a type that needed XCDR2 (@appendable, @mutable,
 * @optional) would make the writer creation fail, so this proves the types are XCDR1. */
static void test_every_topic_writes_xcdr1(void **state)
{
  (void)state;
  for (int t = 0; t < TB_TOPIC_COUNT; t++) {
    dds_qos_t *qos = tb_topic_qos((enum tb_topic)t);
    assert_non_null(qos);
    uint32_t n = 0;
    dds_data_representation_id_t *ids = NULL;
    assert_true(dds_qget_data_representation(qos, &n, &ids));
    assert_int_equal(n, 1);
    assert_int_equal(ids[0], DDS_DATA_REPRESENTATION_XCDR1);
    dds_free(ids);
    dds_entity_t topic = tb_topic_create(participant, (enum tb_topic)t);
    assert_true(topic > 0);
    dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
    assert_true(w > 0);
    dds_delete(w);
    dds_delete_qos(qos);
  }
}

static int take_one(dds_entity_t reader, void *sample)
{
  void *samples[1] = {sample};
  dds_sample_info_t info;
  for (int i = 0; i < 200; i++) {
    int n = dds_take(reader, samples, &info, 1, 1);
    if (n == 1 && info.valid_data)
      return 1;
    dds_sleepfor(DDS_MSECS(10));
  }
  return 0;
}

/* Durable parameters reach a reader created after the writer wrote (late station). */
static void test_vehicle_params_durable_round_trip(void **state)
{
  (void)state;
  dds_entity_t topic = tb_topic_create(participant, TB_TOPIC_VEHICLE_PARAMS);
  dds_qos_t *qos = tb_topic_qos(TB_TOPIC_VEHICLE_PARAMS);
  dds_entity_t pub = tb_topic_publisher(participant, "test-topics");
  dds_entity_t sub = tb_topic_subscriber(participant, "test-topics");
  assert_true(topic > 0 && pub > 0 && sub > 0);
  dds_entity_t w = dds_create_writer(pub, topic, qos, NULL);
  assert_true(w > 0);
  tb_VehicleParams vp = {.mass_kg = 30000.0,
                         .sprocket_radius_m = 0.2857,
                         .equivalent_inertia_kgm2 = 2723.6,
                         .left_share = 0.5,
                         .rolling_resistance_coeff = 0.05};
  snprintf(vp.vehicle_id, sizeof vp.vehicle_id, "tracked-30t");
  assert_int_equal(dds_write(w, &vp), DDS_RETCODE_OK);

  dds_entity_t r = dds_create_reader(sub, topic, qos, NULL);
  assert_true(r > 0);
  tb_VehicleParams got;
  memset(&got, 0, sizeof got);
  assert_true(take_one(r, &got));
  assert_string_equal(got.vehicle_id, "tracked-30t");
  assert_true(got.mass_kg == 30000.0 && got.equivalent_inertia_kgm2 == 2723.6);
  assert_true(got.rolling_resistance_coeff == 0.05);

  /* A reader in another partition sees nothing. */
  dds_entity_t other = tb_topic_subscriber(participant, "another-bench");
  dds_entity_t r2 = dds_create_reader(other, topic, qos, NULL);
  dds_sleepfor(DDS_MSECS(100));
  void *samples[1] = {&got};
  dds_sample_info_t info;
  assert_int_equal(dds_take(r2, samples, &info, 1, 1), 0);
  dds_delete_qos(qos);
  dds_delete(pub);
  dds_delete(sub);
  dds_delete(other);
}

/* A full sample batch (sequence at its bound) crosses intact. */
static void test_sample_batch_round_trip(void **state)
{
  (void)state;
  dds_entity_t topic = tb_topic_create(participant, TB_TOPIC_STATION_SAMPLES);
  dds_qos_t *qos = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
  dds_entity_t r = dds_create_reader(participant, topic, qos, NULL);
  assert_true(w > 0 && r > 0);
  static tb_StationSample buf[128];
  tb_StationSampleBatch b = {.side = tb_SIDE_RIGHT};
  b.samples._buffer = buf;
  b.samples._length = b.samples._maximum = 128;
  for (uint32_t i = 0; i < 128; i++) {
    buf[i].seq = 1000 + i;
    buf[i].speed_meas_rad_s = 0.5 * i;
  }
  assert_int_equal(dds_write(w, &b), DDS_RETCODE_OK);
  tb_StationSampleBatch got;
  memset(&got, 0, sizeof got);
  assert_true(take_one(r, &got));
  assert_int_equal(got.side, tb_SIDE_RIGHT);
  assert_int_equal(got.samples._length, 128);
  for (uint32_t i = 0; i < 128; i++) {
    assert_int_equal(got.samples._buffer[i].seq, 1000 + i);
    assert_true(got.samples._buffer[i].speed_meas_rad_s == 0.5 * i);
  }
  tb_StationSampleBatch_free(&got, DDS_FREE_CONTENTS);
  dds_delete_qos(qos);
  dds_delete(w);
  dds_delete(r);
}

/* The QoS of another vendor's writer: the topic's own, but destination order by reception
 * (Fast DDS 2.9 has no other). */
static dds_qos_t *foreign_writer_qos(enum tb_topic t)
{
  dds_qos_t *q = tb_topic_qos(t);
  assert_non_null(q);
  dds_qset_destination_order(q, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  return q;
}

/* Wait until the writer has matched `want` readers; returns the count at the end. */
static int32_t wait_matched(dds_entity_t w, int32_t want)
{
  dds_publication_matched_status_t st = {0};
  for (int i = 0; i < 200; i++) {
    assert_int_equal(dds_get_publication_matched_status(w, &st), DDS_RETCODE_OK);
    if ((int32_t)st.current_count >= want)
      break;
    dds_sleepfor(DDS_MSECS(10));
  }
  return (int32_t)st.current_count;
}

/* Issue 17: a writer that offers reception order only (as Fast DDS 2.9) matches the
 * bench's reader of every topic, and nothing is reported incompatible. The control: a
 * reader that asks for source-timestamp order (what every bench reader asked for before)
 * does not match the same writer, so the check can fail. */
static void test_foreign_writer_matches_every_reader(void **state)
{
  (void)state;
  for (int t = 0; t < TB_TOPIC_COUNT; t++) {
    dds_entity_t topic = tb_topic_create(participant, (enum tb_topic)t);
    dds_entity_t pub = tb_topic_publisher(participant, "test-foreign");
    dds_entity_t sub = tb_topic_subscriber(participant, "test-foreign");
    assert_true(topic > 0 && pub > 0 && sub > 0);
    dds_qos_t *rq = tb_topic_qos((enum tb_topic)t);
    dds_qos_t *wq = foreign_writer_qos((enum tb_topic)t);
    dds_entity_t w = dds_create_writer(pub, topic, wq, NULL);
    dds_entity_t r = dds_create_reader(sub, topic, rq, NULL);
    assert_true(w > 0 && r > 0);
    if (wait_matched(w, 1) != 1)
      fail_msg("%s: a reception-order writer matched no bench reader", tb_topic_name(t));
    dds_requested_incompatible_qos_status_t inc = {0};
    assert_int_equal(dds_get_requested_incompatible_qos_status(r, &inc), DDS_RETCODE_OK);
    assert_int_equal(inc.total_count, 0);

    /* Control: a reader asking for source-timestamp order stays unmatched, and says why. */
    dds_qset_destination_order(rq, DDS_DESTINATIONORDER_BY_SOURCE_TIMESTAMP);
    dds_entity_t strict = dds_create_reader(sub, topic, rq, NULL);
    assert_true(strict > 0);
    for (int i = 0; i < 200; i++) {
      assert_int_equal(dds_get_requested_incompatible_qos_status(strict, &inc), DDS_RETCODE_OK);
      if (inc.total_count > 0)
        break;
      dds_sleepfor(DDS_MSECS(10));
    }
    assert_int_equal(inc.total_count, 1);
    assert_int_equal(inc.last_policy_id, DDS_DESTINATIONORDER_QOS_POLICY_ID);
    assert_int_equal(wait_matched(w, 1), 1);
    dds_delete_qos(rq);
    dds_delete_qos(wq);
    dds_delete(pub);
    dds_delete(sub);
  }
}

/* Run control from another vendor's writer is received by a bench reader: the latest
 * command (by command_seq) is what the reader holds, as with the bench's own writers. */
static void test_foreign_run_control_received(void **state)
{
  (void)state;
  dds_entity_t topic = tb_topic_create(participant, TB_TOPIC_RUN_CONTROL);
  dds_entity_t pub = tb_topic_publisher(participant, "test-foreign-rc");
  dds_entity_t sub = tb_topic_subscriber(participant, "test-foreign-rc");
  dds_qos_t *rq = tb_topic_qos(TB_TOPIC_RUN_CONTROL);
  dds_qos_t *wq = foreign_writer_qos(TB_TOPIC_RUN_CONTROL);
  dds_entity_t w = dds_create_writer(pub, topic, wq, NULL);
  dds_entity_t r = dds_create_reader(sub, topic, rq, NULL);
  assert_true(w > 0 && r > 0);
  assert_int_equal(wait_matched(w, 1), 1);
  tb_RunControl rc = {.command_seq = 7, .command = tb_CMD_START};
  snprintf(rc.run_id, sizeof rc.run_id, "foreign-1");
  assert_int_equal(dds_write(w, &rc), DDS_RETCODE_OK);
  rc.command_seq = 8;
  rc.command = tb_CMD_STOP;
  assert_int_equal(dds_write(w, &rc), DDS_RETCODE_OK);
  dds_sleepfor(DDS_MSECS(200));
  tb_RunControl got;
  memset(&got, 0, sizeof got);
  assert_true(take_one(r, &got));
  assert_int_equal(got.command_seq, 8);
  assert_int_equal(got.command, tb_CMD_STOP);
  assert_string_equal(got.run_id, "foreign-1");
  dds_delete_qos(rq);
  dds_delete_qos(wq);
  dds_delete(pub);
  dds_delete(sub);
}

/* A recorder that joins late or restarts gets the stations' whole sample history, not only
 * the last batch (the durability service's default history, KEEP_LAST 1, gave 1 of 300). */
static void test_late_reader_gets_sample_history(void **state)
{
  (void)state;
  dds_entity_t topic = tb_topic_create(participant, TB_TOPIC_STATION_SAMPLES);
  dds_qos_t *qos = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
  assert_true(w > 0);
  enum { N = 300 }; /* batches, below the history of TB_SAMPLE_HISTORY_S seconds */
  assert_true(N < TB_SAMPLE_HISTORY_S * TB_SAMPLE_BATCHES_PER_S);
  static tb_StationSample one;
  tb_StationSampleBatch b = {.side = tb_SIDE_LEFT};
  b.samples._buffer = &one;
  b.samples._length = b.samples._maximum = 1;
  for (uint32_t i = 0; i < N; i++) {
    one.seq = i;
    assert_int_equal(dds_write(w, &b), DDS_RETCODE_OK);
  }
  /* The late reader on a participant of its own, as a recorder process has. */
  dds_domainid_t domain;
  assert_int_equal(dds_get_domainid(participant, &domain), DDS_RETCODE_OK);
  dds_entity_t pp2 = dds_create_participant(domain, NULL, NULL);
  dds_entity_t topic2 = tb_topic_create(pp2, TB_TOPIC_STATION_SAMPLES);
  dds_entity_t r = dds_create_reader(pp2, topic2, qos, NULL);
  assert_true(pp2 > 0 && r > 0);
  uint32_t got = 0, next = 0;
  for (int tries = 0; tries < 300 && got < N; tries++) {
    tb_StationSampleBatch in;
    memset(&in, 0, sizeof in);
    void *ptr = &in;
    dds_sample_info_t si;
    while (dds_take(r, &ptr, &si, 1, 1) == 1) {
      if (si.valid_data && in.samples._length == 1) {
        assert_int_equal(in.samples._buffer[0].seq, next); /* in order, none skipped */
        next++;
        got++;
      }
      tb_StationSampleBatch_free(&in, DDS_FREE_CONTENTS);
      memset(&in, 0, sizeof in);
    }
    if (got < N)
      dds_sleepfor(DDS_MSECS(10));
  }
  assert_int_equal(got, N);
  dds_delete_qos(qos);
  dds_delete(w);
  dds_delete(pp2);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_names_and_descriptors),
      cmocka_unit_test(test_every_topic_writes_xcdr1),
      cmocka_unit_test(test_vehicle_params_durable_round_trip),
      cmocka_unit_test(test_sample_batch_round_trip),
      cmocka_unit_test(test_late_reader_gets_sample_history),
      cmocka_unit_test(test_foreign_writer_matches_every_reader),
      cmocka_unit_test(test_foreign_run_control_received),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
