/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: paper-style results, JSON and PNG plots of one recorded run. */
#include <stdio.h>
#include <stdlib.h>

#include "report.h"

int main(int argc, char **argv)
{
  static struct rep_opts opt;
  static struct rep_run run;
  static struct rep_results res;
  char err[512];
  rep_opts_defaults(&opt);
  int p = rep_opts_parse(&opt, argc, argv);
  if (p != 0)
    return p > 0 ? REP_EXIT_PASS : REP_EXIT_BAD;
  if (opt.list) {
    if (rep_list_runs(opt.db_path, opt.json, stdout, err, sizeof err) < 0) {
      fprintf(stderr, "tb-report: %s\n", err);
      return REP_EXIT_BAD;
    }
    return REP_EXIT_PASS;
  }
  if (rep_run_load(&run, opt.db_path, opt.run_id, err, sizeof err) < 0) {
    fprintf(stderr, "tb-report: %s\n", err);
    return REP_EXIT_BAD;
  }
  int status = REP_EXIT_BAD;
  if (opt.scenario_path && rep_scenario_apply(&opt, run.run_id) < 0)
    goto out_run;
  if (rep_analyze(&opt, &run, &res, err, sizeof err) < 0) {
    fprintf(stderr, "tb-report: %s\n", err);
    goto out_run;
  }
  if (opt.json)
    rep_print_json(stdout, &opt, &run, &res);
  else
    rep_print_text(stdout, &opt, &run, &res);
  if (fflush(stdout) != 0) {
    fprintf(stderr, "tb-report: writing the results failed\n");
    goto out_run;
  }
  if (opt.out_dir && rep_plot(opt.out_dir, &run, &res, err, sizeof err) < 0) {
    fprintf(stderr, "tb-report: plots: %s\n", err);
    goto out_run;
  }
  status = res.pass ? REP_EXIT_PASS : REP_EXIT_FAIL;
out_run:
  rep_run_free(&run);
  return status;
}
