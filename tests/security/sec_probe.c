/* SPDX-License-Identifier: Apache-2.0 */
/* sec_probe: a participant that is not one of ours by role, for the DDS Security tests: its
 * security (none, another CA's, a bench identity) comes from CYCLONEDDS_URI alone, as any
 * Cyclone program's would, never from trackbench's participant code. It reports what it saw:
 *   sec_probe DOMAIN PARTITION read SECONDS
 *     counts station samples and statuses for SECONDS; prints the counts, the writers it
 *     matched and the last state of each side
 *   sec_probe DOMAIN PARTITION command estop|configure SECONDS
 *     creates writers of run control and tb_estop and publishes the command on both for
 *     SECONDS (CMD_ESTOP or CMD_CONFIGURE on run control; an EStop on tb_estop); prints
 *     whether each writer could be created and how many readers it matched
 * Output: one "key=value ..." line. Exit 0 when it ran (whatever it saw), 3 when its
 * participant was refused, 2 bad usage. Test helper of tests/security/test_security.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "tb/topics.h"

static const char *state_name(int s)
{
  static const char *const names[] = {"idle",     "configured", "ready", "running",
                                      "stopping", "fault",      "estop"};
  return s >= 0 && s < 7 ? names[s] : "none";
}

/* A reader or writer of topic t with the bench's QoS; rc gets the failure, if any. */
static dds_entity_t endpoint(dds_entity_t pp, dds_entity_t ps, enum tb_topic t, int writer,
                             dds_return_t *rc)
{
  dds_entity_t topic = tb_topic_create(pp, t);
  if (topic < 0) {
    *rc = topic;
    return topic;
  }
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t e =
      writer ? dds_create_writer(ps, topic, q, NULL) : dds_create_reader(ps, topic, q, NULL);
  dds_delete_qos(q);
  *rc = e < 0 ? e : 0;
  return e;
}

static int probe_read(dds_entity_t pp, const char *part, double seconds)
{
  dds_entity_t sub = tb_topic_subscriber(pp, part);
  dds_return_t rc_s, rc_t;
  dds_entity_t r_samples = endpoint(pp, sub, TB_TOPIC_STATION_SAMPLES, 0, &rc_s);
  dds_entity_t r_status = endpoint(pp, sub, TB_TOPIC_STATION_STATUS, 0, &rc_t);
  if (r_samples < 0 || r_status < 0) {
    printf("readers=refused samples_rc=%d status_rc=%d\n", (int)rc_s, (int)rc_t);
    return 0;
  }
  long samples = 0, batches = 0, statuses = 0;
  int last[2] = {-1, -1};
  uint32_t matched_samples = 0, matched_status = 0;
  dds_time_t end = dds_time() + (dds_duration_t)(seconds * 1e9);
  void *buf[16];
  dds_sample_info_t info[16];
  while (dds_time() < end) {
    memset(buf, 0, sizeof buf);
    int n = dds_take(r_samples, buf, info, 16, 16);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data) {
        batches++;
        samples += ((tb_StationSampleBatch *)buf[i])->samples._length;
      }
    if (n > 0)
      (void)dds_return_loan(r_samples, buf, n);
    memset(buf, 0, sizeof buf);
    n = dds_take(r_status, buf, info, 16, 16);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data) {
        const tb_StationStatus *s = buf[i];
        statuses++;
        if ((unsigned)s->side < 2)
          last[s->side] = (int)s->state;
      }
    if (n > 0)
      (void)dds_return_loan(r_status, buf, n);
    dds_subscription_matched_status_t m;
    if (dds_get_subscription_matched_status(r_samples, &m) == 0 && m.total_count > matched_samples)
      matched_samples = m.total_count;
    if (dds_get_subscription_matched_status(r_status, &m) == 0 && m.total_count > matched_status)
      matched_status = m.total_count;
    dds_sleepfor(DDS_MSECS(20));
  }
  printf("readers=ok samples=%ld batches=%ld statuses=%ld matched_samples=%u matched_status=%u "
         "left=%s right=%s\n",
         samples, batches, statuses, matched_samples, matched_status, state_name(last[0]),
         state_name(last[1]));
  return 0;
}

static int probe_command(dds_entity_t pp, const char *part, const char *what, double seconds)
{
  dds_entity_t pub = tb_topic_publisher(pp, part);
  dds_return_t rc_rc, rc_es;
  dds_entity_t w_rc = endpoint(pp, pub, TB_TOPIC_RUN_CONTROL, 1, &rc_rc);
  dds_entity_t w_es = endpoint(pp, pub, TB_TOPIC_ESTOP, 1, &rc_es);
  uint32_t matched_rc = 0, matched_es = 0;
  long written = 0;
  dds_time_t end = dds_time() + (dds_duration_t)(seconds * 1e9);
  for (uint32_t seq = 1000000; dds_time() < end; seq++) {
    tb_RunControl rc;
    memset(&rc, 0, sizeof rc);
    snprintf(rc.run_id, sizeof rc.run_id, "intruder");
    rc.command_seq = seq;
    rc.command = strcmp(what, "estop") == 0 ? tb_CMD_ESTOP : tb_CMD_CONFIGURE;
    rc.issued_realtime_ns = dds_time();
    tb_EStop es = {.issued_realtime_ns = dds_time()};
    snprintf(es.source, sizeof es.source, "sec_probe");
    if (w_rc > 0 && dds_write(w_rc, &rc) == 0)
      written++;
    if (w_es > 0 && strcmp(what, "estop") == 0 && dds_write(w_es, &es) == 0)
      written++;
    dds_publication_matched_status_t m;
    if (w_rc > 0 && dds_get_publication_matched_status(w_rc, &m) == 0 && m.total_count > matched_rc)
      matched_rc = m.total_count;
    if (w_es > 0 && dds_get_publication_matched_status(w_es, &m) == 0 && m.total_count > matched_es)
      matched_es = m.total_count;
    dds_sleepfor(DDS_MSECS(100));
  }
  /* A refused writer shows as refused:<DDS return code>, e.g. refused:-15 (not allowed by
   * security). */
  char why_rc[32] = "ok", why_es[32] = "ok";
  if (w_rc <= 0)
    snprintf(why_rc, sizeof why_rc, "refused:%d", (int)rc_rc);
  if (w_es <= 0)
    snprintf(why_es, sizeof why_es, "refused:%d", (int)rc_es);
  printf("run_control_writer=%s estop_writer=%s written=%ld matched_run_control=%u "
         "matched_estop=%u\n",
         why_rc, why_es, written, matched_rc, matched_es);
  return 0;
}

int main(int argc, char **argv)
{
  int is_read = argc == 5 && strcmp(argv[3], "read") == 0;
  int is_cmd = argc == 6 && strcmp(argv[3], "command") == 0 &&
               (strcmp(argv[4], "estop") == 0 || strcmp(argv[4], "configure") == 0);
  if (!is_read && !is_cmd) {
    fprintf(stderr, "usage: sec_probe DOMAIN PARTITION read SECONDS\n"
                    "       sec_probe DOMAIN PARTITION command estop|configure SECONDS\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IOLBF, 0);
  double seconds = atof(argv[argc - 1]);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (pp < 0) {
    printf("participant=refused rc=%d\n", (int)pp);
    return 3;
  }
  int rc =
      is_read ? probe_read(pp, argv[2], seconds) : probe_command(pp, argv[2], argv[4], seconds);
  dds_delete(pp);
  return rc;
}
