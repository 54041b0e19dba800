/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cli: command-line numbers parsed in full, with the message every program gives. */
#ifndef TB_CLI_H
#define TB_CLI_H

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

#ifdef __cplusplus
}
#endif
#endif
