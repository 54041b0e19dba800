/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_safety: every fault raises its alarm with its graded action, debounce
 * and hold times are honoured, latching and reset work, codes match the IDL. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb.h"
#include "tb/safety.h"

#define DT      1e-3
#define RATED_W 30.0    /* rad/s at the sprocket */
#define RATED_T 20000.0 /* N·m at the sprocket */

static struct tb_safety mon;
static double noise_k;

static int setup(void **state)
{
  (void)state;
  struct tb_safety_limits lim;
  tb_safety_limits_default(&lim, RATED_W, RATED_T);
  noise_k = 0;
  return tb_safety_init(&mon, &lim) == TB_OK ? 0 : -1;
}

/* A healthy running cycle: readings carry a little noise so they never repeat exactly. */
static struct tb_safety_input healthy(double speed)
{
  noise_k += 1.0;
  double n = 1e-4 * sin(noise_k * 1.7);
  return (struct tb_safety_input){.dt_s = DT,
                                  .speed_rad_s = speed + n,
                                  .torque_nm = 5000.0 + 10.0 * n,
                                  .target_speed_rad_s = speed,
                                  .running = true,
                                  .master_alive = true};
}

static struct tb_safety_result step(struct tb_safety_input in)
{
  struct tb_safety_result r;
  tb_safety_step(&mon, &in, &r);
  return r;
}

static void test_healthy_cycles_raise_nothing(void **state)
{
  (void)state;
  for (int i = 0; i < 5000; i++) {
    struct tb_safety_result r = step(healthy(10.0 + 1e-3 * i));
    assert_int_equal(r.action, TB_SAFETY_NONE);
    assert_int_equal(r.raised_mask, 0);
  }
}

static void test_overspeed_is_graded_and_debounced(void **state)
{
  (void)state;
  /* 1.05 × rated: above warn, below max. Two cycles are not enough (debounce 3). */
  struct tb_safety_input in = healthy(1.05 * RATED_W);
  assert_int_equal(step(in).action, TB_SAFETY_NONE);
  in = healthy(1.05 * RATED_W);
  assert_int_equal(step(in).action, TB_SAFETY_NONE);
  in = healthy(1.05 * RATED_W);
  struct tb_safety_result r = step(in);
  assert_int_equal(r.action, TB_SAFETY_WARN);
  assert_true(r.raised_mask & (1u << TB_ALARM_OVERSPEED));
  /* Ramp up by 0.1 rad/s per cycle (within the 0.2 rad/s jump limit) to 1.25 × rated:
   * a controlled stop past 1.1 ×, an e-stop past 1.2 ×. */
  double w = 1.05 * RATED_W;
  enum tb_safety_action seen_max = TB_SAFETY_WARN;
  bool saw_stop = false;
  while (w < 1.25 * RATED_W) {
    w += 0.1;
    r = step(healthy(w));
    if (r.action == TB_SAFETY_CONTROLLED_STOP)
      saw_stop = true;
    seen_max = r.action;
  }
  assert_true(saw_stop);
  assert_int_equal(seen_max, TB_SAFETY_ESTOP);
  assert_int_equal(tb_safety_alarm_action(&mon, TB_ALARM_OVERSPEED), TB_SAFETY_ESTOP);
}

static void test_overtorque(void **state)
{
  (void)state;
  struct tb_safety_input in;
  double t = 5000.0;
  struct tb_safety_result r = {0};
  while (t < 1.6 * RATED_T) { /* plausible ramp: 50 × rated per second allows 1000 N·m/ms */
    t += 500.0;
    in = healthy(10.0);
    in.torque_nm = t;
    r = step(in);
  }
  assert_int_equal(r.action, TB_SAFETY_CONTROLLED_STOP);
  assert_int_equal(tb_safety_alarm_action(&mon, TB_ALARM_OVERTORQUE), TB_SAFETY_CONTROLLED_STOP);
}

static void test_tracking_error_holds_then_stops(void **state)
{
  (void)state;
  /* Error 2 rad/s > 5 % of rated (1.5 rad/s): a warning at once, a stop after 0.5 s. */
  int cycles_to_stop = -1;
  for (int i = 0; i < 1000 && cycles_to_stop < 0; i++) {
    struct tb_safety_input in = healthy(10.0);
    in.target_speed_rad_s = 12.0;
    struct tb_safety_result r = step(in);
    if (i == 0)
      assert_int_equal(r.action, TB_SAFETY_WARN);
    if (r.action == TB_SAFETY_CONTROLLED_STOP)
      cycles_to_stop = i + 1;
  }
  /* 0.5 s hold at 1 kHz: the stop comes on cycle 501 (within one cycle). */
  assert_true(cycles_to_stop >= 500 && cycles_to_stop <= 502);
  /* Not running: no tracking check. */
  assert_int_equal(setup(NULL), 0);
  for (int i = 0; i < 1000; i++) {
    struct tb_safety_input in = healthy(10.0);
    in.target_speed_rad_s = 20.0;
    in.running = false;
    assert_int_equal(step(in).action, TB_SAFETY_NONE);
  }
}

static void test_implausible_sensors(void **state)
{
  (void)state;
  struct tb_safety_input in = healthy(10.0);
  in.speed_rad_s = NAN;
  assert_int_equal(step(in).action, TB_SAFETY_ESTOP);
  assert_int_equal(tb_safety_alarm_action(&mon, TB_ALARM_SENSOR_IMPLAUSIBLE), TB_SAFETY_ESTOP);

  /* A jump of 5 rad/s in 1 ms is 5000 rad/s²: implausible, controlled stop. */
  assert_int_equal(setup(NULL), 0);
  step(healthy(10.0));
  assert_int_equal(step(healthy(15.0)).action, TB_SAFETY_CONTROLLED_STOP);

  /* Stuck: the same encoder reading bit for bit for 0.2 s while running and while the
   * target speed moves (here 10 rad/s², 2 rad/s in 0.2 s, above the 0.5 rad/s limit). */
  assert_int_equal(setup(NULL), 0);
  int stuck_after = -1;
  for (int i = 0; i < 400 && stuck_after < 0; i++) {
    struct tb_safety_input s = healthy(10.0);
    s.speed_rad_s = 10.0;
    s.target_speed_rad_s = 10.0 + 0.01 * i;
    if (step(s).action == TB_SAFETY_CONTROLLED_STOP)
      stuck_after = i;
  }
  assert_true(stuck_after >= 199 && stuck_after <= 201);

  /* A noiseless encoder at a constant speed repeats its reading: not stuck while the
   * target stays (within 0.5 rad/s). */
  assert_int_equal(setup(NULL), 0);
  for (int i = 0; i < 2000; i++) {
    struct tb_safety_input s = healthy(10.0);
    s.speed_rad_s = 10.0;
    s.target_speed_rad_s = 10.0 + 1e-4 * (i % 7);
    assert_int_equal(step(s).action, TB_SAFETY_NONE);
  }

  /* A stuck torque meter: the same torque bit for bit for 0.2 s while running. */
  assert_int_equal(setup(NULL), 0);
  stuck_after = -1;
  for (int i = 0; i < 400 && stuck_after < 0; i++) {
    struct tb_safety_input s = healthy(10.0);
    s.torque_nm = 5000.0;
    if (step(s).action == TB_SAFETY_CONTROLLED_STOP)
      stuck_after = i;
  }
  assert_true(stuck_after >= 199 && stuck_after <= 201);

  /* A bench at rest reads the same zero while idle; the hold counts from the start of the
   * run, not from the last change (a first running cycle must not trip at once). */
  assert_int_equal(setup(NULL), 0);
  for (int i = 0; i < 1000; i++) {
    struct tb_safety_input s = healthy(0.0);
    s.speed_rad_s = 0.0;
    s.running = false;
    assert_int_equal(step(s).action, TB_SAFETY_NONE);
  }
  /* Running and still at rest with the target at rest: a zero reading is plausible. */
  for (int i = 0; i < 500; i++) {
    struct tb_safety_input s = healthy(0.0);
    s.speed_rad_s = 0.0;
    s.target_speed_rad_s = 0.0;
    assert_int_equal(step(s).action, TB_SAFETY_NONE);
  }
  /* The target starts to move (10 rad/s²) and the encoder, unchanged for 0.5 s already,
   * stays at zero: stuck once the target has moved 0.5 rad/s, 50 cycles later. */
  stuck_after = -1;
  for (int i = 0; i < 400 && stuck_after < 0; i++) {
    struct tb_safety_input s = healthy(0.0);
    s.speed_rad_s = 0.0;
    s.target_speed_rad_s = 0.01 * i;
    if (step(s).action == TB_SAFETY_CONTROLLED_STOP)
      stuck_after = i;
  }
  assert_true(stuck_after >= 50 && stuck_after <= 52);
}

static void test_communication_faults_estop(void **state)
{
  (void)state;
  const struct {
    size_t offset;
    enum tb_safety_alarm alarm;
  } cases[] = {
      {offsetof(struct tb_safety_input, drive_fault), TB_ALARM_DRIVE_FAULT},
      {offsetof(struct tb_safety_input, heartbeat_lost), TB_ALARM_HEARTBEAT_LOST},
      {offsetof(struct tb_safety_input, bus_off), TB_ALARM_BUS_OFF},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    assert_int_equal(setup(NULL), 0);
    step(healthy(10.0));
    struct tb_safety_input in = healthy(10.0);
    *(bool *)((char *)&in + cases[c].offset) = true;
    struct tb_safety_result r = step(in);
    assert_int_equal(r.action, TB_SAFETY_ESTOP);
    assert_int_equal(r.raised_mask, 1u << cases[c].alarm);
    /* Latched: the fault going away does not clear it; a reset does. */
    assert_int_equal(step(healthy(10.0)).action, TB_SAFETY_ESTOP);
    assert_int_equal(step(healthy(10.0)).raised_mask, 0);
    tb_safety_reset(&mon);
    assert_int_equal(step(healthy(10.0)).action, TB_SAFETY_NONE);
  }
}

static void test_master_lost_only_while_running(void **state)
{
  (void)state;
  struct tb_safety_input in = healthy(10.0);
  in.master_alive = false;
  in.running = false;
  assert_int_equal(step(in).action, TB_SAFETY_NONE);
  in = healthy(10.0);
  in.master_alive = false;
  assert_int_equal(step(in).action, TB_SAFETY_CONTROLLED_STOP);
}

static void test_overruns_warn_then_stop(void **state)
{
  (void)state;
  struct tb_safety_input in = healthy(10.0);
  in.new_overruns = 1;
  assert_int_equal(step(in).action, TB_SAFETY_WARN);
  /* Ten within one second: controlled stop. */
  enum tb_safety_action a = TB_SAFETY_WARN;
  for (int i = 0; i < 9; i++) {
    for (int k = 0; k < 50; k++)
      step(healthy(10.0));
    in = healthy(10.0);
    in.new_overruns = 1;
    a = step(in).action;
  }
  assert_int_equal(a, TB_SAFETY_CONTROLLED_STOP);
  /* Ten spread over ten seconds: only warnings. */
  assert_int_equal(setup(NULL), 0);
  for (int i = 0; i < 10; i++) {
    for (int k = 0; k < 1000; k++)
      step(healthy(10.0));
    in = healthy(10.0);
    in.new_overruns = 1;
    a = step(in).action;
  }
  assert_int_equal(a, TB_SAFETY_WARN);
}

/* Before the first sensor reading the inputs are placeholders (zero): the first real
 * reading, here 20 rad/s on a bench already turning, is the reference, not a jump. The
 * same reading after a real zero is a jump (controlled stop). */
static void test_first_reading_after_missing_sensor(void **state)
{
  (void)state;
  struct tb_safety_input in = healthy(0.0);
  in.sensor_missing = true;
  for (int k = 0; k < 5; k++)
    assert_int_equal(step(in).raised_mask, 0);
  in = healthy(20.0);
  for (int k = 0; k < 5; k++)
    assert_int_equal(step(in).raised_mask, 0);
  assert_int_equal(tb_safety_alarm_action(&mon, TB_ALARM_SENSOR_IMPLAUSIBLE), TB_SAFETY_NONE);
  tb_safety_reset(&mon);
  (void)step(healthy(0.0));
  assert_true(step(healthy(20.0)).raised_mask & (1u << TB_ALARM_SENSOR_IMPLAUSIBLE));
}

static void test_ring_overflow_warns(void **state)
{
  (void)state;
  struct tb_safety_input in = healthy(10.0);
  in.new_ring_overflows = 3;
  struct tb_safety_result r = step(in);
  assert_int_equal(r.action, TB_SAFETY_WARN);
  assert_int_equal(r.raised_mask, 1u << TB_ALARM_RING_OVERFLOW);
}

static void test_limits_validation_and_idl_codes(void **state)
{
  (void)state;
  struct tb_safety_limits lim;
  char why[128] = "";
  tb_safety_limits_default(&lim, RATED_W, RATED_T);
  assert_int_equal(tb_safety_limits_check(&lim, why, sizeof why), TB_OK);
  lim.trip_speed_rad_s = lim.max_speed_rad_s - 1.0;
  assert_int_equal(tb_safety_limits_check(&lim, why, sizeof why), TB_EINVAL);
  assert_string_equal(why, "trip_speed_rad_s: must be >= max_speed_rad_s");
  struct tb_safety s;
  assert_int_equal(tb_safety_init(&s, &lim), TB_EINVAL);
  /* The codes and actions are the IDL's, so the station publishes them by cast. */
  assert_int_equal(TB_ALARM_OVERSPEED, tb_ALARM_OVERSPEED);
  assert_int_equal(TB_ALARM_MASTER_LOST, tb_ALARM_MASTER_LOST);
  assert_int_equal(TB_ALARM_RING_OVERFLOW, tb_ALARM_RING_OVERFLOW);
  assert_int_equal(TB_ALARM_STOP_TIMEOUT, tb_ALARM_STOP_TIMEOUT);
  assert_int_equal(TB_ALARM_RECORD_LOST, tb_ALARM_RECORD_LOST);
  assert_int_equal(TB_ALARM_COUNT, tb_ALARM_RECORD_LOST + 1);
  assert_int_equal(TB_SAFETY_ESTOP, tb_SEV_ESTOP);
  assert_int_equal(TB_SAFETY_CONTROLLED_STOP, tb_SEV_CONTROLLED_STOP);
  assert_string_equal(tb_safety_alarm_name(TB_ALARM_BUS_OFF), "CAN bus-off");
}

/* A realistic encoder (issue 14): 1e-4 rad of Gaussian angle noise, the speed a difference of
 * two angles 1 ms apart (0.14 rad/s RMS per sample, single-period changes up to ~1.2 rad/s,
 * i.e. 1200 rad/s² against the 200 allowed) for 60 s at a steady 0.1 rad/s² ramp: not
 * implausible (the tracking warning may see the raw noise: it is not asked here),
 * since the change over the 20 ms window carries only two samples' noise (0.2 rad/s RMS
 * against the 4 rad/s the limit allows over it). The same series with a 5 rad/s step in
 * it: implausible at that very sample. */
static void test_noisy_encoder_is_plausible(void **state)
{
  (void)state;
  uint64_t x = 0x9e3779b97f4a7c15ULL;
  double th_prev = 0.0;
  bool raised = false;
  for (int k = 0; k < 60000 + 2 && !raised; k++) {
    double t = k * DT, g = 0.0;
    for (int i = 0; i < 12; i++) { /* Irwin-Hall: 12 uniforms less 6 is N(0, 1) closely */
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      g += (double)(x >> 11) * 0x1.0p-53;
    }
    double th = 10.0 * t + 0.05 * t * t + 1e-4 * (g - 6.0);
    if (k > 0) {
      struct tb_safety_input in = healthy(10.0 + 0.1 * t);
      in.speed_rad_s = (th - th_prev) / DT;
      (void)step(in);
      raised = tb_safety_alarm_action(&mon, TB_ALARM_SENSOR_IMPLAUSIBLE) != TB_SAFETY_NONE;
    }
    th_prev = th;
  }
  assert_false(raised);
  struct tb_safety_input in = healthy(16.0);
  in.speed_rad_s = 16.0 + 5.0;
  (void)step(in);
  assert_int_equal(tb_safety_alarm_action(&mon, TB_ALARM_SENSOR_IMPLAUSIBLE),
                   TB_SAFETY_CONTROLLED_STOP);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup(test_healthy_cycles_raise_nothing, setup),
      cmocka_unit_test_setup(test_overspeed_is_graded_and_debounced, setup),
      cmocka_unit_test_setup(test_overtorque, setup),
      cmocka_unit_test_setup(test_tracking_error_holds_then_stops, setup),
      cmocka_unit_test_setup(test_implausible_sensors, setup),
      cmocka_unit_test_setup(test_noisy_encoder_is_plausible, setup),
      cmocka_unit_test_setup(test_communication_faults_estop, setup),
      cmocka_unit_test_setup(test_master_lost_only_while_running, setup),
      cmocka_unit_test_setup(test_overruns_warn_then_stop, setup),
      cmocka_unit_test_setup(test_ring_overflow_warns, setup),
      cmocka_unit_test_setup(test_first_reading_after_missing_sensor, setup),
      cmocka_unit_test_setup(test_limits_validation_and_idl_codes, setup),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
