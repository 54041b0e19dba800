/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cli: command-line numbers parsed in full, with the message every program gives. */
#ifndef TB_CLI_H
#define TB_CLI_H

#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A number option's text is taken in full (no trailing text, finite) and within [lo, hi];
 * otherwise stderr gets "PROG: OPT: 'TEXT' is not a number in LO..HI" (or "not an integer")
 * and the call returns TB_ERANGE; *out is only written on success. No allocation.
 */
TB_MUST_CHECK int tb_cli_double(const char *prog, const char *opt, const char *text, double lo,
                                double hi, double *out);
TB_MUST_CHECK int tb_cli_long(const char *prog, const char *opt, const char *text, long lo, long hi,
                              long *out);

/*
 * An unsigned 64-bit integer as strtoull reads it with base 0 (decimal, 0x hexadecimal, a
 * leading 0 octal; no minus sign), within [lo, hi]; otherwise "PROG: OPT: 'TEXT' is not an integer
 * in LO..HI" and TB_ERANGE, as tb_cli_long. For seeds and other values above LONG_MAX.
 */
TB_MUST_CHECK int tb_cli_u64(const char *prog, const char *opt, const char *text, uint64_t lo,
                             uint64_t hi, uint64_t *out);

/*
 * The same parsing without a message, for a program whose messages have their own form:
 * TB_OK; TB_EPARSE when text is no number (NULL, empty, trailing text, not finite, too
 * large for the type, a minus sign for tb_cli_parse_u64), *out untouched; TB_ERANGE when the
 * number is outside [lo, hi], with *out set to it (for the message). No allocation.
 */
TB_MUST_CHECK int tb_cli_parse_double(const char *text, double lo, double hi, double *out);
TB_MUST_CHECK int tb_cli_parse_long(const char *text, long lo, long hi, long *out);
TB_MUST_CHECK int tb_cli_parse_u64(const char *text, uint64_t lo, uint64_t hi, uint64_t *out);

#ifdef __cplusplus
}
#endif
#endif
