/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode private: how the compiled kernels of dense.c and vector.c are built. */
#ifndef TB_ODE_KERNEL_H
#define TB_ODE_KERNEL_H

/* The compiled kernels (dense.c, vector.c) in two versions, AVX2 and baseline x86-64, picked
 * at load time by the CPU (GCC function multi-versioning). The two give the same results:
 * element-wise loops without contraction (ISO C11 mode keeps a * b + c two operations) and
 * no reordered sums. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(TB_ODE_NO_CLONES)
#define TB_ODE_KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define TB_ODE_KERNEL
#endif

#endif
