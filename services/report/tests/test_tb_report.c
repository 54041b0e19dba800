/* SPDX-License-Identifier: Apache-2.0 */
/* Builds recorder databases (tb_store) of synthetic runs with known answers, runs the
 * tb-report program on them and checks its numbers, verdicts, exit codes and plots. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <jansson.h>

#include "tb/store.h"

static const char *prog;    /* path of tb-report, from argv[1] */
static const char *vehprog; /* path of tb-vehicle, from argv[2] (may be absent) */
static char out[1 << 20];
static char dir[64]; /* a fresh folder per test binary run */

#define J_E    2723.6
#define RADIUS 0.318
#define SLIP   0.05
#define KMH    (RADIUS * (1.0 - SLIP) * 3.6) /* km/h per rad/s */

static int run(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Runs "prog ARGS" with stderr joined to stdout; returns the exit status, output in out. */
static int run(const char *fmt, ...)
{
  char args[2048], cmd[4096];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(args, sizeof(args), fmt, ap);
  va_end(ap);
  snprintf(cmd, sizeof(cmd), "'%s' %s 2>&1", prog, args);
  FILE *p = popen(cmd, "r");
  assert_non_null(p);
  size_t n = fread(out, 1, sizeof(out) - 1, p);
  out[n] = '\0';
  int st = pclose(p);
  assert_true(WIFEXITED(st));
  return WEXITSTATUS(st);
}

/* The output parses as one JSON object (jansson) whose top-level pass is want_pass. */
static void assert_json(bool want_pass)
{
  json_error_t e;
  json_t *root = json_loads(out, 0, &e);
  if (!root) {
    print_error("not JSON (line %d: %s): %s\n", e.line, e.text, out);
    fail();
  }
  assert_true(json_is_object(root));
  json_t *pass = json_object_get(root, "pass");
  assert_true(json_is_boolean(pass));
  assert_int_equal(json_is_true(pass), want_pass);
  json_decref(root);
}

/* The output parses as one JSON object (jansson), whatever its verdict. */
static void assert_json_object(void)
{
  json_error_t e;
  json_t *root = json_loads(out, 0, &e);
  if (!root) {
    print_error("not JSON (line %d: %s): %s\n", e.line, e.text, out);
    fail();
  }
  assert_true(json_is_object(root));
  json_decref(root);
}

/* The number after "key": that follows the text section (raw) in the JSON output. */
static double json_number(const char *section, const char *key)
{
  char pat[128];
  const char *at = out;
  if (section) {
    at = strstr(out, section); /* a raw piece of the output */
    if (!at) {
      print_error("no section %s in: %s\n", section, out);
      fail();
    }
  }
  snprintf(pat, sizeof(pat), "\"%s\": ", key);
  at = strstr(at, pat);
  if (!at) {
    print_error("no %s after %s in: %s\n", key, section ? section : "start", out);
    fail();
  }
  return strtod(at + strlen(pat), NULL);
}

/* What a synthetic run looks like at time t on one side. */
typedef void (*gen_fn)(double t, int side, tb_StationSample *x);

struct run_spec {
  const char *run_id;
  double rate_hz, duration_s;
  gen_fn gen;
  int sides;                   /* 1: left only, 2: both */
  uint64_t drop_from, drop_to; /* left samples with seq in [from, to) are not stored */
  bool params;                 /* record vehicle parameters */
  int64_t started_ns;
};

static void make_run(const char *db, const struct run_spec *spec)
{
  char err[256];
  tb_store *s = NULL;
  assert_int_equal(tb_store_open(&s, db, err, sizeof err), TB_OK);
  tb_VehicleParams v = {.mass_kg = 30000.0,
                        .sprocket_radius_m = RADIUS,
                        .equivalent_inertia_kgm2 = J_E,
                        .slip_ratio = SLIP,
                        .left_share = 0.5};
  snprintf(v.vehicle_id, sizeof v.vehicle_id, spec->params ? "tracked-30t" : "none");
  if (spec->params)
    assert_int_equal(tb_store_add_vehicle(s, &v, 1), TB_OK);
  tb_RunControl rc = {
      .command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = spec->started_ns};
  snprintf(rc.run_id, sizeof rc.run_id, "%s", spec->run_id);
  snprintf(rc.scenario, sizeof rc.scenario, "synthetic");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "%s", v.vehicle_id);
  assert_int_equal(tb_store_add_run_control(s, &rc, 2), TB_OK);
  static tb_StationSample buf[128];
  const uint64_t n = (uint64_t)(spec->duration_s * spec->rate_hz) + 1;
  const int64_t period_ns = (int64_t)llround(1e9 / spec->rate_hz);
  assert_int_equal(tb_store_begin(s), TB_OK);
  for (int side = 0; side < spec->sides; side++) {
    tb_StationSampleBatch b = {.side = (tb_Side)side};
    snprintf(b.run_id, sizeof b.run_id, "%s", spec->run_id);
    b.samples._buffer = buf;
    uint32_t k = 0;
    for (uint64_t seq = 0; seq < n; seq++) {
      if (side == 0 && seq >= spec->drop_from && seq < spec->drop_to)
        continue;
      tb_StationSample *x = &buf[k++];
      memset(x, 0, sizeof *x);
      x->seq = seq;
      /* the stations' monotonic clocks differ; times count from each one's run start */
      x->t_mono_ns = (side ? 777000000000LL : 1000000000LL) + (int64_t)seq * period_ns;
      x->t_real_ns = spec->started_ns + (int64_t)seq * period_ns;
      spec->gen((double)seq * (double)period_ns * 1e-9, side, x);
      if (k == 128 || seq + 1 == n) {
        b.samples._length = b.samples._maximum = k;
        assert_int_equal(tb_store_add_samples(s, &b, NULL), TB_OK);
        k = 0;
      }
    }
  }
  if (spec->drop_to > spec->drop_from)
    assert_int_equal(
        tb_store_add_gap(s, spec->run_id, tb_SIDE_LEFT, spec->drop_from, spec->drop_to - 1, 3),
        TB_OK);
  assert_int_equal(tb_store_commit(s), TB_OK);
  tb_store_close(&s);
}

/* ---- the load test: §5.2 ------------------------------------------------------------ */

/* α of the paper's J α = 1724.03 Nm (printed as 0.63 rad/s²) */
#define ALPHA (1724.03 / J_E)

/* flat at 10 rad/s for 2 s, α for 6 s, flat for 2 s; road 4204 Nm in all; during the ramp
 * the sprockets measure 5957.2 Nm in all (the paper's), 60/40 between the sides */
static void gen_load(double t, int side, tb_StationSample *x)
{
  double ramp = fmin(fmax(t - 2.0, 0.0), 6.0);
  double share = side ? 0.4 : 0.6;
  x->speed_meas_rad_s = x->target_speed_rad_s = 10.0 + ALPHA * ramp;
  x->target_accel_rad_s2 = (t > 2.0 && t < 8.0) ? ALPHA : 0.0;
  x->road_torque_nm = 0.5 * 4204.0;
  x->torque_meas_nm = (t > 2.0 && t < 8.0) ? share * 5957.2 : 0.5 * 4204.0;
  x->distance_m = 10.0 * t;
}

/* The §5.2 load run "load-1" in db (each case makes its own: ctest runs one case a process). */
static void make_load_run(const char *db)
{
  make_run(db, &(struct run_spec){.run_id = "load-1",
                                  .rate_hz = 1000,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
}

static void test_load_test(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/load.db", dir);
  make_load_run(db);
  assert_int_equal(run("--db %s --run load-1 --analysis load_test --json", db), 0);
  assert_json(true);
  /* T_th = 2723.6 α + 4204 = 5928.03 Nm, measured 5957.2 Nm (§5.2): exact data, so only
   * rounding in the LSQ and the means: 1e-6 */
  assert_true(fabs(json_number("\"load_test\"", "theoretical_torque_nm") - 5928.03) < 1e-6);
  assert_true(fabs(json_number("\"load_test\"", "measured_torque_nm") - 5957.2) < 1e-6);
  assert_true(fabs(json_number("\"load_test\"", "deviation") - 29.17 / 5928.03) < 1e-9);
  assert_true(fabs(json_number("\"load_test\"", "accel_rad_s2") - ALPHA) < 1e-9);
  assert_true(fabs(json_number("\"load_test\"", "accel_lsq_rad_s2") - ALPHA) < 1e-9);
  /* the detected window is the steady part of the ramp: inside 2..8 s, cut by at most
   * half the 0.2 s fit window at each end */
  double t0 = json_number("\"load_test\"", "t0_s"), t1 = json_number("\"load_test\"", "t1_s");
  assert_true(t0 >= 2.0 && t0 <= 2.1 + 1e-9 && t1 <= 8.0 && t1 >= 7.9 - 1e-9);
  /* per side: the left measures 60 % of 5957.2 against half of J_e and road: (0.6·5957.2 −
   * 2964.015) / 2964.015 */
  double left_dev = json_number("\"sides\": {\"left\"", "deviation");
  assert_true(fabs(left_dev - fabs(0.6 * 5957.2 - 2964.015) / 2964.015) < 1e-9);
  assert_non_null(strstr(out, "\"pass\": true}\n"));

  /* a tighter limit fails (0.49 % > 0.4 %); an explicit window gives the same numbers */
  assert_int_equal(run("--db %s --analysis load_test --max-load-error-pct 0.4", db), 1);
  assert_non_null(strstr(out, "Theoretical torque/Nm"));
  assert_non_null(strstr(out, "5928.03"));
  assert_non_null(strstr(out, "0.49%"));
  assert_non_null(strstr(out, "LSQ slope 0.6330 rad/s²"));
  assert_non_null(strstr(out, "FAIL"));
  assert_int_equal(run("--db %s --analysis load_test --load-window 3:7 --json", db), 0);
  assert_json(true);
  assert_true(fabs(json_number("\"load_test\"", "deviation") - 29.17 / 5928.03) < 1e-9);

  /* bad input: a window outside the run, an unknown run */
  assert_int_equal(run("--db %s --analysis load_test --load-window 30:40", db), 2);
  assert_non_null(strstr(out, "--load-window 30:40 s: fewer than 2 samples (the run covers"));
  assert_int_equal(run("--db %s --run nope", db), 2);
  assert_non_null(strstr(out, "run 'nope' has no samples"));
}

/* Deterministic uniform noise in [-1, 1] from a sample's time and side (the generators
 * keep no state): a 64-bit mix of the sample number. */
static double hash_noise(double t, int side, int channel)
{
  const uint64_t k1 = 0x9E3779B97F4A7C15u, k2 = 0xD1B54A32D192ED03u;
  uint64_t n = (uint64_t)llround(t * 1e6), c = (uint64_t)(side * 2 + channel + 1);
  uint64_t x = (n * k1) ^ (c * k2);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9u;
  x ^= x >> 29;
  return (double)(x >> 11) / (double)(UINT64_C(1) << 52) - 1.0;
}

/* The §5.2 run with encoder noise of ±0.005 rad/s and torque-meter noise of ±50 Nm. */
static void gen_load_noisy(double t, int side, tb_StationSample *x)
{
  gen_load(t, side, x);
  x->speed_meas_rad_s += 0.005 * hash_noise(t, side, 0);
  x->torque_meas_nm += 50.0 * hash_noise(t, side, 1);
}

static void test_load_test_noisy(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/noisy.db", dir);
  make_run(db, &(struct run_spec){.run_id = "noisy-1",
                                  .rate_hz = 1000,
                                  .duration_s = 10,
                                  .gen = gen_load_noisy,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --analysis load_test --json", db), 0);
  assert_json(true);
  /* the steady window is still found inside the ramp (noise on the 0.2 s slope:
   * 0.0029·sqrt(12/(1000·0.2³)) = 0.0035 rad/s², well inside the 5 % = 0.032 band) */
  double t0 = json_number("\"load_test\"", "t0_s"), t1 = json_number("\"load_test\"", "t1_s");
  assert_true(t0 >= 2.0 && t0 <= 2.3 && t1 <= 8.0 && t1 >= 7.7);
  /* α over ~5.7 s (Δω/Δt between edge fits over 285 samples each): σ = 2·√2·0.0029 /
   * (√285·5.7) = 8.5e-5 rad/s², 4e-4 is > 4σ (the LSQ slope: 0.0029·sqrt(12/(5700·5.7²)) =
   * 2.3e-5, 1e-4); the deviation: α's σ × J_e = 0.23 Nm and the summed torque's mean,
   * σ = 41/sqrt(5700) = 0.54 Nm, together 0.59 Nm of 5928 Nm = 1e-4: 4e-4 is 4σ */
  assert_true(fabs(json_number("\"load_test\"", "accel_rad_s2") - ALPHA) < 4e-4);
  assert_true(fabs(json_number("\"load_test\"", "accel_lsq_rad_s2") - ALPHA) < 1e-4);
  assert_true(fabs(json_number("\"load_test\"", "deviation") - 29.17 / 5928.03) < 4e-4);
  /* the noise is there: the vehicle speed averages two sides' uniform ±0.005 rad/s, so
   * the tracking RMS is 0.00289/√2 = 0.00204 rad/s (10 000 samples: ±2 %) */
  double rms = json_number("\"tracking\"", "rms_rad_s");
  assert_true(rms > 0.0019 && rms < 0.0022);
  /* what that noise does to the measured acceleration of the response test: the ±5 ms
   * LSQ slope (11 samples, Σ(x − x̄)² = 110 ms²) of noise 0.00204 rad/s has σ = 0.00204 /
   * sqrt(110e-6) = 0.195 rad/s², far above 1 % of α = 0.633; ±10 % (about 3σ of the
   * estimate from ~900 independent windows) */
  (void)run("--db %s --analysis response_time --json", db);
  assert_json_object();
  double arms = json_number("\"continuous\"", "accel_error_rms_rad_s2");
  assert_true(fabs(arms - 0.195) < 0.0195);
}

/* ---- acceleration bands: Table 2 rows 1 and 2 --------------------------------------- */

static double band_speed_kmh(double t)
{
  /* row 1: 3.32 → 9.08 km/h in 5.15 s from 2 s; hold; down to 4.65 at 12 s; hold;
   * row 2: 4.65 → 13.52 km/h in 5.93 s from 16 s; hold to 25 s */
  if (t < 2.0)
    return 3.32;
  if (t < 7.15)
    return 3.32 + (9.08 - 3.32) * (t - 2.0) / 5.15;
  if (t < 10.0)
    return 9.08;
  if (t < 12.0)
    return 9.08 + (4.65 - 9.08) * (t - 10.0) / 2.0;
  if (t < 16.0)
    return 4.65;
  if (t < 21.93)
    return 4.65 + (13.52 - 4.65) * (t - 16.0) / 5.93;
  return 13.52;
}

static void gen_bands(double t, int side, tb_StationSample *x)
{
  (void)side;
  x->speed_meas_rad_s = x->target_speed_rad_s = band_speed_kmh(t) / KMH;
  x->road_torque_nm = 1000.0;
  x->torque_meas_nm = 1000.0;
}

static void test_acceleration_bands(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/bands.db", dir);
  make_run(db, &(struct run_spec){.run_id = "bands-1",
                                  .rate_hz = 500,
                                  .duration_s = 25,
                                  .gen = gen_bands,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --analysis acceleration_bands --json", db), 0);
  assert_json(true);
  /* two rows, each within the detector's 2 ms corner error of the ramps (2 ms of ramp is
   * < 0.004 km/h, so 0.01 km/h; times 0.005 s; averages 0.5 %) */
  assert_null(strstr(out, "\"number\": 3"));
  assert_true(fabs(json_number("\"number\": 1", "min_speed_kmh") - 3.32) < 0.01);
  assert_true(fabs(json_number("\"number\": 1", "max_speed_kmh") - 9.08) < 0.01);
  assert_true(fabs(json_number("\"number\": 1", "accel_time_s") - 5.15) < 0.005);
  double a1 = (9.08 - 3.32) / 3.6 / 5.15;
  assert_true(fabs(json_number("\"number\": 1", "avg_accel_m_s2") - a1) < 0.005 * a1);
  assert_true(fabs(json_number("\"number\": 2", "min_speed_kmh") - 4.65) < 0.01);
  assert_true(fabs(json_number("\"number\": 2", "max_speed_kmh") - 13.52) < 0.01);
  assert_true(fabs(json_number("\"number\": 2", "accel_time_s") - 5.93) < 0.005);
  /* bands by speed, with Table 2's time as expected: 5.15 s passes, a wrong 6 s fails */
  assert_int_equal(run("--db %s --analysis acceleration_bands --band-speed 3.4:9.0 --json", db), 0);
  assert_json(true);
  double t = (9.0 - 3.4) / (9.08 - 3.32) * 5.15; /* part of the ramp between the speeds */
  assert_true(fabs(json_number("\"number\": 1", "accel_time_s") - t) < 2.0 / 500 + 1e-9);
  assert_int_equal(run("--db %s --analysis acceleration_bands --band-speed 20:30", db), 1);
  assert_non_null(strstr(out, "never rises from 20 to 30 km/h"));
  /* the text table is the paper's */
  assert_int_equal(run("--db %s --analysis acceleration_bands", db), 0);
  assert_non_null(strstr(out, "Minimum Speed (km/h)"));
  assert_non_null(strstr(out, "Average Acceleration (m/s²)"));
}

/* ---- slope test: §5.3 --------------------------------------------------------------- */

static double grade_at(double t)
{
  return t < 2.0 ? 0.0 : t < 6.0 ? 0.10 : t < 10.0 ? 0.20 : 0.0;
}

static void gen_slope(double t, int side, tb_StationSample *x)
{
  (void)side;
  x->speed_meas_rad_s = x->target_speed_rad_s = 5.0;
  x->grade_rad = x->inclination_rad = grade_at(t);
  /* road 6000 + 27640·grade per side; the load is 0.39 % above it everywhere */
  x->road_torque_nm = 6000.0 + 27640.0 * x->grade_rad;
  x->torque_meas_nm = x->road_torque_nm * (1.0 + 45.0 / 11528.0);
  x->distance_m = 1.5 * t;
}

static void test_slope_test(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/slope.db", dir);
  make_run(db, &(struct run_spec){.run_id = "slope-1",
                                  .rate_hz = 1000,
                                  .duration_s = 12,
                                  .gen = gen_slope,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --analysis slope_test --json", db), 0);
  assert_json(true);
  /* two areas of constant grade, 2.5..5.5 s and 6.5..9.5 s (0.5 s trimmed): mean road
   * torque 2·(6000 + 27640·0.15) = 20292 Nm in all; the error is the constant 45/11528 */
  assert_non_null(strstr(out, "\"areas\": [{"));
  assert_true(fabs(json_number("\"areas\"", "t0_s") - 2.5) < 1e-9);
  assert_true(fabs(json_number("\"areas\"", "t1_s") - 5.5) <= 1e-3 + 1e-9); /* last sample */
  assert_true(fabs(json_number("], \"road_torque_nm\"", "duration_s") - 6.0) <= 2e-3 + 1e-9);
  const char *tail = strstr(out, "], \"road_torque_nm\"");
  assert_non_null(tail);
  assert_true(fabs(strtod(tail + strlen("], \"road_torque_nm\": "), NULL) - 20292.0) < 1e-6);
  assert_true(fabs(json_number("], \"road_torque_nm\"", "deviation") - 45.0 / 11528.0) < 1e-9);
  /* by distance: 3.75..7.5 m is 2.5..5 s, all at grade 0.1: 2·(6000 + 2764) */
  assert_int_equal(run("--db %s --analysis slope_test --slope-distance 3.75:7.5 --json", db), 0);
  assert_json(true);
  assert_true(fabs(json_number("\"areas\"", "road_torque_nm") - 2.0 * (6000.0 + 2764.0)) < 1e-6);
  assert_int_equal(run("--db %s --analysis slope_test --slope-distance 100:200", db), 2);
  assert_non_null(strstr(out, "slope-test area 100:200 m (--slope-distance or the scenario): not "
                              "covered (the run covers 0.0..18.0 m)"));
}

/* ---- gear shifts and response time --------------------------------------------------- */

#define SHIFT_T  3.0
#define SHIFT_E  1.8 /* km/h */
#define SHIFT_TC 0.2 /* s */

static void gen_shift(double t, int side, tb_StationSample *x)
{
  (void)side;
  double tgt = 20.0 + 1.0 * t; /* km/h */
  double e = t >= SHIFT_T ? SHIFT_E * exp(-(t - SHIFT_T) / SHIFT_TC) : 0.0;
  x->target_speed_rad_s = tgt / KMH;
  x->speed_meas_rad_s = (tgt - e) / KMH;
  /* the power is released for 0.2 s: the target decelerates */
  x->target_accel_rad_s2 = (t >= SHIFT_T && t < SHIFT_T + 0.2) ? -1.0 : 1.0 / 3.6 / (KMH / 3.6);
  x->road_torque_nm = x->torque_meas_nm = 500.0;
}

static void test_gear_shift(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/shift.db", dir);
  make_run(db, &(struct run_spec){.run_id = "shift-1",
                                  .rate_hz = 1000,
                                  .duration_s = 8,
                                  .gen = gen_shift,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --analysis gear_shift --json --shift-tol-kmh 0.1", db), 0);
  assert_json(true);
  /* one shift detected at 3 s (within a sample); max error E; converged within 0.1 km/h
   * τ ln(E / 0.1) after it, to a 1 ms sample */
  assert_true(fabs(json_number("\"shifts\"", "t_shift_s") - SHIFT_T) <= 1e-3 + 1e-9);
  assert_true(fabs(json_number("\"shifts\"", "max_error_kmh") - SHIFT_E) < 1e-6);
  assert_true(fabs(json_number("\"shifts\"", "converge_time_s") - SHIFT_TC * log(SHIFT_E / 0.1)) <=
              2e-3);
  assert_int_equal(run("--db %s --analysis gear_shift --max-shift-error-kmh 1.5", db), 1);
  assert_int_equal(run("--db %s --analysis gear_shift --shift 3:4 --max-shift-settle-s 0.2", db),
                   1);
  assert_non_null(strstr(out, "Gear shifts"));
}

/* ---- sampling, latest run, missing parameters, plots -------------------------------- */

static void test_sampling_gap_fails(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/gap.db", dir);
  make_run(db, &(struct run_spec){.run_id = "gap-1",
                                  .rate_hz = 1000,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10,
                                  .drop_from = 4000,
                                  .drop_to = 4010});
  assert_int_equal(run("--db %s --analysis load_test --json --rate-hz 1000", db), 1);
  assert_json(false);
  assert_true(json_number("\"left\": {\"count\"", "seq_missing") == 10.0);
  assert_true(json_number("\"left\": {\"count\"", "gap_rows") == 1.0);
  assert_true(json_number("\"right\": {\"count\"", "seq_missing") == 0.0);
  assert_non_null(strstr(out, "\"pass\": false}\n"));
  /* the load test itself still passes on the cycles present on both sides */
  assert_non_null(strstr(out, "\"load_test\": {\"status\": \"evaluated\", \"pass\": true"));
}

static void test_latest_params_and_one_side(void **state)
{
  (void)state;
  char db[128];
  snprintf(db, sizeof db, "%s/multi.db", dir);
  make_run(db, &(struct run_spec){.run_id = "old",
                                  .rate_hz = 200,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  make_run(db, &(struct run_spec){.run_id = "new",
                                  .rate_hz = 200,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 1,
                                  .params = false,
                                  .started_ns = 100000000000LL});
  /* the newest run has no parameters: bad input until they are given */
  assert_int_equal(run("--db %s --latest --analysis load_test", db), 2);
  assert_non_null(strstr(out, "run 'new' has no recorded vehicle parameters"));
  /* one side only: the vehicle totals are the left's, with its share 0.5 of J_e */
  assert_int_equal(run("--db %s --analysis load_test --inertia-kgm2 2723.6 --json", db), 1);
  assert_json(false);
  assert_non_null(strstr(out, "\"run_id\": \"new\""));
  assert_non_null(strstr(out, "only the left side is recorded"));
  assert_true(fabs(json_number("\"load_test\"", "inertia_kgm2") - 0.5 * J_E) < 1e-9);
  assert_true(fabs(json_number("\"load_test\"", "theoretical_torque_nm") - 0.5 * 5928.03) < 1e-6);
  /* the left measures 60 % of 5957.2 against half of 5928.03: 20.6 % off, a failure */
  assert_true(json_number("\"load_test\"", "deviation") > 0.2);
  assert_int_equal(run("--db %s --run old --analysis load_test", db), 0);
  /* the list: oldest first, with the sample counts per side */
  assert_int_equal(run("--db %s --list", db), 0);
  const char *o1 = strstr(out, "old "), *o2 = strstr(out, "new ");
  assert_true(o1 && o2 && o1 < o2);
  assert_int_equal(run("--db %s --list --json", db), 0);
  assert_non_null(strstr(out, "{\"run_id\": \"new\", \"scenario\": \"synthetic\""));
  assert_non_null(strstr(out, "\"samples_left\": 2001, \"samples_right\": 0}"));
  assert_int_equal(run("--db %s --run old --latest", db), 2);
}

static void test_plots(void **state)
{
  (void)state;
  char db[128], png[192];
  snprintf(db, sizeof db, "%s/load.db", dir);
  make_load_run(db);
  assert_int_equal(
      run("--db %s --run load-1 --analysis load_test,response_time --out %s/plots", db, dir), 0);
  static const char *const names[] = {"speed.png", "torque.png", "tracking_error.png", "grade.png"};
  for (size_t i = 0; i < 4; i++) {
    snprintf(png, sizeof png, "%s/plots/%s", dir, names[i]);
    FILE *f = fopen(png, "rb");
    assert_non_null(f);
    unsigned char magic[8] = {0};
    assert_int_equal(fread(magic, 1, 8, f), 8);
    fclose(f);
    assert_memory_equal(magic, "\x89PNG\r\n\x1a\n", 8);
  }
  snprintf(png, sizeof png, "%s/plots/report.gp", dir);
  struct stat st;
  assert_int_equal(stat(png, &st), 0);
  /* a folder that cannot be made (below a file), a quote in its name: bad input */
  assert_int_equal(run("--db %s --analysis load_test --out %s/load.db/plots", db, dir), 2);
  assert_non_null(strstr(out, "tb-report: plots: --out"));
  assert_non_null(strstr(out, "Not a directory"));
  assert_int_equal(run("--db %s --analysis load_test --out \"%s/it's\"", db, dir), 2);
  assert_non_null(strstr(out, "quotes and newlines are not allowed"));
}

/* ---- response time: §4.4 ------------------------------------------------------------ */

/* Continuous test: α_t steps every 0.2 s through these levels; the measured acceleration
 * follows with a first-order lag τc, the speed is its exact integral. */
static const double resp_lv[] = {1.0, 1.5, 0.8, 1.2, 2.0, 0.6, 1.1, 1.6};
#define RESP_NL  (sizeof resp_lv / sizeof resp_lv[0])
#define RESP_TC  0.01
#define RESP_SEG 0.2
static double resp_a0[RESP_NL], resp_w0[RESP_NL]; /* α_r and ω at each segment start */

static void resp_init(void)
{
  double a = resp_lv[0], w = 5.0;
  for (size_t k = 0; k < RESP_NL; k++) {
    resp_a0[k] = a;
    resp_w0[k] = w;
    double L = resp_lv[k], e = exp(-RESP_SEG / RESP_TC);
    w += L * RESP_SEG + (a - L) * RESP_TC * (1.0 - e);
    a = L + (a - L) * e;
  }
}

static void gen_resp(double t, int side, tb_StationSample *x)
{
  (void)side;
  size_t k = (size_t)(t / RESP_SEG + 1e-9);
  if (k >= RESP_NL)
    k = RESP_NL - 1;
  double L = resp_lv[k], u = t - RESP_SEG * (double)k;
  x->speed_meas_rad_s = resp_w0[k] + L * u + (resp_a0[k] - L) * RESP_TC * (1.0 - exp(-u / RESP_TC));
  x->target_accel_rad_s2 = L;
  x->target_speed_rad_s = x->speed_meas_rad_s;
  x->road_torque_nm = x->torque_meas_nm = 100.0;
}

/* Step test: the target speed jumps by 10 r/min at 1 s; the measured acceleration rises
 * to A after a 2 ms dead time with a time constant τ. */
#define STEP_T    1.0
#define STEP_A    0.8
#define STEP_DEAD 0.002
#define STEP_TAU  0.02

static void gen_step(double t, int side, tb_StationSample *x)
{
  (void)side;
  double u = t - STEP_T - STEP_DEAD;
  x->speed_meas_rad_s = 3.0 + (u > 0 ? STEP_A * (u - STEP_TAU * (1.0 - exp(-u / STEP_TAU))) : 0);
  x->target_speed_rad_s = 3.0 + (t >= STEP_T - 1e-9 ? 10.0 * 2.0 * M_PI / 60.0 : 0.0);
  x->road_torque_nm = x->torque_meas_nm = 100.0;
}

static void test_response_time(void **state)
{
  (void)state;
  char db[128];
  resp_init();
  snprintf(db, sizeof db, "%s/resp.db", dir);
  make_run(db, &(struct run_spec){.run_id = "resp-1",
                                  .rate_hz = 10000,
                                  .duration_s = 1.6,
                                  .gen = gen_resp,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  /* a ±1 ms differentiator: on this data it is within ~1e-3 rad/s² of α_r near the 1 %
   * crossings, which moves them by < 1 ms; 1.5 ms is allowed */
  assert_int_equal(run("--db %s --analysis response_time --resp-fit-window-s 0.002 --json", db), 0);
  assert_json(true);
  double sum = 0.0, mx = 0.0;
  for (size_t k = 1; k < RESP_NL; k++) {
    double d = resp_lv[k] - resp_lv[k - 1];
    double a_start = resp_a0[k]; /* the lag has not quite reached the old level */
    double dd = resp_lv[k] - a_start;
    double x = RESP_TC * log((dd > 0 ? 1.01 : 0.99) * fabs(dd) / (0.01 * resp_lv[k]));
    (void)d;
    sum += x;
    mx = fmax(mx, x);
  }
  assert_true(json_number("\"continuous\"", "events") == (double)(RESP_NL - 1));
  assert_true(json_number("\"continuous\"", "unresolved") == 0.0);
  assert_true(fabs(json_number("\"continuous\"", "mean_s") - sum / (double)(RESP_NL - 1)) < 1.5e-3);
  assert_true(fabs(json_number("\"continuous\"", "max_s") - mx) < 1.5e-3);
  assert_non_null(strstr(out, "\"step\": null"));
  /* the slowest event (from 2.0 down to 0.6 rad/s², 54 ms) above a 30 ms limit fails */
  assert_int_equal(run("--db %s --analysis response_time --resp-fit-window-s 0.002 "
                       "--max-response-s 0.03",
                       db),
                   1);

  snprintf(db, sizeof db, "%s/step.db", dir);
  make_run(db, &(struct run_spec){.run_id = "step-1",
                                  .rate_hz = 10000,
                                  .duration_s = 2.5,
                                  .gen = gen_step,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --analysis response_time --resp-fit-window-s 0.002 --json", db), 0);
  assert_json(true);
  assert_true(fabs(json_number("\"step\"", "t_step_s") - STEP_T) <= 1e-4 + 1e-9);
  assert_true(fabs(json_number("\"step\"", "final_accel_rad_s2") - STEP_A) < 1e-6);
  /* 40 CFR 1066.245: within ±10 % of A from dead + τ ln 10 = 48.05 ms; it starts to move
   * (by 10 %) at dead + τ ln(1/0.9) = 4.1 ms. The ±1 ms window smooths the corner at the
   * dead time and the crossings sit at 0.1 ms samples: 1 ms */
  assert_true(fabs(json_number("\"step\"", "settle_s") - (STEP_DEAD + STEP_TAU * log(10.0))) <
              1e-3);
  assert_true(fabs(json_number("\"step\"", "respond_s") - (STEP_DEAD + STEP_TAU * log(1.0 / 0.9))) <
              1e-3);
  assert_int_equal(
      run("--db %s --analysis response_time --resp-fit-window-s 0.002 --max-settle-s 0.04", db), 1);
  assert_non_null(strstr(out, "40 CFR 1066.245"));
}

/* ---- a scenario's report: section ---------------------------------------------------- */

static void test_scenario(void **state)
{
  (void)state;
  char db[128], scn[128];
  snprintf(db, sizeof db, "%s/scn.db", dir);
  make_run(db, &(struct run_spec){.run_id = "paper-r1",
                                  .rate_hz = 1000,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  snprintf(scn, sizeof scn, "%s/load.yaml", dir);
  FILE *f = fopen(scn, "w");
  assert_non_null(f);
  const char *src = getenv("TB_SOURCE_DIR");
  assert_non_null(src);
  fprintf(f,
          "name: report-test\n"
          "vehicle: %s/deploy/vehicles/tracked-30t.yaml\n"
          "control_rate_hz: 1000\n"
          "profiles:\n  flat: {segments: [{length_m: 1000, grade_deg: 0}]}\n"
          "steps:\n"
          "  - {kind: configure, profile: flat}\n"
          "  - {kind: wait_ready, timeout_s: 10}\n"
          "  - {kind: run, name: load, mode: road_load, duration_s: 10}\n"
          "  - {kind: stop}\n"
          "report:\n"
          "  analysis: load_test\n"
          "  windows:\n"
          "    - {name: w, run: load, from_s: 3, to_s: 7, expected_torque_nm: 5928.03}\n"
          "  thresholds: {max_error_pct: 0.4}\n",
          src);
  fclose(f);
#ifdef TB_REPORT_HAVE_SCENARIO
  /* the window and the 0.4 % limit come from the scenario: 0.49 % fails; the command line
   * takes precedence over the scenario's threshold */
  assert_int_equal(run("--db %s --scenario %s --json", db, scn), 1);
  assert_json(false);
  assert_true(fabs(json_number("\"load_test\"", "t0_s") - 3.0) < 1e-12);
  assert_true(fabs(json_number("\"load_test\"", "t1_s") - 7.0) < 1e-12);
  assert_true(fabs(json_number("\"load_test\"", "max_deviation") - 0.004) < 1e-12);
  assert_true(fabs(json_number("\"load_test\"", "expected_torque_nm") - 5928.03) < 1e-9);
  assert_true(fabs(json_number("\"load_test\"", "deviation") - 29.17 / 5928.03) < 1e-9);
  assert_null(strstr(out, "\"slope_test\"")); /* only the scenario's analysis */
  assert_int_equal(run("--db %s --scenario %s --max-load-error-pct 1", db, scn), 0);
  /* a run of another run step has no window here */
  make_run(db, &(struct run_spec){.run_id = "paper-r2",
                                  .rate_hz = 1000,
                                  .duration_s = 10,
                                  .gen = gen_load,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 20});
  assert_int_equal(run("--db %s --run paper-r2 --scenario %s", db, scn), 2);
  assert_non_null(strstr(out, "no report window belongs to run 'paper-r2'"));
  /* a broken scenario: its loader's message with file and line */
  f = fopen(scn, "a");
  assert_non_null(f);
  fprintf(f, "bogus: 1\n");
  fclose(f);
  assert_int_equal(run("--db %s --scenario %s", db, scn), 2);
  assert_non_null(strstr(out, "bogus"));

  /* the project's Table 2 scenario: run -r2 is its band-2 (4.65 → 13.52 km/h, 5.93 s
   * expected, 10 % allowed); the synthetic run has that ramp from 16 s, at the scenario's
   * 1 kHz (another rate would fail the sampling check against control_rate_hz) */
  char acc[1024];
  snprintf(acc, sizeof acc, "%s/deploy/scenarios/paper-5.4-acceleration.yaml", src);
  snprintf(db, sizeof db, "%s/acc.db", dir);
  make_run(db, &(struct run_spec){.run_id = "acc-r2",
                                  .rate_hz = 1000,
                                  .duration_s = 25,
                                  .gen = gen_bands,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  assert_int_equal(run("--db %s --scenario %s --json", db, acc), 0);
  assert_json(true);
  assert_true(fabs(json_number("\"number\": 1", "accel_time_s") - 5.93) < 2e-3 + 1e-9);
  assert_true(fabs(json_number("\"number\": 1", "expected_time_s") - 5.93) < 1e-12);
  assert_null(strstr(out, "\"number\": 2"));
  assert_true(fabs(json_number("\"acceleration_bands_result\"", "max_time_deviation") - 0.10) <
              1e-12);
#else
  assert_int_equal(run("--db %s --scenario %s", db, scn), 2);
  assert_non_null(strstr(out, "no tb_scenario library"));
#endif
}

/* ---- the vehicle model's own §5.3 run through tb-report ------------------------------ */

/* tb-vehicle simulate's CSV of the project's §5.3 profile and torque at 1 kHz: an ideal
 * bench, whose sprockets measure exactly the model's driving torque. */
#define SIM_MAX 200000
static struct sim_row {
  double t, d, grade, gamma, omega, alpha, torque, road;
} sim[SIM_MAX];
static size_t n_sim;

static void gen_sim(double t, int side, tb_StationSample *x)
{
  (void)side;
  size_t i = (size_t)llround(t * 1000.0);
  if (i >= n_sim)
    i = n_sim - 1;
  const struct sim_row *r = &sim[i];
  x->speed_meas_rad_s = x->target_speed_rad_s = r->omega;
  x->target_accel_rad_s2 = r->alpha;
  x->torque_meas_nm = 0.5 * r->torque; /* left_share 0.5 */
  x->road_torque_nm = 0.5 * r->road;
  x->distance_m = r->d;
  x->grade_rad = r->grade;
  x->inclination_rad = r->gamma;
}

static void test_vehicle_model_slope(void **state)
{
  (void)state;
  const char *src = getenv("TB_SOURCE_DIR");
  if (!vehprog || !vehprog[0] || access(vehprog, X_OK) != 0 || !src)
    skip(); /* needs tb-vehicle (services/vehicle) and the source tree */
  char csv[128], cmd[4096], line[512], db[128];
  snprintf(csv, sizeof csv, "%s/sim.csv", dir);
  snprintf(cmd, sizeof cmd,
           "'%s' simulate --vehicle '%s/deploy/vehicles/tracked-30t.yaml' --profile "
           "'%s/deploy/profiles/paper-5.3-slope.yaml' --torque "
           "'%s/deploy/profiles/torque-paper-5.3.yaml' --duration-s 180 --until-end --every 1 "
           "--output '%s'",
           vehprog, src, src, src, csv);
  assert_int_equal(system(cmd), 0);
  FILE *f = fopen(csv, "r");
  assert_non_null(f);
  assert_non_null(fgets(line, sizeof line, f)); /* header */
  n_sim = 0;
  while (n_sim < SIM_MAX && fgets(line, sizeof line, f)) {
    struct sim_row *r = &sim[n_sim];
    double v, slope, rolling, air;
    int rest;
    assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d", &r->t,
                            &r->d, &r->grade, &r->gamma, &r->omega, &v, &r->alpha, &r->torque,
                            &slope, &rolling, &air, &r->road, &rest),
                     13);
    n_sim++;
  }
  fclose(f);
  assert_true(n_sim > 50000); /* the 360 m road takes about 80 s */
  snprintf(db, sizeof db, "%s/sim.db", dir);
  make_run(db, &(struct run_spec){.run_id = "sim-r1",
                                  .rate_hz = 1000,
                                  .duration_s = (double)(n_sim - 1) / 1000.0,
                                  .gen = gen_sim,
                                  .sides = 2,
                                  .params = true,
                                  .started_ns = 10});
  /* the project's §5.3 scenario (its five areas by distance), with the model's J_e */
  assert_int_equal(run("--db %s --scenario %s/deploy/scenarios/paper-5.3-slope.yaml "
                       "--inertia-kgm2 2723.5897236744395 --json",
                       db, src),
                   0);
  assert_json(true);
  /* the same figures computed here from the CSV: in each area (first sample at or past
   * from_m to the last at or before to_m) the means of the road and driving torques,
   * weighted by the area's duration */
  static const double areas[5][2] = {{35, 50}, {60, 75}, {85, 100}, {110, 125}, {135, 150}};
  double sum_road = 0, sum_meas = 0, sum_t = 0;
  for (int a = 0; a < 5; a++) {
    size_t i0 = 0, i1 = 0;
    while (i0 < n_sim && sim[i0].d < areas[a][0])
      i0++;
    i1 = i0;
    while (i1 < n_sim && sim[i1].d <= areas[a][1])
      i1++;
    assert_true(i1 > i0 + 100);
    double road = 0, meas = 0;
    for (size_t i = i0; i < i1; i++)
      road += sim[i].road, meas += sim[i].torque;
    double dur = sim[i1 - 1].t - sim[i0].t;
    sum_road += road / (double)(i1 - i0) * dur;
    sum_meas += meas / (double)(i1 - i0) * dur;
    sum_t += dur;
  }
  const char *tail = strstr(out, "], \"road_torque_nm\": ");
  assert_non_null(tail);
  double road_nm = strtod(tail + strlen("], \"road_torque_nm\": "), NULL);
  /* same data, same sums: only rounding (the CSV has 3 decimals of a Nm, so 1e-9 relative) */
  assert_true(fabs(road_nm - sum_road / sum_t) < 1e-9 * fabs(road_nm));
  assert_true(fabs(json_number("], \"road_torque_nm\"", "measured_torque_nm") - sum_meas / sum_t) <
              1e-9 * fabs(road_nm));
  /* the paper's form: the project's torque profile holds 300 Nm above the road torque, so
   * the ideal bench is 1.26 % above the road torque alone */
  double dev = json_number("], \"road_torque_nm\"", "deviation");
  assert_true(fabs(dev - fabs(sum_meas - sum_road) / sum_road) < 1e-9);
  assert_true(json_number("], \"road_torque_nm\"", "deviation_inertia") < 5e-4);
  /* in every area the model's identity T_e = J_e α + T_road holds, so the error against
   * road + J α is the rounding of the CSV and the LSQ α against the mean α (the speed is
   * close to a parabola over 15 m): below 0.05 % */
  const char *p = strstr(out, "\"areas\": [");
  assert_non_null(p);
  for (int a = 0; a < 5; a++) {
    p = strstr(p, "\"deviation_inertia\": ");
    assert_non_null(p);
    p += strlen("\"deviation_inertia\": ");
    dev = strtod(p, NULL);
    if (!(dev < 5e-4)) {
      print_error("area %d: deviation_inertia %g\n", a + 1, dev);
      fail();
    }
  }
  /* without the scenario: the ten areas of constant grade and inclination, climbing and
   * descending; the driving torque ramps inside some of them, which the mean-α inertia
   * term follows: the total against T_road + J_e ᾱ stays below 0.05 % */
  assert_int_equal(
      run("--db %s --analysis slope_test --inertia-kgm2 2723.5897236744395 --json", db), 0);
  assert_json(true);
  assert_null(strstr(out, "\"t0_s\": 0")); /* nothing on the flat run-in */
  assert_true(json_number("], \"road_torque_nm\"", "deviation_inertia") < 5e-4);
  /* an ideal bench: α_r (±5 ms centred window) is α_t but near kinks of α_t, so every
   * resolved event takes at most the half window, and few events stay unresolved */
  assert_int_equal(run("--db %s --analysis response_time --json", db), 0);
  assert_json(true);
  assert_true(json_number("\"continuous\"", "events") > 500);
  assert_true(json_number("\"continuous\"", "max_s") <= 0.005 + 1e-9);
  assert_true(json_number("\"continuous\"", "unresolved") <=
              0.01 * json_number("\"continuous\"", "events"));
}

static void test_usage(void **state)
{
  (void)state;
  assert_int_equal(run("--help"), 0);
  assert_non_null(strstr(out, "--load-window T0:T1"));
  assert_int_equal(run("%s", ""), 2);
  assert_non_null(strstr(out, "--db FILE is required"));
  assert_int_equal(run("--db x --bogus"), 2);
  assert_int_equal(run("--db x --max-load-error-pct abc"), 2);
  assert_non_null(strstr(out, "--max-load-error-pct: 'abc' is not a number (allowed 0..100)"));
  assert_int_equal(run("--db x --slip 1.5"), 2);
  assert_non_null(strstr(out, "--slip: 1.5 is above 0.99 (allowed 0..0.99)"));
  assert_int_equal(run("--db x --load-window 5:3"), 2);
  assert_int_equal(run("--db x --analysis nope"), 2);
  assert_int_equal(run("--db %s/does-not-exist.db", dir), 2);
  assert_non_null(strstr(out, "cannot open"));
  /* a file that is not a recorder database */
  char path[128];
  snprintf(path, sizeof path, "%s/empty.db", dir);
  char err[128];
  (void)err;
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fclose(f);
  assert_int_equal(run("--db %s", path), 2);
  assert_non_null(strstr(out, "not a trackbench recorder database"));
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_tb_report PATH-OF-tb-report\n");
    return 2;
  }
  prog = argv[1];
  vehprog = argc > 2 ? argv[2] : NULL;
  snprintf(dir, sizeof dir, "/tmp/test_tb_report_XXXXXX");
  if (!mkdtemp(dir))
    return 2;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_usage),
      cmocka_unit_test(test_load_test),
      cmocka_unit_test(test_load_test_noisy),
      cmocka_unit_test(test_acceleration_bands),
      cmocka_unit_test(test_slope_test),
      cmocka_unit_test(test_gear_shift),
      cmocka_unit_test(test_sampling_gap_fails),
      cmocka_unit_test(test_latest_params_and_one_side),
      cmocka_unit_test(test_plots),
      cmocka_unit_test(test_response_time),
      cmocka_unit_test(test_scenario),
      cmocka_unit_test(test_vehicle_model_slope),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  if (getenv("TB_TEST_KEEP")) /* keep the databases to look at */
    fprintf(stderr, "test_tb_report: databases kept in %s\n", dir);
  else if (rc == 0) {
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
      fprintf(stderr, "could not remove %s\n", dir);
  }
  return rc;
}
