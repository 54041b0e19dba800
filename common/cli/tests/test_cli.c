/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_cli: accepted and refused texts, ranges inclusive, *out untouched on error;
 * the quiet parsers tell a bad text from a number out of range. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "tb/cli.h"

static void test_double(void **state)
{
  (void)state;
  double v = 7.0;
  assert_int_equal(tb_cli_double("p", "--x", "1.5e3", 0, 2000, &v), TB_OK);
  assert_true(v == 1500.0);
  assert_int_equal(tb_cli_double("p", "--x", "2000", 0, 2000, &v), TB_OK); /* inclusive */
  v = 7.0;
  const char *bad[] = {"", "abc", "1.5x", "2000.1", "-1", "nan", "inf", "1e999", NULL};
  for (int i = 0; bad[i]; i++)
    assert_int_equal(tb_cli_double("p", "--x", bad[i], 0, 2000, &v), TB_ERANGE);
  assert_int_equal(tb_cli_double("p", "--x", NULL, 0, 2000, &v), TB_ERANGE);
  assert_true(v == 7.0);
}

static void test_long(void **state)
{
  (void)state;
  long v = 7;
  assert_int_equal(tb_cli_long("p", "--n", "230", 0, 230, &v), TB_OK);
  assert_int_equal(v, 230);
  assert_int_equal(tb_cli_long("p", "--n", "-0", 0, 230, &v), TB_OK);
  assert_int_equal(v, 0);
  v = 7;
  const char *bad[] = {"", "1.0", "231", "-1", "12a", "99999999999999999999", NULL};
  for (int i = 0; bad[i]; i++)
    assert_int_equal(tb_cli_long("p", "--n", bad[i], 0, 230, &v), TB_ERANGE);
  assert_int_equal(v, 7);
}

static void test_u64(void **state)
{
  (void)state;
  uint64_t v = 7;
  assert_int_equal(tb_cli_u64("p", "--seed", "18446744073709551615", 0, UINT64_MAX, &v), TB_OK);
  assert_true(v == UINT64_MAX);
  assert_int_equal(tb_cli_u64("p", "--node", "0x7f", 1, 127, &v), TB_OK); /* base 0 */
  assert_true(v == 127);
  v = 7;
  const char *bad[] = {"", "-1", " -1", "0x80", "12a", "18446744073709551616", "1.0", NULL};
  for (int i = 0; bad[i]; i++)
    assert_int_equal(tb_cli_u64("p", "--node", bad[i], 1, 127, &v), TB_ERANGE);
  assert_true(v == 7);
}

static void test_quiet_parsers(void **state)
{
  (void)state;
  double d = 7.0;
  assert_int_equal(tb_cli_parse_double("abc", 0, 1, &d), TB_EPARSE);
  assert_int_equal(tb_cli_parse_double("inf", -INFINITY, INFINITY, &d), TB_EPARSE);
  assert_int_equal(tb_cli_parse_double(NULL, 0, 1, &d), TB_EPARSE);
  assert_true(d == 7.0);
  assert_int_equal(tb_cli_parse_double("50", 100, 20000, &d), TB_ERANGE);
  assert_true(d == 50.0); /* the number, for the caller's message */
  assert_int_equal(tb_cli_parse_double("0.1", 0.1, 50, &d), TB_OK);
  long l = 7;
  assert_int_equal(tb_cli_parse_long("1.5", 0, 230, &l), TB_EPARSE);
  assert_int_equal(l, 7);
  assert_int_equal(tb_cli_parse_long("231", 0, 230, &l), TB_ERANGE);
  assert_int_equal(l, 231);
  uint64_t u = 7;
  assert_int_equal(tb_cli_parse_u64("-3", 0, UINT64_MAX, &u), TB_EPARSE);
  assert_true(u == 7);
  assert_int_equal(tb_cli_parse_u64("18446744073709551615", 0, INT64_MAX, &u), TB_ERANGE);
  assert_true(u == UINT64_MAX);
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_double), cmocka_unit_test(test_long),
                                     cmocka_unit_test(test_u64),
                                     cmocka_unit_test(test_quiet_parsers)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
