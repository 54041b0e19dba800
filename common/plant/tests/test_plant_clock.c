/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the plant clock: lock-step counting and the SYNC phase-locked loop. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "tb/plant_clock.h"

#define PERIOD_NS 1000000

static void test_lockstep(void **state)
{
  (void)state;
  struct tb_plant_clock_cfg cfg;
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_LOCKSTEP, PERIOD_NS);
  struct tb_plant_clock c;
  assert_int_equal(tb_plant_clock_init(&c, &cfg), 0);
  int64_t next;
  assert_int_equal(tb_plant_clock_next_ns(&c, &next), TB_EAGAIN);
  /* SYNCs at irregular wall times: one step each, simulated time ignores wall time. */
  int64_t wall = 5;
  for (int i = 0; i < 1000; i++) {
    wall += 1 + (i * 7919) % 300000;
    assert_int_equal(tb_plant_clock_on_sync(&c, wall), 1);
    assert_int_equal(tb_plant_clock_tick(&c, wall, NULL), 0);
  }
  /* 1000 periods of 1 ms, exact in binary to well below 1e-12 s. */
  assert_true(fabs(tb_plant_clock_sim_time_s(&c) - 1.0) < 1e-12);
  assert_int_equal(c.ticks, 1000);
}

static void test_bad_cfg(void **state)
{
  (void)state;
  struct tb_plant_clock_cfg cfg;
  struct tb_plant_clock c;
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, PERIOD_NS);
  cfg.phase_ns = PERIOD_NS;
  assert_int_equal(tb_plant_clock_init(&c, &cfg), TB_EINVAL);
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, 5);
  assert_int_equal(tb_plant_clock_init(&c, &cfg), TB_EINVAL);
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, PERIOD_NS);
  cfg.ki = 0.5;
  cfg.kp = 0.1;
  assert_int_equal(tb_plant_clock_init(&c, &cfg), TB_EINVAL);
  assert_int_equal(tb_plant_clock_init(NULL, &cfg), TB_EINVAL);
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, PERIOD_NS);
  assert_int_equal(tb_plant_clock_init(&c, &cfg), 0);
  assert_int_equal(tb_plant_clock_tick(&c, 0, NULL), TB_EAGAIN); /* before the first SYNC */
}

/*
 * Real time: the station's SYNC runs 200 ppm fast with +-20 us of jitter, and the plant's
 * first tick is set a quarter period off. The loop must pull the ticks to SYNC + phase and
 * hold them there: after locking, every tick is within 40 us of SYNC + phase (jitter 20 us
 * plus what a second-order loop with kp 0.3 lets through of it), and the mean error is
 * below 5 us (no steady-state offset from the 200 ppm frequency error: the integral term).
 */
static void test_realtime_holds_phase(void **state)
{
  (void)state;
  struct tb_plant_clock_cfg cfg;
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, PERIOD_NS);
  cfg.phase_ns = 300000;
  struct tb_plant_clock c;
  assert_int_equal(tb_plant_clock_init(&c, &cfg), 0);

  const double sync_period = PERIOD_NS * (1.0 - 200e-6);
  const double t_start = 1e9;
  int64_t tick_times[4000];
  size_t n_ticks = 0;
  double sum_err = 0.0;
  int64_t max_err = 0;
  unsigned n_err = 0;
  uint64_t overruns_total = 0;
  for (int j = 0; j < 3000; j++) {
    int64_t jitter = ((j * 7919) % 41) - 20; /* -20..20 us pattern */
    int64_t sync = (int64_t)(t_start + j * sync_period) + jitter * 1000;
    /* Ticks due before this SYNC happen first (the service's timer). */
    int64_t next;
    while (tb_plant_clock_next_ns(&c, &next) == 0 && next <= sync) {
      uint64_t ov;
      assert_int_equal(tb_plant_clock_tick(&c, next, &ov), 0);
      overruns_total += ov;
      if (n_ticks < 4000)
        tick_times[n_ticks++] = next;
    }
    assert_int_equal(tb_plant_clock_on_sync(&c, sync), 0);
    if (j == 0) {
      /* Start a quarter period late to see the pull-in. */
      c.next_tick_ns += PERIOD_NS / 4;
    }
    if (j > 500) {
      int64_t e = c.last_error_ns;
      sum_err += (double)e;
      n_err++;
      int64_t ae = e < 0 ? -e : e;
      if (ae > max_err)
        max_err = ae;
    }
  }
  assert_true(c.locked);
  assert_true(max_err <= 40000);
  assert_true(fabs(sum_err / n_err) < 5000.0);
  assert_int_equal(overruns_total, 0);
  /* One tick per SYNC over the run: the plant neither gains nor loses periods. */
  assert_true(c.ticks >= 2998 && c.ticks <= 3000);
  (void)tick_times;
}

/* A late wake-up skips whole periods and counts them. */
static void test_realtime_overrun(void **state)
{
  (void)state;
  struct tb_plant_clock_cfg cfg;
  tb_plant_clock_cfg_default(&cfg, TB_PLANT_CLOCK_REALTIME, PERIOD_NS);
  struct tb_plant_clock c;
  assert_int_equal(tb_plant_clock_init(&c, &cfg), 0);
  assert_int_equal(tb_plant_clock_on_sync(&c, 1000000000), 0);
  int64_t next;
  assert_int_equal(tb_plant_clock_next_ns(&c, &next), 0);
  assert_int_equal(next, 1000000000);
  uint64_t ov;
  assert_int_equal(tb_plant_clock_tick(&c, next + 3500000, &ov), 0);
  assert_int_equal(ov, 3);
  assert_int_equal(tb_plant_clock_next_ns(&c, &next), 0);
  assert_int_equal(next, 1000000000 + 4 * PERIOD_NS);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_lockstep),
      cmocka_unit_test(test_bad_cfg),
      cmocka_unit_test(test_realtime_holds_phase),
      cmocka_unit_test(test_realtime_overrun),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
