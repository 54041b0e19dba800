/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_store's simulator_truth table: rows in, rows out, a database without it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tb/store.h"

static char path[64];

static int setup(void **state)
{
  (void)state;
  snprintf(path, sizeof path, "/tmp/tb-truth-%d.db", (int)getpid());
  unlink(path);
  return 0;
}

static int teardown(void **state)
{
  (void)state;
  char wal[80];
  unlink(path);
  snprintf(wal, sizeof wal, "%s-wal", path);
  unlink(wal);
  snprintf(wal, sizeof wal, "%s-shm", path);
  unlink(wal);
  return 0;
}

/* Every field of 300 rows comes back as written, in order; the rx window selects. */
static void test_truth_roundtrip(void **state)
{
  (void)state;
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, NULL, 0), TB_OK);
  assert_int_equal(tb_store_begin(s), TB_OK);
  for (int i = 0; i < 300; i++) {
    tb_BenchTruth t;
    memset(&t, 0, sizeof t);
    snprintf(t.bench_id, sizeof t.bench_id, "vehicle-30t");
    t.sim_time_s = 0.01 * i;
    t.steps = 10u * (uint64_t)i;
    for (int k = 0; k < 2; k++) {
      t.side[k].speed_rad_s = 1.0 + i + k * 0.5;
      t.side[k].shaft_torque_nm = 100.0 * i - k;
      t.side[k].motor_torque_nm = -50.0 * i;
      t.side[k].vehicle_torque_nm = 3000.0 + k;
      t.side[k].drive_enabled = (i + k) % 2;
    }
    t.engine_speed_rad_s = 73.3;
    t.gear = i / 100;
    assert_int_equal(tb_store_add_truth(s, &t, 1000 + i), TB_OK);
  }
  assert_int_equal(tb_store_commit(s), TB_OK);
  tb_store_close(&s);

  assert_int_equal(tb_store_open_read(&s, path, NULL, 0), TB_OK);
  tb_BenchTruth t = {0};
  assert_int_equal(tb_store_add_truth(s, &t, 0), TB_ESTATE); /* read-only */
  struct tb_store_truth tr;
  char err[128] = "";
  assert_int_equal(tb_store_read_truth(s, 1100, 1199, &tr, err, sizeof err), TB_OK);
  assert_int_equal(tr.n, 100);
  for (size_t j = 0; j < tr.n; j++) {
    int i = 100 + (int)j;
    assert_int_equal(tr.rx_realtime_ns[j], 1000 + i);
    assert_int_equal(tr.steps[j], 10u * (uint64_t)i);
    assert_true(tr.sim_time_s[j] == 0.01 * i);
    for (int k = 0; k < 2; k++) {
      assert_true(tr.speed_rad_s[k][j] == 1.0 + i + k * 0.5);
      assert_true(tr.shaft_torque_nm[k][j] == 100.0 * i - k);
      assert_true(tr.motor_torque_nm[k][j] == -50.0 * i);
      assert_true(tr.vehicle_torque_nm[k][j] == 3000.0 + k);
      assert_int_equal(tr.drive_enabled[k][j], (i + k) % 2);
    }
    assert_int_equal(tr.gear[j], 1);
  }
  tb_store_truth_free(&tr);
  assert_null(tr.steps);
  tb_store_truth_free(NULL);
  tb_store_close(&s);
}

/* A database without truth (a real bench) reads as no rows, not as an error. */
static void test_truth_absent(void **state)
{
  (void)state;
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, path, NULL, 0), TB_OK);
  tb_store_close(&s);
  assert_int_equal(tb_store_open_read(&s, path, NULL, 0), TB_OK);
  struct tb_store_truth tr;
  assert_int_equal(tb_store_read_truth(s, 0, INT64_MAX, &tr, NULL, 0), TB_OK);
  assert_int_equal(tr.n, 0);
  tb_store_truth_free(&tr);
  assert_int_equal(tb_store_read_truth(NULL, 0, 1, &tr, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_store_add_truth(NULL, NULL, 0), TB_EINVAL);
  tb_store_close(&s);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_truth_roundtrip, setup, teardown),
      cmocka_unit_test_setup_teardown(test_truth_absent, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
