/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: CVODE and ARKODE behind a small interface that advances by one period. */
#include "tb/ode.h"

#include <math.h>
#include <stdlib.h>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_ls.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "dense.h"
#include "vector.h"

/*
 * TB_ODE_DIRK settings (ARKODE user guide: ARKStep optional inputs, Butcher tables):
 * - the table ESDIRK4(3)6L[2]SA (Kennedy & Carpenter 2016): order 4 with an embedded order
 *   3, stiffly accurate, and both the method and its embedding A- and L-stable, so the error
 *   estimate holds for stiff components too (the locked clutch and the compliant shafts of the
 *   plant). The first stage is explicit: five Newton solves a step. With ARK4(3)6L[2]SA's
 *   implicit table, whose embedding is not L-stable, the plant's compliant-shaft torque
 *   strayed 96 N*m from a tight reference where this table strays 9 (rtol 1e-7, the
 *   scenario of test_plant_solver);
 * - the Newton predictor: the maximum-order interpolant of the last step (method 1); it only
 *   starts the iteration, and needed the fewest iterations of the predictors;
 * - each stage's right-hand side is evaluated at the converged stage, not deduced from the
 *   Newton correction: deduced, the Newton error passes into the solution unchecked by the
 *   error estimate (there the rigid-shaft torque strayed 635 N*m, against 0.9 N*m).
 */
static const ARKODE_DIRKTableID dirk_table = ARKODE_ESDIRK436L2SA_6_3_4;
static const int dirk_predictor = 1;

struct tb_ode {
  enum tb_ode_method method;
  void *mem; /* CVODE or ARKODE memory */
  N_Vector y;
  N_Vector ewt; /* DIRK: error weights for the difference quotients */
  SUNMatrix a;
  SUNLinearSolver ls;
  SUNNonlinearSolver nls;
  tb_ode_rhs_fn rhs;
  void *user;
  size_t n;
  double t_s;
  long jac_rhs_evals;         /* DIRK: right-hand sides spent on Jacobians */
  struct tb_ode_stats before; /* CVODE: counters of the runs before its last restart */
  /* The integrator's own SUNContext: SUNDIALS objects are thread-safe only "provided that
   * each thread has its own context object" (SUNDIALS user guide, SUNContext). One context
   * per integrator meets that for any thread model: an integrator may be created in one
   * thread and stepped in another, and no context is ever used by two threads at once
   * (tb-station's main thread builds integrators while its control thread steps one). It is
   * created first and freed last, after every object made with it (SUNDIALS examples). */
  SUNContext sunctx;
};

static int rhs_adapter(realtype t, N_Vector y, N_Vector ydot, void *user_data)
{
  tb_ode *ode = user_data;
  return ode->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), ode->user);
}

/*
 * DIRK Jacobian by forward difference quotients, column by column, with CVODE's increments
 * (CVODE user guide, "Dense difference-quotient Jacobian"):
 *   sigma_j = max(sqrt(U) |y_j|, sigma_0 / w_j),  sigma_0 = 1000 |h| U n ||f||_WRMS
 * (U the unit roundoff, w the error weights; sigma_0 = 1 when f = 0). A column of a state
 * that no right-hand side depends on comes out exactly zero, which the LU skips (dense.c).
 */
static int jac_dq(realtype t, N_Vector y, N_Vector fy, SUNMatrix jac, void *user_data,
                  N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
  (void)tmp2;
  (void)tmp3;
  tb_ode *ode = user_data;
  realtype h = 0.0;
  if (ARKStepGetErrWeights(ode->mem, ode->ewt) != ARK_SUCCESS ||
      ARKStepGetCurrentStep(ode->mem, &h) != ARK_SUCCESS)
    return -1;
  const size_t n = ode->n;
  const double u = UNIT_ROUNDOFF, srur = sqrt(u);
  const double fnorm = N_VWrmsNorm(fy, ode->ewt);
  const double sigma0 = fnorm != 0.0 ? 1000.0 * fabs(h) * u * (double)n * fnorm : 1.0;
  const double *w = N_VGetArrayPointer(ode->ewt), *f0 = N_VGetArrayPointer(fy);
  double *yd = N_VGetArrayPointer(y), *f1 = N_VGetArrayPointer(tmp1);
  double *col = tb_ode_dense_data(jac);
  for (size_t j = 0; j < n; j++, col += n) {
    const double yj = yd[j];
    const double inc = fmax(srur * fabs(yj), sigma0 / w[j]);
    yd[j] = yj + inc;
    int r = ode->rhs(t, yd, f1, ode->user);
    ode->jac_rhs_evals++;
    yd[j] = yj;
    if (r != 0)
      return r;
    const double inv = 1.0 / inc;
    for (size_t i = 0; i < n; i++)
      col[i] = (f1[i] - f0[i]) * inv;
  }
  return 0;
}

static int cfg_valid(const struct tb_ode_cfg *cfg)
{
  return cfg && cfg->n >= 1 && cfg->n <= TB_ODE_MAX_STATES && cfg->rhs && cfg->rtol > 0.0 &&
         cfg->atol > 0.0 && cfg->max_step_s >= 0.0 && cfg->max_steps >= 0 &&
         (cfg->method == TB_ODE_BDF || cfg->method == TB_ODE_ADAMS || cfg->method == TB_ODE_DIRK);
}

static int cvode_setup(tb_ode *ode, const struct tb_ode_cfg *cfg, double t0_s, SUNContext sctx)
{
  ode->mem = CVodeCreate(cfg->method == TB_ODE_BDF ? CV_BDF : CV_ADAMS, sctx);
  if (!ode->mem)
    return TB_ENOMEM;
  if (CVodeInit(ode->mem, rhs_adapter, t0_s, ode->y) != CV_SUCCESS ||
      CVodeSetUserData(ode->mem, ode) != CV_SUCCESS ||
      CVodeSStolerances(ode->mem, cfg->rtol, cfg->atol) != CV_SUCCESS ||
      CVodeSetMaxNumSteps(ode->mem, cfg->max_steps ? cfg->max_steps : 10000) != CV_SUCCESS)
    return TB_ESOLVER;
  if (cfg->max_step_s > 0.0 && CVodeSetMaxStep(ode->mem, cfg->max_step_s) != CV_SUCCESS)
    return TB_ESOLVER;
  if (cfg->method == TB_ODE_BDF) {
    ode->a = SUNDenseMatrix((sunindextype)cfg->n, (sunindextype)cfg->n, sctx);
    ode->ls = ode->a ? SUNLinSol_Dense(ode->y, ode->a, sctx) : NULL;
    if (!ode->ls || CVodeSetLinearSolver(ode->mem, ode->ls, ode->a) != CV_SUCCESS)
      return TB_ESOLVER;
  } else {
    ode->nls = SUNNonlinSol_FixedPoint(ode->y, 0, sctx);
    if (!ode->nls || CVodeSetNonlinearSolver(ode->mem, ode->nls) != CV_SUCCESS)
      return TB_ESOLVER;
  }
  return TB_OK;
}

static int arkode_setup(tb_ode *ode, const struct tb_ode_cfg *cfg, double t0_s, SUNContext sctx)
{
  ode->ewt = N_VClone(ode->y);
  ode->a = tb_ode_dense_new(cfg->n, sctx);
  ode->ls = tb_ode_dense_solver_new(cfg->n, sctx);
  if (!ode->ewt || !ode->a || !ode->ls)
    return TB_ENOMEM;
  ode->mem = ARKStepCreate(NULL, rhs_adapter, t0_s, ode->y, sctx);
  if (!ode->mem)
    return TB_ENOMEM;
  if (ARKStepSetUserData(ode->mem, ode) != ARK_SUCCESS ||
      ARKStepSStolerances(ode->mem, cfg->rtol, cfg->atol) != ARK_SUCCESS ||
      ARKStepSetMaxNumSteps(ode->mem, cfg->max_steps ? cfg->max_steps : 10000) != ARK_SUCCESS ||
      ARKStepSetTableNum(ode->mem, dirk_table, ARKODE_ERK_NONE) != ARK_SUCCESS ||
      ARKStepSetLinearSolver(ode->mem, ode->ls, ode->a) != ARKLS_SUCCESS ||
      ARKStepSetJacFn(ode->mem, jac_dq) != ARKLS_SUCCESS ||
      ARKStepSetPredictorMethod(ode->mem, dirk_predictor) != ARK_SUCCESS ||
      ARKStepSetDeduceImplicitRhs(ode->mem, SUNFALSE) != ARK_SUCCESS)
    return TB_ESOLVER;
  if (cfg->max_step_s > 0.0 && ARKStepSetMaxStep(ode->mem, cfg->max_step_s) != ARK_SUCCESS)
    return TB_ESOLVER;
  return TB_OK;
}

static void ode_free_solver(tb_ode *ode)
{
  if (ode->method == TB_ODE_DIRK)
    ARKStepFree(&ode->mem);
  else
    CVodeFree(&ode->mem);
  if (ode->nls)
    SUNNonlinSolFree(ode->nls);
  if (ode->ls)
    SUNLinSolFree(ode->ls);
  if (ode->a)
    SUNMatDestroy(ode->a);
  if (ode->ewt)
    N_VDestroy(ode->ewt);
}

int tb_ode_create(tb_ode **out, const struct tb_ode_cfg *cfg, double t0_s, const double *y0)
{
  if (!out || !cfg_valid(cfg) || !y0 || !isfinite(t0_s))
    return TB_EINVAL;
  for (size_t i = 0; i < cfg->n; i++)
    if (!isfinite(y0[i]))
      return TB_EINVAL;

  int ret = TB_ENOMEM;
  tb_ode *ode = calloc(1, sizeof(*ode));
  if (!ode)
    goto err_alloc;
  ode->method = cfg->method;
  ode->rhs = cfg->rhs;
  ode->user = cfg->user;
  ode->n = cfg->n;
  ode->t_s = t0_s;
  if (SUNContext_Create(NULL, &ode->sunctx) != 0)
    goto err_ctx;
  SUNContext sctx = ode->sunctx;
  ode->y = cfg->method == TB_ODE_DIRK ? tb_ode_vector_new(cfg->n, sctx)
                                      : N_VNew_Serial((sunindextype)cfg->n, sctx);
  if (!ode->y)
    goto err_vector;
  for (size_t i = 0; i < cfg->n; i++)
    NV_Ith_S(ode->y, (sunindextype)i) = y0[i];

  ret = cfg->method == TB_ODE_DIRK ? arkode_setup(ode, cfg, t0_s, sctx)
                                   : cvode_setup(ode, cfg, t0_s, sctx);
  if (ret != TB_OK)
    goto err_solver;
  *out = ode;
  return TB_OK;

err_solver:
  ode_free_solver(ode);
  N_VDestroy(ode->y);
err_vector:
  SUNContext_Free(&ode->sunctx);
err_ctx:
  free(ode);
err_alloc:
  return ret;
}

int tb_ode_advance(tb_ode *ode, double t_out_s, double *y)
{
  if (!ode || !y || !isfinite(t_out_s) || t_out_s < ode->t_s)
    return TB_EINVAL;
  /* A zero-length request (within rounding of the current time) returns the state. */
  if (t_out_s - ode->t_s <= 1e-14 * fmax(1.0, fabs(ode->t_s))) {
    const double *yd = N_VGetArrayPointer(ode->y);
    for (size_t i = 0; i < ode->n; i++)
      y[i] = yd[i];
    return TB_OK;
  }
  /* SUNDIALS 6 disables the stop time once reached, so set it on every call. */
  realtype t_ret = ode->t_s;
  if (ode->method == TB_ODE_DIRK) {
    if (ARKStepSetStopTime(ode->mem, t_out_s) != ARK_SUCCESS ||
        ARKStepEvolve(ode->mem, t_out_s, ode->y, &t_ret, ARK_NORMAL) < 0)
      return TB_ESOLVER;
  } else {
    if (CVodeSetStopTime(ode->mem, t_out_s) != CV_SUCCESS ||
        CVode(ode->mem, t_out_s, ode->y, &t_ret, CV_NORMAL) < 0)
      return TB_ESOLVER;
  }
  ode->t_s = t_ret;
  const double *yd = N_VGetArrayPointer(ode->y);
  for (size_t i = 0; i < ode->n; i++)
    y[i] = yd[i];
  return TB_OK;
}

static int cvode_stats(const tb_ode *ode, struct tb_ode_stats *st)
{
  long nje = 0, nfe_ls = 0, nsetups = 0;
  if (CVodeGetNumSteps(ode->mem, &st->steps) != CV_SUCCESS ||
      CVodeGetNumRhsEvals(ode->mem, &st->rhs_evals) != CV_SUCCESS ||
      CVodeGetNumNonlinSolvIters(ode->mem, &st->nonlin_iters) != CV_SUCCESS ||
      CVodeGetNumErrTestFails(ode->mem, &st->err_test_fails) != CV_SUCCESS)
    return TB_ESOLVER;
  if (ode->method == TB_ODE_BDF && (CVodeGetNumJacEvals(ode->mem, &nje) != CVLS_SUCCESS ||
                                    CVodeGetNumLinRhsEvals(ode->mem, &nfe_ls) != CVLS_SUCCESS ||
                                    CVodeGetNumLinSolvSetups(ode->mem, &nsetups) != CV_SUCCESS))
    return TB_ESOLVER;
  st->rhs_evals += nfe_ls;
  st->jac_evals = nje;
  st->lin_setups = nsetups;
  return TB_OK;
}

int tb_ode_reset(tb_ode *ode, double t0_s, const double *y0)
{
  if (!ode || !y0 || !isfinite(t0_s))
    return TB_EINVAL;
  for (size_t i = 0; i < ode->n; i++)
    if (!isfinite(y0[i]))
      return TB_EINVAL;
  double *yd = N_VGetArrayPointer(ode->y);
  for (size_t i = 0; i < ode->n; i++)
    yd[i] = y0[i];
  if (ode->method == TB_ODE_DIRK) {
    if (ARKStepReset(ode->mem, t0_s, ode->y) != ARK_SUCCESS)
      return TB_ESOLVER;
  } else {
    /* CVodeReInit restarts CVODE's counters: keep what they held. */
    struct tb_ode_stats st;
    if (cvode_stats(ode, &st) != TB_OK)
      return TB_ESOLVER;
    ode->before.steps += st.steps;
    ode->before.rhs_evals += st.rhs_evals;
    ode->before.jac_evals += st.jac_evals;
    ode->before.lin_setups += st.lin_setups;
    ode->before.nonlin_iters += st.nonlin_iters;
    ode->before.err_test_fails += st.err_test_fails;
    if (CVodeReInit(ode->mem, t0_s, ode->y) != CV_SUCCESS)
      return TB_ESOLVER;
  }
  ode->t_s = t0_s;
  return TB_OK;
}

double tb_ode_time(const tb_ode *ode)
{
  return ode ? ode->t_s : NAN;
}

long tb_ode_steps(const tb_ode *ode)
{
  long steps = 0;
  if (!ode)
    return -1;
  int ret = ode->method == TB_ODE_DIRK ? ARKStepGetNumSteps(ode->mem, &steps)
                                       : CVodeGetNumSteps(ode->mem, &steps);
  return ret == 0 ? steps : -1;
}

int tb_ode_get_stats(const tb_ode *ode, struct tb_ode_stats *st)
{
  if (!ode || !st)
    return TB_EINVAL;
  *st = (struct tb_ode_stats){0};
  if (ode->method != TB_ODE_DIRK) {
    if (cvode_stats(ode, st) != TB_OK)
      return TB_ESOLVER;
    st->steps += ode->before.steps;
    st->rhs_evals += ode->before.rhs_evals;
    st->jac_evals += ode->before.jac_evals;
    st->lin_setups += ode->before.lin_setups;
    st->nonlin_iters += ode->before.nonlin_iters;
    st->err_test_fails += ode->before.err_test_fails;
    return TB_OK;
  }
  long nfe = 0, nfi = 0;
  if (ARKStepGetNumSteps(ode->mem, &st->steps) != ARK_SUCCESS ||
      ARKStepGetNumRhsEvals(ode->mem, &nfe, &nfi) != ARK_SUCCESS ||
      ARKStepGetNumJacEvals(ode->mem, &st->jac_evals) != ARKLS_SUCCESS ||
      ARKStepGetNumLinSolvSetups(ode->mem, &st->lin_setups) != ARK_SUCCESS ||
      ARKStepGetNumNonlinSolvIters(ode->mem, &st->nonlin_iters) != ARK_SUCCESS ||
      ARKStepGetNumErrTestFails(ode->mem, &st->err_test_fails) != ARK_SUCCESS)
    return TB_ESOLVER;
  st->rhs_evals = nfe + nfi + ode->jac_rhs_evals;
  return TB_OK;
}

void tb_ode_destroy(tb_ode **ode)
{
  if (!ode || !*ode)
    return;
  tb_ode *o = *ode;
  ode_free_solver(o);
  N_VDestroy(o->y);
  SUNContext_Free(&o->sunctx);
  free(o);
  *ode = NULL;
}
