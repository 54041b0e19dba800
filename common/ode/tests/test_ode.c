/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_ode against analytic solutions: decay, oscillator, a stiff system, errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>

#include "tb/ode.h"

struct decay {
  double k;
};

static int rhs_decay(double t, const double *y, double *ydot, void *user)
{
  (void)t;
  const struct decay *d = user;
  ydot[0] = -d->k * y[0];
  return 0;
}

/* y' = -k y from y(0) = 1 advanced in 1 ms periods: y(t) = exp(-k t). */
static void test_decay_matches_exponential(void **state)
{
  (void)state;
  struct decay d = {.k = 3.0};
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_ADAMS};
  for (size_t m = 0; m < 2; m++) {
    struct tb_ode_cfg cfg = {
        .n = 1, .rhs = rhs_decay, .user = &d, .method = methods[m], .rtol = 1e-10, .atol = 1e-12};
    double y0 = 1.0, y = 0.0;
    tb_ode *ode = NULL;
    assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, &y0), TB_OK);
    for (int i = 1; i <= 2000; i++) {
      double t = i * 1e-3;
      assert_int_equal(tb_ode_advance(ode, t, &y), TB_OK);
      /* rtol 1e-10 per step; the global error over 2000 steps stays below 1e-7 relative. */
      assert_true(fabs(y - exp(-d.k * t)) <= 1e-7 * exp(-d.k * t));
      assert_true(fabs(tb_ode_time(ode) - t) < 1e-12);
    }
    assert_true(tb_ode_steps(ode) > 0);
    tb_ode_destroy(&ode);
    assert_null(ode);
  }
}

static int rhs_oscillator(double t, const double *y, double *ydot, void *user)
{
  (void)t;
  const double w = *(const double *)user;
  ydot[0] = y[1];
  ydot[1] = -w * w * y[0];
  return 0;
}

/* x'' = -w^2 x, x(0) = 1, x'(0) = 0: x = cos(w t); the integrator never passes t_out. */
static void test_oscillator_and_stop_time(void **state)
{
  (void)state;
  double w = 2.0 * M_PI * 5.0;
  struct tb_ode_cfg cfg = {.n = 2,
                           .rhs = rhs_oscillator,
                           .user = &w,
                           .method = TB_ODE_ADAMS,
                           .rtol = 1e-10,
                           .atol = 1e-12};
  double y0[2] = {1.0, 0.0}, y[2];
  tb_ode *ode = NULL;
  assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, y0), TB_OK);
  for (int i = 1; i <= 1000; i++) {
    double t = i * 1e-3;
    assert_int_equal(tb_ode_advance(ode, t, y), TB_OK);
    assert_true(tb_ode_time(ode) <= t);
  }
  /* 5 periods in 1 s: back at x = 1, x' = 0; 1e-6 covers the accumulated phase error. */
  assert_true(fabs(y[0] - 1.0) < 1e-6);
  assert_true(fabs(y[1]) < 1e-6 * w);
  tb_ode_destroy(&ode);
}

/* Stiff: y1' = -1e6 (y1 - cos t), y2' = y1. y1 tracks cos t (lag 1e-6 s), y2 -> sin t. */
static int rhs_stiff(double t, const double *y, double *ydot, void *user)
{
  (void)user;
  ydot[0] = -1e6 * (y[0] - cos(t));
  ydot[1] = y[0];
  return 0;
}

static void test_stiff_problem_with_bdf(void **state)
{
  (void)state;
  struct tb_ode_cfg cfg = {.n = 2,
                           .rhs = rhs_stiff,
                           .method = TB_ODE_BDF,
                           .rtol = 1e-9,
                           .atol = 1e-12,
                           .max_steps = 500};
  double y0[2] = {1.0, 0.0}, y[2];
  tb_ode *ode = NULL;
  assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, y0), TB_OK);
  for (int i = 1; i <= 100; i++)
    assert_int_equal(tb_ode_advance(ode, i * 0.01, y), TB_OK);
  /* The quasi-steady solution y1 = cos t + O(1e-6): tolerance 1e-5. */
  assert_true(fabs(y[0] - cos(1.0)) < 1e-5);
  assert_true(fabs(y[1] - sin(1.0)) < 1e-5);
  /* BDF needs few steps; an explicit method would need about 1e6. */
  assert_true(tb_ode_steps(ode) < 5000);
  tb_ode_destroy(&ode);
}

static void test_reset_restarts_from_new_state(void **state)
{
  (void)state;
  struct decay d = {.k = 1.0};
  struct tb_ode_cfg cfg = {
      .n = 1, .rhs = rhs_decay, .user = &d, .method = TB_ODE_BDF, .rtol = 1e-10, .atol = 1e-12};
  double y0 = 1.0, y;
  tb_ode *ode = NULL;
  assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, &y0), TB_OK);
  assert_int_equal(tb_ode_advance(ode, 1.0, &y), TB_OK);
  double y1 = 5.0;
  assert_int_equal(tb_ode_reset(ode, 1.0, &y1), TB_OK);
  assert_int_equal(tb_ode_advance(ode, 2.0, &y), TB_OK);
  assert_true(fabs(y - 5.0 * exp(-1.0)) < 1e-7);
  /* Zero-length advance returns the state unchanged. */
  double y_again;
  assert_int_equal(tb_ode_advance(ode, 2.0, &y_again), TB_OK);
  assert_true(y_again == y);
  tb_ode_destroy(&ode);
}

static int rhs_fails(double t, const double *y, double *ydot, void *user)
{
  (void)y;
  (void)user;
  ydot[0] = 0.0;
  return t > 0.5 ? -1 : 0;
}

static void test_errors(void **state)
{
  (void)state;
  struct decay d = {.k = 1.0};
  struct tb_ode_cfg cfg = {
      .n = 1, .rhs = rhs_decay, .user = &d, .method = TB_ODE_BDF, .rtol = 1e-8, .atol = 1e-10};
  double y0 = 1.0, y;
  tb_ode *ode = NULL;
  struct tb_ode_cfg bad = cfg;
  bad.n = 0;
  assert_int_equal(tb_ode_create(&ode, &bad, 0.0, &y0), TB_EINVAL);
  bad = cfg;
  bad.rtol = 0.0;
  assert_int_equal(tb_ode_create(&ode, &bad, 0.0, &y0), TB_EINVAL);
  bad = cfg;
  bad.n = TB_ODE_MAX_STATES + 1;
  assert_int_equal(tb_ode_create(&ode, &bad, 0.0, &y0), TB_EINVAL);
  double nan0 = NAN;
  assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, &nan0), TB_EINVAL);
  assert_null(ode);

  assert_int_equal(tb_ode_create(&ode, &cfg, 1.0, &y0), TB_OK);
  assert_int_equal(tb_ode_advance(ode, 0.5, &y), TB_EINVAL); /* backwards */
  assert_int_equal(tb_ode_advance(ode, NAN, &y), TB_EINVAL);
  assert_int_equal(tb_ode_advance(NULL, 2.0, &y), TB_EINVAL);
  tb_ode_destroy(&ode);
  tb_ode_destroy(&ode); /* second destroy of a cleared pointer is harmless */
  tb_ode_destroy(NULL);

  struct tb_ode_cfg failing = cfg;
  failing.rhs = rhs_fails;
  assert_int_equal(tb_ode_create(&ode, &failing, 0.0, &y0), TB_OK);
  assert_int_equal(tb_ode_advance(ode, 1.0, &y), TB_ESOLVER);
  tb_ode_destroy(&ode);
}

/* Two integrators share the one SUNContext; freeing them in either order is fine. */
static void test_many_integrators(void **state)
{
  (void)state;
  struct decay d = {.k = 1.0};
  struct tb_ode_cfg cfg = {
      .n = 1, .rhs = rhs_decay, .user = &d, .method = TB_ODE_BDF, .rtol = 1e-8, .atol = 1e-10};
  double y0 = 1.0, y;
  tb_ode *a = NULL, *b = NULL;
  assert_int_equal(tb_ode_create(&a, &cfg, 0.0, &y0), TB_OK);
  assert_int_equal(tb_ode_create(&b, &cfg, 0.0, &y0), TB_OK);
  tb_ode_destroy(&a);
  assert_int_equal(tb_ode_advance(b, 1.0, &y), TB_OK);
  assert_true(fabs(y - exp(-1.0)) < 1e-6);
  tb_ode_destroy(&b);
  assert_int_equal(tb_ode_create(&a, &cfg, 0.0, &y0), TB_OK);
  tb_ode_destroy(&a);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_decay_matches_exponential),
      cmocka_unit_test(test_oscillator_and_stop_time),
      cmocka_unit_test(test_stiff_problem_with_bdf),
      cmocka_unit_test(test_reset_restarts_from_new_state),
      cmocka_unit_test(test_errors),
      cmocka_unit_test(test_many_integrators),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
