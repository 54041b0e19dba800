/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_wire: the deploy vehicle and profile survive a round trip through the DDS
 * types field for field; bad samples are rejected with the field named. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>

#include "tb/vehicle_file.h"
#include "tb/wire.h"

static const char *src_dir;

static void test_vehicle_round_trip(void **state)
{
  (void)state;
  char path[512], err[256];
  snprintf(path, sizeof path, "%s/deploy/vehicles/tracked-30t.yaml", src_dir);
  static struct tb_veh_file vf;
  assert_int_equal(tb_veh_file_load_vehicle(path, &vf, err, sizeof err), TB_OK);
  tb_VehicleParams dds;
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "tracked-30t", "cal-1", &dds);
  assert_string_equal(dds.vehicle_id, "tracked-30t");
  assert_string_equal(dds.calibration_id, "cal-1");
  struct tb_veh_params back;
  double share = 0.0;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_OK);
  /* Every field is copied exactly: the structs compare equal byte for byte. */
  assert_memory_equal(&back, &vf.params, sizeof back);
  assert_true(share == 0.5);
  /* The paper's vehicle: J_e within 0.5 % of 2723.6. */
  assert_true(dds.equivalent_inertia_kgm2 > 2723.6 * 0.995 &&
              dds.equivalent_inertia_kgm2 < 2723.6 * 1.005);
}

static void test_vehicle_rejections_name_the_field(void **state)
{
  (void)state;
  char path[512], err[256];
  snprintf(path, sizeof path, "%s/deploy/vehicles/tracked-30t.yaml", src_dir);
  static struct tb_veh_file vf;
  assert_int_equal(tb_veh_file_load_vehicle(path, &vf, err, sizeof err), TB_OK);
  tb_VehicleParams dds;
  struct tb_veh_params back;
  double share;
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "v", "", &dds);
  dds.mass_kg = -5.0;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "vehicle_params.mass_kg"));
  tb_wire_vehicle_to_dds(&vf.params, 1.5, "v", "", &dds);
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "vehicle_params.left_share: 1.5"));
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "v", "", &dds);
  dds.road_load_model = (tb_RoadLoadModel)7;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "road_load_model"));
}

static void test_profile_round_trip_and_checks(void **state)
{
  (void)state;
  char path[512], err[256], name[64];
  snprintf(path, sizeof path, "%s/deploy/profiles/paper-5.3-slope.yaml", src_dir);
  static struct tb_veh_profile p, back;
  assert_int_equal(tb_veh_file_load_profile(path, &p, name, sizeof name, err, sizeof err), TB_OK);
  static tb_SlopeSegment buf[TB_VEH_MAX_SEGMENTS];
  tb_SlopeProfile dds;
  tb_wire_profile_to_dds(&p, "paper-5.3", buf, &dds);
  assert_int_equal(dds.segments._length, p.n);
  assert_int_equal(tb_wire_profile_from_dds(&dds, 4.0, &back, err, sizeof err), TB_OK);
  assert_int_equal(back.n, p.n);
  for (size_t i = 0; i < p.n; i++) {
    assert_true(back.seg[i].length_m == p.seg[i].length_m);
    assert_true(back.seg[i].grade_rad == p.seg[i].grade_rad);
    assert_true(back.start_m[i] == p.start_m[i]);
  }
  /* A 2 m inner segment is shorter than a 4 m track contact. */
  tb_SlopeSegment shortseg[3] = {{10.0, 0.0}, {2.0, 0.05}, {10.0, 0.1}};
  tb_SlopeProfile s = {.segments = {._buffer = shortseg, ._length = 3, ._maximum = 3}};
  assert_int_equal(tb_wire_profile_from_dds(&s, 4.0, &back, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "slope_profile.segments[1]"));
  s.segments._length = 0;
  assert_int_equal(tb_wire_profile_from_dds(&s, 4.0, &back, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "0 segments"));
}

static void test_id_check(void **state)
{
  (void)state;
  char err[128];
  assert_int_equal(tb_wire_id_check("tracked-30t", err, sizeof err), TB_OK);
  assert_int_equal(tb_wire_id_check("", err, sizeof err), TB_ERANGE);
  assert_int_equal(tb_wire_id_check("with space", err, sizeof err), TB_ERANGE);
  assert_int_equal(tb_wire_id_check("0123456789012345678901234567890123", err, sizeof err),
                   TB_ERANGE);
  assert_non_null(strstr(err, "longer than 32"));
}

int main(int argc, char **argv)
{
  src_dir = argc > 1 ? argv[1] : ".";
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_vehicle_round_trip),
      cmocka_unit_test(test_vehicle_rejections_name_the_field),
      cmocka_unit_test(test_profile_round_trip_and_checks),
      cmocka_unit_test(test_id_check),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
