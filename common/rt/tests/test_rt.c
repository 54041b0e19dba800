/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_rt: histogram quantiles against exact ones, timespec arithmetic, the
 * periodic timer's phase and overrun accounting, and set-up that degrades to warnings. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>
#include <string.h>

#include "tb/rt.h"

static int cmp_i64(const void *a, const void *b)
{
  int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
  return (x > y) - (x < y);
}

static void test_hist_quantiles_within_resolution(void **state)
{
  (void)state;
  static int64_t v[20000];
  struct tb_hist h;
  tb_hist_init(&h);
  uint64_t x = 88172645463325252ULL;
  for (int i = 0; i < 20000; i++) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    v[i] = (int64_t)(x % 2000000); /* 0..2 ms */
    tb_hist_add(&h, v[i]);
  }
  qsort(v, 20000, sizeof v[0], cmp_i64);
  const double qs[] = {0.5, 0.9, 0.99, 0.999};
  for (size_t k = 0; k < 4; k++) {
    int64_t exact = v[(size_t)(qs[k] * 20000) - 1];
    int64_t got = tb_hist_quantile(&h, qs[k]);
    /* Buckets are 1.1 % wide: the upper edge is within 1.2 % above the exact value. */
    assert_true(got >= exact);
    assert_true((double)got <= 1.012 * (double)exact + 1.0);
  }
  assert_int_equal(tb_hist_quantile(&h, 1.0), v[19999]);
  assert_int_equal(h.min_ns, v[0]);
  /* Small values are exact. */
  tb_hist_init(&h);
  for (int i = 0; i < 100; i++)
    tb_hist_add(&h, i);
  assert_int_equal(tb_hist_quantile(&h, 0.5), 49);
  assert_true(tb_hist_mean(&h) == 49.5);
  tb_hist_add(&h, -5); /* negative latencies count as zero */
  assert_int_equal(h.min_ns, 0);
}

static void test_timespec_add(void **state)
{
  (void)state;
  struct timespec t = {.tv_sec = 10, .tv_nsec = 999999999};
  tb_timespec_add_ns(&t, 2);
  assert_int_equal(t.tv_sec, 11);
  assert_int_equal(t.tv_nsec, 1);
  tb_timespec_add_ns(&t, -3);
  assert_int_equal(t.tv_sec, 10);
  assert_int_equal(t.tv_nsec, 999999998);
  tb_timespec_add_ns(&t, 3500000000LL);
  assert_int_equal(t.tv_sec, 14);
  assert_int_equal(t.tv_nsec, 499999998);
}

static void test_periodic_keeps_phase_and_counts_overruns(void **state)
{
  (void)state;
  struct tb_periodic p;
  assert_int_equal(tb_periodic_init(&p, 1000), TB_EINVAL); /* 1 µs is below 10 µs */
  assert_int_equal(tb_periodic_init(&p, 1000000), TB_OK);
  struct timespec first = p.next;
  int64_t lat = 0;
  for (int i = 0; i < 20; i++)
    assert_int_equal(tb_periodic_wait(&p, &lat, NULL), TB_OK);
  assert_int_equal(p.cycles, 20);
  /* Phase-locked: the 21st planned start is exactly 20 periods after the first. */
  int64_t d =
      (int64_t)(p.next.tv_sec - first.tv_sec) * 1000000000 + (p.next.tv_nsec - first.tv_nsec);
  assert_int_equal(d % 1000000, 0);
  assert_true(d >= 20 * 1000000);
  uint64_t before = p.overruns;
  /* Stall for 5.5 periods: at least 4 missed starts are skipped and counted. */
  struct timespec stall = {.tv_sec = 0, .tv_nsec = 5500000};
  nanosleep(&stall, NULL);
  assert_int_equal(tb_periodic_wait(&p, &lat, NULL), TB_OK);
  assert_true(lat > 4000000);
  assert_true(p.overruns - before >= 4);
  /* After the skip the next start lies in the future again. */
  assert_true(p.next.tv_sec * 1000000000LL + p.next.tv_nsec > tb_mono_ns());
}

static void test_setup_degrades_to_warnings(void **state)
{
  (void)state;
  char warn[512];
  struct tb_rt_cfg cfg = {.lock_memory = false, .priority = 0, .cpu = -1};
  assert_int_equal(tb_rt_setup(&cfg, warn, sizeof warn), TB_OK);
  assert_string_equal(warn, "");
  cfg.cpu = 100000;
  assert_int_equal(tb_rt_setup(&cfg, warn, sizeof warn), TB_EINVAL);
  /* Pinning to CPU 0 works everywhere; priorities may or may not be permitted, and
   * either way the call succeeds. */
  cfg.cpu = 0;
  cfg.priority = 1000; /* clamped to the maximum */
  assert_int_equal(tb_rt_setup(&cfg, warn, sizeof warn), TB_OK);
  assert_null(strstr(warn, "affinity"));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_hist_quantiles_within_resolution),
      cmocka_unit_test(test_timespec_add),
      cmocka_unit_test(test_periodic_keeps_phase_and_counts_overruns),
      cmocka_unit_test(test_setup_degrades_to_warnings),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
