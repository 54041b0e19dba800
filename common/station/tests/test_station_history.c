/* SPDX-License-Identifier: Apache-2.0 */
/* tb_sth: the durable sample history's window and the record-lost rule (ALARM_RECORD_LOST). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tb/station_history.h"

/* n batches of per samples each of run, seq from first */
static uint64_t write_run(struct tb_sth *h, const char *run, uint64_t first, int n, uint32_t per)
{
  for (int i = 0; i < n; i++, first += per)
    tb_sth_written(h, run, first, per);
  return first;
}

static void test_window(void **state)
{
  (void)state;
  struct tb_sth_batch ring[100];
  struct tb_sth h;
  assert_int_equal(tb_sth_init(&h, ring, 0), TB_EINVAL);
  assert_int_equal(tb_sth_init(&h, ring, 100), TB_OK);
  assert_int_equal(tb_sth_capacity(&h), 0);
  /* real time at 1 kHz: 10 samples a batch; 100 batches hold 1000 samples */
  write_run(&h, "a", 0, 100, 10);
  assert_int_equal(tb_sth_first_seq(&h), 0); /* full, nothing gone yet */
  assert_int_equal(tb_sth_capacity(&h), 1000);
  tb_sth_written(&h, "a", 1000, 10); /* batch 0 (seq 0..9) leaves */
  assert_int_equal(tb_sth_first_seq(&h), 10);
  write_run(&h, "a", 1010, 49, 10);
  assert_int_equal(tb_sth_first_seq(&h), 500);
  /* a new run: what is left of the old one is not this run's; its window counts anew */
  write_run(&h, "b", 0, 30, 100); /* lock-step: 100 a batch */
  assert_int_equal(tb_sth_first_seq(&h), 0);
  assert_int_equal(tb_sth_capacity(&h), 10000);
  write_run(&h, "b", 3000, 71, 100); /* 101 batches of b: its first has left */
  assert_int_equal(tb_sth_first_seq(&h), 100);
}

static void test_record_lost(void **state)
{
  (void)state;
  struct tb_sth_batch ring[100];
  struct tb_sth h;
  assert_int_equal(tb_sth_init(&h, ring, 100), TB_OK);
  char why[128] = "";
  struct tb_sth_ack ack = {.matched = 1, .reported = 1, .committed_until = 0};
  snprintf(ack.recorder, sizeof ack.recorder, "host-12");
  write_run(&h, "a", 0, 100, 10);
  /* a recorder that has committed nothing yet: everything is still in the history */
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 0);
  write_run(&h, "a", 1000, 50, 10); /* seq 0..499 gone */
  ack.committed_until = 500;        /* exactly what left: nothing lost */
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 0);
  ack.committed_until = 300; /* a recorder stopped at 300: 300..499 are lost */
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 1);
  assert_string_equal(why, "seq 300..499 left the history uncommitted (recorder host-12)");
  /* no recorder matched (a station alone, as in tests without one): no alarm */
  ack.matched = 0;
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 0);
  /* an alive recorder that never reported this run acknowledged nothing of it */
  ack = (struct tb_sth_ack){.matched = 1, .reported = 0, .committed_until = 999};
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 1);
  assert_string_equal(why, "seq 0..499 left the history uncommitted (recorder ?)");
  /* a gap it reports for this side: lost whatever the history holds */
  ack = (struct tb_sth_ack){
      .matched = 1, .reported = 1, .committed_until = 2000, .gaps = 2, .missing = 40};
  snprintf(ack.recorder, sizeof ack.recorder, "h-1");
  assert_int_equal(tb_sth_record_lost(&h, &ack, why, sizeof why), 1);
  assert_string_equal(why, "recorder h-1: 40 samples missing in 2 gaps");
  assert_int_equal(tb_sth_record_lost(NULL, &ack, why, sizeof why), 0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_window),
                                     cmocka_unit_test(test_record_lost)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
