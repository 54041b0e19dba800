/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: windows and thresholds from a scenario's report: section (tb_scenario). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"

#ifdef TB_REPORT_HAVE_SCENARIO
#include "tb/scenario.h"

/* The run index N of a run id "<base>-rN" (docs/run-protocol.md), 0 when it has none. */
static int run_index_of(const char *run_id)
{
  const char *r = strrchr(run_id, 'r');
  if (!r || r == run_id || r[-1] != '-' || r[1] == '\0')
    return 0;
  char *end;
  long n = strtol(r + 1, &end, 10);
  return *end == '\0' && n > 0 && n <= TB_SCN_MAX_RUNS ? (int)n : 0;
}

static const struct tb_scn_threshold *threshold(const struct tb_scn_report *r, const char *name)
{
  for (size_t i = 0; i < r->n_thresholds; i++)
    if (strcmp(r->threshold[i].name, name) == 0)
      return &r->threshold[i];
  return NULL;
}

/* A scenario threshold, unless the command line gave that option. */
static void take(struct rep_opts *o, const struct tb_scn_report *r, const char *name,
                 const char *option, double scale, double *field)
{
  const struct tb_scn_threshold *t = threshold(r, name);
  if (t && !rep_opts_given(o, option))
    *field = t->value * scale;
}

int rep_scenario_apply(struct rep_opts *o, const char *run_id)
{
  static struct tb_scn scn; /* large: profiles in full */
  char err[512];
  if (tb_scn_load(&scn, o->scenario_path, err, sizeof err) < 0) {
    fprintf(stderr, "tb-report: %s\n", err);
    return -1;
  }
  const struct tb_scn_report *rep = &scn.report;
  if (!rep->present) {
    fprintf(stderr, "tb-report: %s: the scenario has no report: section\n", o->scenario_path);
    return -1;
  }
  /* the analysis the scenario names, unless --analysis chose */
  static const enum rep_analysis map[TB_SCN_AN_COUNT] = {
      [TB_SCN_AN_LOAD_TEST] = REP_LOAD_TEST,
      [TB_SCN_AN_ACCELERATION_BANDS] = REP_BANDS,
      [TB_SCN_AN_SLOPE_TEST] = REP_SLOPE_TEST,
      [TB_SCN_AN_GEAR_SHIFT] = REP_GEAR_SHIFT,
  };
  const enum rep_analysis an = map[rep->analysis];
  if (!o->explicit_analysis) {
    for (int a = 0; a < REP_N_ANALYSES; a++)
      o->want[a] = a == (int)an;
    o->explicit_analysis = true;
  }
  if (isnan(o->rate_hz))
    o->rate_hz = scn.control_rate_hz;

  /* the windows of this run: its run step has the run id's index; a run id without one
   * takes the windows of the scenario's only run step */
  int idx = run_index_of(run_id);
  if (idx == 0 && scn.n_runs == 1)
    idx = 1;
  size_t used = 0;
  for (size_t i = 0; i < rep->n_windows; i++) {
    const struct tb_scn_window *w = &rep->window[i];
    if (w->run_step < 0 || scn.steps[w->run_step].run_index != idx)
      continue;
    used++;
    switch (an) {
    case REP_LOAD_TEST:
      if (!o->have_load_window) {
        o->load_window = (struct tb_an_window){w->from_s, w->to_s};
        o->have_load_window = true;
        o->load_expected_nm = w->expected_torque_nm;
      }
      break;
    case REP_SLOPE_TEST:
      if (o->n_slope_t == 0 && o->n_slope_d < REP_MAX_WINDOWS) {
        o->slope_d[o->n_slope_d][0] = w->from_m;
        o->slope_d[o->n_slope_d++][1] = w->to_m;
      }
      break;
    case REP_BANDS:
      if (o->n_band_t == 0 && o->n_band_v < REP_MAX_WINDOWS)
        o->band_v[o->n_band_v++] = (struct rep_speed_band){
            w->min_speed_km_h, w->max_speed_km_h, w->expected_time_s, w->expected_accel_m_s2};
      break;
    case REP_GEAR_SHIFT:
      /* a range in which shifts are detected and judged */
      if (o->n_shift == 0 && o->n_shift_range < REP_MAX_WINDOWS)
        o->shift_range[o->n_shift_range++] = (struct tb_an_window){w->from_s, w->to_s};
      break;
    case REP_RESPONSE:
    case REP_N_ANALYSES: break;
    }
  }
  if (used == 0) {
    fprintf(stderr,
            "tb-report: %s: no report window belongs to run '%s' (run index %d; windows name "
            "run steps, whose run ids end in -rN)\n",
            o->scenario_path, run_id, idx);
    return -1;
  }
  take(o, rep, "max_error_pct", an == REP_LOAD_TEST ? "max-load-error-pct" : "max-slope-error-pct",
       0.01, an == REP_LOAD_TEST ? &o->max_load_dev : &o->max_slope_dev);
  take(o, rep, "max_time_error_pct", "max-band-time-error-pct", 0.01, &o->max_band_time_dev);
  take(o, rep, "max_accel_error_pct", "max-band-accel-error-pct", 0.01, &o->max_band_accel_dev);
  take(o, rep, "max_speed_error_km_h", "max-shift-error-kmh", 1.0, &o->max_shift_kmh);
  take(o, rep, "max_settle_s", "max-shift-settle-s", 1.0, &o->max_shift_settle_s);
  return 0;
}

#else

int rep_scenario_apply(struct rep_opts *o, const char *run_id)
{
  (void)run_id;
  fprintf(stderr, "tb-report: --scenario %s: this build has no tb_scenario library\n",
          o->scenario_path);
  return -1;
}

#endif
