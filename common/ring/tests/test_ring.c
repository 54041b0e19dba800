/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_ring: order, full and empty, overflow counting, and a two-thread run in
 * which every record arrives exactly once and in order. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <pthread.h>

#include "tb/ring.h"

struct rec {
  uint64_t seq;
  double value;
};

static void test_init_rejects_bad_arguments(void **state)
{
  (void)state;
  tb_ring r;
  struct rec storage[8];
  assert_int_equal(tb_ring_init(&r, storage, 6, sizeof(struct rec)), TB_EINVAL); /* not 2^k */
  assert_int_equal(tb_ring_init(&r, storage, 1, sizeof(struct rec)), TB_EINVAL);
  assert_int_equal(tb_ring_init(&r, NULL, 8, sizeof(struct rec)), TB_EINVAL);
  assert_int_equal(tb_ring_init(&r, storage, 8, 0), TB_EINVAL);
  assert_int_equal(tb_ring_init(&r, storage, 8, sizeof(struct rec)), TB_OK);
}

static void test_fifo_full_empty_and_overflow(void **state)
{
  (void)state;
  tb_ring r;
  struct rec storage[4], in, out;
  assert_int_equal(tb_ring_init(&r, storage, 4, sizeof(struct rec)), TB_OK);
  assert_int_equal(tb_ring_pop(&r, &out), TB_EAGAIN);
  for (uint64_t i = 0; i < 4; i++) {
    in = (struct rec){.seq = i, .value = (double)i * 0.5};
    assert_int_equal(tb_ring_push(&r, &in), TB_OK);
  }
  assert_int_equal(tb_ring_count(&r), 4);
  in.seq = 99;
  assert_int_equal(tb_ring_push(&r, &in), TB_ENOSPC);
  assert_int_equal(tb_ring_push(&r, &in), TB_ENOSPC);
  assert_int_equal(tb_ring_overflows(&r), 2);
  for (uint64_t i = 0; i < 4; i++) {
    assert_int_equal(tb_ring_pop(&r, &out), TB_OK);
    assert_int_equal(out.seq, i);
    assert_true(out.value == (double)i * 0.5);
  }
  assert_int_equal(tb_ring_pop(&r, &out), TB_EAGAIN);
  /* Wrap around several times with pop_many. */
  uint64_t next_in = 0, next_out = 0;
  struct rec many[3];
  for (int round = 0; round < 10; round++) {
    for (int k = 0; k < 3; k++) {
      in.seq = next_in++;
      assert_int_equal(tb_ring_push(&r, &in), TB_OK);
    }
    size_t n = tb_ring_pop_many(&r, many, 3);
    assert_int_equal(n, 3);
    for (size_t k = 0; k < n; k++)
      assert_int_equal(many[k].seq, next_out++);
  }
}

#define STRESS_N 2000000u
static struct rec stress_storage[1024];

static void *producer(void *arg)
{
  tb_ring *r = arg;
  for (uint64_t i = 0; i < STRESS_N;) {
    struct rec in = {.seq = i, .value = (double)i};
    if (tb_ring_push(r, &in) == TB_OK)
      i++;
  }
  return NULL;
}

static void test_two_threads_lose_nothing(void **state)
{
  (void)state;
  tb_ring r;
  assert_int_equal(tb_ring_init(&r, stress_storage, 1024, sizeof(struct rec)), TB_OK);
  pthread_t t;
  assert_int_equal(pthread_create(&t, NULL, producer, &r), 0);
  uint64_t expect = 0;
  struct rec buf[64];
  while (expect < STRESS_N) {
    size_t n = tb_ring_pop_many(&r, buf, 64);
    for (size_t k = 0; k < n; k++) {
      assert_int_equal(buf[k].seq, expect);
      assert_true(buf[k].value == (double)expect);
      expect++;
    }
  }
  assert_int_equal(pthread_join(t, NULL), 0);
  assert_int_equal(tb_ring_count(&r), 0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_init_rejects_bad_arguments),
      cmocka_unit_test(test_fifo_full_empty_and_overflow),
      cmocka_unit_test(test_two_threads_lose_nothing),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
