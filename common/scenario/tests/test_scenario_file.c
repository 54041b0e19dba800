/* SPDX-License-Identifier: Apache-2.0 */
/* Scenario file tests: a full file field by field, every error message with its line, and
 * the paper's scenarios in deploy/scenarios/ against the paper's numbers. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "tb/scenario.h"

/* cmocka 1.1 compares floats in single precision: use doubles. */
#define assert_near(a, b, tol) assert_true(fabs((double)(a) - (double)(b)) <= (double)(tol))

static char src_dir[1024];
static struct tb_scn scn;

static const char *good =
    "name: file-test\n"                                           /* 1 */
    "description: a test\n"                                       /* 2 */
    "vehicle: deploy/vehicles/tracked-30t.yaml\n"                 /* 3 */
    "bench: deploy/benches/vehicle.yaml\n"                        /* 4 */
    "control_rate_hz: 5000\n"                                     /* 5 */
    "profiles:\n"                                                 /* 6 */
    "  flat: {segments: [{length_m: 1000, grade_deg: 0}]}\n"      /* 7 */
    "  slope: deploy/profiles/paper-5.3-slope.yaml\n"             /* 8 */
    "steps:\n"                                                    /* 9 */
    "  - {kind: configure, profile: flat, timeout_s: 5}\n"        /* 10 */
    "  - {kind: wait_ready}\n"                                    /* 11 */
    "  - kind: run\n"                                             /* 12 */
    "    name: calib\n"                                           /* 13 */
    "    mode: torque\n"                                          /* 14 */
    "    torque_setpoint_nm: 1000\n"                              /* 15 */
    "    right: {mode: inertia, inertia_setpoint_kgm2: 2723.6}\n" /* 16 */
    "    duration_s: 10\n"                                        /* 17 */
    "    criteria: {max_speed_error_rad_s: 0.3, min_sample_fraction: 0.99,\n"
    "               speed_error_skip_s: 1, max_alarm_severity: info}\n"
    "  - {kind: change_profile, profile: slope}\n" /* 20 */
    "  - {kind: wait_ready}\n"
    "  - {kind: run, name: climb, distance_m: 400}\n"
    "  - {kind: pause, duration_s: 1}\n"
    "  - {kind: stop}\n"
    "report:\n"
    "  analysis: slope_test\n"
    "  windows:\n"
    "    - {name: a, run: climb, from_m: 55, to_m: 80, expected_torque_nm: 11528}\n"
    "  thresholds: {max_error_pct: 1}\n";

static int parse(const char *text, char *err, size_t len)
{
  err[0] = '\0';
  return tb_scn_parse(&scn, "s.yaml", text, strlen(text), src_dir, err, len);
}

static void test_good_file(void **state)
{
  (void)state;
  char err[1024];
  int ret = parse(good, err, sizeof err);
  if (ret != TB_OK)
    fail_msg("%s", err);
  assert_string_equal(scn.name, "file-test");
  assert_string_equal(scn.description, "a test");
  assert_near(scn.control_rate_hz, 5000, 0);
  assert_non_null(strstr(scn.bench_path, "/deploy/benches/vehicle.yaml"));
  assert_string_equal(scn.vehicle.name, "tracked-30t");
  /* J_e of the paper's 30 t vehicle, eq. 34: 2723.6 (vehicle file tuned to it; 0.1 kg m^2
   * is the rounding of the paper's figure) */
  assert_near(scn.vehicle.params.equivalent_inertia_kgm2, 2723.6, 0.1);
  assert_int_equal(scn.n_profiles, 2);
  assert_string_equal(scn.profiles[0].id, "flat");
  assert_string_equal(scn.profiles[0].path, "");
  assert_int_equal(scn.profiles[0].profile.n, 1);
  assert_int_equal(scn.profiles[1].profile.n, 13);
  assert_near(scn.profiles[1].profile.seg[5].grade_rad, 20 * M_PI / 180, 1e-12);
  assert_int_equal(scn.n_steps, 8);
  assert_int_equal(scn.n_runs, 2);
  const struct tb_scn_step *r = &scn.steps[2];
  assert_int_equal(r->kind, TB_SCN_RUN);
  assert_string_equal(r->name, "calib");
  assert_int_equal(r->line, 12);
  assert_int_equal(r->run_index, 1);
  assert_int_equal(r->side[0].mode, TB_SCN_MODE_TORQUE);
  assert_near(r->side[0].torque_setpoint_nm, 1000, 0);
  assert_int_equal(r->side[1].mode, TB_SCN_MODE_INERTIA);
  assert_near(r->side[1].torque_setpoint_nm, 1000, 0); /* step level applies to both */
  assert_near(r->side[1].inertia_setpoint_kgm2, 2723.6, 0);
  assert_near(r->crit.max_speed_error_rad_s, 0.3, 0);
  assert_near(r->crit.min_sample_fraction, 0.99, 0);
  assert_int_equal(r->crit.max_alarm_severity, TB_SCN_SEV_INFO);
  assert_near(r->crit.running_within_s, 3, 0);      /* default */
  assert_int_equal(r->crit.max_missing_samples, 0); /* default */
  assert_true(r->crit.min_distance_m < 0);          /* not checked by default */
  assert_int_equal(scn.steps[0].profile, 0);
  assert_near(scn.steps[0].timeout_s, 5, 0);
  assert_near(scn.steps[1].timeout_s, 10, 0);
  assert_int_equal(scn.steps[3].profile, 1);
  assert_string_equal(scn.steps[3].name, "change_profile-4");
  assert_int_equal(scn.steps[5].side[1].mode, TB_SCN_MODE_ROAD_LOAD);
  assert_near(scn.steps[5].distance_m, 400, 0);
  assert_near(scn.steps[5].timeout_s, 600, 0); /* distance only: 600 s wall-clock guard */
  assert_near(r->timeout_s, 2 * 10 + 10, 0);   /* 2 x duration + 10 s */
  assert_true(scn.report.present);
  assert_int_equal(scn.report.analysis, TB_SCN_AN_SLOPE_TEST);
  assert_int_equal(scn.report.n_windows, 1);
  assert_int_equal(scn.report.window[0].run_step, 5);
  assert_near(scn.report.window[0].from_m, 55, 0);
  assert_near(scn.report.window[0].expected_torque_nm, 11528, 0);
  assert_true(isnan(scn.report.window[0].from_s));
  assert_int_equal(scn.report.n_thresholds, 1);
  assert_string_equal(scn.report.threshold[0].name, "max_error_pct");

  char id[64];
  assert_int_equal(tb_scn_run_id(&scn, 5, "base", id, sizeof id), TB_OK);
  assert_string_equal(id, "base-r2");
  assert_int_equal(tb_scn_run_id(&scn, 0, "base", id, sizeof id), TB_EINVAL);
  assert_int_equal(tb_scn_run_id(&scn, 5, "12345678901234567890123456789012", id, sizeof id),
                   TB_ENOSPC);
  /* 2026-12-14 18:00:00 UTC */
  tb_scn_default_run_base(&scn, 1797271200, id, sizeof id);
  assert_string_equal(id, "file-test-20261214T180000Z");
  assert_true(strlen(id) <= TB_SCN_RUN_BASE_MAX);
}

/* Replace the first occurrence of from by to in good. */
static const char *patch(const char *from, const char *to)
{
  static char buf[4096];
  const char *p = strstr(good, from);
  assert_non_null(p);
  snprintf(buf, sizeof buf, "%.*s%s%s", (int)(p - good), good, to, p + strlen(from));
  return buf;
}

static void expect(const char *text, int want_ret, const char *want_msg)
{
  char err[1024];
  int ret = parse(text, err, sizeof err);
  if (ret != want_ret || !strstr(err, want_msg))
    fail_msg("got %d '%s', want %d '%s'", ret, err, want_ret, want_msg);
}

static void test_errors(void **state)
{
  (void)state;
  expect(patch("description", "colour"), TB_ERANGE, "s.yaml:2: colour: unknown key (allowed:");
  expect(patch("control_rate_hz: 5000", "control_rate_hz: 5050"), TB_ERANGE,
         "s.yaml:5: control_rate_hz: 5050 is not a multiple of 100");
  expect(patch("control_rate_hz: 5000", "control_rate_hz: 50"), TB_ERANGE,
         "s.yaml:5: control_rate_hz: 50 is below 100");
  expect(patch("tracked-30t.yaml", "nonesuch.yaml"), TB_EIO,
         "s.yaml:3: vehicle: cannot load vehicle: ");
  expect(patch("profile: flat, timeout_s: 5", "profile: hilly"), TB_ERANGE,
         "s.yaml:10: steps[0].profile: 'hilly' is not one of flat, slope");
  expect(patch("kind: configure", "kind: configur"), TB_ERANGE,
         "s.yaml:10: steps[0].kind: 'configur' is not one of configure, wait_ready");
  expect(patch("  - {kind: wait_ready}\n", ""), TB_ERANGE,
         "s.yaml:11: steps[1]: run needs configure (or change_profile) and then wait_ready");
  expect(patch("    duration_s: 10\n", ""), TB_ERANGE,
         "s.yaml:12: steps[2]: duration_s or distance_m: missing");
  expect(patch("mode: torque", "mode: torq"), TB_ERANGE,
         "s.yaml:14: steps[2].mode: 'torq' is not one of off, road_load, torque, inertia");
  expect(patch("inertia_setpoint_kgm2: 2723.6", "inertia_setpoint_kgm2: -1"), TB_ERANGE,
         "s.yaml:16: steps[2].right.inertia_setpoint_kgm2: -1 is below 0");
  expect(patch("min_sample_fraction: 0.99", "min_sample_fraction: 1.5"), TB_ERANGE,
         "steps[2].criteria.min_sample_fraction: 1.5 is above 1 (allowed 0..1)");
  expect(patch("max_alarm_severity: info", "max_alarm_severity: estop"), TB_ERANGE,
         "steps[2].criteria.max_alarm_severity: estop is not allowed");
  expect(patch("name: calib", "name: wait_ready-2"), TB_ERANGE,
         "s.yaml:13: steps[2].name: 'wait_ready-2' is the name of steps[1] too");
  expect(patch("{kind: run, name: climb, distance_m: 400}",
               "{kind: run, name: climb, distance_m: 400, mode: torque}"),
         TB_ERANGE, "steps[5].distance_m: needs road_load on both sides");
  expect(patch("run: climb", "run: calm"), TB_ERANGE,
         "report.windows[0].run: 'calm' is not the name of a run step");
  expect(patch("from_m: 55, to_m: 80", "from_m: 55, to_m: 50"), TB_ERANGE,
         "report.windows[0].to_m: 50 is below 55.001");
  expect(patch("from_m: 55, to_m: 80", "from_s: 55, to_s: 80"), TB_ERANGE,
         "report.windows[0].from_s: unknown key");
  expect(patch("max_error_pct: 1", "max_speed_error_km_h: 2"), TB_ERANGE,
         "report.thresholds.max_speed_error_km_h: unknown key (allowed: max_error_pct)");
  expect(patch("analysis: slope_test", "analysis: slope"), TB_ERANGE,
         "report.analysis: 'slope' is not one of load_test, acceleration_bands");
  expect(patch("grade_deg: 0}]}", "grade_deg: 0, grade_rad: 0}]}"), TB_ERANGE,
         "s.yaml:7: profiles.flat.segments[0]: give exactly one of grade_deg");
  expect(patch("{length_m: 1000, grade_deg: 0}", "{length_m: 1000, grade_deg: 0}, "
                                                 "{length_m: 2, grade_deg: 5}, "
                                                 "{length_m: 100, grade_deg: 0}"),
         TB_ERANGE, "s.yaml:7: profiles.flat: ");
  expect(patch("paper-5.3-slope.yaml", "missing.yaml"), TB_EIO,
         "s.yaml:8: profiles.slope: cannot load profile: ");
  expect(patch("name: file-test", "name: has space"), TB_ERANGE,
         "s.yaml:1: name: 'has space' must be printable ASCII without spaces");
  expect("name: x\nvehicle: deploy/vehicles/tracked-30t.yaml\ncontrol_rate_hz: 1000\n"
         "profiles: {f: {segments: [{length_m: 10, grade_deg: 0}]}}\n"
         "steps: [{kind: configure}, {kind: wait_ready}]\n",
         TB_ERANGE, "s.yaml:5: steps: no run step");
  expect("name: [", TB_EPARSE, "s.yaml");
  char err[64];
  assert_int_equal(tb_scn_parse(NULL, "x", "", 0, NULL, err, sizeof err), TB_EINVAL);
  assert_int_equal(tb_scn_load(&scn, "/nonexistent/s.yaml", err, sizeof err), TB_EIO);
}

/* The paper's §5 scenarios load, and their numbers are the paper's. */
static void load_deploy(const char *file)
{
  char path[2048], err[1024];
  snprintf(path, sizeof path, "%s/deploy/scenarios/%s", src_dir, file);
  if (tb_scn_load(&scn, path, err, sizeof err) != TB_OK)
    fail_msg("%s", err);
  assert_true(scn.report.present);
  assert_true(scn.bench_path[0] != '\0');
  /* every scenario is for the paper's 30 t vehicle with f = 0.05 (§5.2, §5.3) */
  assert_near(scn.vehicle.params.mass_kg, 30000, 0);
  assert_near(scn.vehicle.params.rolling_resistance_coeff, 0.05, 0);
}

static double threshold(const char *name)
{
  for (size_t i = 0; i < scn.report.n_thresholds; i++)
    if (strcmp(scn.report.threshold[i].name, name) == 0)
      return scn.report.threshold[i].value;
  fail_msg("no threshold %s", name);
  return NAN;
}

static void test_paper_scenarios(void **state)
{
  (void)state;
  load_deploy("paper-5.2-load-test.yaml");
  assert_int_equal(scn.report.analysis, TB_SCN_AN_LOAD_TEST);
  /* §5.2: T = 4204 + 2723.6 x 0.63 = 5928.03 Nm, error within 1 % */
  assert_near(scn.report.window[0].expected_torque_nm, 5928.03, 0);
  assert_near(threshold("max_error_pct"), 1.0, 0);

  load_deploy("paper-5.2-gear-shift.yaml");
  assert_int_equal(scn.report.analysis, TB_SCN_AN_GEAR_SHIFT);
  /* §5.2: the maximum speed error is controlled within 2 km/h */
  assert_near(threshold("max_speed_error_km_h"), 2.0, 0);

  load_deploy("paper-5.3-slope.yaml");
  assert_int_equal(scn.report.analysis, TB_SCN_AN_SLOPE_TEST);
  /* §5.3: climb 4..20 deg, descent 20..2 deg */
  const struct tb_veh_profile *p = &scn.profiles[scn.steps[0].profile].profile;
  double up = 0, down = 0;
  for (size_t i = 0; i < p->n; i++) {
    up = fmax(up, p->seg[i].grade_rad);
    down = fmin(down, p->seg[i].grade_rad);
  }
  assert_near(up * 180 / M_PI, 20, 1e-9);
  assert_near(down * 180 / M_PI, -20, 1e-9);
  assert_int_equal(scn.report.n_windows, 5); /* the paper's five simulated areas */

  load_deploy("paper-5.4-acceleration.yaml");
  assert_int_equal(scn.report.analysis, TB_SCN_AN_ACCELERATION_BANDS);
  /* Table 2, row by row */
  static const double t2[6][4] = {{3.32, 9.08, 5.15, 0.31},   {4.65, 13.52, 5.93, 0.41},
                                  {5.85, 20.21, 6.84, 0.58},  {7.10, 28.92, 9.00, 0.67},
                                  {7.84, 40.99, 15.26, 0.61}, {5.46, 58.85, 34.85, 0.43}};
  assert_int_equal(scn.report.n_windows, 6);
  assert_int_equal(scn.n_runs, 6);
  for (int i = 0; i < 6; i++) {
    const struct tb_scn_window *w = &scn.report.window[i];
    assert_near(w->min_speed_km_h, t2[i][0], 0);
    assert_near(w->max_speed_km_h, t2[i][1], 0);
    assert_near(w->expected_time_s, t2[i][2], 0);
    assert_near(w->expected_accel_m_s2, t2[i][3], 0);
    assert_int_equal(scn.steps[w->run_step].run_index, i + 1);
    /* the table is consistent: average acceleration = (v_max - v_min) / t within its
     * printed rounding (0.01 m/s^2; the largest difference is row 5, 0.603 vs 0.61) */
    double a = (t2[i][1] - t2[i][0]) / 3.6 / t2[i][2];
    assert_near(a, t2[i][3], 0.008);
  }
}

int main(void)
{
  const char *s = getenv("TB_SOURCE_DIR");
  snprintf(src_dir, sizeof src_dir, "%s", s ? s : ".");
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_good_file),
      cmocka_unit_test(test_errors),
      cmocka_unit_test(test_paper_scenarios),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
