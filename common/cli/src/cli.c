/* SPDX-License-Identifier: Apache-2.0 */
/* Command-line numbers: strtod/strtol/strtoull in full, a range, one message form. */
#include "tb/cli.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int tb_cli_parse_double(const char *text, double lo, double hi, double *out)
{
  if (!text || !out)
    return TB_EPARSE;
  char *end = NULL;
  errno = 0;
  double v = strtod(text, &end);
  if (end == text || *end || errno || !isfinite(v))
    return TB_EPARSE;
  *out = v;
  return v >= lo && v <= hi ? TB_OK : TB_ERANGE;
}

int tb_cli_parse_long(const char *text, long lo, long hi, long *out)
{
  if (!text || !out)
    return TB_EPARSE;
  char *end = NULL;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (end == text || *end || errno)
    return TB_EPARSE;
  *out = v;
  return v >= lo && v <= hi ? TB_OK : TB_ERANGE;
}

int tb_cli_parse_u64(const char *text, uint64_t lo, uint64_t hi, uint64_t *out)
{
  if (!text || !out)
    return TB_EPARSE;
  const char *p = text;
  while (isspace((unsigned char)*p))
    p++;
  if (*p == '-') /* strtoull would wrap "-1" round to the largest value */
    return TB_EPARSE;
  char *end = NULL;
  errno = 0;
  unsigned long long v = strtoull(text, &end, 0);
  if (end == text || *end || errno)
    return TB_EPARSE;
  *out = (uint64_t)v;
  return *out >= lo && *out <= hi ? TB_OK : TB_ERANGE;
}

int tb_cli_double(const char *prog, const char *opt, const char *text, double lo, double hi,
                  double *out)
{
  double v = 0;
  if (tb_cli_parse_double(text, lo, hi, &v) != TB_OK) {
    fprintf(stderr, "%s: %s: '%s' is not a number in %g..%g\n", prog, opt, text ? text : "", lo,
            hi);
    return TB_ERANGE;
  }
  *out = v;
  return TB_OK;
}

int tb_cli_long(const char *prog, const char *opt, const char *text, long lo, long hi, long *out)
{
  long v = 0;
  if (tb_cli_parse_long(text, lo, hi, &v) != TB_OK) {
    fprintf(stderr, "%s: %s: '%s' is not an integer in %ld..%ld\n", prog, opt, text ? text : "", lo,
            hi);
    return TB_ERANGE;
  }
  *out = v;
  return TB_OK;
}

int tb_cli_u64(const char *prog, const char *opt, const char *text, uint64_t lo, uint64_t hi,
               uint64_t *out)
{
  uint64_t v = 0;
  if (tb_cli_parse_u64(text, lo, hi, &v) != TB_OK) {
    fprintf(stderr, "%s: %s: '%s' is not an integer in %" PRIu64 "..%" PRIu64 "\n", prog, opt,
            text ? text : "", lo, hi);
    return TB_ERANGE;
  }
  *out = v;
  return TB_OK;
}
