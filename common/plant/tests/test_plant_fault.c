/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the fault schedule: text form, errors, and which faults are active when. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "tb/plant_fault.h"

static void test_parse_each_kind(void **state)
{
  (void)state;
  struct tb_plant_fault f;
  char err[160];
  assert_int_equal(tb_plant_fault_parse("t=2.5:stuck-sensor:node=torque", &f, err, sizeof err), 0);
  assert_int_equal(f.kind, TB_PLANT_FAULT_STUCK_SENSOR);
  assert_int_equal(f.node, TB_PLANT_NODE_TORQUE);
  assert_int_equal(f.side, TB_PLANT_BOTH);
  assert_true(f.t_s == 2.5 && f.duration_s == 0.0);

  assert_int_equal(tb_plant_fault_parse("t=1:frame-drop:rate=0.2:node=drive:dur=3:side=left", &f,
                                        err, sizeof err),
                   0);
  assert_int_equal(f.kind, TB_PLANT_FAULT_FRAME_DROP);
  assert_true(f.rate == 0.2 && f.duration_s == 3.0 && f.side == 0);

  assert_int_equal(tb_plant_fault_parse("t=0:frame-delay:delay=0.004", &f, err, sizeof err), 0);
  assert_true(f.kind == TB_PLANT_FAULT_FRAME_DELAY && f.delay_s == 0.004);
  assert_int_equal(tb_plant_fault_parse("t=4:silent-node:node=encoder", &f, err, sizeof err), 0);
  assert_true(f.kind == TB_PLANT_FAULT_SILENT_NODE && f.node == TB_PLANT_NODE_ENCODER);
  assert_int_equal(tb_plant_fault_parse("t=5:bus-off:side=right:dur=0.5", &f, err, sizeof err), 0);
  assert_true(f.kind == TB_PLANT_FAULT_BUS_OFF && f.side == 1);
  assert_int_equal(tb_plant_fault_parse("t=6:drive-fault:code=0x2310", &f, err, sizeof err), 0);
  assert_true(f.kind == TB_PLANT_FAULT_DRIVE_FAULT && f.emcy_code == 0x2310);
  assert_int_equal(tb_plant_fault_parse("t=6:drive-fault", &f, err, sizeof err), 0);
  assert_int_equal(f.emcy_code, 0x5000);
  assert_int_equal(
      tb_plant_fault_parse("t=7:torque-spike:torque=-2000:dur=0.05", &f, err, sizeof err), 0);
  assert_true(f.kind == TB_PLANT_FAULT_TORQUE_SPIKE && f.torque_nm == -2000.0);
  for (int k = 0; k < TB_PLANT_FAULT_KINDS; k++)
    assert_string_not_equal(tb_plant_fault_kind_name((enum tb_plant_fault_kind)k), "unknown");
}

static void expect_error(const char *text, int code, const char *needle)
{
  struct tb_plant_fault f;
  char err[200] = "";
  assert_int_equal(tb_plant_fault_parse(text, &f, err, sizeof err), code);
  if (strstr(err, needle) == NULL)
    fail_msg("'%s': message '%s' lacks '%s'", text, err, needle);
}

static void test_parse_errors(void **state)
{
  (void)state;
  expect_error("stuck-sensor:node=torque", TB_EPARSE, "t: missing");
  expect_error("t=1", TB_EPARSE, "kind: missing");
  expect_error("t=abc:bus-off", TB_EPARSE, "t: 'abc': not a number");
  expect_error("t=1:melt-down", TB_EPARSE, "kind: 'melt-down'");
  expect_error("t=1:bus-off:side=up", TB_EPARSE, "side: 'up'");
  expect_error("t=1:bus-off:node=motor", TB_EPARSE, "node: 'motor'");
  expect_error("t=1:bus-off:colour=red", TB_EPARSE, "colour: unknown key");
  expect_error("t=1:frame-drop:rate=1.5", TB_ERANGE, "rate: 1.5: allowed 0..1");
  expect_error("t=-1:bus-off", TB_ERANGE, "t: -1");
  expect_error("t=1:frame-delay:delay=2", TB_ERANGE, "delay: 2");
  expect_error("t=1:drive-fault:code=0x10000", TB_EPARSE, "code: '0x10000'");
  expect_error("t=1:bus-off:silent-node", TB_EPARSE, "second fault kind");
  expect_error("t=1:torque-spike:torque=1e9", TB_ERANGE, "torque: 1e+09");
  struct tb_plant_fault f;
  assert_int_equal(tb_plant_fault_parse(NULL, &f, NULL, 0), TB_EINVAL);
}

static void test_schedule_active(void **state)
{
  (void)state;
  struct tb_plant_faults s = {0};
  char err[160];
  assert_int_equal(tb_plant_faults_parse_list(&s,
                                              "t=1:frame-drop:rate=0.2:node=drive:dur=2;"
                                              "t=1.5:frame-drop:rate=0.5:node=drive:dur=0.1,"
                                              "t=3:drive-fault:code=0x2310:side=left:dur=1,"
                                              "t=3.5:drive-fault:code=0x3210:side=left:dur=1,"
                                              "t=4:torque-spike:torque=100:side=right:dur=0.5,"
                                              "t=4.2:torque-spike:torque=50:dur=0.1",
                                              err, sizeof err),
                   0);
  assert_int_equal(s.n, 6);
  struct tb_plant_fault_state st;
  tb_plant_faults_eval(&s, 0.5, &st);
  assert_int_equal(st.n_active, 0);
  tb_plant_faults_eval(&s, 1.0, &st); /* start is inclusive */
  assert_int_equal(st.n_active, 1);
  assert_true(st.side[0].drop_rate[TB_PLANT_NODE_DRIVE] == 0.2);
  assert_true(st.side[1].drop_rate[TB_PLANT_NODE_DRIVE] == 0.2);
  assert_true(st.side[0].drop_rate[TB_PLANT_NODE_TORQUE] == 0.0);
  tb_plant_faults_eval(&s, 1.55, &st); /* the larger rate wins */
  assert_true(st.side[0].drop_rate[TB_PLANT_NODE_DRIVE] == 0.5);
  tb_plant_faults_eval(&s, 3.0, &st); /* end is exclusive */
  assert_int_equal(st.n_active, 1);
  assert_true(st.side[0].drive_fault && !st.side[1].drive_fault);
  assert_int_equal(st.side[0].emcy_code, 0x2310);
  tb_plant_faults_eval(&s, 3.7, &st); /* the later drive fault's code */
  assert_int_equal(st.side[0].emcy_code, 0x3210);
  tb_plant_faults_eval(&s, 4.25, &st);
  assert_true(st.side[1].spike_nm == 150.0 && st.side[0].spike_nm == 50.0);
  tb_plant_faults_eval(&s, 100.0, &st);
  assert_int_equal(st.n_active, 0);

  assert_true(tb_plant_faults_next_change(&s, 0.0) == 1.0);
  assert_true(tb_plant_faults_next_change(&s, 1.0) == 1.5);
  assert_true(fabs(tb_plant_faults_next_change(&s, 1.55) - 1.6) < 1e-12);
  assert_true(isinf(tb_plant_faults_next_change(&s, 10.0)));
}

static void test_schedule_limits(void **state)
{
  (void)state;
  struct tb_plant_faults s = {0};
  struct tb_plant_fault f = {.t_s = 1.0, .kind = TB_PLANT_FAULT_BUS_OFF, .side = TB_PLANT_BOTH};
  for (int i = 0; i < TB_PLANT_FAULTS_MAX; i++)
    assert_int_equal(tb_plant_faults_add(&s, &f), 0);
  assert_int_equal(tb_plant_faults_add(&s, &f), TB_ENOSPC);
  char err[160] = "";
  assert_int_equal(tb_plant_faults_parse_list(&s, "t=1:bus-off", err, sizeof err), TB_ENOSPC);
  tb_plant_faults_clear(&s);
  assert_int_equal(s.n, 0);
  f.side = 5;
  assert_int_equal(tb_plant_faults_add(&s, &f), TB_EINVAL);
  assert_int_equal(tb_plant_faults_add(NULL, &f), TB_EINVAL);
  /* Silent node and stuck sensor on all nodes of one side. */
  struct tb_plant_fault g = {.t_s = 0.0, .kind = TB_PLANT_FAULT_SILENT_NODE, .side = 1};
  assert_int_equal(tb_plant_faults_add(&s, &g), 0);
  g.kind = TB_PLANT_FAULT_BUS_OFF;
  assert_int_equal(tb_plant_faults_add(&s, &g), 0);
  struct tb_plant_fault_state st;
  tb_plant_faults_eval(&s, 0.0, &st);
  assert_true(st.side[1].silent[TB_PLANT_NODE_DRIVE] && st.side[1].silent[TB_PLANT_NODE_TORQUE] &&
              st.side[1].silent[TB_PLANT_NODE_ENCODER] && st.side[1].bus_off);
  assert_false(st.side[0].silent[TB_PLANT_NODE_DRIVE] || st.side[0].bus_off);
}

/* The bus-side answers: drop decisions at the scheduled rate, always when silent or off. */
static void test_frame_decisions(void **state)
{
  (void)state;
  struct tb_plant_faults s = {0};
  char err[160];
  assert_int_equal(tb_plant_faults_parse_list(&s,
                                              "t=0:frame-drop:rate=0.2:node=drive:side=left;"
                                              "t=0:frame-delay:delay=0.002:node=torque;"
                                              "t=1:silent-node:node=encoder:side=right;"
                                              "t=2:bus-off:side=left",
                                              err, sizeof err),
                   0);
  struct tb_plant_fault_state st;
  struct tb_sig_rng rng;
  tb_sig_rng_seed(&rng, 5);
  tb_plant_faults_eval(&s, 0.5, &st);
  unsigned dropped = 0;
  const unsigned n = 20000;
  for (unsigned i = 0; i < n; i++)
    dropped += tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_DRIVE, &rng);
  /* Binomial: sd = sqrt(0.2 * 0.8 / 20000) = 0.0028; 0.01 is 3.5 sd. */
  assert_true(fabs((double)dropped / n - 0.2) < 0.01);
  for (unsigned i = 0; i < 100; i++) {
    assert_false(tb_plant_fault_drop_frame(&st, TB_PLANT_RIGHT, TB_PLANT_NODE_DRIVE, &rng));
    assert_false(tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_TORQUE, &rng));
  }
  assert_true(tb_plant_fault_frame_delay_s(&st, TB_PLANT_RIGHT, TB_PLANT_NODE_TORQUE) == 0.002);
  assert_true(tb_plant_fault_frame_delay_s(&st, TB_PLANT_LEFT, TB_PLANT_NODE_DRIVE) == 0.0);
  tb_plant_faults_eval(&s, 1.5, &st);
  assert_true(tb_plant_fault_drop_frame(&st, TB_PLANT_RIGHT, TB_PLANT_NODE_ENCODER, NULL));
  assert_false(tb_plant_fault_drop_frame(&st, TB_PLANT_RIGHT, TB_PLANT_NODE_DRIVE, NULL));
  tb_plant_faults_eval(&s, 2.5, &st);
  assert_true(tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_TORQUE, NULL));
  assert_false(tb_plant_fault_drop_frame(&st, 3, TB_PLANT_NODE_TORQUE, NULL));
  assert_false(tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_ALL, NULL));
  /* Same seed, same decisions. */
  struct tb_sig_rng a, b;
  tb_sig_rng_seed(&a, 9);
  tb_sig_rng_seed(&b, 9);
  tb_plant_faults_eval(&s, 0.5, &st);
  for (unsigned i = 0; i < 1000; i++)
    assert_int_equal(tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_DRIVE, &a),
                     tb_plant_fault_drop_frame(&st, TB_PLANT_LEFT, TB_PLANT_NODE_DRIVE, &b));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_parse_each_kind), cmocka_unit_test(test_parse_errors),
      cmocka_unit_test(test_schedule_active), cmocka_unit_test(test_schedule_limits),
      cmocka_unit_test(test_frame_decisions),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
