/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode private: a small dense SUNMatrix and its direct linear solver, compiled here (dense.c). */
#ifndef TB_ODE_DENSE_H
#define TB_ODE_DENSE_H

#include <stddef.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "kernel.h"
#include "tb/ode.h"

#define TB_ODE_DENSE_MAX TB_ODE_MAX_STATES

/* An n x n matrix (1 <= n <= TB_ODE_DENSE_MAX), column-major: entry (i, j) at data[j * n + i].
 * Allocates; NULL on failure. Free with SUNMatDestroy. */
SUNMatrix tb_ode_dense_new(size_t n, SUNContext ctx);

/* The matrix's storage (n * n values, column-major). */
double *tb_ode_dense_data(SUNMatrix a);

/* A direct solver for systems with a tb_ode_dense_new matrix: Gauss-Jordan with partial
 * pivoting of the columns that are not columns of the identity, so that states nothing
 * depends on (positions, energy integrals) cost nothing in the factorisation. Allocates; NULL on
 * failure. Free with SUNLinSolFree. */
SUNLinearSolver tb_ode_dense_solver_new(size_t n, SUNContext ctx);

#endif
