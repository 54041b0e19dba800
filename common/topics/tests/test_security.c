/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_topic_participant: secured with the build's bench files (build/security) as
 * the identity asked for, and that identity's permissions then hold (a viewer's run-control
 * writer is refused); a missing file or a bad name is refused before DDS is asked; the
 * insecure mode only when asked for (TB_INSECURE set and not "0", or --insecure). */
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

static dds_domainid_t domain;
static char bench_dir[1024];

static int setup(void **state)
{
  (void)state;
  const char *src = getenv("TB_SOURCE_DIR"), *bin = getenv("TB_BINARY_DIR");
  if (!src || !bin)
    return -1;
  char uri[1024];
  snprintf(uri, sizeof uri, "file://%s/deploy/cyclonedds/loopback.xml", src);
  setenv("CYCLONEDDS_URI", uri, 1);
  snprintf(bench_dir, sizeof bench_dir, "%s/security", bin);
  domain = (dds_domainid_t)(1 + (getpid() + 57) % 200);
  return 0;
}

/* Every case starts from a clean environment: secured, the build's bench, no override. */
static int clean_env(void **state)
{
  (void)state;
  unsetenv("TB_INSECURE");
  unsetenv("TB_SECURITY_IDENTITY");
  setenv("TB_SECURITY_DIR", bench_dir, 1);
  return 0;
}

/* A writer of topic t on pp; its return code. */
static dds_entity_t writer_of(dds_entity_t pp, enum tb_topic t)
{
  dds_entity_t pub = tb_topic_publisher(pp, "tb-test-security");
  dds_entity_t topic = tb_topic_create(pp, t);
  if (pub < 0 || topic < 0)
    return pub < 0 ? pub : topic;
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t w = dds_create_writer(pub, topic, q, NULL);
  dds_delete_qos(q);
  return w;
}

static void test_secured_identity_and_its_permissions(void **state)
{
  (void)state;
  assert_false(tb_topic_insecure());
  dds_entity_t pp = tb_topic_participant(domain, "viewer");
  assert_true(pp > 0);
  /* A viewer reads every topic (its topic and reader are created) and writes none. */
  dds_entity_t sub = tb_topic_subscriber(pp, "tb-test-security");
  dds_entity_t topic = tb_topic_create(pp, TB_TOPIC_STATION_SAMPLES);
  assert_true(sub > 0 && topic > 0);
  dds_qos_t *q = tb_topic_qos(TB_TOPIC_STATION_SAMPLES);
  assert_true(dds_create_reader(sub, topic, q, NULL) > 0);
  dds_delete_qos(q);
  assert_int_equal(writer_of(pp, TB_TOPIC_RUN_CONTROL), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
  assert_int_equal(writer_of(pp, TB_TOPIC_ESTOP), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
  assert_int_equal(dds_delete(pp), DDS_RETCODE_OK);
}

static void test_identity_override(void **state)
{
  (void)state;
  /* The program asks for "viewer"; TB_SECURITY_IDENTITY=operator wins: run control allowed. */
  setenv("TB_SECURITY_IDENTITY", "operator", 1);
  assert_string_equal(tb_topic_identity("viewer"), "operator");
  dds_entity_t pp = tb_topic_participant(domain, "viewer");
  assert_true(pp > 0);
  assert_true(writer_of(pp, TB_TOPIC_RUN_CONTROL) > 0);
  assert_int_equal(writer_of(pp, TB_TOPIC_STATION_SAMPLES), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
  assert_int_equal(dds_delete(pp), DDS_RETCODE_OK);
}

static void test_missing_files_refused(void **state)
{
  (void)state;
  setenv("TB_SECURITY_DIR", "/nonexistent/trackbench-security", 1);
  assert_int_equal(tb_topic_participant(domain, "master"), DDS_RETCODE_PRECONDITION_NOT_MET);
  setenv("TB_SECURITY_DIR", bench_dir, 1);
  assert_int_equal(tb_topic_participant(domain, "no-such-identity"),
                   DDS_RETCODE_PRECONDITION_NOT_MET);
}

static void test_bad_identity_names(void **state)
{
  (void)state;
  assert_int_equal(tb_topic_participant(domain, "../master"), DDS_RETCODE_BAD_PARAMETER);
  assert_int_equal(tb_topic_participant(domain, ""), DDS_RETCODE_BAD_PARAMETER);
  assert_int_equal(tb_topic_participant(domain, NULL), DDS_RETCODE_BAD_PARAMETER);
}

static void test_insecure_only_when_asked(void **state)
{
  (void)state;
  setenv("TB_INSECURE", "0", 1);
  assert_false(tb_topic_insecure());
  setenv("TB_INSECURE", "", 1);
  assert_false(tb_topic_insecure());
  setenv("TB_INSECURE", "1", 1);
  assert_true(tb_topic_insecure());
  /* Insecure: no security files needed, and a viewer's name gives no protection. */
  setenv("TB_SECURITY_DIR", "/nonexistent/trackbench-security", 1);
  dds_entity_t pp = tb_topic_participant(domain, "viewer");
  assert_true(pp > 0);
  assert_true(writer_of(pp, TB_TOPIC_RUN_CONTROL) > 0);
  assert_int_equal(dds_delete(pp), DDS_RETCODE_OK);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup(test_secured_identity_and_its_permissions, clean_env),
      cmocka_unit_test_setup(test_identity_override, clean_env),
      cmocka_unit_test_setup(test_missing_files_refused, clean_env),
      cmocka_unit_test_setup(test_bad_identity_names, clean_env),
      cmocka_unit_test_setup(test_insecure_only_when_asked, clean_env),
  };
  return cmocka_run_group_tests(tests, setup, NULL);
}
