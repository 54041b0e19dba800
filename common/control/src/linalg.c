/* SPDX-License-Identifier: Apache-2.0 */
/* Small dense linear algebra for discretising transfer functions (init time only). */
#include "linalg.h"

#include <math.h>
#include <string.h>

int tb_la_inverse(const tb_la_mat m, unsigned n, tb_la_mat inv)
{
  tb_la_mat a;
  memcpy(a, m, sizeof a);
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++)
      inv[i][j] = i == j ? 1.0 : 0.0;
  double scale = 0.0;
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++)
      scale = fmax(scale, fabs(a[i][j]));
  if (scale == 0.0)
    return -1;
  for (unsigned col = 0; col < n; col++) {
    unsigned piv = col;
    for (unsigned r = col + 1; r < n; r++)
      if (fabs(a[r][col]) > fabs(a[piv][col]))
        piv = r;
    if (fabs(a[piv][col]) <= 1e-14 * scale)
      return -1;
    if (piv != col) {
      for (unsigned j = 0; j < n; j++) {
        double t = a[col][j];
        a[col][j] = a[piv][j];
        a[piv][j] = t;
        t = inv[col][j];
        inv[col][j] = inv[piv][j];
        inv[piv][j] = t;
      }
    }
    const double p = a[col][col];
    for (unsigned j = 0; j < n; j++) {
      a[col][j] /= p;
      inv[col][j] /= p;
    }
    for (unsigned r = 0; r < n; r++) {
      if (r == col)
        continue;
      const double f = a[r][col];
      if (f == 0.0)
        continue;
      for (unsigned j = 0; j < n; j++) {
        a[r][j] -= f * a[col][j];
        inv[r][j] -= f * inv[col][j];
      }
    }
  }
  return 0;
}

void tb_la_mul(const tb_la_mat a, const tb_la_mat b, unsigned n, tb_la_mat out)
{
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++) {
      double s = 0.0;
      for (unsigned k = 0; k < n; k++)
        s += a[i][k] * b[k][j];
      out[i][j] = s;
    }
}

void tb_la_expm(const tb_la_mat m, unsigned n, tb_la_mat out)
{
  /* Scale so that the 1-norm is below 0.5, sum 20 Taylor terms (truncation < 0.5^21/21!),
   * then square back. */
  double norm = 0.0;
  for (unsigned j = 0; j < n; j++) {
    double s = 0.0;
    for (unsigned i = 0; i < n; i++)
      s += fabs(m[i][j]);
    norm = fmax(norm, s);
  }
  int sq = 0;
  while (norm > 0.5 && sq < 60) {
    norm *= 0.5;
    sq++;
  }
  const double f = ldexp(1.0, -sq);
  tb_la_mat a, term, tmp;
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++) {
      a[i][j] = m[i][j] * f;
      term[i][j] = i == j ? 1.0 : 0.0;
      out[i][j] = term[i][j];
    }
  for (int k = 1; k <= 20; k++) {
    tb_la_mul(term, a, n, tmp);
    for (unsigned i = 0; i < n; i++)
      for (unsigned j = 0; j < n; j++) {
        term[i][j] = tmp[i][j] / k;
        out[i][j] += term[i][j];
      }
  }
  for (int s = 0; s < sq; s++) {
    tb_la_mul(out, out, n, tmp);
    memcpy(out, tmp, sizeof tmp);
  }
}
