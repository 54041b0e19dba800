/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_veh_equivalent_inertia: kinetic energy part by part equals ½ J_e ω_d². */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/vehicle.h"
#include "near.h"

/* xorshift64*: a fixed seed makes every run test the same parameter sets. */
static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;

static double uniform(double lo, double hi)
{
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  uint64_t r = rng_state * 0x2545F4914F6CDD1DULL;
  return lo + (hi - lo) * (double)(r >> 11) / 9007199254740992.0;
}

static void random_wheel(struct tb_veh_wheel *w, int is_drive)
{
  memset(w, 0, sizeof(*w));
  w->count = (unsigned)uniform(0, 13);
  if (uniform(0, 1) < 0.3) {
    w->inertia_kgm2 = uniform(0.1, 30);
    w->rolling_radius_m = uniform(0.05, 0.5);
  } else {
    w->mass_kg = uniform(5, 300);
    w->outer_radius_m = uniform(0.05, 0.5);
    w->inner_radius_m = uniform(0, w->outer_radius_m);
    if (uniform(0, 1) < 0.5)
      w->rolling_radius_m = uniform(0.05, 0.5);
  }
  (void)is_drive;
}

/* Kinetic energy from velocity vectors (x forward, y up; hull frame moving at v_v):
 * each track part moves at v_v + its velocity relative to the hull (eq. 13, 19), whose
 * speed is ω_d R and whose direction follows the run: upper forwards, lower backwards,
 * front run from the idler down and back to the ground at α, rear run from the ground up
 * and back to the sprocket at β. Wheels: ½ J ω² with ω = ω_d R / r_roll. Written without
 * any of the closed forms of eq. (11)-(34). */
static double kinetic_energy(const struct tb_veh_build *b, double slip, double omega_d)
{
  double r = b->sprocket_radius_m;
  double vr = omega_d * r;     /* track speed relative to the hull */
  double vx = vr * (1 - slip); /* hull speed, eq. (9) */
  const struct tb_veh_track *t = &b->track;
  struct {
    double m, dx, dy;
  } parts[4] = {
      {t->upper_mass_kg, 1.0, 0.0},
      {t->lower_mass_kg, -1.0, 0.0},
      {t->front_mass_kg, -cos(t->front_angle_rad), -sin(t->front_angle_rad)},
      {t->rear_mass_kg, -cos(t->rear_angle_rad), sin(t->rear_angle_rad)},
  };
  double m_track = 0, e = 0;
  for (int i = 0; i < 4; i++) {
    double ux = vx + vr * parts[i].dx, uy = vr * parts[i].dy;
    e += 0.5 * parts[i].m * (ux * ux + uy * uy);
    m_track += parts[i].m;
  }
  e += 0.5 * (b->mass_kg - m_track) * vx * vx; /* hull with the wheels' translation */
  const struct tb_veh_wheel *w[4] = {&b->road_wheels, &b->idlers, &b->support_rollers,
                                     &b->drive_wheels};
  for (int i = 0; i < 4; i++) {
    double j = w[i]->inertia_kgm2 > 0 ? w[i]->inertia_kgm2
                                      : 0.5 * w[i]->mass_kg *
                                            (w[i]->outer_radius_m * w[i]->outer_radius_m +
                                             w[i]->inner_radius_m * w[i]->inner_radius_m);
    double rr = w[i]->rolling_radius_m > 0 ? w[i]->rolling_radius_m : w[i]->outer_radius_m;
    double om = i == 3 ? omega_d : vr / rr; /* the drive wheel turns at ω_d */
    e += 0.5 * w[i]->count * j * om * om;
  }
  return e;
}

static void test_energy_equivalence_random(void **state)
{
  (void)state;
  for (int k = 0; k < 2000; k++) {
    struct tb_veh_build b;
    memset(&b, 0, sizeof(b));
    b.mass_kg = uniform(2000, 80000);
    b.sprocket_radius_m = uniform(0.15, 0.6);
    b.track.upper_mass_kg = uniform(0, 0.05 * b.mass_kg);
    b.track.lower_mass_kg = uniform(0, 0.05 * b.mass_kg);
    b.track.front_mass_kg = uniform(0, 0.02 * b.mass_kg);
    b.track.rear_mass_kg = uniform(0, 0.02 * b.mass_kg);
    b.track.front_angle_rad = uniform(0, M_PI / 2);
    b.track.rear_angle_rad = uniform(0, M_PI / 2);
    random_wheel(&b.road_wheels, 0);
    random_wheel(&b.idlers, 0);
    random_wheel(&b.support_rollers, 0);
    random_wheel(&b.drive_wheels, 1);
    double slip = uniform(0, 0.3);
    double omega = uniform(0.1, 100);
    struct tb_veh_inertia in;
    assert_int_equal(tb_veh_equivalent_inertia(&b, slip, &in), TB_OK);
    double e = kinetic_energy(&b, slip, omega);
    /* 1e-9 relative (the bound): both sides are sums of a dozen positive terms in
     * double precision, so rounding alone stays near 1e-15. */
    assert_true(fabs(0.5 * in.total_kgm2 * omega * omega - e) <= 1e-9 * e);
    double sum = in.body_kgm2 + in.track_upper_kgm2 + in.track_lower_kgm2 + in.track_front_kgm2 +
                 in.track_rear_kgm2 + in.road_wheels_kgm2 + in.idlers_kgm2 +
                 in.support_rollers_kgm2 + in.drive_wheels_kgm2;
    assert_true(fabs(sum - in.total_kgm2) <= 1e-12 * in.total_kgm2);
  }
}

/* Hand-computed: only a 1000 kg hull on R = 0.5 m: J = m R² (1-δ)² (eq. 11, not eq. 12's
 * m R). Only an upper run of 100 kg: (2-δ)² R² m (eq. 18). Only a lower run: δ² R² m. */
static void test_single_parts(void **state)
{
  (void)state;
  struct tb_veh_build b;
  struct tb_veh_inertia in;
  memset(&b, 0, sizeof(b));
  b.mass_kg = 1000;
  b.sprocket_radius_m = 0.5;
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.0, &in), TB_OK);
  assert_near(in.total_kgm2, 250.0, 1e-12);
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.2, &in), TB_OK);
  assert_near(in.total_kgm2, 1000 * 0.25 * 0.64, 1e-12);

  b.mass_kg = 1100;
  b.track.upper_mass_kg = 100;
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.1, &in), TB_OK);
  assert_near(in.track_upper_kgm2, 100 * 0.25 * 1.9 * 1.9, 1e-12);
  assert_near(in.body_kgm2, 1000 * 0.25 * 0.81, 1e-12);

  b.track.upper_mass_kg = 0;
  b.track.lower_mass_kg = 100;
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.1, &in), TB_OK);
  assert_near(in.track_lower_kgm2, 100 * 0.25 * 0.01, 1e-12);

  /* Front run at α = 90° (vertical) at δ = 0: |v|² = v² + v² → 2 m R². */
  b.track.lower_mass_kg = 0;
  b.track.front_mass_kg = 100;
  b.track.front_angle_rad = M_PI / 2;
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.0, &in), TB_OK);
  assert_near(in.track_front_kgm2, 2 * 100 * 0.25, 1e-12);
}

/* Road wheels: 10 annuli of 100 kg between 0.1 and 0.3 m rolling at 0.3 m, R = 0.6 m:
 * J = ½·100·(0.09 + 0.01) = 5 kg·m² each, turning at 2 ω_d → 10·5·4 = 200 kg·m².
 * (Eq. 29 would give ½·100·0.08 = 4, eq. 31 100·0.10·4 = 40 per wheel: both wrong.) */
static void test_road_wheel_annulus(void **state)
{
  (void)state;
  struct tb_veh_build b;
  struct tb_veh_inertia in;
  memset(&b, 0, sizeof(b));
  b.mass_kg = 5000;
  b.sprocket_radius_m = 0.6;
  b.road_wheels = (struct tb_veh_wheel){
      .count = 10, .mass_kg = 100, .outer_radius_m = 0.3, .inner_radius_m = 0.1};
  b.drive_wheels = (struct tb_veh_wheel){.count = 2, .inertia_kgm2 = 7};
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.0, &in), TB_OK);
  assert_near(in.road_wheels_kgm2, 200.0, 1e-9);
  assert_near(in.drive_wheels_kgm2, 14.0, 1e-12);
  assert_near(tb_veh_wheel_inertia(&b.road_wheels), 5.0, 1e-12);
}

static void test_validation(void **state)
{
  (void)state;
  struct tb_veh_build b;
  struct tb_veh_inertia in;
  char msg[160];
  memset(&b, 0, sizeof(b));
  b.mass_kg = 30000;
  b.sprocket_radius_m = 0.3;
  b.track.upper_mass_kg = -3;
  assert_int_equal(tb_veh_build_validate(&b, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "track.upper_mass_kg: -3 is below 0 (allowed 0..20000)");
  assert_int_equal(tb_veh_equivalent_inertia(&b, 0.0, &in), TB_ERANGE);
  b.track.upper_mass_kg = 0;
  b.road_wheels = (struct tb_veh_wheel){
      .count = 4, .mass_kg = 10, .outer_radius_m = 0.2, .inner_radius_m = 0.3};
  assert_int_equal(tb_veh_build_validate(&b, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "road_wheels.inner_radius_m: 0.3 is above 0.2 (allowed 0..0.2)");
  b.road_wheels = (struct tb_veh_wheel){.count = 4, .inertia_kgm2 = 3};
  assert_int_equal(tb_veh_build_validate(&b, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "road_wheels.rolling_radius_m: 0 is below 0.01 (allowed 0.01..3)");
  b.road_wheels.rolling_radius_m = 0.3;
  assert_int_equal(tb_veh_build_validate(&b, msg, sizeof(msg)), TB_OK);
  assert_int_equal(tb_veh_equivalent_inertia(&b, 1.0, &in), TB_ERANGE);
  assert_int_equal(tb_veh_equivalent_inertia(NULL, 0.0, &in), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_energy_equivalence_random),
      cmocka_unit_test(test_single_parts),
      cmocka_unit_test(test_road_wheel_annulus),
      cmocka_unit_test(test_validation),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
