/* SPDX-License-Identifier: Apache-2.0 */
/* tb_analysis filters: the zero-phase low-pass that the command's chatter is measured with. */
#include <math.h>

#include "tb/analysis.h"

/* 2nd-order Butterworth low-pass by the bilinear transform with the cut-off pre-warped, run
 * forward then backward (zero phase, |H|² of the single pass), each pass started at rest on
 * its first input. Written by hand: no filter library is a dependency here, and it is a
 * dozen lines. */
void tb_an_lowpass_zero_phase(const double *x, double *y, size_t n, double fc_hz, double dt_s)
{
  if (!x || !y || n == 0)
    return;
  const double k = tan(M_PI * fc_hz * dt_s), q = M_SQRT2;
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - q * k + k * k) * norm;
  for (int pass = 0; pass < 2; pass++) {
    const double *in = pass == 0 ? x : y;
    double x1 = in[pass == 0 ? 0 : n - 1], x2 = x1, y1 = x1, y2 = x1;
    for (size_t j = 0; j < n; j++) {
      size_t i = pass == 0 ? j : n - 1 - j;
      double xi = in[i];
      double yi = b0 * xi + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = xi, y2 = y1, y1 = yi;
      y[i] = yi;
    }
  }
}
