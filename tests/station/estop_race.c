/* SPDX-License-Identifier: Apache-2.0 */
/* estop_race: a participant that is not one of ours by role publishes the command races of
 * issue 15 on a bench's domain and partition: `collide SEQ` sends CMD_ESTOP on run control
 * with a command_seq the stations have already taken (a tbctl racing the master); `together
 * SEQ` publishes a tb_estop and, in the same instant, a CMD_START numbered SEQ on run control
 * (with one run-control instance the start overwrote the e-stop). Test helper of
 * tests/station/test_station.py (case estop-race). */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "tb/topics.h"

/* Whether the writer w has matched a reader of the participant whose GUID is key. */
static bool matches_participant(dds_entity_t w, const dds_guid_t *key)
{
  dds_instance_handle_t h[32];
  dds_return_t n = dds_get_matched_subscriptions(w, h, 32);
  for (dds_return_t i = 0; i < n; i++) {
    dds_builtintopic_endpoint_t *ep = dds_get_matched_subscription_data(w, h[i]);
    bool same = ep && memcmp(&ep->participant_key, key, sizeof *key) == 0;
    dds_builtintopic_free_endpoint(ep);
    if (same)
      return true;
  }
  return false;
}

/* Wait (up to 10 s) until both writers have matched the readers of both stations: the
 * stations' participants are those that write their status (any other reader, a master, a
 * tbctl, a recorder, must not count: "2 readers matched" could be the master and one
 * station). @return true when matched. */
static bool await_stations(dds_entity_t pp, const char *partition, dds_entity_t w_rc,
                           dds_entity_t w_es)
{
  dds_entity_t sub = tb_topic_subscriber(pp, partition);
  dds_qos_t *q = tb_topic_qos(TB_TOPIC_STATION_STATUS);
  dds_entity_t r = dds_create_reader(sub, tb_topic_create(pp, TB_TOPIC_STATION_STATUS), q, NULL);
  dds_delete_qos(q);
  dds_guid_t key[2];
  bool have[2] = {false, false};
  for (int i = 0; i < 1000; i++) {
    tb_StationStatus st;
    memset(&st, 0, sizeof st);
    void *ptr = &st;
    dds_sample_info_t si;
    while (r > 0 && dds_take(r, &ptr, &si, 1, 1) == 1) {
      if (si.valid_data && (st.side == tb_SIDE_LEFT || st.side == tb_SIDE_RIGHT)) {
        dds_builtintopic_endpoint_t *ep =
            dds_get_matched_publication_data(r, si.publication_handle);
        if (ep) {
          key[st.side] = ep->participant_key;
          have[st.side] = true;
        }
        dds_builtintopic_free_endpoint(ep);
      }
      tb_StationStatus_free(&st, DDS_FREE_CONTENTS);
      memset(&st, 0, sizeof st);
    }
    if (have[0] && have[1] && matches_participant(w_rc, &key[0]) &&
        matches_participant(w_rc, &key[1]) && matches_participant(w_es, &key[0]) &&
        matches_participant(w_es, &key[1]))
      return true;
    dds_sleepfor(DDS_MSECS(10));
  }
  return false;
}

static dds_entity_t writer(dds_entity_t pp, dds_entity_t pub, enum tb_topic t)
{
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t w = dds_create_writer(pub, tb_topic_create(pp, t), q, NULL);
  dds_delete_qos(q);
  return w;
}

int main(int argc, char **argv)
{
  if (argc != 5 || (strcmp(argv[3], "collide") != 0 && strcmp(argv[3], "together") != 0)) {
    fprintf(stderr, "usage: estop_race DOMAIN PARTITION collide|together SEQ\n");
    return 2;
  }
  dds_entity_t pp = tb_topic_participant((dds_domainid_t)atoi(argv[1]), "operator");
  dds_entity_t pub = tb_topic_publisher(pp, argv[2]);
  dds_entity_t w_rc = writer(pp, pub, TB_TOPIC_RUN_CONTROL);
  dds_entity_t w_es = writer(pp, pub, TB_TOPIC_ESTOP);
  if (pp < 0 || pub < 0 || w_rc < 0 || w_es < 0) {
    fprintf(stderr, "estop_race: DDS set-up failed\n");
    return 1;
  }
  /* Both stations matched, so that nothing is sent before they listen. */
  if (!await_stations(pp, argv[2], w_rc, w_es)) {
    fprintf(stderr, "estop_race: the stations' readers did not match within 10 s\n");
    dds_delete(pp);
    return 1;
  }
  tb_RunControl rc;
  memset(&rc, 0, sizeof rc);
  rc.command_seq = (uint32_t)strtoul(argv[4], NULL, 10);
  snprintf(rc.run_id, sizeof rc.run_id, "race");
  dds_return_t r;
  if (strcmp(argv[3], "collide") == 0) {
    rc.command = tb_CMD_ESTOP;
    r = dds_write(w_rc, &rc);
  } else {
    tb_EStop e = {.issued_realtime_ns = 1};
    snprintf(e.source, sizeof e.source, "estop_race");
    r = dds_write(w_es, &e);
    rc.command = tb_CMD_START;
    rc.side[0].mode = rc.side[1].mode = tb_MODE_TORQUE;
    rc.side[0].torque_setpoint_nm = rc.side[1].torque_setpoint_nm = 1000;
    if (r == DDS_RETCODE_OK)
      r = dds_write(w_rc, &rc);
  }
  (void)dds_wait_for_acks(w_rc, DDS_SECS(5));
  (void)dds_wait_for_acks(w_es, DDS_SECS(5));
  dds_delete(pp);
  if (r != DDS_RETCODE_OK) {
    fprintf(stderr, "estop_race: write: %s\n", dds_strretcode(r));
    return 1;
  }
  return 0;
}
