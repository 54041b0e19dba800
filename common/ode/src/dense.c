/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: a small dense SUNMatrix and a direct linear solver that skips identity columns. */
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
 *   M = [ M_AA  0 ]    so   x_A = M_AA^-1 b_A      (Gauss-Jordan, partial pivoting)
 *       [ M_PA  I ]         x_P = b_P - M_PA x_A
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
  size_t m;        /* active columns */
  size_t np;       /* passive columns */
  size_t *act;     /* [n] active state indices */
  size_t *pas;     /* [n] passive state indices */
  double *gj;      /* [2 n * n] Gauss-Jordan work: [M_AA | I] -> [I | M_AA^-1], row-major */
  double *mpa;     /* [n * n] -M_PA M_AA^-1, np x m, row-major */
  double *sol;     /* [n * n] the solve operator [M_AA^-1; -M_PA M_AA^-1], (m + np) x m */
  bool contiguous; /* act = 0..m-1 and pas = m..n-1: no gather, no scatter */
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

/* row[j] -= f * src[j], j < len: the elimination's one loop. */
TB_ODE_KERNEL static void row_axpy(size_t len, double f, const double *restrict src,
                                   double *restrict row)
{
  for (size_t j = 0; j < len; j++)
    row[j] -= f * src[j];
}

/*
 * Gauss-Jordan elimination with partial pivoting on [A | I] (m x 2m, row-major, in g) until
 * the left half is I; the right half is then A^-1 (Golub & Van Loan, Matrix Computations,
 * §3.4 for the pivoting). False when a pivot is zero. Each elimination is a contiguous row
 * update, which vectorises.
 */
static bool gauss_jordan(double *g, size_t m)
{
  const size_t w = 2 * m;
  for (size_t k = 0; k < m; k++) {
    size_t p = k;
    double big = fabs(g[k * w + k]);
    for (size_t i = k + 1; i < m; i++)
      if (fabs(g[i * w + k]) > big) {
        big = fabs(g[i * w + k]);
        p = i;
      }
    if (big == 0.0)
      return false;
    if (p != k)
      for (size_t j = 0; j < w; j++) {
        double t = g[k * w + j];
        g[k * w + j] = g[p * w + j];
        g[p * w + j] = t;
      }
    double *rk = g + k * w;
    const double inv = 1.0 / rk[k];
    for (size_t j = 0; j < w; j++)
      rk[j] *= inv;
    for (size_t i = 0; i < m; i++) {
      const double f = g[i * w + k];
      if (i != k && f != 0.0)
        row_axpy(w, f, rk, g + i * w);
    }
  }
  return true;
}

/*
 * Setup inverts M_AA and forms the whole solve as one (m + np) x m matrix, column-major: the
 * columns of M_AA^-1 over -M_PA M_AA^-1. A solve is then one matrix-vector product of
 * contiguous columns, which vectorises; setups are rare (an integrator keeps its Newton matrix
 * over many steps), solves are several per step. The inverse's error is of the LU solve's
 * order (cond(M) times the roundoff) and enters only the Newton corrections, which the
 * iteration itself checks.
 */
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
  const size_t m = l->m, np = l->np, rows = m + np, w = 2 * m;
  l->contiguous = true;
  for (size_t r = 0; r < m; r++)
    l->contiguous &= l->act[r] == r;
  double *g = l->gj;
  for (size_t r = 0; r < m; r++) {
    double *gr = g + r * w;
    for (size_t c = 0; c < m; c++) {
      gr[c] = d[l->act[c] * n + l->act[r]];
      gr[m + c] = r == c ? 1.0 : 0.0;
    }
  }
  if (!gauss_jordan(g, m))
    return (int)(l->last_flag = SUNLS_LUFACT_FAIL); /* recoverable: a smaller step */
  /* The passive rows, -M_PA M_AA^-1: each a combination of the rows of the inverse. */
  double *q = l->mpa;
  for (size_t r = 0; r < np; r++) {
    double *qr = q + r * m;
    for (size_t c = 0; c < m; c++)
      qr[c] = 0.0;
    for (size_t k = 0; k < m; k++) {
      const double f = d[l->act[k] * n + l->pas[r]];
      if (f != 0.0)
        row_axpy(m, f, g + k * w + m, qr);
    }
  }
  for (size_t c = 0; c < m; c++) {
    double *col = l->sol + c * rows;
    for (size_t r = 0; r < m; r++)
      col[r] = g[r * w + m + c];
    for (size_t r = 0; r < np; r++)
      col[m + r] = q[r * m + c];
  }
  return (int)(l->last_flag = SUNLS_SUCCESS);
}

/* acc (rows) += sol (rows x m, column-major) b (m): the solve's one loop. */
TB_ODE_KERNEL static void matvec_acc(size_t rows, size_t m, const double *restrict sol,
                                     const double *restrict b, double *restrict acc)
{
  for (size_t c = 0; c < m; c++) {
    const double bc = b[c];
    const double *col = sol + c * rows;
    for (size_t r = 0; r < rows; r++)
      acc[r] += col[r] * bc;
  }
}

/* x = M^-1 b; x and b may be the same vector (b is read before x is written). */
static int ls_solve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype tol)
{
  (void)a;
  (void)tol;
  const struct dense_ls *l = LS(s);
  const size_t m = l->m, np = l->np, n = m + np;
  const double *bd = N_VGetArrayPointer(b);
  double *xd = N_VGetArrayPointer(x);
  double bb[TB_ODE_DENSE_MAX], acc[TB_ODE_DENSE_MAX];
  if (l->contiguous) {
    memcpy(bb, bd, m * sizeof bb[0]);
    for (size_t r = 0; r < m; r++)
      acc[r] = 0.0;
    memcpy(acc + m, bd + m, np * sizeof acc[0]);
  } else {
    for (size_t r = 0; r < m; r++) {
      bb[r] = bd[l->act[r]];
      acc[r] = 0.0;
    }
    for (size_t r = 0; r < np; r++)
      acc[m + r] = bd[l->pas[r]];
  }
  matvec_acc(n, m, l->sol, bb, acc);
  if (l->contiguous) {
    memcpy(xd, acc, n * sizeof acc[0]);
  } else {
    for (size_t r = 0; r < m; r++)
      xd[l->act[r]] = acc[r];
    for (size_t r = 0; r < np; r++)
      xd[l->pas[r]] = acc[m + r];
  }
  return (int)SUNLS_SUCCESS;
}

static sunindextype ls_lastflag(SUNLinearSolver s)
{
  return LS(s)->last_flag;
}

static int ls_space(SUNLinearSolver s, long *lenrw, long *leniw)
{
  const size_t n = LS(s)->n;
  *lenrw = (long)(4 * n * n);
  *leniw = (long)(2 * n + 3);
  return SUNLS_SUCCESS;
}

static void ls_content_free(struct dense_ls *l)
{
  free(l->act);
  free(l->pas);
  free(l->gj);
  free(l->mpa);
  free(l->sol);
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
  l->gj = calloc(2 * n * n, sizeof *l->gj);
  l->mpa = calloc(n * n, sizeof *l->mpa);
  l->sol = calloc(n * n, sizeof *l->sol);
  if (!l->act || !l->pas || !l->gj || !l->mpa || !l->sol)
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
