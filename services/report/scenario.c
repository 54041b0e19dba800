/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: windows and thresholds from a scenario's report: section (tb_scenario). */
#include <stdio.h>

#include "report.h"

int rep_scenario_apply(struct rep_opts *o, const char *run_id)
{
  (void)run_id;
  fprintf(stderr, "tb-report: --scenario %s: not supported yet\n", o->scenario_path);
  return -1;
}
