/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: CVODE behind a small interface that advances by one period without allocating. */
#include "tb/ode.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

struct tb_ode {
  void *cvode;
  N_Vector y;
  SUNMatrix a;
  SUNLinearSolver ls;
  SUNNonlinearSolver nls;
  tb_ode_rhs_fn rhs;
  void *user;
  size_t n;
  double t_s;
};

/* One SUNContext per process, shared by every integrator (SUNDIALS asks for one per
 * thread of use; creation and destruction are serialised here, stepping is not). */
static pthread_mutex_t ctx_lock = PTHREAD_MUTEX_INITIALIZER;
static SUNContext ctx_shared;
static unsigned ctx_users;

static int ctx_acquire(SUNContext *out)
{
  int ret = TB_OK;
  pthread_mutex_lock(&ctx_lock);
  if (ctx_users == 0 && SUNContext_Create(NULL, &ctx_shared) != 0)
    ret = TB_ENOMEM;
  else {
    ctx_users++;
    *out = ctx_shared;
  }
  pthread_mutex_unlock(&ctx_lock);
  return ret;
}

static void ctx_release(void)
{
  pthread_mutex_lock(&ctx_lock);
  if (ctx_users > 0 && --ctx_users == 0)
    SUNContext_Free(&ctx_shared);
  pthread_mutex_unlock(&ctx_lock);
}

static int rhs_adapter(realtype t, N_Vector y, N_Vector ydot, void *user_data)
{
  tb_ode *ode = user_data;
  return ode->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), ode->user);
}

static int cfg_valid(const struct tb_ode_cfg *cfg)
{
  return cfg && cfg->n >= 1 && cfg->n <= TB_ODE_MAX_STATES && cfg->rhs && cfg->rtol > 0.0 &&
         cfg->atol > 0.0 && cfg->max_step_s >= 0.0 && cfg->max_steps >= 0 &&
         (cfg->method == TB_ODE_BDF || cfg->method == TB_ODE_ADAMS);
}

int tb_ode_create(tb_ode **out, const struct tb_ode_cfg *cfg, double t0_s, const double *y0)
{
  if (!out || !cfg_valid(cfg) || !y0 || !isfinite(t0_s))
    return TB_EINVAL;
  for (size_t i = 0; i < cfg->n; i++)
    if (!isfinite(y0[i]))
      return TB_EINVAL;

  int ret = TB_ENOMEM;
  SUNContext sctx;
  tb_ode *ode = calloc(1, sizeof(*ode));
  if (!ode)
    goto err_alloc;
  ode->rhs = cfg->rhs;
  ode->user = cfg->user;
  ode->n = cfg->n;
  ode->t_s = t0_s;
  if ((ret = ctx_acquire(&sctx)) != TB_OK)
    goto err_ctx;

  ret = TB_ENOMEM;
  ode->y = N_VNew_Serial((sunindextype)cfg->n, sctx);
  if (!ode->y)
    goto err_vector;
  for (size_t i = 0; i < cfg->n; i++)
    NV_Ith_S(ode->y, (sunindextype)i) = y0[i];

  ode->cvode = CVodeCreate(cfg->method == TB_ODE_BDF ? CV_BDF : CV_ADAMS, sctx);
  if (!ode->cvode)
    goto err_cvode;

  ret = TB_ESOLVER;
  if (CVodeInit(ode->cvode, rhs_adapter, t0_s, ode->y) != CV_SUCCESS ||
      CVodeSetUserData(ode->cvode, ode) != CV_SUCCESS ||
      CVodeSStolerances(ode->cvode, cfg->rtol, cfg->atol) != CV_SUCCESS ||
      CVodeSetMaxNumSteps(ode->cvode, cfg->max_steps ? cfg->max_steps : 10000) != CV_SUCCESS)
    goto err_solver;
  if (cfg->max_step_s > 0.0 && CVodeSetMaxStep(ode->cvode, cfg->max_step_s) != CV_SUCCESS)
    goto err_solver;

  if (cfg->method == TB_ODE_BDF) {
    ode->a = SUNDenseMatrix((sunindextype)cfg->n, (sunindextype)cfg->n, sctx);
    ode->ls = ode->a ? SUNLinSol_Dense(ode->y, ode->a, sctx) : NULL;
    if (!ode->ls || CVodeSetLinearSolver(ode->cvode, ode->ls, ode->a) != CV_SUCCESS)
      goto err_solver;
  } else {
    ode->nls = SUNNonlinSol_FixedPoint(ode->y, 0, sctx);
    if (!ode->nls || CVodeSetNonlinearSolver(ode->cvode, ode->nls) != CV_SUCCESS)
      goto err_solver;
  }
  *out = ode;
  return TB_OK;

err_solver:
  if (ode->nls)
    SUNNonlinSolFree(ode->nls);
  if (ode->ls)
    SUNLinSolFree(ode->ls);
  if (ode->a)
    SUNMatDestroy(ode->a);
  CVodeFree(&ode->cvode);
err_cvode:
  N_VDestroy(ode->y);
err_vector:
  ctx_release();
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
  if (CVodeSetStopTime(ode->cvode, t_out_s) != CV_SUCCESS)
    return TB_ESOLVER;
  realtype t_ret = ode->t_s;
  int flag = CVode(ode->cvode, t_out_s, ode->y, &t_ret, CV_NORMAL);
  if (flag < 0)
    return TB_ESOLVER;
  ode->t_s = t_ret;
  const double *yd = N_VGetArrayPointer(ode->y);
  for (size_t i = 0; i < ode->n; i++)
    y[i] = yd[i];
  return TB_OK;
}

int tb_ode_reset(tb_ode *ode, double t0_s, const double *y0)
{
  if (!ode || !y0 || !isfinite(t0_s))
    return TB_EINVAL;
  double *yd = N_VGetArrayPointer(ode->y);
  for (size_t i = 0; i < ode->n; i++) {
    if (!isfinite(y0[i]))
      return TB_EINVAL;
    yd[i] = y0[i];
  }
  if (CVodeReInit(ode->cvode, t0_s, ode->y) != CV_SUCCESS)
    return TB_ESOLVER;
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
  if (!ode || CVodeGetNumSteps(ode->cvode, &steps) != CV_SUCCESS)
    return -1;
  return steps;
}

void tb_ode_destroy(tb_ode **ode)
{
  if (!ode || !*ode)
    return;
  tb_ode *o = *ode;
  CVodeFree(&o->cvode);
  if (o->nls)
    SUNNonlinSolFree(o->nls);
  if (o->ls)
    SUNLinSolFree(o->ls);
  if (o->a)
    SUNMatDestroy(o->a);
  N_VDestroy(o->y);
  free(o);
  ctx_release();
  *ode = NULL;
}
