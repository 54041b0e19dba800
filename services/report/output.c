/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: results as paper-style text tables and as JSON with stable keys. */
#include <math.h>
#include <string.h>

#include "report.h"

/* Prints label left-aligned in width columns, counting UTF-8 characters, not bytes
 * ("kg·m²" is 5 columns wide). */
static void label(FILE *f, const char *text, int width)
{
  int cols = 0;
  for (const unsigned char *p = (const unsigned char *)text; *p; p++)
    if ((*p & 0xC0) != 0x80)
      cols++;
  fprintf(f, "  %s%*s", text, width > cols ? width - cols : 0, "");
}

static const char *verdict(bool pass)
{
  return pass ? "PASS" : "FAIL";
}

static void text_sampling(FILE *f, const struct rep_run *r, const struct rep_results *res)
{
  static const char *const name[2] = {"left", "right"};
  fprintf(f, "Sampling\n");
  for (int s = 0; s < 2; s++) {
    if (!res->sampling_ok[s]) {
      fprintf(f, "  %-5s  no samples\n", name[s]);
      continue;
    }
    const struct tb_an_sampling *m = &res->sampling[s];
    fprintf(f, "  %-5s  %zu samples in %.3f s, %.1f Hz", name[s], m->count, m->duration_s,
            m->rate_hz);
    if (!isnan(m->expected))
      fprintf(f, " (expected %.0f)", m->expected);
    fprintf(
        f,
        ", %llu missing in %llu gaps, %llu out of order, gaps table %llu, longest step %.3f ms\n",
        (unsigned long long)m->seq_missing, (unsigned long long)m->seq_gaps,
        (unsigned long long)(m->seq_disorder + m->time_disorder),
        (unsigned long long)r->gap_rows[s], m->max_interval_s * 1e3);
  }
  fprintf(f, "  %s\n\n", verdict(res->sampling_pass));
  const struct tb_an_tracking *t = &res->tracking;
  fprintf(f, "Speed tracking (target - measured, vehicle)\n");
  fprintf(f, "  RMS %.4f rad/s, max %.4f rad/s at %.3f s", t->rms_rad_s, t->max_abs_rad_s,
          t->t_max_abs_s);
  if (!isnan(res->kmh_per_rad_s))
    fprintf(f, " (RMS %.3f km/h, max %.3f km/h)", t->rms_rad_s * res->kmh_per_rad_s,
            t->max_abs_rad_s * res->kmh_per_rad_s);
  fprintf(f, "\n\n");
}

static void text_load(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  const struct tb_an_load *v = &res->load, *s = res->load_side;
  fprintf(f, "Load test (paper §5.2, Table 1), window %.3f .. %.3f s\n", res->load_w.t0_s,
          res->load_w.t1_s);
  fprintf(f, "  %-32s %12s %12s %12s\n", "", "vehicle", "left", "right");
#define ROW(text, field, fmt)                                                                      \
  do {                                                                                             \
    label(f, text, 32);                                                                            \
    fprintf(f, " " fmt, v->field);                                                                 \
    for (int k = 0; k < 2; k++)                                                                    \
      if (res->load_side_ok[k])                                                                    \
        fprintf(f, " " fmt, s[k].field);                                                           \
      else                                                                                         \
        fprintf(f, " %12s", "-");                                                                  \
    fprintf(f, "\n");                                                                              \
  } while (0)
  ROW("Input inertia/kg·m²", inertia_kgm2, "%12.2f");
  ROW("Angular acceleration/rad·s⁻²", accel_rad_s2, "%12.4f");
  ROW("Inertia torque J·α/Nm", inertia_torque_nm, "%12.2f");
  ROW("Road resistance torque/Nm", road_torque_nm, "%12.2f");
  ROW("Theoretical torque/Nm", theoretical_torque_nm, "%12.2f");
  ROW("Measured torque/Nm", measured_torque_nm, "%12.2f");
#undef ROW
  label(f, "Deviation", 32);
  fprintf(f, " %11.2f%%", v->deviation * 100.0);
  for (int k = 0; k < 2; k++)
    if (res->load_side_ok[k])
      fprintf(f, " %11.2f%%", s[k].deviation * 100.0);
    else
      fprintf(f, " %12s", "-");
  if (!isnan(o->load_expected_nm))
    fprintf(f, "\n  expected theoretical torque (scenario) %.2f Nm", o->load_expected_nm);
  fprintf(f, "\n  limit %.2f %%: %s\n\n", o->max_load_dev * 100.0,
          verdict(res->an_pass[REP_LOAD_TEST]));
}

static void text_slope(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  fprintf(f, "Slope test (paper §5.3)\n");
  fprintf(f, "  %-4s %10s %10s %16s %16s %10s %12s\n", "area", "from/s", "to/s", "road torque/Nm",
          "measured/Nm", "deviation", "with J·α");
  for (size_t i = 0; i < res->n_slope; i++) {
    const struct tb_an_slope *s = &res->slope[i];
    fprintf(f, "  %-4zu %10.3f %10.3f %16.2f %16.2f %9.2f%% %11.2f%%\n", i + 1,
            res->slope_w[i].t0_s, res->slope_w[i].t1_s, s->road_torque_nm, s->measured_torque_nm,
            s->deviation * 100.0, s->deviation_inertia * 100.0);
  }
  const struct tb_an_slope *t = &res->slope_total;
  fprintf(f, "  %-26s %16.2f %16.2f %9.2f%%\n", "average (time-weighted)", t->road_torque_nm,
          t->measured_torque_nm, t->deviation * 100.0);
  fprintf(f, "  limit %.2f %%: %s\n\n", o->max_slope_dev * 100.0,
          verdict(res->an_pass[REP_SLOPE_TEST]));
}

static void text_bands(FILE *f, const struct rep_results *res)
{
  fprintf(f, "Acceleration test (paper §5.4, Table 2)\n");
  fprintf(f, "  %-6s %10s %10s %20s %20s %21s %28s\n", "Number", "from/s", "to/s",
          "Minimum Speed (km/h)", "Maximum Speed (km/h)", "Acceleration Time (s)",
          "Average Acceleration (m/s²)");
  for (size_t i = 0; i < res->n_bands; i++) {
    const struct tb_an_band *b = &res->band[i];
    fprintf(f, "  %-6zu %10.3f %10.3f %20.2f %20.2f %21.2f %27.2f", i + 1, b->window.t0_s,
            b->window.t1_s, b->min_speed_kmh, b->max_speed_kmh, b->accel_time_s, b->avg_accel_m_s2);
    if (!isnan(res->band_expected_time[i]) || !isnan(res->band_expected_accel[i]))
      fprintf(f, "   expected %.2f s, %.2f m/s²", res->band_expected_time[i],
              res->band_expected_accel[i]);
    fprintf(f, "\n");
  }
  fprintf(f, "  %s\n\n", verdict(res->an_pass[REP_BANDS]));
}

static void text_shift(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  fprintf(f, "Gear shifts (paper §5.2)\n");
  fprintf(f, "  %-4s %10s %10s %22s %14s %22s\n", "#", "start/s", "end/s", "max speed error/km/h",
          "at/s", "converged after/s");
  for (size_t i = 0; i < res->n_shifts; i++) {
    const struct tb_an_shift *s = &res->shift[i];
    fprintf(f, "  %-4zu %10.3f %10.3f %22.3f %14.3f %21.3f%s\n", i + 1, s->t_shift_s,
            res->shift_w[i].t1_s, s->max_error_kmh, s->t_max_error_s, s->converge_time_s,
            s->converged ? "" : " (not converged)");
  }
  fprintf(f, "  max %.3f km/h (limit %.2f km/h, converged within %.2f km/h): %s\n\n",
          res->shift_max_kmh, o->max_shift_kmh, o->shift_tol_kmh,
          verdict(res->an_pass[REP_GEAR_SHIFT]));
}

static void text_response(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  fprintf(f, "Response time (paper §4.4)\n");
  if (res->have_step) {
    fprintf(f,
            "  step at %.4f s: responds after %.1f ms, settles within ±10 %% of %.4f rad/s² "
            "after %.1f ms%s (40 CFR 1066.245 limit %.0f ms)\n",
            res->step_t_s, res->step_respond_s * 1e3, res->step_final, res->step_settle_s * 1e3,
            res->step_settled ? "" : " (not settled)", o->max_settle_s * 1e3);
  } else {
    fprintf(f, "  no target step\n");
  }
  const struct tb_an_resp *c = &res->cont;
  fprintf(f, "  continuous: %zu events, %zu unresolved", c->events, c->unresolved);
  if (c->events > c->unresolved)
    fprintf(f, ", mean %.2f ms, max %.2f ms (limit %.0f ms)", c->mean_s * 1e3, c->max_s * 1e3,
            o->max_resp_s * 1e3);
  fprintf(f, "\n");
  if (c->events > c->unresolved) {
    fprintf(f, "  histogram (ms):");
    for (int b = 0; b < REP_HIST_BINS; b++)
      if (res->hist[b])
        fprintf(f, " [%g,%g%s %u", b * o->hist_bin_s * 1e3, (b + 1) * o->hist_bin_s * 1e3,
                b == REP_HIST_BINS - 1 ? "+)" : ")", res->hist[b]);
    fprintf(f, "\n");
  }
  fprintf(f, "  %s\n\n", verdict(res->an_pass[REP_RESPONSE]));
}

void rep_print_text(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res)
{
  fprintf(f, "Run %s", r->run_id);
  if (r->scenario[0] || r->vehicle_id[0])
    fprintf(f, " (scenario %s, vehicle %s)", r->scenario[0] ? r->scenario : "-",
            r->vehicle_id[0] ? r->vehicle_id : "-");
  fprintf(f, ": %zu cycles on both sides; J_e %.2f kg·m², R %.4f m, slip %.3f, left share %.3f\n",
          r->veh.n, res->inertia_kgm2, res->radius_m, res->slip, res->left_share);
  if (res->note[0])
    fprintf(f, "Note: %s\n", res->note);
  fprintf(f, "\n");
  text_sampling(f, r, res);
  for (int a = 0; a < REP_N_ANALYSES; a++) {
    if (res->state[a] == REP_SKIPPED) {
      fprintf(f, "%s: not evaluated: %s%s\n\n", rep_analysis_name((enum rep_analysis)a),
              res->reason[a], o->explicit_analysis ? " (FAIL: asked for)" : "");
      continue;
    }
    if (res->state[a] != REP_DONE)
      continue;
    switch ((enum rep_analysis)a) {
    case REP_LOAD_TEST: text_load(f, o, res); break;
    case REP_SLOPE_TEST: text_slope(f, o, res); break;
    case REP_BANDS: text_bands(f, res); break;
    case REP_GEAR_SHIFT: text_shift(f, o, res); break;
    case REP_RESPONSE: text_response(f, o, res); break;
    case REP_N_ANALYSES: break;
    }
  }
  fprintf(f, "Result: %s\n", verdict(res->pass));
}

/* ---- JSON --------------------------------------------------------------------------- */

static void jnum(FILE *f, const char *key, double v, bool comma)
{
  if (isfinite(v))
    fprintf(f, "\"%s\": %.10g%s", key, v, comma ? ", " : "");
  else
    fprintf(f, "\"%s\": null%s", key, comma ? ", " : "");
}

static void jstr(FILE *f, const char *key, const char *s, bool comma)
{
  fprintf(f, "\"%s\": \"", key);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\')
      fprintf(f, "\\%c", *p);
    else if (*p < 0x20)
      fprintf(f, "\\u%04x", *p);
    else
      fputc(*p, f);
  }
  fprintf(f, "\"%s", comma ? ", " : "");
}

static void jbool(FILE *f, const char *key, bool v, bool comma)
{
  fprintf(f, "\"%s\": %s%s", key, v ? "true" : "false", comma ? ", " : "");
}

static void jload(FILE *f, const struct tb_an_load *l)
{
  fprintf(f, "{");
  jnum(f, "inertia_kgm2", l->inertia_kgm2, true);
  jnum(f, "accel_rad_s2", l->accel_rad_s2, true);
  jnum(f, "inertia_torque_nm", l->inertia_torque_nm, true);
  jnum(f, "road_torque_nm", l->road_torque_nm, true);
  jnum(f, "theoretical_torque_nm", l->theoretical_torque_nm, true);
  jnum(f, "measured_torque_nm", l->measured_torque_nm, true);
  jnum(f, "deviation", l->deviation, true);
  fprintf(f, "\"samples\": %zu}", l->n);
}

static void jwindow(FILE *f, struct tb_an_window w)
{
  fprintf(f, "\"window\": {");
  jnum(f, "t0_s", w.t0_s, true);
  jnum(f, "t1_s", w.t1_s, false);
  fprintf(f, "}, ");
}

/* "name": {"status": ..., "pass": ...; more: fields follow when it was evaluated */
static void jhead(FILE *f, const struct rep_results *res, enum rep_analysis a, bool more)
{
  fprintf(f, ",\n  \"%s\": {", rep_analysis_name(a));
  jstr(f, "status", res->state[a] == REP_DONE ? "evaluated" : "not_evaluated", true);
  if (res->state[a] == REP_SKIPPED)
    jstr(f, "reason", res->reason[a], true);
  jbool(f, "pass", res->an_pass[a], more && res->state[a] == REP_DONE);
}

void rep_print_json(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res)
{
  static const char *const side_name[2] = {"left", "right"};
  fprintf(f, "{\n  \"run\": {");
  jstr(f, "run_id", r->run_id, true);
  jstr(f, "scenario", r->scenario, true);
  jstr(f, "vehicle_id", r->vehicle_id, true);
  jstr(f, "end_command", r->end_command, true);
  fprintf(f, "\"cycles_both_sides\": %zu, \"samples\": {\"left\": %zu, \"right\": %zu}, ", r->veh.n,
          r->side[0].n, r->side[1].n);
  jstr(f, "note", res->note, false);
  fprintf(f, "},\n  \"params\": {");
  jnum(f, "equivalent_inertia_kgm2", res->inertia_kgm2, true);
  jnum(f, "sprocket_radius_m", res->radius_m, true);
  jnum(f, "slip_ratio", res->slip, true);
  jnum(f, "left_share", res->left_share, false);
  fprintf(f, "},\n  \"sampling\": {");
  for (int s = 0; s < 2; s++) {
    const struct tb_an_sampling *m = &res->sampling[s];
    if (!res->sampling_ok[s]) {
      fprintf(f, "\"%s\": null, ", side_name[s]);
      continue;
    }
    fprintf(f, "\"%s\": {\"count\": %zu, ", side_name[s], m->count);
    jnum(f, "duration_s", m->duration_s, true);
    jnum(f, "expected", m->expected, true);
    jnum(f, "rate_hz", m->rate_hz, true);
    fprintf(f,
            "\"seq_missing\": %llu, \"seq_gaps\": %llu, \"seq_disorder\": %llu, "
            "\"time_disorder\": %llu, \"gap_rows\": %llu, ",
            (unsigned long long)m->seq_missing, (unsigned long long)m->seq_gaps,
            (unsigned long long)m->seq_disorder, (unsigned long long)m->time_disorder,
            (unsigned long long)r->gap_rows[s]);
    jnum(f, "max_interval_s", m->max_interval_s, false);
    fprintf(f, "}, ");
  }
  jbool(f, "pass", res->sampling_pass, false);
  fprintf(f, "},\n  \"tracking\": {");
  jnum(f, "mean_rad_s", res->tracking.mean_rad_s, true);
  jnum(f, "rms_rad_s", res->tracking.rms_rad_s, true);
  jnum(f, "max_abs_rad_s", res->tracking.max_abs_rad_s, true);
  jnum(f, "t_max_abs_s", res->tracking.t_max_abs_s, true);
  jnum(f, "rms_kmh", res->tracking.rms_rad_s * res->kmh_per_rad_s, true);
  jnum(f, "max_abs_kmh", res->tracking.max_abs_rad_s * res->kmh_per_rad_s, false);
  fprintf(f, "}");

  if (o->want[REP_LOAD_TEST]) {
    jhead(f, res, REP_LOAD_TEST, true);
    if (res->state[REP_LOAD_TEST] == REP_DONE) {
      jwindow(f, res->load_w);
      const struct tb_an_load *l = &res->load;
      jnum(f, "inertia_kgm2", l->inertia_kgm2, true);
      jnum(f, "accel_rad_s2", l->accel_rad_s2, true);
      jnum(f, "inertia_torque_nm", l->inertia_torque_nm, true);
      jnum(f, "road_torque_nm", l->road_torque_nm, true);
      jnum(f, "theoretical_torque_nm", l->theoretical_torque_nm, true);
      jnum(f, "measured_torque_nm", l->measured_torque_nm, true);
      jnum(f, "deviation", l->deviation, true);
      jnum(f, "max_deviation", o->max_load_dev, true);
      jnum(f, "expected_torque_nm", o->load_expected_nm, true);
      fprintf(f, "\"sides\": {");
      for (int s = 0; s < 2; s++) {
        fprintf(f, "\"%s\": ", side_name[s]);
        if (res->load_side_ok[s])
          jload(f, &res->load_side[s]);
        else
          fprintf(f, "null");
        fprintf(f, "%s", s == 0 ? ", " : "");
      }
      fprintf(f, "}");
    }
    fprintf(f, "}");
  }
  if (o->want[REP_SLOPE_TEST]) {
    jhead(f, res, REP_SLOPE_TEST, true);
    if (res->state[REP_SLOPE_TEST] == REP_DONE) {
      fprintf(f, "\"areas\": [");
      for (size_t i = 0; i < res->n_slope; i++) {
        const struct tb_an_slope *s = &res->slope[i];
        fprintf(f, "%s{", i ? ", " : "");
        jnum(f, "t0_s", res->slope_w[i].t0_s, true);
        jnum(f, "t1_s", res->slope_w[i].t1_s, true);
        jnum(f, "road_torque_nm", s->road_torque_nm, true);
        jnum(f, "measured_torque_nm", s->measured_torque_nm, true);
        jnum(f, "inertia_torque_nm", s->inertia_torque_nm, true);
        jnum(f, "deviation", s->deviation, true);
        jnum(f, "deviation_inertia", s->deviation_inertia, false);
        fprintf(f, "}");
      }
      fprintf(f, "], ");
      jnum(f, "road_torque_nm", res->slope_total.road_torque_nm, true);
      jnum(f, "measured_torque_nm", res->slope_total.measured_torque_nm, true);
      jnum(f, "deviation", res->slope_total.deviation, true);
      jnum(f, "duration_s", res->slope_total.duration_s, true);
      jnum(f, "max_deviation", o->max_slope_dev, false);
    }
    fprintf(f, "}");
  }
  if (o->want[REP_BANDS]) {
    /* acceleration_bands is the list of Table 2 rows; its verdict sits beside it */
    fprintf(f, ",\n  \"acceleration_bands\": [");
    for (size_t i = 0; i < res->n_bands; i++) {
      const struct tb_an_band *b = &res->band[i];
      fprintf(f, "%s\n    {\"number\": %zu, ", i ? "," : "", i + 1);
      jnum(f, "t0_s", b->window.t0_s, true);
      jnum(f, "t1_s", b->window.t1_s, true);
      jnum(f, "min_speed_kmh", b->min_speed_kmh, true);
      jnum(f, "max_speed_kmh", b->max_speed_kmh, true);
      jnum(f, "accel_time_s", b->accel_time_s, true);
      jnum(f, "avg_accel_m_s2", b->avg_accel_m_s2, true);
      jnum(f, "lsq_accel_m_s2", b->lsq_accel_m_s2, true);
      jnum(f, "expected_time_s", res->band_expected_time[i], true);
      jnum(f, "expected_accel_m_s2", res->band_expected_accel[i], false);
      fprintf(f, "}");
    }
    fprintf(f, "]");
    fprintf(f, ",\n  \"acceleration_bands_result\": {");
    jstr(f, "status", res->state[REP_BANDS] == REP_DONE ? "evaluated" : "not_evaluated", true);
    if (res->state[REP_BANDS] == REP_SKIPPED)
      jstr(f, "reason", res->reason[REP_BANDS], true);
    jbool(f, "pass", res->an_pass[REP_BANDS], false);
    fprintf(f, "}");
  }
  if (o->want[REP_GEAR_SHIFT]) {
    jhead(f, res, REP_GEAR_SHIFT, true);
    if (res->state[REP_GEAR_SHIFT] == REP_DONE) {
      fprintf(f, "\"shifts\": [");
      for (size_t i = 0; i < res->n_shifts; i++) {
        const struct tb_an_shift *s = &res->shift[i];
        fprintf(f, "%s{", i ? ", " : "");
        jnum(f, "t_shift_s", s->t_shift_s, true);
        jnum(f, "t_end_s", res->shift_w[i].t1_s, true);
        jnum(f, "max_error_kmh", s->max_error_kmh, true);
        jnum(f, "t_max_error_s", s->t_max_error_s, true);
        jnum(f, "converge_time_s", s->converge_time_s, true);
        jbool(f, "converged", s->converged, false);
        fprintf(f, "}");
      }
      fprintf(f, "], ");
      jnum(f, "max_error_kmh", res->shift_max_kmh, true);
      jnum(f, "max_converge_time_s", res->shift_max_settle_s, true);
      jnum(f, "limit_kmh", o->max_shift_kmh, true);
      jnum(f, "tolerance_kmh", o->shift_tol_kmh, false);
    }
    fprintf(f, "}");
  }
  if (o->want[REP_RESPONSE]) {
    jhead(f, res, REP_RESPONSE, true);
    if (res->state[REP_RESPONSE] == REP_DONE) {
      fprintf(f, "\"step\": ");
      if (res->have_step) {
        fprintf(f, "{");
        jnum(f, "t_step_s", res->step_t_s, true);
        jnum(f, "final_accel_rad_s2", res->step_final, true);
        jnum(f, "respond_s", res->step_respond_s, true);
        jnum(f, "settle_s", res->step_settle_s, true);
        jbool(f, "settled", res->step_settled, true);
        jnum(f, "limit_s", o->max_settle_s, false);
        fprintf(f, "}, ");
      } else {
        fprintf(f, "null, ");
      }
      const struct tb_an_resp *c = &res->cont;
      fprintf(f, "\"continuous\": {\"events\": %zu, \"unresolved\": %zu, ", c->events,
              c->unresolved);
      jnum(f, "mean_s", c->mean_s, true);
      jnum(f, "max_s", c->max_s, true);
      jnum(f, "limit_s", o->max_resp_s, true);
      fprintf(f, "\"histogram\": {");
      jnum(f, "bin_s", o->hist_bin_s, true);
      fprintf(f, "\"counts\": [");
      for (int b = 0; b < REP_HIST_BINS; b++)
        fprintf(f, "%s%u", b ? ", " : "", res->hist[b]);
      fprintf(f, "]}}");
    }
    fprintf(f, "}");
  }
  fprintf(f, ",\n  ");
  jbool(f, "pass", res->pass, false);
  fprintf(f, "\n}\n");
}
