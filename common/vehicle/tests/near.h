/* SPDX-License-Identifier: Apache-2.0 */
/* Test helper: assert |a - b| <= tol for doubles, printing both values on failure. */
#ifndef TB_TEST_NEAR_H
#define TB_TEST_NEAR_H

#include <math.h>

/* cmocka 1.1.5 has no double comparison; include after cmocka.h. */
#define assert_near(a, b, tol)                                                                     \
  do {                                                                                             \
    double a_ = (a), b_ = (b), t_ = (tol);                                                         \
    if (!(fabs(a_ - b_) <= t_)) {                                                                  \
      print_error("%s = %.17g, expected %.17g within %g\n", #a, a_, b_, t_);                       \
      fail();                                                                                      \
    }                                                                                              \
  } while (0)

#endif
