/* SPDX-License-Identifier: Apache-2.0 */
/* Command-line numbers: strtod/strtol in full, a range, one message form. */
#include "tb/cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int tb_cli_double(const char *prog, const char *opt, const char *text, double lo, double hi,
                  double *out)
{
  char *end = NULL;
  errno = 0;
  double v = text ? strtod(text, &end) : NAN;
  if (!text || end == text || *end || errno || !isfinite(v) || v < lo || v > hi) {
    fprintf(stderr, "%s: %s: '%s' is not a number in %g..%g\n", prog, opt, text ? text : "", lo,
            hi);
    return TB_ERANGE;
  }
  *out = v;
  return TB_OK;
}

int tb_cli_long(const char *prog, const char *opt, const char *text, long lo, long hi, long *out)
{
  char *end = NULL;
  errno = 0;
  long v = text ? strtol(text, &end, 10) : 0;
  if (!text || end == text || *end || errno || v < lo || v > hi) {
    fprintf(stderr, "%s: %s: '%s' is not an integer in %ld..%ld\n", prog, opt, text ? text : "", lo,
            hi);
    return TB_ERANGE;
  }
  *out = v;
  return TB_OK;
}
