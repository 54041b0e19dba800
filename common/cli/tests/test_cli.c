/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_cli: accepted and refused texts, ranges inclusive, *out untouched on error. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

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

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_double), cmocka_unit_test(test_long)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
