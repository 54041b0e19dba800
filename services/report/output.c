/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: results as paper-style text tables and as JSON with stable keys. */
#include <jansson.h>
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
    if (res->sampling_lockstep[s])
      fprintf(f, " of wall time (lock-step: station time is the cycle count, rate not judged)");
    fprintf(
        f,
        ", %llu missing in %llu gaps, %llu out of order, gaps table %llu, longest step %.3f ms\n",
        (unsigned long long)m->seq_missing, (unsigned long long)m->seq_gaps,
        (unsigned long long)(m->seq_disorder + m->time_disorder),
        (unsigned long long)r->gap_rows[s], m->max_interval_s * 1e3);
  }
  fprintf(f, "  %s\n\n", verdict(res->sampling_pass));
  if (res->sides_checked) {
    const struct tb_an_sides *d = &res->sides;
    fprintf(f, "Sides (one vehicle)\n");
    fprintf(f,
            "  left %zu cycles to %.3f m, right %zu cycles to %.3f m; %zu cycles on both, "
            "largest distance apart %.3f m at cycle %llu (allowed %.3f m), cycle counts apart "
            "%.0f (allowed %.0f)\n",
            d->cycles[0], d->distance_end_m[0], d->cycles[1], d->distance_end_m[1], d->common,
            d->worst_distance_m, (unsigned long long)d->worst_seq, d->allowed_distance_m,
            fabs((double)d->cycles[0] - (double)d->cycles[1]), d->allowed_cycles);
    fprintf(f, "  %s\n\n", verdict(d->agree));
  }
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
  /* α is the window's mean (Δω/Δt), which the mean torques need; the LSQ slope differs from
   * it where the acceleration is not uniform (the paper's window is uniform) */
  fprintf(f, "\n  α is the mean over the window (Δω/Δt); LSQ slope %.4f rad/s² (%+.2f %%)",
          v->accel_lsq_rad_s2,
          v->accel_rad_s2 != 0.0
              ? 100.0 * (v->accel_lsq_rad_s2 - v->accel_rad_s2) / fabs(v->accel_rad_s2)
              : 0.0);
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
  fprintf(f, "  %-26s %16.2f %16.2f %9.2f%% %11.2f%%\n", "average (time-weighted)",
          t->road_torque_nm, t->measured_torque_nm, t->deviation * 100.0,
          t->deviation_inertia * 100.0);
  fprintf(f, "  mean J_e·α %.2f Nm; limit %.2f %% on the error against T_road + J_e·α: %s\n\n",
          t->inertia_torque_nm, o->max_slope_dev * 100.0, verdict(res->an_pass[REP_SLOPE_TEST]));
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
  fprintf(f,
          "  continuous: %zu events, %zu superseded (target turned back), %zu cut by the end,"
          " %zu unresolved",
          c->events, c->superseded, c->truncated, c->unresolved);
  const size_t resolved = c->events - c->superseded - c->truncated - c->unresolved;
  if (resolved > 0)
    fprintf(f, ", mean %.2f ms, max %.2f ms", c->mean_s * 1e3, c->max_s * 1e3);
  fprintf(f, " (limits: max %.0f ms, %.1f %% unresolved)\n", o->max_resp_s * 1e3,
          o->max_unresolved * 100.0);
  fprintf(f,
          "  RMS of measured − target acceleration %.4f rad/s² (measured: ±%.1f ms sliding LSQ)\n",
          res->accel_err_rms, 0.5e3 * o->resp_fit_window_s);
  if (resolved > 0) {
    fprintf(f, "  histogram (ms):");
    for (int b = 0; b < REP_HIST_BINS; b++)
      if (res->hist[b])
        fprintf(f, " [%g,%g%s %u", b * o->hist_bin_s * 1e3, (b + 1) * o->hist_bin_s * 1e3,
                b == REP_HIST_BINS - 1 ? "+)" : ")", res->hist[b]);
    fprintf(f, "\n");
  }
  fprintf(f, "  %s\n\n", verdict(res->an_pass[REP_RESPONSE]));
}

/* The simulator's truth (docs/report.md): what the paper's figure cannot show. */
static void text_truth(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  const struct rep_truth *x = &res->truth;
  fprintf(f,
          "Simulator truth (simulator_truth: tb-benchsim's true state; a real bench has none)\n");
  if (!x->evaluated) {
    fprintf(f, "  not evaluated: %s\n\n", x->reason);
    return;
  }
  fprintf(f,
          "  %zu truth rows; the run's cycle 0 is simulator step %lld (true against measured "
          "speed %.5f rad/s RMS)\n",
          x->rows, (long long)x->c0_steps, x->align_rms_rad_s);
  fprintf(f, "  Load, %s %.3f .. %.3f s: true driving torque %.2f Nm (true shaft torque %.2f Nm)\n",
          x->window_name, x->window.t0_s, x->window.t1_s, x->drive_nm, x->shaft_nm);
  fprintf(f, "    against J_e·α_true + T_road(true) = %.2f × %.5f + %.2f = %.2f Nm: %+.3f %%\n",
          x->inertia_kgm2, x->alpha_rad_s2, x->road_nm, x->theoretical_nm,
          100.0 * x->load_deviation);
  fprintf(f, "    work: driving %.1f J against ½J_e·Δω² + road %.1f J: %+.3f %%\n", x->work_drive_j,
          x->work_road_j, 100.0 * x->energy_deviation);
  fprintf(f,
          "  Speed against a reference vehicle driven by the true torque (from the true state "
          "every %.1f s), %.1f .. %.3f s: RMS %.4f rad/s (%.3f %% of the mean %.3f rad/s), max "
          "%.4f rad/s\n",
          o->truth_horizon_s, o->truth_skip_s, x->t_end_s, x->speed_rms_rad_s,
          100.0 * x->speed_error_rms, x->speed_mean_rad_s, x->speed_max_rad_s);
  fprintf(f, "  limits %.2f %% (load), %.2f %% (speed): %s\n\n", 100.0 * o->max_truth_load_dev,
          100.0 * o->max_truth_speed_dev, verdict(x->pass));
}

static void text_command(FILE *f, const struct rep_opts *o, const struct rep_results *res)
{
  static const char *const name[2] = {"left", "right"};
  const struct rep_command *c = &res->command;
  if (!c->evaluated)
    return;
  fprintf(f,
          "Torque command (after %.1f s; limit %.0f Nm; chatter: RMS of command − its %.0f Hz "
          "low-pass)\n",
          o->command_skip_s, o->command_limit_nm, o->command_fc_hz);
  for (int k = 0; k < 2; k++) {
    const struct rep_command_side *cs = &c->side[k];
    if (cs->evaluated)
      fprintf(f, "  %-5s  at the limit %.3f %% of %llu cycles, chatter %.1f Nm, RMS %.1f Nm\n",
              name[k], 100.0 * cs->limit_share, (unsigned long long)cs->judged, cs->chatter_nm,
              cs->rms_nm);
  }
  fprintf(f, "  limits %.2f %% at the limit, %.0f Nm chatter: %s%s\n\n",
          100.0 * o->max_command_limit_share, o->max_chatter_nm, c->pass ? "PASS" : "FAIL",
          !c->pass && !o->command_verdict_fail ? " (a warning: --command-verdict warn)" : "");
}

void rep_print_text(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res)
{
  fprintf(f, "Run %s", r->run_id);
  if (r->info.scenario[0] || r->info.vehicle_id[0])
    fprintf(f, " (scenario %s, vehicle %s)", r->info.scenario[0] ? r->info.scenario : "-",
            r->info.vehicle_id[0] ? r->info.vehicle_id : "-");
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
  text_command(f, o, res);
  text_truth(f, o, res);
  fprintf(f, "Result: %s\n", verdict(res->pass));
}

/* ---- JSON (jansson) ------------------------------------------------------------------ */

/* A number, or null where it is not finite (JSON has no NaN; jansson refuses one). */
static void jnum(json_t *o, const char *key, double v)
{
  json_object_set_new(o, key, isfinite(v) ? json_real(v) : json_null());
}

static void jint(json_t *o, const char *key, unsigned long long v)
{
  json_object_set_new(o, key, json_integer((json_int_t)v));
}

static json_t *jwindow(struct tb_an_window w)
{
  json_t *o = json_object();
  jnum(o, "t0_s", w.t0_s);
  jnum(o, "t1_s", w.t1_s);
  return o;
}

static json_t *jload(const struct tb_an_load *l)
{
  json_t *o = json_object();
  jnum(o, "inertia_kgm2", l->inertia_kgm2);
  jnum(o, "accel_rad_s2", l->accel_rad_s2);
  jnum(o, "accel_lsq_rad_s2", l->accel_lsq_rad_s2);
  jnum(o, "inertia_torque_nm", l->inertia_torque_nm);
  jnum(o, "road_torque_nm", l->road_torque_nm);
  jnum(o, "theoretical_torque_nm", l->theoretical_torque_nm);
  jnum(o, "measured_torque_nm", l->measured_torque_nm);
  jnum(o, "deviation", l->deviation);
  jint(o, "samples", l->n);
  return o;
}

/* {"status": ..., ["reason": ...,] "pass": ...} of one analysis */
static json_t *jhead(const struct rep_results *res, enum rep_analysis a)
{
  json_t *o = json_object();
  json_object_set_new(o, "status",
                      json_string(res->state[a] == REP_DONE ? "evaluated" : "not_evaluated"));
  if (res->state[a] == REP_SKIPPED)
    json_object_set_new(o, "reason", json_string(res->reason[a]));
  json_object_set_new(o, "pass", json_boolean(res->an_pass[a]));
  return o;
}

static json_t *jsampling(const struct rep_run *r, const struct rep_results *res)
{
  static const char *const side_name[2] = {"left", "right"};
  json_t *o = json_object();
  for (int s = 0; s < 2; s++) {
    const struct tb_an_sampling *m = &res->sampling[s];
    if (!res->sampling_ok[s]) {
      json_object_set_new(o, side_name[s], json_null());
      continue;
    }
    json_t *x = json_object();
    jint(x, "count", m->count);
    jnum(x, "duration_s", m->duration_s);
    jnum(x, "expected", m->expected);
    jnum(x, "rate_hz", m->rate_hz);
    jint(x, "seq_missing", m->seq_missing);
    jint(x, "seq_gaps", m->seq_gaps);
    jint(x, "seq_disorder", m->seq_disorder);
    jint(x, "time_disorder", m->time_disorder);
    jint(x, "gap_rows", r->gap_rows[s]);
    jnum(x, "max_interval_s", m->max_interval_s);
    json_object_set_new(x, "lockstep", json_boolean(res->sampling_lockstep[s]));
    json_object_set_new(o, side_name[s], x);
  }
  json_object_set_new(o, "pass", json_boolean(res->sampling_pass));
  return o;
}

void rep_print_json(FILE *f, const struct rep_opts *o, const struct rep_run *r,
                    const struct rep_results *res)
{
  json_t *root = json_object();
  json_t *run = json_object();
  json_object_set_new(run, "run_id", json_string(r->run_id));
  json_object_set_new(run, "scenario", json_string(r->info.scenario));
  json_object_set_new(run, "vehicle_id", json_string(r->info.vehicle_id));
  json_object_set_new(run, "end_command", json_string(r->info.end_command));
  jint(run, "cycles_both_sides", r->veh.n);
  json_t *samples = json_object();
  jint(samples, "left", r->side[0].n);
  jint(samples, "right", r->side[1].n);
  json_object_set_new(run, "samples", samples);
  json_object_set_new(run, "note", json_string(res->note));
  json_object_set_new(root, "run", run);

  json_t *params = json_object();
  jnum(params, "equivalent_inertia_kgm2", res->inertia_kgm2);
  jnum(params, "sprocket_radius_m", res->radius_m);
  jnum(params, "slip_ratio", res->slip);
  jnum(params, "left_share", res->left_share);
  json_object_set_new(root, "params", params);
  json_object_set_new(root, "sampling", jsampling(r, res));
  if (res->sides_checked) {
    const struct tb_an_sides *d = &res->sides;
    json_t *sd = json_object();
    jint(sd, "cycles_left", d->cycles[0]);
    jint(sd, "cycles_right", d->cycles[1]);
    jint(sd, "cycles_common", d->common);
    jnum(sd, "distance_end_left_m", d->distance_end_m[0]);
    jnum(sd, "distance_end_right_m", d->distance_end_m[1]);
    jnum(sd, "worst_distance_apart_m", d->worst_distance_m);
    jint(sd, "worst_seq", d->worst_seq);
    jnum(sd, "allowed_distance_m", d->allowed_distance_m);
    jnum(sd, "allowed_cycles", d->allowed_cycles);
    json_object_set_new(sd, "pass", json_boolean(d->agree));
    json_object_set_new(root, "sides", sd);
  }

  json_t *tr = json_object();
  jnum(tr, "mean_rad_s", res->tracking.mean_rad_s);
  jnum(tr, "rms_rad_s", res->tracking.rms_rad_s);
  jnum(tr, "max_abs_rad_s", res->tracking.max_abs_rad_s);
  jnum(tr, "t_max_abs_s", res->tracking.t_max_abs_s);
  jnum(tr, "rms_kmh", res->tracking.rms_rad_s * res->kmh_per_rad_s);
  jnum(tr, "max_abs_kmh", res->tracking.max_abs_rad_s * res->kmh_per_rad_s);
  json_object_set_new(root, "tracking", tr);

  if (o->want[REP_LOAD_TEST]) {
    json_t *x = jhead(res, REP_LOAD_TEST);
    if (res->state[REP_LOAD_TEST] == REP_DONE) {
      json_object_set_new(x, "window", jwindow(res->load_w));
      json_t *l = jload(&res->load);
      json_object_update(x, l); /* the vehicle's figures at the top: load_test.deviation */
      json_decref(l);
      jnum(x, "max_deviation", o->max_load_dev);
      jnum(x, "expected_torque_nm", o->load_expected_nm);
      json_t *sides = json_object();
      json_object_set_new(sides, "left",
                          res->load_side_ok[0] ? jload(&res->load_side[0]) : json_null());
      json_object_set_new(sides, "right",
                          res->load_side_ok[1] ? jload(&res->load_side[1]) : json_null());
      json_object_set_new(x, "sides", sides);
    }
    json_object_set_new(root, "load_test", x);
  }
  if (o->want[REP_SLOPE_TEST]) {
    json_t *x = jhead(res, REP_SLOPE_TEST);
    if (res->state[REP_SLOPE_TEST] == REP_DONE) {
      json_t *areas = json_array();
      for (size_t i = 0; i < res->n_slope; i++) {
        const struct tb_an_slope *s = &res->slope[i];
        json_t *a = json_object();
        jnum(a, "t0_s", res->slope_w[i].t0_s);
        jnum(a, "t1_s", res->slope_w[i].t1_s);
        jnum(a, "road_torque_nm", s->road_torque_nm);
        jnum(a, "measured_torque_nm", s->measured_torque_nm);
        jnum(a, "inertia_torque_nm", s->inertia_torque_nm);
        jnum(a, "deviation", s->deviation);
        jnum(a, "deviation_inertia", s->deviation_inertia);
        json_array_append_new(areas, a);
      }
      json_object_set_new(x, "areas", areas);
      jnum(x, "road_torque_nm", res->slope_total.road_torque_nm);
      jnum(x, "measured_torque_nm", res->slope_total.measured_torque_nm);
      jnum(x, "deviation", res->slope_total.deviation);
      jnum(x, "inertia_torque_nm", res->slope_total.inertia_torque_nm);
      jnum(x, "deviation_inertia", res->slope_total.deviation_inertia);
      jnum(x, "duration_s", res->slope_total.duration_s);
      jnum(x, "max_deviation", o->max_slope_dev);
    }
    json_object_set_new(root, "slope_test", x);
  }
  if (o->want[REP_BANDS]) {
    /* acceleration_bands is the list of Table 2 rows; its verdict sits beside it */
    json_t *rows = json_array();
    for (size_t i = 0; i < res->n_bands; i++) {
      const struct tb_an_band *b = &res->band[i];
      json_t *a = json_object();
      jint(a, "number", i + 1);
      jnum(a, "t0_s", b->window.t0_s);
      jnum(a, "t1_s", b->window.t1_s);
      jnum(a, "min_speed_kmh", b->min_speed_kmh);
      jnum(a, "max_speed_kmh", b->max_speed_kmh);
      jnum(a, "accel_time_s", b->accel_time_s);
      jnum(a, "avg_accel_m_s2", b->avg_accel_m_s2);
      jnum(a, "lsq_accel_m_s2", b->lsq_accel_m_s2);
      jnum(a, "expected_time_s", res->band_expected_time[i]);
      jnum(a, "expected_accel_m_s2", res->band_expected_accel[i]);
      json_array_append_new(rows, a);
    }
    json_object_set_new(root, "acceleration_bands", rows);
    json_t *x = jhead(res, REP_BANDS);
    jnum(x, "max_time_deviation", o->max_band_time_dev);
    jnum(x, "max_accel_deviation", o->max_band_accel_dev);
    json_object_set_new(root, "acceleration_bands_result", x);
  }
  if (o->want[REP_GEAR_SHIFT]) {
    json_t *x = jhead(res, REP_GEAR_SHIFT);
    if (res->state[REP_GEAR_SHIFT] == REP_DONE) {
      json_t *shifts = json_array();
      for (size_t i = 0; i < res->n_shifts; i++) {
        const struct tb_an_shift *s = &res->shift[i];
        json_t *a = json_object();
        jnum(a, "t_shift_s", s->t_shift_s);
        jnum(a, "t_end_s", res->shift_w[i].t1_s);
        jnum(a, "max_error_kmh", s->max_error_kmh);
        jnum(a, "t_max_error_s", s->t_max_error_s);
        jnum(a, "converge_time_s", s->converge_time_s);
        json_object_set_new(a, "converged", json_boolean(s->converged));
        json_array_append_new(shifts, a);
      }
      json_object_set_new(x, "shifts", shifts);
      jnum(x, "max_error_kmh", res->shift_max_kmh);
      jnum(x, "max_converge_time_s", res->shift_max_settle_s);
      jnum(x, "limit_kmh", o->max_shift_kmh);
      jnum(x, "limit_converge_s", o->max_shift_settle_s);
      jnum(x, "tolerance_kmh", o->shift_tol_kmh);
    }
    json_object_set_new(root, "gear_shift", x);
  }
  if (o->want[REP_RESPONSE]) {
    json_t *x = jhead(res, REP_RESPONSE);
    if (res->state[REP_RESPONSE] == REP_DONE) {
      json_t *step = json_null();
      if (res->have_step) {
        step = json_object();
        jnum(step, "t_step_s", res->step_t_s);
        jnum(step, "final_accel_rad_s2", res->step_final);
        jnum(step, "respond_s", res->step_respond_s);
        jnum(step, "settle_s", res->step_settle_s);
        json_object_set_new(step, "settled", json_boolean(res->step_settled));
        jnum(step, "limit_s", o->max_settle_s);
      }
      json_object_set_new(x, "step", step);
      const struct tb_an_resp *c = &res->cont;
      json_t *cont = json_object();
      jint(cont, "events", c->events);
      jint(cont, "unresolved", c->unresolved);
      jint(cont, "superseded", c->superseded);
      jint(cont, "truncated", c->truncated);
      jnum(cont, "accel_error_rms_rad_s2", res->accel_err_rms);
      jnum(cont, "fit_window_s", o->resp_fit_window_s);
      jnum(cont, "max_unresolved", o->max_unresolved);
      jnum(cont, "mean_s", c->mean_s);
      jnum(cont, "max_s", c->max_s);
      jnum(cont, "limit_s", o->max_resp_s);
      json_t *hist = json_object(), *counts = json_array();
      jnum(hist, "bin_s", o->hist_bin_s);
      for (int b = 0; b < REP_HIST_BINS; b++)
        json_array_append_new(counts, json_integer(res->hist[b]));
      json_object_set_new(hist, "counts", counts);
      json_object_set_new(cont, "histogram", hist);
      json_object_set_new(x, "continuous", cont);
    }
    json_object_set_new(root, "response_time", x);
  }
  {
    const struct rep_command *c = &res->command;
    json_t *x = json_object();
    json_object_set_new(x, "status", json_string(c->evaluated ? "evaluated" : "not_evaluated"));
    json_object_set_new(x, "pass", json_boolean(c->pass));
    json_object_set_new(x, "verdict", json_string(o->command_verdict_fail ? "fail" : "warn"));
    jnum(x, "limit_share_pct", 100.0 * c->limit_share);
    jnum(x, "chatter_nm", c->chatter_nm);
    jnum(x, "max_limit_share_pct", 100.0 * o->max_command_limit_share);
    jnum(x, "max_chatter_nm", o->max_chatter_nm);
    jnum(x, "limit_nm", o->command_limit_nm);
    jnum(x, "skip_s", o->command_skip_s);
    jnum(x, "lowpass_hz", o->command_fc_hz);
    static const char *const side_key[2] = {"left", "right"};
    for (int k = 0; k < 2; k++) {
      const struct rep_command_side *cs = &c->side[k];
      if (!cs->evaluated)
        continue;
      json_t *y = json_object();
      jint(y, "cycles", cs->judged);
      jint(y, "at_limit", cs->at_limit);
      jnum(y, "limit_share_pct", 100.0 * cs->limit_share);
      jnum(y, "chatter_nm", cs->chatter_nm);
      jnum(y, "rms_nm", cs->rms_nm);
      json_object_set_new(x, side_key[k], y);
    }
    json_object_set_new(root, "command", x);
  }
  {
    const struct rep_truth *t = &res->truth;
    json_t *x = json_object();
    json_object_set_new(x, "status", json_string(t->evaluated ? "evaluated" : "not_evaluated"));
    if (!t->evaluated)
      json_object_set_new(x, "reason", json_string(t->reason));
    json_object_set_new(x, "source", json_string("simulator"));
    json_object_set_new(x, "pass", json_boolean(!t->evaluated || t->pass));
    jint(x, "rows", t->rows);
    if (t->evaluated) {
      json_object_set_new(x, "run_start_step", json_integer((json_int_t)t->c0_steps));
      jnum(x, "align_rms_rad_s", t->align_rms_rad_s);
      json_object_set_new(x, "window", jwindow(t->window));
      json_object_set_new(x, "window_kind", json_string(t->window_name));
      jnum(x, "load_error_pct", 100.0 * fabs(t->load_deviation));
      jnum(x, "load_deviation_pct", 100.0 * t->load_deviation);
      jnum(x, "drive_torque_nm", t->drive_nm);
      jnum(x, "shaft_torque_nm", t->shaft_nm);
      jnum(x, "inertia_kgm2", t->inertia_kgm2);
      jnum(x, "accel_rad_s2", t->alpha_rad_s2);
      jnum(x, "road_torque_nm", t->road_nm);
      jnum(x, "theoretical_torque_nm", t->theoretical_nm);
      jnum(x, "work_drive_j", t->work_drive_j);
      jnum(x, "work_road_j", t->work_road_j);
      jnum(x, "energy_error_pct", 100.0 * t->energy_deviation);
      jnum(x, "speed_error_rms_pct", 100.0 * t->speed_error_rms);
      jnum(x, "speed_error_rms_rad_s", t->speed_rms_rad_s);
      jnum(x, "speed_error_max_rad_s", t->speed_max_rad_s);
      jnum(x, "speed_mean_rad_s", t->speed_mean_rad_s);
      jnum(x, "run_end_s", t->t_end_s);
      jnum(x, "horizon_s", o->truth_horizon_s);
    }
    jnum(x, "max_load_error_pct", 100.0 * o->max_truth_load_dev);
    jnum(x, "max_speed_error_pct", 100.0 * o->max_truth_speed_dev);
    json_object_set_new(root, "truth", x);
  }
  json_object_set_new(root, "pass", json_boolean(res->pass));
  /* one line, ", " and ": " separators, keys in insertion order, 10 significant digits */
  if (json_dumpf(root, f, JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10)) == 0)
    fputc('\n', f);
  json_decref(root);
}
