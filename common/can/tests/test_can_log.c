/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_can_log_line: the lines can-utils' candump -l writes, byte for byte (as
 * lib.c's sprint_canframe and candump.c's "(%010ld.%06ld) %s %s"), and its refusals. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "tb/can_log.h"

static void expect(int64_t t_ns, const char *ifname, struct can_frame f, const char *want)
{
  char buf[TB_CAN_LOG_LINE_MAX];
  int n = tb_can_log_line(buf, sizeof buf, t_ns, ifname, &f);
  assert_int_equal(n, (int)strlen(want));
  assert_string_equal(buf, want);
}

static void test_formats(void **state)
{
  (void)state;
  struct can_frame pdo = {.can_id = 0x185, .len = 8, .data = {1, 2, 0xAB, 0xCD, 0, 0xFF, 0x10, 9}};
  expect(1700000000123456789LL, "can0", pdo, "(1700000000.123456) can0 185#0102ABCD00FF1009\n");
  /* Seconds padded to 10 digits, microseconds to 6 (truncated, not rounded). */
  struct can_frame sync = {.can_id = 0x080, .len = 0};
  expect(5999999, "vcan0", sync, "(0000000000.005999) vcan0 080#\n");
  struct can_frame eff = {.can_id = 0x1ABCDEF0 | CAN_EFF_FLAG, .len = 1, .data = {0x7}};
  expect(0, "can1", eff, "(0000000000.000000) can1 1ABCDEF0#07\n");
  struct can_frame rtr = {.can_id = 0x705 | CAN_RTR_FLAG, .len = 0};
  expect(0, "can0", rtr, "(0000000000.000000) can0 705#R\n");
  rtr.len = 1;
  expect(0, "can0", rtr, "(0000000000.000000) can0 705#R1\n");
  struct can_frame err = {.can_id = CAN_ERR_FLAG | 0x40, .len = 8};
  expect(0, "can0", err, "(0000000000.000000) can0 20000040#0000000000000000\n");
  /* The longest interface name fits TB_CAN_LOG_LINE_MAX with an 8-byte extended frame. */
  struct can_frame big = {.can_id = 0x1FFFFFFF | CAN_EFF_FLAG, .len = 8};
  char buf[TB_CAN_LOG_LINE_MAX];
  assert_true(tb_can_log_line(buf, sizeof buf, INT64_MAX, "abcdefghijklmno", &big) > 0);
}

static void test_refusals(void **state)
{
  (void)state;
  char buf[TB_CAN_LOG_LINE_MAX];
  struct can_frame f = {.can_id = 0x123, .len = 2};
  assert_int_equal(tb_can_log_line(buf, sizeof buf, -1, "can0", &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(buf, sizeof buf, 0, "", &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(buf, sizeof buf, 0, "can 0", &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(buf, sizeof buf, 0, "abcdefghijklmnop", &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(buf, sizeof buf, 0, NULL, &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(NULL, sizeof buf, 0, "can0", &f), TB_EINVAL);
  assert_int_equal(tb_can_log_line(buf, 10, 0, "can0", &f), TB_ENOSPC);
  f.len = 9;
  assert_int_equal(tb_can_log_line(buf, sizeof buf, 0, "can0", &f), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_formats),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
