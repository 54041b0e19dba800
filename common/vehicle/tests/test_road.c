/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the road load: the paper's §5.2 numbers, the air constant, signs, coastdown. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/vehicle.h"
#include "near.h"

/* The paper's 30 t vehicle (§5.2): m = 30 t, f = 0.05, J = 2723.6 kg·m². The paper gives
 * no sprocket radius; its road moment 4204 Nm implies R = 4204 / (m g f) = 0.28569 m with
 * g = 9.81. deploy/vehicles/tracked-30t.yaml uses R = 0.2857 m. */
static void paper_vehicle(struct tb_veh_params *p)
{
  tb_veh_params_default(p);
  p->mass_kg = 30000;
  p->sprocket_radius_m = 0.2857;
  p->equivalent_inertia_kgm2 = 2723.6;
  p->rolling_resistance_coeff = 0.05;
  p->contact_length_m = 4.0;
}

static void test_paper_load_test(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_road_load rl;
  paper_vehicle(&p);
  char msg[128];
  assert_int_equal(tb_veh_params_validate(&p, msg, sizeof(msg)), TB_OK);
  tb_veh_road_load(&p, 0.0, 1.0, &rl);
  /* 0.5 Nm: the paper rounds the road moment to whole Nm (R given to 4 digits gives
   * 4204.08). */
  assert_near(rl.rolling_nm, 4204.0, 0.5);
  assert_near(rl.slope_nm, 0.0, 1e-12);
  assert_near(rl.air_nm, 0.0, 1e-12);
  /* T_a = J α. The paper prints α = 0.63 rad/s² but its product 1724.03 needs α = 0.633
   * (2723.6 × 0.63 = 1715.87); 0.01 Nm is the paper's last printed digit. */
  assert_near(2723.6 * 0.633, 1724.03, 0.01);
  /* The sum the paper asks for: 4204 + 1724.03 = 5928.03 Nm; the acceleration that this
   * driving torque gives on the flat road through the road-load function: */
  double alpha = (5928.03 - rl.total_nm) / p.equivalent_inertia_kgm2;
  assert_near(alpha, 0.633, 1e-4); /* 1e-4: 0.08 Nm of R's rounding / J */
  assert_near(rl.total_nm + p.equivalent_inertia_kgm2 * 0.633, 5928.03, 0.5);
}

static void test_air_constant(void **state)
{
  (void)state;
  /* 2·3.6²/1.2258 = 21.1454; the paper's 21.45 would need ρ = 1.2084. */
  assert_near(tb_veh_air_kmh_constant(1.2258), 21.15, 0.005);
  assert_near(tb_veh_air_kmh_constant(25.92 / 21.45), 21.45, 1e-12);
  /* The SI drag and the paper's km/h form agree: T_w = R C_D A V² / 21.15. */
  struct tb_veh_params p;
  struct tb_veh_road_load rl;
  paper_vehicle(&p);
  p.rolling_resistance_coeff = 0;
  p.drag_coefficient = 1.1;
  p.frontal_area_m2 = 6.0;
  double v_kmh = 50.0;
  tb_veh_road_load(&p, 0.0, v_kmh / 3.6, &rl);
  double paper_form = p.sprocket_radius_m * 1.1 * 6.0 * v_kmh * v_kmh /
                      tb_veh_air_kmh_constant(p.air_density_kg_m3);
  assert_near(rl.air_nm, paper_form, 1e-9 * paper_form);
  /* Against the motion: reversing flips its sign. */
  struct tb_veh_road_load back;
  tb_veh_road_load(&p, 0.0, -v_kmh / 3.6, &back);
  assert_near(back.air_nm, -rl.air_nm, 1e-9);
}

static void test_slope_and_signs(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_road_load rl;
  paper_vehicle(&p);
  double g = 10.0 * M_PI / 180.0;
  double w = 0.2857 * 30000 * 9.81;
  tb_veh_road_load(&p, g, 2.0, &rl);
  assert_near(rl.slope_nm, w * sin(g), 1e-9);
  assert_near(rl.rolling_nm, w * 0.05 * cos(g), 1e-9);
  assert_near(rl.total_nm, w * (sin(g) + 0.05 * cos(g)), 1e-9);
  /* Downhill: the slope drives the vehicle (negative load); rolling still brakes. */
  tb_veh_road_load(&p, -g, 2.0, &rl);
  assert_near(rl.slope_nm, -w * sin(g), 1e-9);
  assert_near(rl.rolling_nm, w * 0.05 * cos(g), 1e-9);
  /* Reversing: rolling opposes the motion, slope does not change. */
  tb_veh_road_load(&p, g, -2.0, &rl);
  assert_near(rl.rolling_nm, -w * 0.05 * cos(g), 1e-9);
  assert_near(rl.slope_nm, w * sin(g), 1e-9);
  /* At rest: no kinetic rolling term; the limit is there for static friction. */
  tb_veh_road_load(&p, g, 0.0, &rl);
  assert_near(rl.rolling_nm, 0.0, 0.0);
  assert_near(tb_veh_rolling_limit_nm(&p, g), w * 0.05 * cos(g), 1e-9);
}

static void test_coastdown(void **state)
{
  (void)state;
  struct tb_veh_params p;
  struct tb_veh_road_load rl;
  paper_vehicle(&p);
  p.road_load_model = TB_VEH_ROAD_COASTDOWN;
  p.coastdown_a_n = 12000;
  p.coastdown_b_n_per_m_s = 50;
  p.coastdown_c_n_per_m2_s2 = 3;
  tb_veh_road_load(&p, 0.0, 10.0, &rl);
  /* R (A + B v + C v²) = 0.2857 (12000 + 500 + 300) */
  assert_near(rl.total_nm, 0.2857 * 12800, 1e-9);
  assert_near(rl.rolling_nm, 0.2857 * 12000, 1e-9);
  tb_veh_road_load(&p, 0.0, -10.0, &rl);
  assert_near(rl.total_nm, -0.2857 * 12800, 1e-9);
  /* The slope is added to the coastdown fit as in the physical model. */
  tb_veh_road_load(&p, 0.1, 10.0, &rl);
  assert_near(rl.slope_nm, 0.2857 * 30000 * 9.81 * sin(0.1), 1e-9);
}

static void test_validate_messages(void **state)
{
  (void)state;
  struct tb_veh_params p;
  char msg[128];
  paper_vehicle(&p);
  p.slip_ratio = 1.5;
  assert_int_equal(tb_veh_params_validate(&p, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "slip_ratio: 1.5 is above 0.99 (allowed 0..0.99)");
  paper_vehicle(&p);
  p.mass_kg = NAN;
  assert_int_equal(tb_veh_params_validate(&p, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "mass_kg: nan is not finite (allowed 100..500000)");
  paper_vehicle(&p);
  p.centroid_offset_m = 2.5;
  assert_int_equal(tb_veh_params_validate(&p, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "centroid_offset_m: 2.5 is above 1.96 (allowed -1.96..1.96)");
  paper_vehicle(&p);
  p.road_load_model = (enum tb_veh_road_model)7;
  assert_int_equal(tb_veh_params_validate(&p, NULL, 0), TB_ERANGE);
  assert_int_equal(tb_veh_params_validate(NULL, msg, sizeof(msg)), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_paper_load_test),   cmocka_unit_test(test_air_constant),
      cmocka_unit_test(test_slope_and_signs),   cmocka_unit_test(test_coastdown),
      cmocka_unit_test(test_validate_messages),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
