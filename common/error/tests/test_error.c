/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_strerror: every code has its own text; unknown codes are named so. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "tb/error.h"

static void test_every_code_has_distinct_text(void **state)
{
  (void)state;
  for (int a = TB_EPROTO; a <= TB_OK; a++) {
    assert_string_not_equal(tb_strerror(a), "unknown error");
    for (int b = a + 1; b <= TB_OK; b++)
      assert_string_not_equal(tb_strerror(a), tb_strerror(b));
  }
}

static void test_unknown_code(void **state)
{
  (void)state;
  assert_string_equal(tb_strerror(-9999), "unknown error");
  assert_string_equal(tb_strerror(5), "unknown error");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_every_code_has_distinct_text),
      cmocka_unit_test(test_unknown_code),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
