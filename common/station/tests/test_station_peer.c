/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_stc_peer: exact cycles in lock-step, hold and loss in real time. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>

#include "tb/station_peer.h"

static struct tb_stc_peer peer;

/* Lock-step: the answer for a cycle is its own value or WAIT, whatever arrived around it,
 * so that the hull's inputs never depend on arrival times. */
static void test_lockstep_exact_or_wait(void **state)
{
  (void)state;
  struct tb_stc_peer_cfg cfg = {.lockstep = true, .max_late_cycles = 10};
  assert_int_equal(tb_stc_peer_init(&peer, &cfg), TB_OK);
  double t = 0, w = 0;
  uint32_t age = 99;
  assert_int_equal(tb_stc_peer_get(&peer, 0, &t, &w, &age), TB_STC_PEER_WAIT);
  assert_int_equal(tb_stc_peer_put(&peer, 0, 100.0, 1.0), TB_OK);
  assert_int_equal(tb_stc_peer_put(&peer, 2, 300.0, 3.0), TB_OK); /* out of order */
  assert_int_equal(tb_stc_peer_get(&peer, 0, &t, &w, &age), TB_STC_PEER_FRESH);
  assert_true(t == 100.0 && w == 1.0 && age == 0);
  assert_int_equal(tb_stc_peer_get(&peer, 1, &t, &w, &age), TB_STC_PEER_WAIT); /* not held */
  assert_int_equal(tb_stc_peer_put(&peer, 1, 200.0, 2.0), TB_OK);
  assert_int_equal(tb_stc_peer_get(&peer, 1, &t, &w, &age), TB_STC_PEER_FRESH);
  assert_true(t == 200.0);
  assert_int_equal(tb_stc_peer_get(&peer, 2, &t, &w, &age), TB_STC_PEER_FRESH);
  assert_true(t == 300.0 && w == 3.0);
  /* A long run: the ring of 64 slots never answers with a value of another cycle. */
  for (uint64_t c = 3; c < 10000; c++) {
    assert_int_equal(tb_stc_peer_put(&peer, c, (double)c, 0.0), TB_OK);
    assert_int_equal(tb_stc_peer_get(&peer, c, &t, &w, &age), TB_STC_PEER_FRESH);
    assert_true(t == (double)c);
    assert_int_equal(tb_stc_peer_get(&peer, c + 64, &t, &w, &age), TB_STC_PEER_WAIT);
  }
  assert_int_equal(tb_stc_peer_put(&peer, 9999 - 64, 1.0, 0.0), TB_ERANGE);
  assert_int_equal(tb_stc_peer_put(&peer, 5, NAN, 0.0), TB_EINVAL);
}

/* Real time: a late value is held for up to max_late_cycles with its age, then LOST. */
static void test_realtime_hold_then_lost(void **state)
{
  (void)state;
  struct tb_stc_peer_cfg cfg = {.lockstep = false, .max_late_cycles = 5};
  assert_int_equal(tb_stc_peer_init(&peer, &cfg), TB_OK);
  double t = 0, w = 0;
  uint32_t age = 0;
  assert_int_equal(tb_stc_peer_get(&peer, 0, &t, &w, &age), TB_STC_PEER_LOST); /* none yet */
  for (uint64_t c = 0; c <= 100; c++)
    assert_int_equal(tb_stc_peer_put(&peer, c, 10.0 * (double)c, 0.5), TB_OK);
  assert_int_equal(tb_stc_peer_get(&peer, 100, &t, &w, &age), TB_STC_PEER_FRESH);
  for (uint32_t late = 1; late <= 5; late++) {
    assert_int_equal(tb_stc_peer_get(&peer, 100 + late, &t, &w, &age), TB_STC_PEER_HELD);
    assert_true(t == 1000.0 && age == late);
  }
  assert_int_equal(tb_stc_peer_get(&peer, 106, &t, &w, &age), TB_STC_PEER_LOST);
  assert_true(peer.held == 5 && peer.worst_age == 5);
  /* It comes back: fresh again. */
  assert_int_equal(tb_stc_peer_put(&peer, 106, 1060.0, 0.5), TB_OK);
  assert_int_equal(tb_stc_peer_get(&peer, 106, &t, &w, &age), TB_STC_PEER_FRESH);
  tb_stc_peer_reset(&peer);
  assert_int_equal(tb_stc_peer_get(&peer, 106, &t, &w, &age), TB_STC_PEER_LOST);
  assert_true(peer.cfg.max_late_cycles == 5);
  struct tb_stc_peer_cfg bad = {.lockstep = false, .max_late_cycles = 64};
  assert_int_equal(tb_stc_peer_init(&peer, &bad), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_lockstep_exact_or_wait),
      cmocka_unit_test(test_realtime_hold_then_lost),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
