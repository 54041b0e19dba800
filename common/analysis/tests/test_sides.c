/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_an_sides_agree: one vehicle on two stations, and two that diverged. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>

#include "tb/analysis.h"

#define N 200000

static uint64_t seq[2][N];
static double dist[2][N];

/* Side k: n cycles from seq0, distance v_k t (1 kHz) plus a wobble of amplitude w_k. */
static void side(int k, size_t n, uint64_t seq0, double v, double wobble)
{
  for (size_t i = 0; i < n; i++) {
    seq[k][i] = seq0 + i;
    double t = (double)(seq0 + i) * 1e-3;
    dist[k][i] = v * t + wobble * sin(t);
  }
}

static struct tb_an_sides run(size_t nl, size_t nr)
{
  struct tb_an_sides_limits lim;
  tb_an_sides_limits_default(&lim);
  struct tb_an_sides out;
  assert_int_equal(tb_an_sides_agree(seq[0], dist[0], nl, seq[1], dist[1], nr, &lim, &out), TB_OK);
  return out;
}

/* The slope run of issue 16 whose halves diverged: left 187 792 cycles to 244.9 m, right
 * 180 135 cycles to 570.5 m. Both limits are exceeded and the figures say so. */
static void test_diverged_run_fails(void **state)
{
  (void)state;
  side(0, 187792, 0, 244.9 / 187.791, 0.0);
  side(1, 180135, 0, 570.5 / 180.134, 0.0);
  struct tb_an_sides s = run(187792, 180135);
  assert_false(s.agree);
  assert_false(s.distance_ok);
  assert_false(s.cycles_ok);
  assert_int_equal(s.common, 180135);
  assert_true(fabs(s.distance_end_m[0] - 244.9) < 1e-9);
  assert_true(fabs(s.distance_end_m[1] - 570.5) < 1e-9);
  assert_true(s.worst_distance_m > 300.0); /* at the right side's last common cycle */
  assert_true(fabs(s.allowed_cycles - 1877.92) < 1e-6);
}

/* One hull: identical distances and counts agree; so do the per-side halves of a normal
 * slope run that wobble apart by 2.6 m over 355 m (within 2 %). 1 % more distance on one
 * side over 355 m is 3.55 m, still within; 3 % (10.7 m) is not. */
static void test_limits(void **state)
{
  (void)state;
  side(0, 80000, 0, 355.0 / 80.0, 0.0);
  side(1, 80000, 0, 355.0 / 80.0, 0.0);
  struct tb_an_sides s = run(80000, 80000);
  assert_true(s.agree);
  assert_true(s.worst_distance_m == 0.0);
  side(1, 80000, 0, 355.0 / 80.0, 2.6);
  s = run(80000, 80000);
  assert_true(s.agree);
  assert_true(fabs(s.worst_distance_m - 2.6) < 1e-3);
  side(1, 80000, 0, 1.03 * 355.0 / 80.0, 0.0);
  s = run(80000, 80000);
  assert_false(s.agree);
  assert_true(fabs(s.allowed_distance_m - 0.02 * dist[1][79999]) < 1e-9);
  /* Counts: 100 cycles apart is allowed on a short run, 101 not; 1 % on a long one. */
  side(1, 80000, 0, 355.0 / 80.0, 0.0);
  s = run(5000, 5100);
  assert_true(s.cycles_ok);
  s = run(5000, 5101);
  assert_false(s.cycles_ok);
  assert_false(s.agree);
  s = run(80000, 79300);
  assert_true(s.cycles_ok);
  /* Sides that started at different cycles are compared on the common ones only. */
  side(1, 79500, 500, 355.0 / 80.0, 0.0);
  s = run(80000, 79500);
  assert_int_equal(s.common, 79500);
  assert_true(s.worst_distance_m == 0.0);
  assert_true(s.agree);
}

static void test_errors(void **state)
{
  (void)state;
  struct tb_an_sides_limits lim;
  tb_an_sides_limits_default(&lim);
  struct tb_an_sides out;
  assert_int_equal(tb_an_sides_agree(NULL, NULL, 3, seq[1], dist[1], 3, &lim, &out), TB_EINVAL);
  assert_int_equal(tb_an_sides_agree(seq[0], dist[0], 3, seq[1], dist[1], 3, NULL, &out),
                   TB_EINVAL);
  assert_int_equal(tb_an_sides_agree(seq[0], dist[0], 0, seq[1], dist[1], 3, &lim, &out),
                   TB_ENOENT);
  assert_int_equal(out.cycles[1], 3);
  assert_false(out.agree);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_diverged_run_fails),
      cmocka_unit_test(test_limits),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
