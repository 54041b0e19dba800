/* SPDX-License-Identifier: Apache-2.0 */
/* Private: range checks that write "field: value is below lo (allowed lo..hi)". */
#ifndef TB_VEH_CHECK_H
#define TB_VEH_CHECK_H

#include <stddef.h>

/**
 * TB_OK when lo <= v <= hi (and v is finite); else writes the message to msg (may be
 * NULL) and returns TB_ERANGE. field may contain a printf %zu for index (or not).
 */
int tb_veh_check(char *msg, size_t len, const char *field, double v, double lo, double hi);

/** As tb_veh_check with "prefix[index].field" as the name. */
int tb_veh_check_at(char *msg, size_t len, const char *prefix, size_t index, const char *field,
                    double v, double lo, double hi);

#endif
