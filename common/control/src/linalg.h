/* SPDX-License-Identifier: Apache-2.0 */
/* Private dense linear algebra for small (<= 8x8) matrices: solve, inverse, exponential. */
#ifndef TB_CTL_LINALG_H
#define TB_CTL_LINALG_H

#define TB_LA_MAX 8

/** Row-major n×n matrix in a fixed TB_LA_MAX×TB_LA_MAX array. */
typedef double tb_la_mat[TB_LA_MAX][TB_LA_MAX];

/** inv = m⁻¹ by Gauss-Jordan with partial pivoting. Returns 0, or -1 if singular. */
int tb_la_inverse(const tb_la_mat m, unsigned n, tb_la_mat inv);

/** out = a · b. out may not alias a or b. */
void tb_la_mul(const tb_la_mat a, const tb_la_mat b, unsigned n, tb_la_mat out);

/** out = e^m by scaling and squaring with a Taylor series. */
void tb_la_expm(const tb_la_mat m, unsigned n, tb_la_mat out);

#endif
