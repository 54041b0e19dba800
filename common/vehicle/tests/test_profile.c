/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the slope profile: lookup, and the hull inclination γ over grade breaks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/vehicle.h"
#include "near.h"

#define DEG (M_PI / 180.0)

/* L = 4 m, centroid 0.3 m ahead of the contact middle, 1 m above the contact line. */
static const struct tb_veh_contact contact = {4.0, 1.0, 0.3};

static void make(struct tb_veh_profile *p, const struct tb_veh_segment *seg, size_t n)
{
  char msg[128];
  assert_int_equal(tb_veh_profile_init(p, seg, n, msg, sizeof(msg)), TB_OK);
  assert_int_equal(tb_veh_profile_check(p, contact.length_m, msg, sizeof(msg)), TB_OK);
}

static double gamma_at(const struct tb_veh_profile *p, double s, int *stage)
{
  struct tb_veh_pose pose;
  size_t hint = 0;
  tb_veh_profile_pose(p, &contact, s, &hint, &pose);
  if (stage)
    *stage = pose.stage;
  return pose.gamma_rad;
}

/* Tolerance 1e-12 rad wherever γ is one segment's grade (exact copies); 1e-9 for the
 * chord (a few sin/cos/sqrt). */
static void test_flat_and_constant(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment flat[] = {{100, 0}};
  make(&p, flat, 1);
  assert_near(gamma_at(&p, 50, NULL), 0.0, 1e-12);
  assert_near(gamma_at(&p, -20, NULL), 0.0, 1e-12); /* before the start: first extends */
  struct tb_veh_segment up[] = {{100, 10 * DEG}};
  make(&p, up, 1);
  assert_near(gamma_at(&p, 30, NULL), 10 * DEG, 1e-12);
  assert_near(gamma_at(&p, 500, NULL), 10 * DEG, 1e-12); /* after the end: last extends */
  struct tb_veh_segment down[] = {{100, -20 * DEG}};
  make(&p, down, 1);
  assert_near(gamma_at(&p, 30, NULL), -20 * DEG, 1e-12);
}

/* Sag from 0° to 10° at s = 100 m. Halfway (s = 100: rear end 2 m before the break):
 * the front end is b past the break with b² + 2·2·b·cos10° + 4 - 16 = 0,
 * b = -2 cos10° + sqrt(16 - 4 sin²10°) = 2.0152791277 m; the chord (2 + b cos10°,
 * b sin10°) is inclined at atan(0.349948/3.984651) = 0.0875993785 rad = 5.0191°. */
static void test_sag_halfway(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[] = {{100, 0}, {100, 10 * DEG}};
  make(&p, seg, 2);
  int stage;
  assert_near(gamma_at(&p, 100, &stage), 0.0875993785358156, 1e-9);
  assert_int_equal(stage, 1);
  /* Front end just reaching the break (s = 98) and rear end leaving it (s = 102). */
  assert_near(gamma_at(&p, 98, &stage), 0.0, 1e-12);
  assert_int_equal(stage, 0);
  assert_near(gamma_at(&p, 102, NULL), 10 * DEG, 1e-9);
  /* Check the geometry independently: both chord ends on the road, L apart. At s = 99
   * the rear end is 3 m before the break at (97, 0); the front end is on the 10° road
   * at (100 + b cos10°, b sin10°) and the chord has length L. */
  double g = gamma_at(&p, 99, NULL);
  /* Intersect the line from (97, 0) at angle g with the 10° road through (100, 0). */
  double t = 3.0 * sin(10 * DEG) / sin(10 * DEG - g); /* distance along the chord */
  assert_near(t, 4.0, 1e-9);
}

/* Sag while descending: -20° to -2° (the §5.3 descent ends so). Rear 1 m before the break
 * (s = 101): b = -cos18° + sqrt(16 - sin²18°) = 3.0369891827; the chord
 * (cos(-20°) + b cos(-2°), sin(-20°) + b sin(-2°)) is at -0.1122378858 rad. */
static void test_sag_downhill(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[] = {{100, -20 * DEG}, {100, -2 * DEG}};
  make(&p, seg, 2);
  assert_near(gamma_at(&p, 101, NULL), -0.11223788579717289, 1e-9);
}

/* Crest from 0° to -10° at 100 m: the centroid (x_c = L/2 + l_d = 2.3 m from the rear
 * end, 1 m up) is above the crest when the rear end is 2.3 m before it (θ = 0: h_c has no
 * lever), i.e. at s = 100 - 2.3 + 2 = 99.7 m. */
static void test_crest_tipping_flat(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[] = {{100, 0}, {100, -10 * DEG}};
  make(&p, seg, 2);
  int stage;
  assert_near(gamma_at(&p, 98.5, &stage), 0.0, 1e-12); /* front overhangs the crest */
  assert_int_equal(stage, 2);
  assert_near(gamma_at(&p, 99.7 - 1e-6, &stage), 0.0, 1e-12);
  assert_int_equal(stage, 2);
  assert_near(gamma_at(&p, 99.7 + 1e-6, &stage), -10 * DEG, 1e-12);
  assert_int_equal(stage, 3);
  assert_near(gamma_at(&p, 101.5, NULL), -10 * DEG, 1e-12);
}

/* Crest while climbing, 20° to 10° at 100 m: on the 20° run the centroid is h_c tan20°
 * = 0.36397 m further back, so the rear end must come to 2.3 - 0.36397 = 1.93603 m of the
 * crest: s = 100 + 2 - 1.93603 = 100.06397 m. */
static void test_crest_tipping_uphill(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[] = {{100, 20 * DEG}, {100, 10 * DEG}};
  make(&p, seg, 2);
  double s_tip = 102.0 - (2.3 - tan(20 * DEG));
  assert_near(s_tip, 100.0639702342662, 1e-9);
  assert_near(gamma_at(&p, s_tip - 1e-6, NULL), 20 * DEG, 1e-12);
  assert_near(gamma_at(&p, s_tip + 1e-6, NULL), 10 * DEG, 1e-12);
}

/* γ is continuous except at the tipping point: along a profile with every kind of break,
 * sample every 1 mm and allow a jump only where stage goes 2 -> 3. On a sag the chord
 * angle changes at most by about Δθ·step/(L·small) - 1e-3 rad per mm is a generous bound
 * (the steepest rate here is ~12°/4 m = 5e-5 rad/mm). */
static void test_continuity(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[] = {{50, 0}, {30, 4 * DEG},   {30, 12 * DEG}, {30, 20 * DEG},
                                 {30, 0}, {30, -20 * DEG}, {30, -2 * DEG}, {50, 0}};
  make(&p, seg, 8);
  struct tb_veh_pose prev, pose;
  size_t hint = 0;
  tb_veh_profile_pose(&p, &contact, -10.0, &hint, &prev);
  int tips = 0;
  for (int k = 1; k <= 320000; k++) {
    double s = -10.0 + 1e-3 * k;
    tb_veh_profile_pose(&p, &contact, s, &hint, &pose);
    if (prev.stage == 2 && pose.stage == 3)
      tips++;
    else
      assert_true(fabs(pose.gamma_rad - prev.gamma_rad) < 1e-3);
    prev = pose;
  }
  assert_int_equal(tips, 2); /* 20° -> 0° and 0° -> -20° */
}

static void test_lookup(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS];
  for (size_t i = 0; i < TB_VEH_MAX_SEGMENTS; i++)
    seg[i] = (struct tb_veh_segment){10.0, (double)(i % 7) * DEG};
  make(&p, seg, TB_VEH_MAX_SEGMENTS);
  assert_near(p.start_m[511], 5110.0, 1e-9);
  size_t hint = 0;
  assert_int_equal(tb_veh_profile_find(&p, -5, &hint), 0);
  assert_int_equal(tb_veh_profile_find(&p, 4999.5, &hint), 499); /* jump: binary search */
  assert_int_equal(hint, 499);
  assert_int_equal(tb_veh_profile_find(&p, 5000.0, &hint), 500); /* neighbour */
  assert_int_equal(tb_veh_profile_find(&p, 9999, &hint), 511);
  assert_int_equal(tb_veh_profile_find(&p, 35, NULL), 3);
  /* Every lookup from a stale hint agrees with a fresh one. */
  for (double s = -3; s < 5200; s += 3.7) {
    size_t h = 0;
    assert_int_equal(tb_veh_profile_find(&p, s, &hint), tb_veh_profile_find(&p, s, &h));
  }
  /* Heights: the start of segment 2 is at 10 sin0° + 10 sin1°. */
  assert_near(p.y_m[2], 10 * sin(1 * DEG), 1e-12);
}

static void test_errors(void **state)
{
  (void)state;
  static struct tb_veh_profile p;
  char msg[160];
  struct tb_veh_segment bad[] = {{100, 0}, {-1, 0}};
  assert_int_equal(tb_veh_profile_init(&p, bad, 2, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "segments[1].length_m: -1 is below 0.01 (allowed 0.01..1e+06)");
  struct tb_veh_segment steep[] = {{100, 1.2}};
  assert_int_equal(tb_veh_profile_init(&p, steep, 1, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "segments[0].grade_rad: 1.2 is above 1.0472 (allowed -1.0472..1.0472)");
  assert_int_equal(tb_veh_profile_init(&p, steep, 0, msg, sizeof(msg)), TB_ERANGE);
  struct tb_veh_segment shortseg[] = {{100, 0}, {2, 0.1}, {100, 0}};
  assert_int_equal(tb_veh_profile_init(&p, shortseg, 3, msg, sizeof(msg)), TB_OK);
  assert_int_equal(tb_veh_profile_check(&p, 4.0, msg, sizeof(msg)), TB_ERANGE);
  assert_string_equal(msg, "segments[1].length_m: 2 is below 4 (allowed 4..1e+06); inner "
                           "segments must be at least the contact length");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_flat_and_constant),
      cmocka_unit_test(test_sag_halfway),
      cmocka_unit_test(test_sag_downhill),
      cmocka_unit_test(test_crest_tipping_flat),
      cmocka_unit_test(test_crest_tipping_uphill),
      cmocka_unit_test(test_continuity),
      cmocka_unit_test(test_lookup),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
