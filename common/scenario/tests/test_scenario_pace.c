/* SPDX-License-Identifier: Apache-2.0 */
/* tb-master's lock-step pacer: when a sync point is, the sequencer's clock on station time
 * and across the switches, and the grants. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "tb/scenario_pace.h"

static struct tb_scn_pace_side held_at(uint64_t cycle, const char *run, uint64_t samples)
{
  struct tb_scn_pace_side s = {.paced = 1, .held = 1, .cycle = cycle, .run_samples = samples};
  strcpy(s.run_id, run);
  return s;
}

static void test_init_refuses_bad_rates(void **state)
{
  (void)state;
  struct tb_scn_pace p;
  assert_int_equal(tb_scn_pace_init(NULL, 1000, 0.1), TB_EINVAL);
  assert_int_equal(tb_scn_pace_init(&p, 0, 0.1), TB_EINVAL);
  assert_int_equal(tb_scn_pace_init(&p, 1000, 0), TB_EINVAL);
  assert_int_equal(tb_scn_pace_init(&p, 1000, 0.1), TB_OK);
  assert_int_equal(p.grant_cycles, 100);
  assert_int_equal(p.period_ns, 1000000);
  assert_int_equal(tb_scn_pace_init(&p, 1000, 1e-6), TB_OK);
  assert_int_equal(p.grant_cycles, 1); /* never a grant of nothing */
}

/* Active only once both sides are paced; the clock does not jump at the switch. */
static void test_switch_keeps_the_clock_continuous(void **state)
{
  (void)state;
  struct tb_scn_pace p;
  assert_int_equal(tb_scn_pace_init(&p, 1000, 0.1), TB_OK);
  assert_int_equal(tb_scn_pace_now(&p, 0, 5000), 5000); /* wall clock before */
  struct tb_scn_pace_side s = held_at(40, "", 0);
  tb_scn_pace_status(&p, 0, &s, 7000000000LL);
  assert_false(p.active);
  /* the other side's status from before its hold came first: not yet (issue: under load the
   * master began a grant ahead, and the run started 100 cycles later than when idle) */
  struct tb_scn_pace_side booting = {.paced = 1, .cycle = 0};
  tb_scn_pace_status(&p, 1, &booting, 7000000000LL);
  assert_false(p.active);
  assert_true(tb_scn_pace_waiting(&p));
  tb_scn_pace_poll(&p, 7000000000LL + TB_SCN_PACE_HOLD_WAIT_NS / 2);
  assert_false(p.active);
  tb_scn_pace_status(&p, 1, &s, 7000000000LL);
  assert_true(p.active);
  assert_false(p.need_grant); /* together at 40: a sync point at once */
  assert_int_equal(tb_scn_pace_now(&p, 40, 0), 7000000000LL);
  assert_int_equal(tb_scn_pace_now(&p, 140, 0), 7100000000LL); /* +100 cycles = 100 ms */
  uint64_t c = 0;
  assert_true(tb_scn_pace_ready(&p, &c));
  assert_int_equal(c, 40);
  assert_int_equal(tb_scn_pace_grant(&p, c, 7000000000LL), 140);
  /* Given up: the clock goes on from the last sync point's station time, on the wall. */
  tb_scn_pace_end(&p, 9000000000LL);
  assert_false(p.active);
  assert_int_equal(p.granted, UINT64_MAX);
  assert_int_equal(tb_scn_pace_now(&p, 0, 9000000000LL), 7000000000LL);
  assert_int_equal(tb_scn_pace_now(&p, 0, 9500000000LL), 7500000000LL);
  /* Ended pacing does not come back on its own. */
  tb_scn_pace_status(&p, 0, &s, 9600000000LL);
  assert_false(p.active);
}

/* A sync point needs both held at the same cycle, at or past the grant, samples all in. */
static void test_ready_needs_both_held_and_every_sample(void **state)
{
  (void)state;
  struct tb_scn_pace p;
  assert_int_equal(tb_scn_pace_init(&p, 1000, 0.1), TB_OK);
  struct tb_scn_pace_side a = held_at(100, "r1", 80), b = held_at(100, "r1", 80);
  tb_scn_pace_status(&p, 0, &a, 0);
  tb_scn_pace_status(&p, 1, &b, 0);
  (void)tb_scn_pace_grant(&p, 0, 0);        /* granted 100 */
  assert_true(tb_scn_pace_ready(&p, NULL)); /* r1 is not this master's run: no wait */
  tb_scn_pace_run(&p, "r1");
  for (uint64_t k = 0; k < 80; k++)
    tb_scn_pace_sample(&p, 0, "r1", k);
  tb_scn_pace_sample(&p, 1, "r0", 500); /* an older run's */
  for (uint64_t k = 0; k < 79; k++)
    tb_scn_pace_sample(&p, 1, "r1", k);
  assert_false(tb_scn_pace_ready(&p, NULL)); /* one sample on its way */
  tb_scn_pace_sample(&p, 1, "r1", 79);
  tb_scn_pace_sample(&p, 1, "r1", 3); /* a repeat changes nothing */
  assert_true(tb_scn_pace_ready(&p, NULL));
  /* a new run whose first samples have not come */
  tb_scn_pace_run(&p, "r2");
  a = held_at(100, "r2", 5);
  tb_scn_pace_status(&p, 0, &a, 0);
  assert_false(tb_scn_pace_ready(&p, NULL));
  for (uint64_t k = 0; k < 5; k++)
    tb_scn_pace_sample(&p, 0, "r2", k);
  assert_true(tb_scn_pace_ready(&p, NULL));
  /* not held, or one side behind the grant: no sync point */
  b.held = 0;
  tb_scn_pace_status(&p, 1, &b, 0);
  assert_false(tb_scn_pace_ready(&p, NULL));
  b = held_at(99, "r1", 0);
  tb_scn_pace_status(&p, 1, &b, 0);
  assert_false(tb_scn_pace_ready(&p, NULL)); /* 99 < granted 100: an old hold */
  /* on two simulators the sides may hold apart: the later one is the station time */
  b = held_at(130, "r1", 0);
  tb_scn_pace_status(&p, 1, &b, 0);
  uint64_t c = 0;
  assert_true(tb_scn_pace_ready(&p, &c));
  assert_int_equal(c, 130);
}

/* Stations that ran unpaced (the master saw one, freed it) get a first grant ahead. */
static void test_activation_apart_asks_for_a_grant(void **state)
{
  (void)state;
  struct tb_scn_pace p;
  assert_int_equal(tb_scn_pace_init(&p, 1000, 0.1), TB_OK);
  struct tb_scn_pace_side a = {.paced = 1, .cycle = 5000}, b = {.paced = 1, .cycle = 4990};
  tb_scn_pace_status(&p, 0, &a, 0);
  tb_scn_pace_status(&p, 1, &b, 0);
  assert_false(p.active); /* not holding: maybe booting; waits */
  tb_scn_pace_poll(&p, TB_SCN_PACE_HOLD_WAIT_NS + 1);
  assert_true(p.active);
  assert_true(p.need_grant);
  assert_int_equal(p.granted, 5100);
  assert_false(tb_scn_pace_ready(&p, NULL));
  a = held_at(5100, "", 0);
  b = held_at(5100, "", 0);
  tb_scn_pace_status(&p, 0, &a, 0);
  tb_scn_pace_status(&p, 1, &b, 0);
  assert_true(tb_scn_pace_ready(&p, NULL));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_init_refuses_bad_rates),
      cmocka_unit_test(test_switch_keeps_the_clock_continuous),
      cmocka_unit_test(test_ready_needs_both_held_and_every_sample),
      cmocka_unit_test(test_activation_apart_asks_for_a_grant),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
