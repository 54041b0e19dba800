/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: a small dense SUNMatrix and an LU linear solver that skips identity columns. */
#include "dense.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>

/*
 * Why not SUNDIALS' dense matrix and solver: the packaged SUNDIALS is built without
 * optimisation (vector.c), and its LU of the full system also factors the columns of states
 * that no right-hand side depends on. The Newton matrix M = I - gamma J has a column e_j for
 * such a state j (a position, an energy integral): J's column j is zero. Ordering the states
 * as active A (columns not e_j) and passive P:
 *
 *   M = [ M_AA  0 ]    so   M_AA x_A = b_A         (LU with partial pivoting)
 *       [ M_PA  I ]         x_P = b_P - M_PA x_A   (the nonzeros of M_PA only)
 *
 * The matrix implements the operations the CVODE and ARKODE linear-solver interfaces use
 * with a user Jacobian: clone, destroy, zero, copy, scale-add-identity (SUNMatrix docs).
 */

struct dense_mat {
  size_t n;
  double *data; /* column-major */
};

#define MAT(A) ((struct dense_mat *)(A)->content)

static SUNMatrix_ID mat_getid(SUNMatrix a)
{
  (void)a;
  return SUNMATRIX_CUSTOM;
}

static SUNMatrix mat_clone(SUNMatrix a)
{
  return tb_ode_dense_new(MAT(a)->n, a->sunctx);
}

static void mat_destroy(SUNMatrix a)
{
  if (a == NULL)
    return;
  if (a->content != NULL) {
    free(MAT(a)->data);
    free(a->content);
    a->content = NULL;
  }
  SUNMatFreeEmpty(a);
}

static int mat_zero(SUNMatrix a)
{
  memset(MAT(a)->data, 0, MAT(a)->n * MAT(a)->n * sizeof(double));
  return SUNMAT_SUCCESS;
}

static int mat_copy(SUNMatrix a, SUNMatrix b)
{
  if (MAT(a)->n != MAT(b)->n)
    return SUNMAT_ILL_INPUT;
  memcpy(MAT(b)->data, MAT(a)->data, MAT(a)->n * MAT(a)->n * sizeof(double));
  return SUNMAT_SUCCESS;
}

/* A = c A + I */
static int mat_scaleaddi(realtype c, SUNMatrix a)
{
  const size_t n = MAT(a)->n;
  double *d = MAT(a)->data;
  for (size_t k = 0; k < n * n; k++)
    d[k] *= c;
  for (size_t i = 0; i < n; i++)
    d[i * n + i] += 1.0;
  return SUNMAT_SUCCESS;
}

/* A = c A + B */
static int mat_scaleadd(realtype c, SUNMatrix a, SUNMatrix b)
{
  const size_t n = MAT(a)->n;
  if (MAT(b)->n != n)
    return SUNMAT_ILL_INPUT;
  double *d = MAT(a)->data;
  const double *e = MAT(b)->data;
  for (size_t k = 0; k < n * n; k++)
    d[k] = c * d[k] + e[k];
  return SUNMAT_SUCCESS;
}

/* y = A x */
static int mat_matvec(SUNMatrix a, N_Vector x, N_Vector y)
{
  const size_t n = MAT(a)->n;
  const double *d = MAT(a)->data, *xd = N_VGetArrayPointer(x);
  double *yd = N_VGetArrayPointer(y);
  if (xd == yd)
    return SUNMAT_ILL_INPUT;
  for (size_t i = 0; i < n; i++)
    yd[i] = 0.0;
  for (size_t j = 0; j < n; j++)
    for (size_t i = 0; i < n; i++)
      yd[i] += d[j * n + i] * xd[j];
  return SUNMAT_SUCCESS;
}

static int mat_space(SUNMatrix a, long *lenrw, long *leniw)
{
  *lenrw = (long)(MAT(a)->n * MAT(a)->n);
  *leniw = 2;
  return SUNMAT_SUCCESS;
}

SUNMatrix tb_ode_dense_new(size_t n, SUNContext ctx)
{
  if (n == 0 || n > TB_ODE_DENSE_MAX)
    return NULL;
  SUNMatrix a = SUNMatNewEmpty(ctx);
  if (a == NULL)
    goto err_empty;
  struct dense_mat *m = calloc(1, sizeof *m);
  if (m == NULL)
    goto err_content;
  m->n = n;
  m->data = calloc(n * n, sizeof(double));
  if (m->data == NULL)
    goto err_data;
  a->content = m;
  a->ops->getid = mat_getid;
  a->ops->clone = mat_clone;
  a->ops->destroy = mat_destroy;
  a->ops->zero = mat_zero;
  a->ops->copy = mat_copy;
  a->ops->scaleadd = mat_scaleadd;
  a->ops->scaleaddi = mat_scaleaddi;
  a->ops->matvec = mat_matvec;
  a->ops->space = mat_space;
  return a;

err_data:
  free(m);
err_content:
  SUNMatFreeEmpty(a);
err_empty:
  return NULL;
}

double *tb_ode_dense_data(SUNMatrix a)
{
  return MAT(a)->data;
}

/* ------------------------------------------------------------------------------------- */

struct dense_ls {
  size_t n;
  size_t m;      /* active columns */
  size_t np;     /* passive columns */
  size_t *act;   /* [n] active state indices */
  size_t *pas;   /* [n] passive state indices */
  size_t *piv;   /* [n] row swapped with row k at step k */
  double *lu;    /* [m * m] column-major: L below the diagonal (unit), U on and above */
  double *inv_d; /* [m] 1 / U(k, k) */
  size_t ncpl;   /* nonzeros of M_PA */
  size_t *cpl_r; /* [n * n] row in pas[] */
  size_t *cpl_c; /* [n * n] column in act[] */
  double *cpl_v; /* [n * n] value */
  sunindextype last_flag;
};

#define LS(S) ((struct dense_ls *)(S)->content)

static SUNLinearSolver_Type ls_gettype(SUNLinearSolver s)
{
  (void)s;
  return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID ls_getid(SUNLinearSolver s)
{
  (void)s;
  return SUNLINEARSOLVER_CUSTOM;
}

static int ls_initialize(SUNLinearSolver s)
{
  LS(s)->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

static bool identity_column(const double *col, size_t n, size_t j)
{
  for (size_t i = 0; i < n; i++)
    if (col[i] != (i == j ? 1.0 : 0.0))
      return false;
  return true;
}

static int ls_setup(SUNLinearSolver s, SUNMatrix a)
{
  struct dense_ls *l = LS(s);
  const size_t n = l->n;
  if (a == NULL || MAT(a)->n != n)
    return (int)(l->last_flag = SUNLS_ILL_INPUT);
  const double *d = MAT(a)->data;

  l->m = l->np = 0;
  for (size_t j = 0; j < n; j++) {
    if (identity_column(d + j * n, n, j))
      l->pas[l->np++] = j;
    else
      l->act[l->m++] = j;
  }
  const size_t m = l->m;
  for (size_t c = 0; c < m; c++)
    for (size_t r = 0; r < m; r++)
      l->lu[c * m + r] = d[l->act[c] * n + l->act[r]];
  l->ncpl = 0;
  for (size_t c = 0; c < m; c++)
    for (size_t r = 0; r < l->np; r++) {
      double v = d[l->act[c] * n + l->pas[r]];
      if (v != 0.0) {
        l->cpl_r[l->ncpl] = r;
        l->cpl_c[l->ncpl] = c;
        l->cpl_v[l->ncpl++] = v;
      }
    }

  /* Gaussian elimination with partial pivoting (Golub & Van Loan, Matrix Computations, §3.4). */
  double *lu = l->lu;
  for (size_t k = 0; k < m; k++) {
    size_t p = k;
    double big = fabs(lu[k * m + k]);
    for (size_t i = k + 1; i < m; i++)
      if (fabs(lu[k * m + i]) > big) {
        big = fabs(lu[k * m + i]);
        p = i;
      }
    l->piv[k] = p;
    if (big == 0.0)
      return (int)(l->last_flag = SUNLS_LUFACT_FAIL); /* recoverable: a smaller step */
    if (p != k)
      for (size_t j = 0; j < m; j++) {
        double t = lu[j * m + k];
        lu[j * m + k] = lu[j * m + p];
        lu[j * m + p] = t;
      }
    const double inv = 1.0 / lu[k * m + k];
    l->inv_d[k] = inv;
    double *colk = lu + k * m;
    for (size_t i = k + 1; i < m; i++)
      colk[i] *= inv;
    for (size_t j = k + 1; j < m; j++) {
      double *colj = lu + j * m;
      const double f = colj[k];
      if (f != 0.0)
        for (size_t i = k + 1; i < m; i++)
          colj[i] -= f * colk[i];
    }
  }
  return (int)(l->last_flag = SUNLS_SUCCESS);
}

/* x = M^-1 b; x and b may be the same vector (b is read before x is written). */
static int ls_solve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype tol)
{
  (void)a;
  (void)tol;
  const struct dense_ls *l = LS(s);
  const size_t m = l->m, np = l->np;
  const double *bd = N_VGetArrayPointer(b);
  double *xd = N_VGetArrayPointer(x);
  double z[TB_ODE_DENSE_MAX], zp[TB_ODE_DENSE_MAX];
  for (size_t r = 0; r < m; r++)
    z[r] = bd[l->act[r]];
  for (size_t r = 0; r < np; r++)
    zp[r] = bd[l->pas[r]];
  const double *lu = l->lu;
  for (size_t k = 0; k < m; k++) {
    const size_t p = l->piv[k];
    if (p != k) {
      double t = z[k];
      z[k] = z[p];
      z[p] = t;
    }
    const double zk = z[k];
    if (zk != 0.0)
      for (size_t i = k + 1; i < m; i++)
        z[i] -= lu[k * m + i] * zk;
  }
  for (size_t k = m; k-- > 0;) {
    const double zk = z[k] * l->inv_d[k];
    z[k] = zk;
    if (zk != 0.0)
      for (size_t i = 0; i < k; i++)
        z[i] -= lu[k * m + i] * zk;
  }
  for (size_t q = 0; q < l->ncpl; q++)
    zp[l->cpl_r[q]] -= l->cpl_v[q] * z[l->cpl_c[q]];
  for (size_t r = 0; r < m; r++)
    xd[l->act[r]] = z[r];
  for (size_t r = 0; r < np; r++)
    xd[l->pas[r]] = zp[r];
  return (int)SUNLS_SUCCESS;
}

static sunindextype ls_lastflag(SUNLinearSolver s)
{
  return LS(s)->last_flag;
}

static int ls_space(SUNLinearSolver s, long *lenrw, long *leniw)
{
  const size_t n = LS(s)->n;
  *lenrw = (long)(2 * n * n + n);
  *leniw = (long)(5 * n + 2 * n * n);
  return SUNLS_SUCCESS;
}

static void ls_content_free(struct dense_ls *l)
{
  free(l->act);
  free(l->pas);
  free(l->piv);
  free(l->lu);
  free(l->inv_d);
  free(l->cpl_r);
  free(l->cpl_c);
  free(l->cpl_v);
  free(l);
}

static int ls_free(SUNLinearSolver s)
{
  if (s == NULL)
    return SUNLS_SUCCESS;
  if (s->content != NULL) {
    ls_content_free(LS(s));
    s->content = NULL;
  }
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

SUNLinearSolver tb_ode_dense_solver_new(size_t n, SUNContext ctx)
{
  if (n == 0 || n > TB_ODE_DENSE_MAX)
    return NULL;
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (s == NULL)
    goto err_empty;
  struct dense_ls *l = calloc(1, sizeof *l);
  if (l == NULL)
    goto err_content;
  l->n = n;
  l->act = calloc(n, sizeof *l->act);
  l->pas = calloc(n, sizeof *l->pas);
  l->piv = calloc(n, sizeof *l->piv);
  l->lu = calloc(n * n, sizeof *l->lu);
  l->inv_d = calloc(n, sizeof *l->inv_d);
  l->cpl_r = calloc(n * n, sizeof *l->cpl_r);
  l->cpl_c = calloc(n * n, sizeof *l->cpl_c);
  l->cpl_v = calloc(n * n, sizeof *l->cpl_v);
  if (!l->act || !l->pas || !l->piv || !l->lu || !l->inv_d || !l->cpl_r || !l->cpl_c || !l->cpl_v)
    goto err_arrays;
  s->content = l;
  s->ops->gettype = ls_gettype;
  s->ops->getid = ls_getid;
  s->ops->initialize = ls_initialize;
  s->ops->setup = ls_setup;
  s->ops->solve = ls_solve;
  s->ops->lastflag = ls_lastflag;
  s->ops->space = ls_space;
  s->ops->free = ls_free;
  return s;

err_arrays:
  ls_content_free(l);
err_content:
  SUNLinSolFreeEmpty(s);
err_empty:
  return NULL;
}
