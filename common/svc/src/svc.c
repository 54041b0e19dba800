/* SPDX-License-Identifier: Apache-2.0 */
/* --version and the error-message helper. */
#include "tb/svc.h"

#include <stdarg.h>

#ifndef TB_VERSION
#error "TB_VERSION comes from CMake's project(VERSION) (common/svc/CMakeLists.txt)"
#endif

const char *tb_svc_version(void)
{
  return TB_VERSION;
}

int tb_svc_print_version(const char *prog)
{
  printf("%s %s\n", prog ? prog : "trackbench", TB_VERSION);
  return 0;
}

int tb_svc_fail(char *err, size_t len, int ret, const char *fmt, ...)
{
  if (err && len > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
  }
  return ret;
}
