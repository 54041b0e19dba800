/* SPDX-License-Identifier: Apache-2.0 */
/* estop_race: a participant that is not one of ours by role publishes the command races of
 * issue 15 on a bench's domain and partition: `collide SEQ` sends CMD_ESTOP on run control
 * with a command_seq the stations have already taken (a tbctl racing the master); `together
 * SEQ` publishes a tb_estop and, in the same instant, a CMD_START numbered SEQ on run control
 * (with one run-control instance the start overwrote the e-stop). Test helper of
 * tests/station/test_station.py (case estop-race). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "tb/topics.h"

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
  /* Both stations matched, so that nothing is sent before anyone listens. */
  for (int i = 0; i < 500; i++) {
    dds_publication_matched_status_t m1, m2;
    dds_get_publication_matched_status(w_rc, &m1);
    dds_get_publication_matched_status(w_es, &m2);
    if (m1.current_count >= 2 && m2.current_count >= 2)
      break;
    dds_sleepfor(DDS_MSECS(10));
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
