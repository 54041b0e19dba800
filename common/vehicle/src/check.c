/* SPDX-License-Identifier: Apache-2.0 */
/* Range checks shared by the vehicle validators. */
#include "check.h"

#include <math.h>
#include <stdio.h>

#include "tb/error.h"

int tb_veh_check(char *msg, size_t len, const char *field, double v, double lo, double hi)
{
  return tb_veh_check_at(msg, len, field, (size_t)-1, NULL, v, lo, hi);
}

int tb_veh_check_at(char *msg, size_t len, const char *prefix, size_t index, const char *field,
                    double v, double lo, double hi)
{
  if (isfinite(v) && v >= lo && v <= hi)
    return TB_OK;
  if (msg && len > 0) {
    char name[96];
    if (field)
      snprintf(name, sizeof(name), "%s[%zu].%s", prefix, index, field);
    else
      snprintf(name, sizeof(name), "%s", prefix);
    if (!isfinite(v))
      snprintf(msg, len, "%s: %g is not finite (allowed %g..%g)", name, v, lo, hi);
    else
      snprintf(msg, len, "%s: %g is %s %g (allowed %g..%g)", name, v, v < lo ? "below" : "above",
               v < lo ? lo : hi, lo, hi);
  }
  return TB_ERANGE;
}
