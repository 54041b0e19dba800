/* SPDX-License-Identifier: Apache-2.0 */
/* Runs the tb-vehicle program on the deploy files and on bad files; checks its output. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *prog; /* path of tb-vehicle, from argv[1] */
static const char *src;  /* source tree, from TB_SOURCE_DIR */
static char out[1 << 20];

/* Runs "prog ARGS" through the shell with stderr joined to stdout; returns the exit
 * status and leaves the output in out. */
static int run(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static int run(const char *fmt, ...)
{
  char args[2048], cmd[4096];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(args, sizeof(args), fmt, ap);
  va_end(ap);
  snprintf(cmd, sizeof(cmd), "cd '%s' && '%s' %s 2>&1", src, prog, args);
  FILE *p = popen(cmd, "r");
  assert_non_null(p);
  size_t n = fread(out, 1, sizeof(out) - 1, p);
  out[n] = '\0';
  int st = pclose(p);
  assert_true(WIFEXITED(st));
  return WEXITSTATUS(st);
}

/* A fresh file name /tmp/test_tb_vehicle_XXXXXX.yaml (unique, so that several builds can
 * run this test at once) with text written to it. */
static void temp_yaml(char path[64], const char *text)
{
  snprintf(path, 64, "/tmp/test_tb_vehicle_XXXXXX.yaml");
  int fd = mkstemps(path, 5);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

/* The number after "key": in a JSON text (our own flat output). */
static double json_number(const char *key)
{
  char pat[128];
  snprintf(pat, sizeof(pat), "\"%s\": ", key);
  const char *at = strstr(out, pat);
  if (!at) {
    print_error("no %s in: %s\n", key, out);
    fail();
  }
  return strtod(at + strlen(pat), NULL);
}

static void test_help(void **state)
{
  (void)state;
  assert_int_equal(run("--help"), 0);
  assert_non_null(strstr(out, "tb-vehicle inertia"));
  assert_non_null(strstr(out, "--torque-nm"));
  assert_int_equal(run("simulate --help"), 0);
  assert_int_equal(run("bogus"), 2);
  assert_non_null(strstr(out, "unknown command 'bogus'"));
  assert_int_equal(run("%s", ""), 2);
}

static void test_inertia_json(void **state)
{
  (void)state;
  assert_int_equal(run("inertia --json deploy/vehicles/tracked-30t.yaml"), 0);
  assert_true(out[0] == '{');
  /* The acceptance: within 0.5 % of the paper's 2723.6 kg·m². */
  double je = json_number("equivalent_inertia_kgm2");
  assert_true(fabs(je - 2723.6) <= 0.005 * 2723.6);
  assert_true(fabs(json_number("body") - 2220.186128) < 1e-6); /* 27200 kg × 0.2857² */
  /* With slip the hull share falls by (1-δ)² and the lower run appears. */
  assert_int_equal(run("inertia --json --slip 0.2 deploy/vehicles/tracked-30t.yaml"), 0);
  assert_true(fabs(json_number("body") - 2220.186128 * 0.64) < 1e-6);
  assert_true(json_number("track_lower") > 0.0);
  assert_int_equal(run("inertia deploy/vehicles/tracked-30t.yaml"), 0);
  assert_non_null(strstr(out, "J_e"));
  assert_int_equal(run("inertia --slip 2 deploy/vehicles/tracked-30t.yaml"), 2);
  assert_non_null(strstr(out, "--slip: '2' is not a number in 0..0.99"));
}

static void test_simulate_paper_profile(void **state)
{
  (void)state;
  char csv[] = "/tmp/test_tb_vehicle_XXXXXX";
  int fd = mkstemp(csv);
  assert_true(fd >= 0);
  close(fd);
  assert_int_equal(run("simulate --json --until-end --duration-s 200 "
                       "--vehicle deploy/vehicles/tracked-30t.yaml "
                       "--profile deploy/profiles/paper-5.3-slope.yaml "
                       "--torque deploy/profiles/torque-paper-5.3.yaml --output %s",
                       csv),
                   0);
  /* The example torque drives the vehicle over the whole 360 m profile. */
  assert_true(json_number("distance_m") >= 360.0);
  assert_true(fabs(json_number("gamma_max_rad") - 20 * M_PI / 180) < 1e-9);
  assert_true(fabs(json_number("gamma_min_rad") + 20 * M_PI / 180) < 1e-9);
  assert_true(json_number("tips") == 2.0); /* the two crests of the plateau */
  FILE *f = fopen(csv, "r");
  assert_non_null(f);
  char line[512];
  assert_non_null(fgets(line, sizeof(line), f));
  assert_string_equal(line, "time_s,distance_m,grade_rad,gamma_rad,omega_rad_s,speed_m_s,"
                            "alpha_rad_s2,torque_nm,slope_nm,rolling_nm,air_nm,road_torque_nm,"
                            "at_rest\n");
  int rows = 0;
  double t = 0, s = 0, g = 0, gam = 0, w = 0, v = 0, a = 0, tq = 0, ts = 0, tf = 0, tw = 0,
         road = 0;
  int rest = 0;
  while (fgets(line, sizeof(line), f)) {
    assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d", &t, &s, &g,
                            &gam, &w, &v, &a, &tq, &ts, &tf, &tw, &road, &rest),
                     13);
    /* Every row: the parts add up (to the printed 3 decimals) and v = ω R (1-δ). */
    assert_true(fabs(ts + tf + tw - road) < 2e-3);
    assert_true(fabs(v - w * 0.2857) < 1e-8);
    rows++;
  }
  fclose(f);
  remove(csv);
  assert_true(rows > 1000);
}

static void test_simulate_constant_torque(void **state)
{
  (void)state;
  /* §5.2 on the flat: T_e = 5928.03 Nm from 5 rad/s for 10 s gives α = (5928.03 -
   * 4204.08)/2723.59 = 0.63297 rad/s², so ω = 11.3297 rad/s (1e-4: J_e of the file is
   * 2723.59, not 2723.6). */
  char flat[64], nodrag[64];
  temp_yaml(flat, "name: flat\nsegments:\n  - {length_m: 1000, grade_deg: 0}\n");
  /* The deploy vehicle without air drag (the analytic case has none). */
  char path[4096], text[8192];
  snprintf(path, sizeof(path), "%s/deploy/vehicles/tracked-30t.yaml", src);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  size_t n = fread(text, 1, sizeof(text) - 1, f);
  text[n] = '\0';
  fclose(f);
  char *drag = strstr(text, "drag_coefficient: 1.0");
  assert_non_null(drag);
  memcpy(drag, "drag_coefficient: 0.0", 21);
  temp_yaml(nodrag, text);
  assert_int_equal(run("simulate --json --vehicle %s --profile %s "
                       "--torque-nm 5928.03 --duration-s 10 --speed0-kmh %.17g",
                       nodrag, flat, 5.0 * 0.2857 * 3.6),
                   0);
  remove(nodrag);
  double alpha = (5928.03 - 0.2857 * 30000 * 9.81 * 0.05) / 2723.5897236744395;
  assert_true(fabs(json_number("omega_rad_s") - (5.0 + 10 * alpha)) < 1e-4);
  assert_true(fabs(json_number("final_road_torque_nm") - 4204.08) < 0.01);
  remove(flat);
}

/* steer: the hull file turns left with more torque on the right sprocket, on a radius of
 * tens of metres (test_veh_hull checks the radius against the analytic solution); a per-side
 * vehicle file is refused. */
static void test_steer(void **state)
{
  (void)state;
  char flat[64];
  temp_yaml(flat, "name: flat\nsegments:\n  - {length_m: 10000, grade_deg: 0}\n");
  assert_int_equal(run("steer --json --vehicle deploy/vehicles/tracked-30t-hull.yaml --profile "
                       "%s --torque-nm 6000 --split-nm 9000 --duration-s 40 --speed0-kmh 10",
                       flat),
                   0);
  double radius = json_number("turn_radius_m");
  assert_true(radius > 10.0 && radius < 200.0);
  assert_true(json_number("yaw_rate_rad_s") > 0.0);
  assert_true(json_number("omega_right_rad_s") > json_number("omega_left_rad_s"));
  assert_true(json_number("heading_rad") > 1.0);
  assert_int_equal(run("steer --vehicle deploy/vehicles/tracked-30t.yaml --profile %s "
                       "--torque-nm 6000",
                       flat),
                   2);
  assert_non_null(strstr(out, "steer needs model: hull"));
  remove(flat);
}

static void test_bad_files(void **state)
{
  (void)state;
  char bad[64], want[256];
  temp_yaml(bad, "name: bad\nsegments:\n  - {length_m: 10, grade_deg: 0}\n"
                 "  - {length_m: -5, grade_deg: 3}\n");
  assert_int_equal(run("simulate --vehicle deploy/vehicles/tracked-30t.yaml --profile %s "
                       "--torque-nm 1000",
                       bad),
                   2);
  snprintf(want, sizeof(want), "%s:4: segments[1].length_m: -5 is below 0.01 (allowed 0.01..1e+06)",
           bad);
  assert_non_null(strstr(out, want));
  remove(bad);
  /* A profile whose inner segment is shorter than the 4 m track contact. */
  temp_yaml(bad, "name: short\nsegments:\n  - {length_m: 10, grade_deg: 0}\n"
                 "  - {length_m: 2, grade_deg: 3}\n  - {length_m: 10, grade_deg: 0}\n");
  assert_int_equal(run("simulate --vehicle deploy/vehicles/tracked-30t.yaml --profile %s "
                       "--torque-nm 1000",
                       bad),
                   2);
  assert_non_null(strstr(out, "segments[1].length_m: 2 is below 4"));
  remove(bad);
  temp_yaml(bad, "name: v\nmass_kg: 30000\nsprocket_radius_m: 9\n");
  assert_int_equal(run("inertia %s", bad), 2);
  snprintf(want, sizeof(want), "%s:3: sprocket_radius_m: 9 is above 3 (allowed 0.05..3)", bad);
  assert_non_null(strstr(out, want));
  remove(bad);
  assert_int_equal(run("inertia /nonexistent/v.yaml"), 2);
  assert_non_null(strstr(out, "/nonexistent/v.yaml: cannot open"));
  assert_int_equal(run("simulate --vehicle deploy/vehicles/tracked-30t.yaml"), 2);
  assert_non_null(strstr(out, "--profile is required"));
  assert_int_equal(run("simulate --vehicle deploy/vehicles/tracked-30t.yaml --profile "
                       "deploy/profiles/paper-5.3-slope.yaml --torque-nm 1 --dt-s 0"),
                   2);
  assert_non_null(strstr(out, "--dt-s: '0' is not a number in 1e-05..1"));
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: %s PATH-TO-tb-vehicle\n", argv[0]);
    return 2;
  }
  prog = argv[1];
  src = getenv("TB_SOURCE_DIR");
  if (!src)
    src = ".";
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_help),
      cmocka_unit_test(test_inertia_json),
      cmocka_unit_test(test_simulate_paper_profile),
      cmocka_unit_test(test_simulate_constant_torque),
      cmocka_unit_test(test_steer),
      cmocka_unit_test(test_bad_files),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
