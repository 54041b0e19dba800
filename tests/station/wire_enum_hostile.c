/* SPDX-License-Identifier: Apache-2.0 */
/* wire_enum_hostile: a participant that is not one of ours sends enum values outside their
 * enums (issue 15 item 3) on a bench's domain and partition: `params SEQ` publishes vehicle
 * parameters with road_load_model 7 (and a profile) and a CMD_CONFIGURE numbered SEQ that
 * names them; `mode SEQ` a CMD_START whose sides ask for mode 9; `command SEQ` a run command
 * 9. Such a sample used to be dropped by the receiver's deserializer without a word. It
 * joins with the master's identity (the only role that may publish parameters on a secured
 * bench). Test helper of tests/station/test_wire_enums.py. */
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
  if (argc != 5 || (strcmp(argv[3], "params") != 0 && strcmp(argv[3], "mode") != 0 &&
                    strcmp(argv[3], "command") != 0)) {
    fprintf(stderr, "usage: wire_enum_hostile DOMAIN PARTITION params|mode|command SEQ\n");
    return 2;
  }
  /* a master's identity: on a secured bench only a master may publish vehicle parameters
   * (a faulty or subverted one; the station must not trust it either) */
  dds_entity_t pp = tb_topic_participant((dds_domainid_t)atoi(argv[1]), "master");
  dds_entity_t pub = tb_topic_publisher(pp, argv[2]);
  dds_entity_t w_rc = writer(pp, pub, TB_TOPIC_RUN_CONTROL);
  dds_entity_t w_vp = writer(pp, pub, TB_TOPIC_VEHICLE_PARAMS);
  dds_entity_t w_sp = writer(pp, pub, TB_TOPIC_SLOPE_PROFILE);
  if (pp < 0 || pub < 0 || w_rc < 0 || w_vp < 0 || w_sp < 0) {
    fprintf(stderr, "wire_enum_hostile: DDS set-up failed\n");
    return 1;
  }
  /* Both stations matched on every topic, so that nothing is sent before anyone listens. */
  for (int i = 0; i < 500; i++) {
    dds_publication_matched_status_t m1, m2, m3;
    dds_get_publication_matched_status(w_rc, &m1);
    dds_get_publication_matched_status(w_vp, &m2);
    dds_get_publication_matched_status(w_sp, &m3);
    if (m1.current_count >= 2 && m2.current_count >= 2 && m3.current_count >= 2)
      break;
    dds_sleepfor(DDS_MSECS(10));
  }
  tb_RunControl rc;
  memset(&rc, 0, sizeof rc);
  rc.command_seq = (uint32_t)strtoul(argv[4], NULL, 10);
  snprintf(rc.run_id, sizeof rc.run_id, "hostile");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "hostile-7");
  snprintf(rc.profile_id, sizeof rc.profile_id, "hostile-flat");
  dds_return_t r = DDS_RETCODE_OK;
  if (strcmp(argv[3], "params") == 0) {
    tb_VehicleParams vp;
    memset(&vp, 0, sizeof vp);
    snprintf(vp.vehicle_id, sizeof vp.vehicle_id, "hostile-7");
    vp.left_share = 0.5;
    vp.road_load_model = 7; /* neither ROAD_LOAD_PHYSICAL (0) nor ROAD_LOAD_COASTDOWN (1) */
    tb_SlopeSegment seg = {.length_m = 1000, .grade_rad = 0};
    tb_SlopeProfile sp = {.segments = {._maximum = 1, ._length = 1, ._buffer = &seg}};
    snprintf(sp.profile_id, sizeof sp.profile_id, "hostile-flat");
    r = dds_write(w_vp, &vp);
    if (r == DDS_RETCODE_OK)
      r = dds_write(w_sp, &sp);
    rc.command = tb_CMD_CONFIGURE;
  } else if (strcmp(argv[3], "mode") == 0) {
    rc.command = tb_CMD_START;
    rc.side[0].mode = rc.side[1].mode = 9; /* MODE_OFF..MODE_INERTIA are 0..3 */
  } else {
    rc.command = 9; /* CMD_IDLE..CMD_RESET are 0..5 */
  }
  if (r == DDS_RETCODE_OK)
    r = dds_write(w_rc, &rc);
  (void)dds_wait_for_acks(w_vp, DDS_SECS(5));
  (void)dds_wait_for_acks(w_sp, DDS_SECS(5));
  (void)dds_wait_for_acks(w_rc, DDS_SECS(5));
  /* the durable parameters stay readable while the station looks them up */
  dds_sleepfor(DDS_MSECS(500));
  dds_delete(pp);
  if (r != DDS_RETCODE_OK) {
    fprintf(stderr, "wire_enum_hostile: write: %s\n", dds_strretcode(r));
    return 1;
  }
  return 0;
}
