/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ode: a thin wrapper over SUNDIALS CVODE that advances a small ODE by one period. */
#ifndef TB_ODE_H
#define TB_ODE_H

#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Right-hand side dy/dt = f(t, y).
 * @param t_s   time in seconds
 * @param y     state, n values (read only)
 * @param ydot  derivative, n values (written)
 * @param user  the cfg.user pointer
 * @return 0 on success, > 0 for a recoverable error (the solver retries with a smaller
 *         step), < 0 to stop the integration (tb_ode_advance returns TB_ESOLVER).
 */
typedef int (*tb_ode_rhs_fn)(double t_s, const double *y, double *ydot, void *user);

enum tb_ode_method {
  TB_ODE_BDF,   /**< stiff problems: CVODE BDF with Newton iteration and a dense linear solver */
  TB_ODE_ADAMS, /**< non-stiff problems: CVODE Adams-Moulton with fixed-point iteration */
  TB_ODE_DIRK   /**< stiff problems whose inputs are held over each advance and jump between
                     them (a zero-order hold): ARKODE's ESDIRK4(3)6L[2]SA, order 4, L-stable
                     with an L-stable error estimate, Newton with difference-quotient
                     Jacobians and a dense solver compiled here. A one-step method starts each
                     step from the state alone, so a jump at an advance boundary needs no
                     tb_ode_reset (BDF's history would span it and need a restart). */
};

struct tb_ode_cfg {
  size_t n;                  /**< number of states, 1..TB_ODE_MAX_STATES */
  tb_ode_rhs_fn rhs;         /**< right-hand side, not NULL */
  void *user;                /**< passed to rhs */
  enum tb_ode_method method; /**< integration method */
  double rtol;               /**< relative tolerance, > 0 (1e-8 is a good default) */
  double atol;               /**< absolute tolerance for every state, > 0 */
  double max_step_s;         /**< largest internal step, 0 for no limit */
  long max_steps;            /**< internal steps allowed per tb_ode_advance, 0 for 10000 */
};

#define TB_ODE_MAX_STATES 64

typedef struct tb_ode tb_ode;

/**
 * Create an integrator at (t0_s, y0). Allocates (SUNDIALS memory); not cycle-safe.
 * With TB_ODE_DIRK the vector operations and the linear algebra are this library's own
 * compiled loops (src/vector.c, src/dense.c), not the packaged SUNDIALS ones.
 * Each integrator owns its SUNContext (created here, freed by tb_ode_destroy), so
 * integrators may be created, stepped and destroyed in any threads at once; one integrator
 * is used by one thread at a time.
 * @return TB_OK, TB_EINVAL (bad cfg), TB_ENOMEM or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_ode_create(tb_ode **out, const struct tb_ode_cfg *cfg, double t0_s,
                                const double *y0);

/**
 * Integrate to exactly t_out_s (never past it: the solver's stop time is set there) and
 * copy the state into y (n values). Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (t_out_s before the current time, NULL y) or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_ode_advance(tb_ode *ode, double t_out_s, double *y);

/**
 * Restart the integration from (t0_s, y0), e.g. after a discontinuity in the inputs or
 * a state jump. Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL or TB_ESOLVER.
 */
TB_MUST_CHECK int tb_ode_reset(tb_ode *ode, double t0_s, const double *y0);

/** Current time of the integrator in seconds. Cycle-safe. */
double tb_ode_time(const tb_ode *ode);

/** Internal steps taken since creation (CVODE methods: since the last tb_ode_reset, which
 * restarts CVODE's counters). For diagnostics; cycle-safe. */
long tb_ode_steps(const tb_ode *ode);

/** Work counters since creation (tb_ode_reset included), for benchmarks and diagnostics. */
struct tb_ode_stats {
  long steps;          /**< internal steps taken */
  long rhs_evals;      /**< right-hand-side calls, those for Jacobians included */
  long jac_evals;      /**< Jacobian evaluations (BDF, DIRK) */
  long lin_setups;     /**< factorisations of the Newton matrix (BDF, DIRK) */
  long nonlin_iters;   /**< nonlinear-solver iterations */
  long err_test_fails; /**< steps rejected by the local error test */
};

/** Fill st with the work counters. Does not allocate; cycle-safe.
 * @return TB_OK, TB_EINVAL (NULL argument) or TB_ESOLVER. */
TB_MUST_CHECK int tb_ode_get_stats(const tb_ode *ode, struct tb_ode_stats *st);

/** Free an integrator and clear *ode; NULL and *ode == NULL are accepted. */
void tb_ode_destroy(tb_ode **ode);

#ifdef __cplusplus
}
#endif
#endif
