/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the vehicle, profile and torque file loaders: deploy files and bad fields. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tb/vehicle_file.h"
#include "near.h"

static char path_buf[4096];

static const char *deploy(const char *rel)
{
  const char *src = getenv("TB_SOURCE_DIR");
  snprintf(path_buf, sizeof(path_buf), "%s/deploy/%s", src ? src : ".", rel);
  return path_buf;
}

/* Writes text to a fresh temporary .yaml file; returns its path (static buffer). */
static const char *temp_yaml(const char *text)
{
  static char path[64];
  snprintf(path, sizeof(path), "/tmp/test_veh_file_XXXXXX.yaml");
  int fd = mkstemps(path, 5);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
  return path;
}

static void test_deploy_vehicle(void **state)
{
  (void)state;
  static struct tb_veh_file vf;
  char err[512] = "";
  int ret = tb_veh_file_load_vehicle(deploy("vehicles/tracked-30t.yaml"), &vf, err, sizeof(err));
  if (ret)
    print_error("%s\n", err);
  assert_int_equal(ret, TB_OK);
  assert_string_equal(vf.name, "tracked-30t");
  /* The paper's J_e = 2723.6 kg·m² (§5.1) within the 0.5 %. */
  assert_near(vf.params.equivalent_inertia_kgm2, 2723.6, 0.005 * 2723.6);
  assert_near(vf.params.mass_kg, 30000, 0);
  assert_near(vf.params.rolling_resistance_coeff, 0.05, 0);
  assert_near(vf.left_share, 0.5, 0);
  assert_near(vf.build.track.front_angle_rad, 30 * M_PI / 180, 1e-15);
  assert_int_equal(vf.build.road_wheels.count, 12);
  assert_int_equal(tb_veh_params_validate(&vf.params, err, sizeof(err)), TB_OK);
}

/* The hull file: the same vehicle with model hull and its hull: section, valid for tb_hull;
 * the per-side file stays per_side. */
static void test_deploy_hull_vehicle(void **state)
{
  (void)state;
  static struct tb_veh_file vf, ps;
  char err[512] = "";
  int ret =
      tb_veh_file_load_vehicle(deploy("vehicles/tracked-30t-hull.yaml"), &vf, err, sizeof(err));
  if (ret)
    print_error("%s\n", err);
  assert_int_equal(ret, TB_OK);
  assert_int_equal(
      tb_veh_file_load_vehicle(deploy("vehicles/tracked-30t.yaml"), &ps, err, sizeof(err)), TB_OK);
  assert_int_equal(ps.model, TB_VEH_PER_SIDE);
  assert_int_equal(vf.model, TB_VEH_HULL);
  assert_int_equal(vf.hull.traction, TB_HULL_TRACTION_SHEAR);
  assert_near(vf.hull.veh.equivalent_inertia_kgm2, ps.params.equivalent_inertia_kgm2, 0);
  assert_near(vf.hull.track_gauge_m, 2.55, 0);
  /* 1 Hz and ζ 0.4 on I_y: k = I_y (2π)², c = 2 ζ I_y 2π. */
  assert_near(vf.hull.pitch_stiffness_nm_rad, 117725 * 4 * M_PI * M_PI, 1e-6);
  assert_near(vf.hull.pitch_damping_nms_rad, 2 * 0.4 * 117725 * 2 * M_PI, 1e-6);
  assert_int_equal(tb_hull_params_validate(&vf.hull, err, sizeof(err)), TB_OK);
}

static void test_deploy_profile_and_torque(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  static struct tb_veh_torque_profile tq;
  char err[512] = "", name[64];
  int ret = tb_veh_file_load_profile(deploy("profiles/paper-5.3-slope.yaml"), &p, name,
                                     sizeof(name), err, sizeof(err));
  if (ret)
    print_error("%s\n", err);
  assert_int_equal(ret, TB_OK);
  assert_string_equal(name, "paper-5.3-slope");
  /* §5.3: climbing 4° to 20°, descending 20° to 2°. */
  double lo = 0, hi = 0;
  for (size_t i = 0; i < p.n; i++) {
    lo = p.seg[i].grade_rad < lo ? p.seg[i].grade_rad : lo;
    hi = p.seg[i].grade_rad > hi ? p.seg[i].grade_rad : hi;
  }
  assert_near(hi, 20 * M_PI / 180, 1e-12);
  assert_near(lo, -20 * M_PI / 180, 1e-12);
  assert_near(p.seg[1].grade_rad, 4 * M_PI / 180, 1e-12);
  assert_near(p.seg[p.n - 2].grade_rad, -2 * M_PI / 180, 1e-12);
  assert_int_equal(tb_veh_profile_check(&p, 4.0, err, sizeof(err)), TB_OK);
  ret = tb_veh_file_load_torque(deploy("profiles/torque-paper-5.3.yaml"), &tq, err, sizeof(err));
  if (ret)
    print_error("%s\n", err);
  assert_int_equal(ret, TB_OK);
  assert_near(tb_veh_torque_at(&tq, 0.5, NULL), 5250, 1e-9); /* halfway up 0 -> 10500 */
}

static void test_torque_interpolation(void **state)
{
  (void)state;
  static struct tb_veh_torque_profile tq;
  char err[256];
  const char *path = temp_yaml("points:\n  - {t_s: 1, torque_nm: 100}\n"
                               "  - {t_s: 3, torque_nm: 300}\n  - {t_s: 4, torque_nm: -100}\n");
  assert_int_equal(tb_veh_file_load_torque(path, &tq, err, sizeof(err)), TB_OK);
  remove(path);
  size_t hint = 0;
  assert_near(tb_veh_torque_at(&tq, 0.0, &hint), 100, 0); /* held before the first */
  assert_near(tb_veh_torque_at(&tq, 2.0, &hint), 200, 1e-12);
  assert_near(tb_veh_torque_at(&tq, 3.5, &hint), 100, 1e-12);
  assert_near(tb_veh_torque_at(&tq, 9.0, &hint), -100, 0);    /* held after the last */
  assert_near(tb_veh_torque_at(&tq, 1.5, &hint), 150, 1e-12); /* backwards from a hint */
  tb_veh_torque_constant(&tq, 42);
  assert_near(tb_veh_torque_at(&tq, 7, NULL), 42, 0);
}

/* A vehicle file with one line replaced: every bad field is named with file:line. */
static const char good_vehicle[] = "name: v\n"                          /* 1 */
                                   "mass_kg: 30000\n"                   /* 2 */
                                   "sprocket_radius_m: 0.2857\n"        /* 3 */
                                   "track:\n"                           /* 4 */
                                   "  upper_mass_kg: 1100\n"            /* 5 */
                                   "  lower_mass_kg: 1200\n"            /* 6 */
                                   "  front_mass_kg: 250\n"             /* 7 */
                                   "  rear_mass_kg: 250\n"              /* 8 */
                                   "  front_angle_deg: 30\n"            /* 9 */
                                   "  rear_angle_deg: 20\n"             /* 10 */
                                   "road_wheels:\n"                     /* 11 */
                                   "  count: 12\n"                      /* 12 */
                                   "  mass_kg: 170\n"                   /* 13 */
                                   "  outer_radius_m: 0.33\n"           /* 14 */
                                   "  inner_radius_m: 0.15\n"           /* 15 */
                                   "road_load:\n"                       /* 16 */
                                   "  rolling_resistance_coeff: 0.05\n" /* 17 */
                                   "contact:\n"                         /* 18 */
                                   "  length_m: 4\n"                    /* 19 */
                                   "  centroid_height_m: 1\n";          /* 20 */

static void expect_vehicle_error(const char *from, const char *to, const char *want_tail)
{
  char text[2048];
  const char *at = strstr(good_vehicle, from);
  assert_non_null(at);
  size_t k = (size_t)(at - good_vehicle);
  snprintf(text, sizeof(text), "%.*s%s%s", (int)k, good_vehicle, to, at + strlen(from));
  const char *path = temp_yaml(text);
  static struct tb_veh_file vf;
  char err[512] = "", want[768];
  if (tb_veh_file_load_vehicle(path, &vf, err, sizeof(err)) == TB_OK) {
    print_error("accepted:\n%s\n", text);
    fail();
  }
  snprintf(want, sizeof(want), "%s:%s", path, want_tail);
  assert_string_equal(err, want);
  remove(path);
}

static void test_bad_vehicle_fields(void **state)
{
  (void)state;
  const char *path = temp_yaml(good_vehicle);
  static struct tb_veh_file vf;
  char err[512] = "";
  assert_int_equal(tb_veh_file_load_vehicle(path, &vf, err, sizeof(err)), TB_OK);
  remove(path);
  expect_vehicle_error("upper_mass_kg: 1100", "upper_mass_kg: -3",
                       "5: track.upper_mass_kg: -3 is below 0 (allowed 0..20000)");
  expect_vehicle_error("mass_kg: 30000", "mass_kg: heavy",
                       "2: mass_kg: 'heavy' is not a number (allowed 100..500000)");
  expect_vehicle_error("  inner_radius_m: 0.15", "  inner_radius_m: 0.4",
                       "15: road_wheels.inner_radius_m: 0.4 is above 0.33 (allowed 0..0.33)");
  expect_vehicle_error("  rear_angle_deg: 20", "  rear_angle_deg: 20\n  colour: green",
                       "11: track.colour: unknown key (allowed: upper_mass_kg, lower_mass_kg, "
                       "front_mass_kg, rear_mass_kg, front_angle_deg, rear_angle_deg)");
  expect_vehicle_error("  rolling_resistance_coeff: 0.05", "  model: electric",
                       "17: road_load.model: 'electric' is not one of physical, coastdown");
  expect_vehicle_error("  rolling_resistance_coeff: 0.05", "  model: coastdown",
                       "16: road_load.coastdown_a_n: missing (required, allowed 0..1e+06)");
  expect_vehicle_error("  centroid_height_m: 1", "  centroid_height_m: 1\n  centroid_offset_m: 3",
                       "21: contact.centroid_offset_m: 3 is above 1.96 (allowed -1.96..1.96)");
  expect_vehicle_error("contact:\n  length_m: 4\n  centroid_height_m: 1\n", "",
                       "1: contact: missing (required, a mapping)");
  expect_vehicle_error("  count: 12", "  count: 2.5",
                       "12: road_wheels.count: '2.5' is not an integer (allowed 0..64)");
  expect_vehicle_error("name: v\n", "name: v\nmodel: tank\n",
                       "2: model: 'tank' is not one of per_side, hull");
  expect_vehicle_error("name: v\n", "name: v\nmodel: hull\n",
                       "2: model: model hull needs a hull: section");
  expect_vehicle_error("name: v\n", "name: v\nmodel: hull\nhull:\n  track_gauge_m: 0.2\n",
                       "4: hull.track_gauge_m: 0.2 is below 0.5 (allowed 0.5..10)");
  expect_vehicle_error("name: v\n",
                       "name: v\nmodel: hull\nhull:\n  track_gauge_m: 2.5\n"
                       "  yaw_inertia_kgm2: 1e5\n  pitch_inertia_kgm2: 1e5\n"
                       "  pitch_frequency_hz: 1\n  pitch_damping_ratio: 0.4\n"
                       "  lateral_coeff_max: 0.5\n  adhesion_coeff: 3\n",
                       "10: hull.adhesion_coeff: 3 is above 2 (allowed 0.05..2)");
  expect_vehicle_error("mass_kg: 30000", "mass_kg: 3000",
                       "4: track: the four parts weigh 2800 kg, more than 0.9 mass_kg = 2700 kg");
}

static void test_bad_profile_and_torque(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  static struct tb_veh_torque_profile tq;
  char err[512], want[640];
  const char *path = temp_yaml("name: x\nsegments:\n  - {length_m: 10, grade_deg: 0}\n"
                               "  - {length_m: 10, grade_deg: 75}\n");
  assert_int_equal(tb_veh_file_load_profile(path, &p, NULL, 0, err, sizeof(err)), TB_ERANGE);
  snprintf(want, sizeof(want), "%s:4: segments[1].grade_deg: 75 is above 60 (allowed -60..60)",
           path);
  assert_string_equal(err, want);
  remove(path);
  path = temp_yaml("name: x\nsegments:\n  - {length_m: 10}\n");
  assert_int_equal(tb_veh_file_load_profile(path, &p, NULL, 0, err, sizeof(err)), TB_ERANGE);
  snprintf(want, sizeof(want),
           "%s:3: segments[0]: give exactly one of grade_deg (-60..60) or grade_rad "
           "(-1.0472..1.0472)",
           path);
  assert_string_equal(err, want);
  remove(path);
  path = temp_yaml("points:\n  - {t_s: 0, torque_nm: 1}\n  - {t_s: 0, torque_nm: 2}\n");
  assert_int_equal(tb_veh_file_load_torque(path, &tq, err, sizeof(err)), TB_ERANGE);
  snprintf(want, sizeof(want),
           "%s:3: points[1].t_s: 0 is below 4.94066e-324 "
           "(allowed 4.94066e-324..1e+07)",
           path);
  assert_string_equal(err, want);
  remove(path);
  assert_int_equal(tb_veh_file_load_torque("/nonexistent.yaml", &tq, err, sizeof(err)), TB_EIO);
  assert_string_equal(err, "/nonexistent.yaml: cannot open: No such file or directory");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_deploy_vehicle),
      cmocka_unit_test(test_deploy_hull_vehicle),
      cmocka_unit_test(test_deploy_profile_and_torque),
      cmocka_unit_test(test_torque_interpolation),
      cmocka_unit_test(test_bad_vehicle_fields),
      cmocka_unit_test(test_bad_profile_and_torque),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
