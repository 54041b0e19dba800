/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_ode against analytic solutions: decay, oscillator, stiff, held inputs, errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <pthread.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "dense.h"
#include "tb/ode.h"
#include "vector.h"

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
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_ADAMS, TB_ODE_DIRK};
  for (size_t m = 0; m < 3; m++) {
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

static void test_stiff_problem(void **state)
{
  (void)state;
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_DIRK};
  for (size_t m = 0; m < 2; m++) {
    struct tb_ode_cfg cfg = {.n = 2,
                             .rhs = rhs_stiff,
                             .method = methods[m],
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
    /* An implicit method needs few steps; an explicit one would need about 1e6. */
    assert_true(tb_ode_steps(ode) < 5000);
    tb_ode_destroy(&ode);
  }
}

/* A first-order lag behind an input held over each 1 ms period (zero-order hold), and its
 * integral: y1' = -a (y1 - u_k), y2' = y1. Over a period from y1 = p:
 *   y1 = u + (p - u) e^{-a dt},   y2 += u dt + (p - u) (1 - e^{-a dt}) / a.
 * y2 is a state nothing depends on (its Jacobian column is zero: dense.c skips it). */
struct held {
  double a, u;
};

static int rhs_held(double t, const double *y, double *ydot, void *user)
{
  (void)t;
  const struct held *h = user;
  ydot[0] = -h->a * (y[0] - h->u);
  ydot[1] = y[0];
  return 0;
}

static void test_dirk_held_input_jumps(void **state)
{
  (void)state;
  struct held h = {.a = 50.0};
  struct tb_ode_cfg cfg = {
      .n = 2, .rhs = rhs_held, .user = &h, .method = TB_ODE_DIRK, .rtol = 1e-9, .atol = 1e-12};
  double y0[2] = {0.0, 0.0}, y[2], p = 0.0, q = 0.0;
  tb_ode *ode = NULL;
  assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, y0), TB_OK);
  const double dt = 1e-3, e = exp(-h.a * dt);
  double worst = 0.0;
  for (int k = 0; k < 2000; k++) {
    h.u = 100.0 * sin(0.01 * k) + (k % 7 == 0 ? 30.0 : 0.0); /* a jump every period */
    assert_int_equal(tb_ode_advance(ode, (k + 1) * dt, y), TB_OK);
    q += h.u * dt + (p - h.u) * (1.0 - e) / h.a;
    p = h.u + (p - h.u) * e;
    worst = fmax(worst, fmax(fabs(y[0] - p), fabs(y[1] - q)));
  }
  /* rtol 1e-9 on values up to 130: a global error of 1e-6 leaves a factor 10. No restart at
   * the jumps: each step starts from the state alone. */
  assert_true(worst < 1e-6);
  struct tb_ode_stats st;
  assert_int_equal(tb_ode_get_stats(ode, &st), TB_OK);
  assert_true(st.steps >= 2000 && st.rhs_evals > st.steps && st.jac_evals >= 1);
  assert_true(st.lin_setups >= st.jac_evals && st.nonlin_iters >= st.steps);
  tb_ode_destroy(&ode);
}

static void test_reset_restarts_from_new_state(void **state)
{
  (void)state;
  struct decay d = {.k = 1.0};
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_DIRK};
  for (size_t m = 0; m < 2; m++) {
    struct tb_ode_cfg cfg = {
        .n = 1, .rhs = rhs_decay, .user = &d, .method = methods[m], .rtol = 1e-10, .atol = 1e-12};
    double y0 = 1.0, y;
    tb_ode *ode = NULL;
    assert_int_equal(tb_ode_create(&ode, &cfg, 0.0, &y0), TB_OK);
    assert_int_equal(tb_ode_advance(ode, 1.0, &y), TB_OK);
    struct tb_ode_stats before, after;
    assert_int_equal(tb_ode_get_stats(ode, &before), TB_OK);
    double y1 = 5.0, bad = NAN;
    assert_int_equal(tb_ode_reset(ode, 1.0, &bad), TB_EINVAL);
    assert_int_equal(tb_ode_reset(ode, 1.0, &y1), TB_OK);
    assert_int_equal(tb_ode_advance(ode, 2.0, &y), TB_OK);
    assert_true(fabs(y - 5.0 * exp(-1.0)) < 1e-7);
    /* The counters run on across the restart (CVODE restarts its own). */
    assert_int_equal(tb_ode_get_stats(ode, &after), TB_OK);
    assert_true(after.steps > before.steps && after.rhs_evals > before.rhs_evals);
    /* Zero-length advance returns the state unchanged. */
    double y_again;
    assert_int_equal(tb_ode_advance(ode, 2.0, &y_again), TB_OK);
    assert_true(y_again == y);
    tb_ode_destroy(&ode);
  }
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
  struct tb_ode_stats st;
  assert_int_equal(tb_ode_get_stats(NULL, &st), TB_EINVAL);
  assert_int_equal(tb_ode_get_stats(ode, NULL), TB_EINVAL);
  assert_int_equal(tb_ode_reset(NULL, 0.0, &y0), TB_EINVAL);
  tb_ode_destroy(&ode);
  tb_ode_destroy(&ode); /* second destroy of a cleared pointer is harmless */
  tb_ode_destroy(NULL);

  bad = cfg;
  bad.method = (enum tb_ode_method)7;
  assert_int_equal(tb_ode_create(&ode, &bad, 0.0, &y0), TB_EINVAL);

  struct tb_ode_cfg failing = cfg;
  failing.rhs = rhs_fails;
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_DIRK};
  for (size_t m = 0; m < 2; m++) {
    failing.method = methods[m];
    assert_int_equal(tb_ode_create(&ode, &failing, 0.0, &y0), TB_OK);
    assert_int_equal(tb_ode_advance(ode, 1.0, &y), TB_ESOLVER);
    tb_ode_destroy(&ode);
  }
}

/* The dense solver (dense.c) against the definition M x = b, for a matrix with identity
 * columns (states nothing depends on) and rows coupling them; a singular block is reported
 * as a recoverable failure. */
static void test_dense_solver(void **state)
{
  (void)state;
  SUNContext ctx;
  assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
  enum { N = 7 };
  SUNMatrix a = tb_ode_dense_new(N, ctx), c = a ? SUNMatClone(a) : NULL;
  SUNLinearSolver ls = tb_ode_dense_solver_new(N, ctx);
  N_Vector x = N_VNew_Serial(N, ctx), b = N_VNew_Serial(N, ctx);
  assert_non_null(c);
  assert_non_null(ls);
  assert_null(tb_ode_dense_new(0, ctx));
  assert_null(tb_ode_dense_solver_new(TB_ODE_MAX_STATES + 1, ctx));
  double *m = tb_ode_dense_data(a);
  /* J: columns 2 and 5 zero; M = I - 0.3 J. */
  assert_int_equal(SUNMatZero(a), 0);
  unsigned seed = 12345;
  for (int j = 0; j < N; j++)
    for (int i = 0; i < N; i++) {
      seed = seed * 1103515245u + 12345u;
      double r = (double)(seed >> 8) / 16777216.0 - 0.5;
      m[j * N + i] = (j == 2 || j == 5) ? 0.0 : 10.0 * r;
    }
  m[0] = (1.0 - 1e-3) / 0.3; /* M(0, 0) = 1e-3: the first pivot swaps rows */
  assert_int_equal(SUNMatScaleAddI(-0.3, a), 0);
  assert_int_equal(SUNMatCopy(a, c), 0);
  assert_int_equal(SUNLinSolInitialize(ls), 0);
  assert_int_equal(SUNLinSolSetup(ls, a), 0);
  double *bd = N_VGetArrayPointer(b), *xd = N_VGetArrayPointer(x);
  for (int i = 0; i < N; i++)
    bd[i] = 1.0 + i * i - 3.0 * (i % 2);
  assert_int_equal(SUNLinSolSolve(ls, a, x, b, 0.0), 0);
  const double *mc = tb_ode_dense_data(c);
  for (int i = 0; i < N; i++) {
    double r = -bd[i];
    for (int j = 0; j < N; j++)
      r += mc[j * N + i] * xd[j];
    /* A well-conditioned 7 x 7 system: the residual is a few rounding errors. */
    assert_true(fabs(r) < 1e-12 * (1.0 + fabs(bd[i])));
  }
  /* The same solve in place (x and b one vector). */
  N_VScale(1.0, b, x);
  assert_int_equal(SUNLinSolSolve(ls, a, x, x, 0.0), 0);
  double first = xd[0];
  assert_int_equal(SUNLinSolSolve(ls, a, b, b, 0.0), 0);
  assert_true(first == bd[0]);
  /* Two equal active columns: singular, recoverable. */
  for (int i = 0; i < N; i++)
    m[1 * N + i] = m[0 * N + i];
  assert_int_equal(SUNLinSolSetup(ls, a), SUNLS_LUFACT_FAIL);
  assert_int_equal(SUNLinSolLastFlag(ls), SUNLS_LUFACT_FAIL);
  N_VDestroy(b);
  N_VDestroy(x);
  SUNLinSolFree(ls);
  SUNMatDestroy(c);
  SUNMatDestroy(a);
  SUNContext_Free(&ctx);
}

/* The compiled vector operations (vector.c) give SUNDIALS' serial results. */
static void test_vector_ops(void **state)
{
  (void)state;
  SUNContext ctx;
  assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
  enum { N = 9 };
  N_Vector v[2][5];
  for (int k = 0; k < 2; k++)
    for (int j = 0; j < 5; j++) {
      v[k][j] = k == 0 ? N_VNew_Serial(N, ctx) : tb_ode_vector_new(N, ctx);
      assert_non_null(v[k][j]);
      for (int i = 0; i < N; i++)
        NV_Ith_S(v[k][j], i) = (j + 1) * (i - 3.5) + 0.25 * j * i * i;
    }
  double res[2][6];
  for (int k = 0; k < 2; k++) {
    N_Vector *w = v[k];
    N_Vector clone = N_VClone(w[0]); /* a clone keeps the operations */
    assert_true(clone->ops->nvlinearsum == w[0]->ops->nvlinearsum);
    N_VDestroy(clone);
    N_VLinearSum(0.5, w[0], -2.0, w[1], w[2]);
    N_VProd(w[2], w[0], w[3]);
    N_VAbs(w[3], w[3]);
    N_VAddConst(w[3], 1.0, w[3]);
    N_VInv(w[3], w[4]);
    N_VDiv(w[2], w[3], w[2]);
    N_VScale(-3.0, w[2], w[2]);
    double c[3] = {1.0, 0.5, -0.25};
    N_Vector xs[3] = {w[2], w[0], w[1]};
    assert_int_equal(N_VLinearCombination(3, c, xs, w[2]), 0); /* z is one of the X */
    N_Vector ys[2] = {w[0], w[1]}, zs[2] = {w[0], w[3]};
    assert_int_equal(N_VScaleAddMulti(2, c, w[4], ys, zs), 0);
    res[k][0] = N_VWrmsNorm(w[2], w[4]);
    res[k][1] = N_VMaxNorm(w[3]);
    res[k][2] = N_VMin(w[0]);
    res[k][3] = N_VWSqrSumLocal(w[1], w[4]);
    N_VConst(2.5, w[1]);
    res[k][4] = N_VMaxNorm(w[1]);
    res[k][5] = N_VWrmsNorm(w[0], w[3]);
  }
  for (int q = 0; q < 6; q++)
    assert_true(fabs(res[0][q] - res[1][q]) <= 1e-14 * fabs(res[0][q]));
  for (int j = 0; j < 5; j++)
    for (int i = 0; i < N; i++)
      assert_true(fabs(NV_Ith_S(v[0][j], i) - NV_Ith_S(v[1][j], i)) <=
                  1e-14 * fabs(NV_Ith_S(v[0][j], i)));
  for (int k = 0; k < 2; k++)
    for (int j = 0; j < 5; j++)
      N_VDestroy(v[k][j]);
  SUNContext_Free(&ctx);
}

/* Two integrators, each with its own SUNContext; freeing them in either order is fine. */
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

/* One thread's work for test_threads: integrators created, advanced and destroyed while
 * other threads do the same (each integrator has its SUNContext, none is shared), plus one
 * integrator created by the main thread and stepped only here (tb-station's main thread
 * builds integrators, its control thread steps one). */
struct ode_worker {
  double k;
  tb_ode *handed_over; /* created by the main thread, stepped here */
  int failures;
};

static void *ode_worker_run(void *arg)
{
  struct ode_worker *w = arg;
  struct decay d = {.k = w->k};
  const enum tb_ode_method methods[] = {TB_ODE_BDF, TB_ODE_ADAMS, TB_ODE_DIRK};
  for (int round = 0; round < 30; round++) {
    struct tb_ode_cfg cfg = {.n = 1,
                             .rhs = rhs_decay,
                             .user = &d,
                             .method = methods[round % 3],
                             .rtol = 1e-9,
                             .atol = 1e-12};
    double y0 = 1.0, y = 0.0;
    tb_ode *ode = NULL;
    if (tb_ode_create(&ode, &cfg, 0.0, &y0) != TB_OK) {
      w->failures++;
      continue;
    }
    /* rtol 1e-9: after 0.5 s the relative error stays below 1e-6. */
    if (tb_ode_advance(ode, 0.5, &y) != TB_OK || fabs(y - exp(-d.k * 0.5)) > 1e-6 * exp(-d.k * 0.5))
      w->failures++;
    tb_ode_destroy(&ode);
  }
  double y = 0.0;
  if (tb_ode_advance(w->handed_over, 1.0, &y) != TB_OK || fabs(y - exp(-2.0)) > 1e-6 * exp(-2.0))
    w->failures++;
  return NULL;
}

/* Integrators in four threads at once, each checked against y = exp(-k t). */
static void test_threads(void **state)
{
  (void)state;
  enum { N = 4 };
  struct decay d2 = {.k = 2.0};
  struct tb_ode_cfg cfg = {
      .n = 1, .rhs = rhs_decay, .user = &d2, .method = TB_ODE_DIRK, .rtol = 1e-9, .atol = 1e-12};
  struct ode_worker w[N];
  pthread_t th[N];
  double y0 = 1.0;
  for (int i = 0; i < N; i++) {
    w[i] = (struct ode_worker){.k = 1.0 + i};
    assert_int_equal(tb_ode_create(&w[i].handed_over, &cfg, 0.0, &y0), TB_OK);
  }
  for (int i = 0; i < N; i++)
    assert_int_equal(pthread_create(&th[i], NULL, ode_worker_run, &w[i]), 0);
  for (int i = 0; i < N; i++) {
    assert_int_equal(pthread_join(th[i], NULL), 0);
    assert_int_equal(w[i].failures, 0);
    tb_ode_destroy(&w[i].handed_over);
  }
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_decay_matches_exponential),
      cmocka_unit_test(test_oscillator_and_stop_time),
      cmocka_unit_test(test_stiff_problem),
      cmocka_unit_test(test_dirk_held_input_jumps),
      cmocka_unit_test(test_reset_restarts_from_new_state),
      cmocka_unit_test(test_errors),
      cmocka_unit_test(test_many_integrators),
      cmocka_unit_test(test_threads),
      cmocka_unit_test(test_dense_solver),
      cmocka_unit_test(test_vector_ops),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
