/* SPDX-License-Identifier: Apache-2.0 */
/* Linked into every cmocka test: TB_TEST_CASE=name runs only that case, so that ctest can
 * register one entry per case (tb_add_test) and a failure names its case. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>

/* Runs before main(): cmocka_run_group_tests then skips every case but the named one (an
 * exact name: cmocka's pattern has only '*' and '?', which no case name contains). */
__attribute__((constructor)) static void tb_cmocka_case_filter(void)
{
  const char *name = getenv("TB_TEST_CASE");
  if (name && name[0])
    cmocka_set_test_filter(name);
}
