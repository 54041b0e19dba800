/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode private: serial N_Vectors with the hot operations compiled here (vector.c). */
#ifndef TB_ODE_VECTOR_H
#define TB_ODE_VECTOR_H

#include <stddef.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>

#include "kernel.h"

/* A SUNDIALS serial vector of n values (NV_DATA_S layout) whose linear sums, scalings, norms
 * and fused combinations run this file's loops; clones inherit them. Allocates; NULL on
 * failure. Free with N_VDestroy. */
N_Vector tb_ode_vector_new(size_t n, SUNContext ctx);

#endif
