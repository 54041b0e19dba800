/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: SUNDIALS serial vectors whose hot operations are this project's compiled loops. */
#include "vector.h"

#include <math.h>

#include <nvector/nvector_serial.h>

/*
 * Why: the SUNDIALS packaged on the target (Debian 12, 6.4.1+dfsg1-3) is built without
 * optimisation; each serial vector operation costs about 20 instructions per element, and
 * with 20 states a DIRK step spends half its time there (docs/plant.md, profile). The
 * operations below keep SUNDIALS' serial layout and semantics (the SUNDIALS serial NVECTOR
 * documentation) and replace only the function pointers, so every clone the integrator
 * makes inherits them. The remaining operations stay SUNDIALS' own.
 */

#define LEN(v)  ((size_t)NV_LENGTH_S(v))
#define DATA(v) NV_DATA_S(v)

TB_ODE_KERNEL static void vec_linearsum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z)
{
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = a * xd[i] + b * yd[i];
}

TB_ODE_KERNEL static void vec_const(realtype c, N_Vector z)
{
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++)
    zd[i] = c;
}

TB_ODE_KERNEL static void vec_prod(N_Vector x, N_Vector y, N_Vector z)
{
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = xd[i] * yd[i];
}

TB_ODE_KERNEL static void vec_div(N_Vector x, N_Vector y, N_Vector z)
{
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = xd[i] / yd[i];
}

TB_ODE_KERNEL static void vec_scale(realtype c, N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = c * xd[i];
}

TB_ODE_KERNEL static void vec_abs(N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = fabs(xd[i]);
}

TB_ODE_KERNEL static void vec_inv(N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = 1.0 / xd[i];
}

TB_ODE_KERNEL static void vec_addconst(N_Vector x, realtype b, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(x); i < n; i++)
    zd[i] = xd[i] + b;
}

static realtype vec_maxnorm(N_Vector x)
{
  const double *xd = DATA(x);
  double m = 0.0;
  for (size_t i = 0, n = LEN(x); i < n; i++)
    m = fabs(xd[i]) > m ? fabs(xd[i]) : m;
  return m;
}

/* Sum of (x_i w_i)^2 in four interleaved partial sums, added at the end in a fixed order:
 * the same result whichever kernel runs, and one the compiler can vectorise without
 * reordering (SUNDIALS sums in one chain; the difference is rounding). */
TB_ODE_KERNEL static realtype vec_wsqrsum(N_Vector x, N_Vector w)
{
  const size_t n = LEN(x);
  const double *xd = DATA(x), *wd = DATA(w);
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (size_t k = 0; k < 4; k++) {
      double p = xd[i + k] * wd[i + k];
      s[k] += p * p;
    }
  for (; i < n; i++) {
    double p = xd[i] * wd[i];
    s[0] += p * p;
  }
  return (s[0] + s[1]) + (s[2] + s[3]);
}

static realtype vec_wrmsnorm(N_Vector x, N_Vector w)
{
  return sqrt(vec_wsqrsum(x, w) / (double)LEN(x));
}

static realtype vec_min(N_Vector x)
{
  const double *xd = DATA(x);
  double m = xd[0];
  for (size_t i = 1, n = LEN(x); i < n; i++)
    m = xd[i] < m ? xd[i] : m;
  return m;
}

/* z += c x for distinct z and x. */
static inline void axpy(size_t n, double c, const double *restrict x, double *restrict z)
{
  for (size_t i = 0; i < n; i++)
    z[i] += c * x[i];
}

/* z = sum c[j] X[j]; z may be X[0] (not another X, as in SUNDIALS' serial version), so the
 * sum is built column by column in SUNDIALS' order. */
TB_ODE_KERNEL static int vec_linearcombination(int nv, realtype *c, N_Vector *X, N_Vector z)
{
  if (nv < 1)
    return -1;
  const size_t n = LEN(z);
  double *zd = DATA(z);
  const double *x0 = DATA(X[0]);
  if (x0 != zd || c[0] != 1.0)
    for (size_t i = 0; i < n; i++)
      zd[i] = c[0] * x0[i];
  for (int j = 1; j < nv; j++)
    axpy(n, c[j], DATA(X[j]), zd);
  return 0;
}

/* Z[j] = a[j] x + Y[j]; Z[j] may be Y[j]. */
TB_ODE_KERNEL static int vec_scaleaddmulti(int nv, realtype *a, N_Vector x, N_Vector *Y,
                                           N_Vector *Z)
{
  const size_t n = LEN(x);
  const double *xd = DATA(x);
  for (int j = 0; j < nv; j++) {
    const double *yd = DATA(Y[j]);
    double *zd = DATA(Z[j]);
    const double aj = a[j];
    for (size_t i = 0; i < n; i++)
      zd[i] = aj * xd[i] + yd[i];
  }
  return 0;
}

N_Vector tb_ode_vector_new(size_t n, SUNContext ctx)
{
  N_Vector v = N_VNew_Serial((sunindextype)n, ctx);
  if (v == NULL)
    return NULL;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = vec_linearsum;
  o->nvconst = vec_const;
  o->nvprod = vec_prod;
  o->nvdiv = vec_div;
  o->nvscale = vec_scale;
  o->nvabs = vec_abs;
  o->nvinv = vec_inv;
  o->nvaddconst = vec_addconst;
  o->nvmaxnorm = vec_maxnorm;
  o->nvmaxnormlocal = vec_maxnorm;
  o->nvwrmsnorm = vec_wrmsnorm;
  o->nvwsqrsumlocal = vec_wsqrsum;
  o->nvmin = vec_min;
  o->nvminlocal = vec_min;
  o->nvlinearcombination = vec_linearcombination;
  o->nvscaleaddmulti = vec_scaleaddmulti;
  return v;
}
