/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the bench file loader: every deploy/benches file, and each kind of bad input. */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "tb/plant_bench.h"

static void bench_path(char *buf, size_t len, const char *file)
{
  const char *src = getenv("TB_SOURCE_DIR");
  assert_non_null(src);
  snprintf(buf, len, "%s/deploy/benches/%s", src, file);
}

static void load_ok(const char *file, struct tb_plant_cfg *cfg, struct tb_plant_faults *f)
{
  char path[512], err[512] = "";
  bench_path(path, sizeof path, file);
  tb_plant_faults_clear(f);
  int ret = tb_plant_bench_load(path, cfg, f, err, sizeof err);
  if (ret != TB_OK)
    fail_msg("%s: %s", file, err);
}

/* Every file in deploy/benches loads, builds a plant and runs for 0.2 s. */
static void test_every_bench_file_runs(void **state)
{
  (void)state;
  char dir[512];
  bench_path(dir, sizeof dir, "");
  DIR *d = opendir(dir);
  assert_non_null(d);
  unsigned n = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".yaml") != 0)
      continue;
    struct tb_plant_cfg cfg;
    struct tb_plant_faults f;
    load_ok(e->d_name, &cfg, &f);
    tb_plant *p = NULL;
    char err[256] = "";
    assert_int_equal(tb_plant_create(&p, &cfg, &f, err, sizeof err), 0);
    struct tb_plant_inputs in = {.gear = 1, .drive_enabled = {true, true}};
    struct tb_plant_outputs out;
    for (int k = 0; k < 200; k++)
      assert_int_equal(tb_plant_step(p, 0.001, &in, &out), 0);
    tb_plant_destroy(&p);
    n++;
  }
  closedir(d);
  assert_true(n >= 6);
}

static void test_bench_values(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  struct tb_plant_faults f;
  load_ok("flywheel.yaml", &cfg, &f);
  assert_int_equal(cfg.rig, TB_PLANT_RIG_FLYWHEEL);
  assert_false(cfg.station[1].present);
  /* Paper §4.1: 400 kg m^2 at 1:2.36 is 2227.84 (printed to 0.01). */
  assert_true(fabs(tb_plant_load_inertia_kgm2(&cfg) - 2227.84) < 0.01);
  assert_true(cfg.station[0].bench_inertia_kgm2 == 507.0);
  assert_true(cfg.station[0].bench_friction.viscous_nms_rad == 24.0);
  assert_true(cfg.station[0].motor_a2_s2 == 0.000743 && cfg.station[0].motor_a1_s == 0.00726);
  assert_true(cfg.station[0].torque_meter.lsb == 0.5);

  load_ok("basic-inertia.yaml", &cfg, &f);
  assert_int_equal(cfg.rig, TB_PLANT_RIG_BACK_TO_BACK);
  assert_false(cfg.station[1].powered);
  assert_true(cfg.station[0].powered);
  assert_true(cfg.station[1].bench_inertia_kgm2 == 523.96);
  assert_true(cfg.station[1].torque_meter.noise_sd == 2.0); /* from "both" */

  load_ok("vehicle.yaml", &cfg, &f);
  assert_int_equal(cfg.rig, TB_PLANT_RIG_VEHICLE);
  assert_int_equal(cfg.vehicle.n_gears, 6);
  assert_true(cfg.vehicle.gear_ratio[5] == 0.6);
  assert_int_equal(cfg.vehicle.full_load_nm.n, 7);
  assert_true(cfg.vehicle.full_load_nm.y[4] == 2400.0);
  assert_true(cfg.station[1].thermal.capacity_j_k == 2.0e5);
  assert_int_equal(cfg.solver, TB_PLANT_SOLVER_DIRK); /* the default */
  const char *bdf = "rig: flywheel\nsolver: bdf\n";
  char err[256] = "";
  assert_int_equal(tb_plant_bench_parse("bdf.yaml", bdf, strlen(bdf), &cfg, &f, err, sizeof err),
                   TB_OK);
  assert_int_equal(cfg.solver, TB_PLANT_SOLVER_BDF);
  assert_string_equal(tb_plant_solver_name(cfg.solver), "bdf");

  load_ok("vehicle-random-torque.yaml", &cfg, &f);
  assert_int_equal(cfg.vehicle.drive, TB_PLANT_DRIVE_TORQUE);
  assert_int_equal(cfg.vehicle.source[1].kind, TB_PLANT_SOURCE_BANDRAND);
  assert_int_equal(cfg.vehicle.source[1].bandrand.seed, 12);

  load_ok("vehicle-faults.yaml", &cfg, &f);
  assert_int_equal(f.n, 8);
  assert_int_equal(f.item[6].kind, TB_PLANT_FAULT_DRIVE_FAULT);
  assert_int_equal(f.item[6].emcy_code, 0x2310);
  assert_int_equal(cfg.seed, 7);
}

static void expect_bad(const char *text, const char *needle)
{
  struct tb_plant_cfg cfg;
  struct tb_plant_faults f = {0};
  char err[512] = "";
  int ret = tb_plant_bench_parse("bad.yaml", text, strlen(text), &cfg, &f, err, sizeof err);
  assert_true(ret < 0);
  if (strstr(err, needle) == NULL)
    fail_msg("message '%s' lacks '%s'", err, needle);
}

static void test_bench_errors(void **state)
{
  (void)state;
  expect_bad("seed: 1\n", "bad.yaml:1: rig: missing");
  expect_bad("rig: wheel\n", "bad.yaml:1: rig: 'wheel' is not one of");
  expect_bad("rig: flywheel\ncolour: red\n", "bad.yaml:2: colour: unknown key");
  expect_bad("rig: flywheel\nstations:\n  left:\n    bench: {inertia_kgm2: -3}\n",
             "bad.yaml:4: stations.left.bench.inertia_kgm2: -3 is below");
  expect_bad("rig: flywheel\nflywheel: {plate_inertia_kgm2: 2000}\n",
             "bad.yaml:2: flywheel.plate_inertia_kgm2: 2000 is above 1000");
  expect_bad("rig: flywheel\nstations:\n  right: {present: true}\n",
             "station.right.present: true: the flywheel rig has one station");
  expect_bad("rig: vehicle\nfaults:\n  - t=1:bus-off\n  - t=x:bus-off\n",
             "bad.yaml:4: faults[1]: t: 'x': not a number");
  expect_bad("rig: vehicle\nvehicle:\n  gearbox: {ratios: [3, 2], initial_gear: 3}\n",
             "vehicle.gearbox.initial_gear: 3 is above 2");
  expect_bad("rig: vehicle\nvehicle:\n  engine:\n    full_load_nm: [[100, 1], [90, 2]]\n",
             "bad.yaml:4: vehicle.engine.full_load_nm[1][0]: 90 is not above");
  expect_bad("rig: vehicle\nvehicle:\n  sources:\n    left: {kind: bandrand, rms_nm: 1}\n",
             "vehicle.sources.left:");
  expect_bad("rig: [1, 2]\n", "rig: expected a scalar");
  expect_bad("rig: vehicle\nsolver: euler\n", "bad.yaml:2: solver: 'euler' is not one of");
  expect_bad("rig: vehicle\nvehicle:\n  gear_script: [[0, 1], [2, 1.5]]\n",
             "bad.yaml:3: vehicle.gear_script[1][1]: 1.5 is not a whole number");
  expect_bad("rig: vehicle\nvehicle:\n  throttle_script: [[0, 0.1], [0, 0.5]]\n",
             "vehicle.throttle_script[1][0]: 0 is not after the previous time 0");
  expect_bad("rig: vehicle\nvehicle:\n  speed_trace: [[0, 1, 2]]\n",
             "vehicle.speed_trace[0]: expected a pair");
  expect_bad("rig: vehicle\nstations:\n  left:\n    encoder: {phase_s: 0.5}\n",
             "stations.left.encoder.phase_s: 0.5 is above 0.001");

  char err[256] = "";
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_bench_load("/nonexistent/bench.yaml", &cfg, NULL, err, sizeof err),
                   TB_EIO);
  assert_true(strstr(err, "/nonexistent/bench.yaml") != NULL);
  assert_int_equal(tb_plant_bench_load(NULL, &cfg, NULL, err, sizeof err), TB_EINVAL);
}

static void test_faults_file(void **state)
{
  (void)state;
  char path[] = "/tmp/tb-plant-faults-XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  const char *text = "faults:\n  - t=1:bus-off:side=left\n  - t=2:torque-spike:torque=100\n";
  assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
  close(fd);
  struct tb_plant_faults f = {0};
  char err[256] = "";
  assert_int_equal(tb_plant_faults_load(path, &f, err, sizeof err), 0);
  assert_int_equal(f.n, 2);
  assert_int_equal(f.item[0].kind, TB_PLANT_FAULT_BUS_OFF);
  assert_int_equal(f.item[0].side, TB_PLANT_LEFT);
  assert_true(f.item[1].torque_nm == 100.0);

  FILE *fp = fopen(path, "w");
  assert_non_null(fp);
  fputs("faults:\n  - t=1:bus-off\nextra: 1\n", fp);
  fclose(fp);
  assert_true(tb_plant_faults_load(path, &f, err, sizeof err) < 0);
  assert_true(strstr(err, ":3: extra: unknown key") != NULL);
  unlink(path);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_every_bench_file_runs),
      cmocka_unit_test(test_bench_values),
      cmocka_unit_test(test_bench_errors),
      cmocka_unit_test(test_faults_file),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
