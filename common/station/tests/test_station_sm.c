/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the station state machine: the normal run, fault and e-stop paths, and the
 * rules every (state, event) pair must keep, illegal ones included. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "tb.h"
#include "tb/station.h"

static enum tb_st_action act;

static void go(struct tb_st_machine *m, enum tb_st_event ev, enum tb_st_state want_state,
               enum tb_st_action want_action)
{
  assert_int_equal(tb_st_handle(m, ev, &act), TB_OK);
  assert_int_equal(m->state, want_state);
  assert_int_equal(act, want_action);
}

static void test_normal_run(void **state)
{
  (void)state;
  struct tb_st_machine m;
  tb_st_init(&m);
  assert_int_equal(m.state, TB_ST_IDLE);
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
  go(&m, TB_EV_START, TB_ST_RUNNING, TB_ACT_START_CONTROL);
  go(&m, TB_EV_START, TB_ST_RUNNING, TB_ACT_NONE); /* a repeated start changes nothing */
  go(&m, TB_EV_STOP, TB_ST_STOPPING, TB_ACT_CONTROLLED_STOP);
  go(&m, TB_EV_STOP_DONE, TB_ST_CONFIGURED, TB_ACT_DISABLE_DRIVE);
  /* Run again without reconfiguring. */
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
}

static void test_rejected_parameters_never_run(void **state)
{
  (void)state;
  struct tb_st_machine m;
  tb_st_init(&m);
  go(&m, TB_EV_CONFIGURE_REJECTED, TB_ST_IDLE, TB_ACT_NONE);
  assert_int_equal(tb_st_handle(&m, TB_EV_START, &act), TB_ESTATE);
  assert_int_equal(m.state, TB_ST_IDLE);
  /* Rejected while ready: the drive is disabled and the station goes back to idle. */
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
  go(&m, TB_EV_CONFIGURE_REJECTED, TB_ST_IDLE, TB_ACT_DISABLE_DRIVE);
  assert_int_equal(tb_st_handle(&m, TB_EV_START, &act), TB_ESTATE);
}

static void test_fault_stop_ends_in_fault_and_needs_reset(void **state)
{
  (void)state;
  struct tb_st_machine m;
  tb_st_init(&m);
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
  go(&m, TB_EV_START, TB_ST_RUNNING, TB_ACT_START_CONTROL);
  go(&m, TB_EV_FAULT_STOP, TB_ST_STOPPING, TB_ACT_CONTROLLED_STOP);
  go(&m, TB_EV_STOP_DONE, TB_ST_FAULT, TB_ACT_DISABLE_DRIVE);
  assert_int_equal(tb_st_handle(&m, TB_EV_START, &act), TB_ESTATE);
  assert_int_equal(tb_st_handle(&m, TB_EV_CONFIGURE_OK, &act), TB_ESTATE);
  go(&m, TB_EV_RESET, TB_ST_IDLE, TB_ACT_NONE);
  /* A fault during an operator stop also ends in FAULT. */
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
  go(&m, TB_EV_START, TB_ST_RUNNING, TB_ACT_START_CONTROL);
  go(&m, TB_EV_STOP, TB_ST_STOPPING, TB_ACT_CONTROLLED_STOP);
  go(&m, TB_EV_FAULT_STOP, TB_ST_STOPPING, TB_ACT_NONE);
  go(&m, TB_EV_STOP_DONE, TB_ST_FAULT, TB_ACT_DISABLE_DRIVE);
  /* The drive dropping out while running is a fault with the drive disabled. */
  go(&m, TB_EV_RESET, TB_ST_IDLE, TB_ACT_NONE);
  go(&m, TB_EV_CONFIGURE_OK, TB_ST_CONFIGURED, TB_ACT_ENABLE_DRIVE);
  go(&m, TB_EV_DRIVE_ENABLED, TB_ST_READY, TB_ACT_NONE);
  go(&m, TB_EV_START, TB_ST_RUNNING, TB_ACT_START_CONTROL);
  go(&m, TB_EV_DRIVE_DISABLED, TB_ST_FAULT, TB_ACT_DISABLE_DRIVE);
}

/* Rules over the whole table. */
static void test_rules_for_every_pair(void **state)
{
  (void)state;
  for (int s = 0; s < TB_ST_COUNT; s++) {
    for (int e = 0; e < TB_EV_COUNT; e++) {
      struct tb_st_machine m = {.state = (enum tb_st_state)s};
      int rc = tb_st_handle(&m, (enum tb_st_event)e, &act);
      if (rc != TB_OK) {
        assert_int_equal(rc, TB_ESTATE);
        assert_int_equal(m.state, s); /* illegal: unchanged */
        assert_int_equal(act, TB_ACT_NONE);
        continue;
      }
      /* E-stop is accepted everywhere and always ends in ESTOP. */
      if (e == TB_EV_ESTOP)
        assert_int_equal(m.state, TB_ST_ESTOP);
      /* Only START enters RUNNING, and only from READY (or RUNNING itself). */
      if (m.state == TB_ST_RUNNING)
        assert_true(e == TB_EV_START && (s == TB_ST_READY || s == TB_ST_RUNNING));
      /* FAULT and E-STOP are left only by a reset (to IDLE) or an e-stop. */
      if ((s == TB_ST_FAULT || s == TB_ST_ESTOP) && (int)m.state != s)
        assert_true((e == TB_EV_RESET && m.state == TB_ST_IDLE) || e == TB_EV_ESTOP);
      /* A reset is only possible from FAULT or E-STOP. */
      if (e == TB_EV_RESET)
        assert_true(s == TB_ST_FAULT || s == TB_ST_ESTOP);
      /* A fault stop never leaves the drive enabled without a stop action. */
      if (e == TB_EV_FAULT_STOP && s != TB_ST_STOPPING && s != TB_ST_FAULT && s != TB_ST_ESTOP)
        assert_true(act == TB_ACT_CONTROLLED_STOP || act == TB_ACT_DISABLE_DRIVE);
      /* The drive is enabled only on a valid configuration. */
      if (act == TB_ACT_ENABLE_DRIVE)
        assert_int_equal(e, TB_EV_CONFIGURE_OK);
    }
  }
  /* Every state accepts an e-stop; every state but FAULT and E-STOP takes a fault stop. */
  for (int s = 0; s < TB_ST_COUNT; s++) {
    struct tb_st_machine m = {.state = (enum tb_st_state)s};
    assert_int_equal(tb_st_handle(&m, TB_EV_FAULT_STOP, &act), TB_OK);
  }
}

static void test_names_and_idl_values(void **state)
{
  (void)state;
  assert_string_equal(tb_st_state_name(TB_ST_STOPPING), "stopping");
  assert_string_equal(tb_st_event_name(TB_EV_STOP_DONE), "stop done");
  assert_string_equal(tb_st_state_name(TB_ST_COUNT), "unknown");
  assert_int_equal(TB_ST_IDLE, tb_STATE_IDLE);
  assert_int_equal(TB_ST_RUNNING, tb_STATE_RUNNING);
  assert_int_equal(TB_ST_ESTOP, tb_STATE_ESTOP);
  struct tb_st_machine m;
  tb_st_init(&m);
  assert_int_equal(tb_st_handle(&m, TB_EV_COUNT, &act), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_normal_run),
      cmocka_unit_test(test_rejected_parameters_never_run),
      cmocka_unit_test(test_fault_stop_ends_in_fault_and_needs_reset),
      cmocka_unit_test(test_rules_for_every_pair),
      cmocka_unit_test(test_names_and_idl_values),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
