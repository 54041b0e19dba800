/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ctl blocks: transfer functions, Tustin/ZOH discretisation, PI with anti-windup, rate limiter.
 */
#include "tb/control.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "linalg.h"

int tb_ctl_tf_set(struct tb_ctl_tf *tf, const double *num, unsigned n_num, const double *den,
                  unsigned n_den)
{
  if (!tf || !num || !den)
    return TB_EINVAL;
  while (n_num > 1 && num[n_num - 1] == 0.0)
    n_num--;
  while (n_den > 0 && den[n_den - 1] == 0.0)
    n_den--;
  if (n_num < 1 || n_den < 1 || n_num > TB_CTL_MAX_ORDER + 1 || n_den > TB_CTL_MAX_ORDER + 1 ||
      n_num > n_den)
    return TB_EINVAL;
  for (unsigned i = 0; i < n_num; i++)
    if (!isfinite(num[i]))
      return TB_EINVAL;
  for (unsigned i = 0; i < n_den; i++)
    if (!isfinite(den[i]))
      return TB_EINVAL;
  memset(tf, 0, sizeof *tf);
  tf->n_num = n_num;
  tf->n_den = n_den;
  memcpy(tf->num, num, n_num * sizeof num[0]);
  memcpy(tf->den, den, n_den * sizeof den[0]);
  return TB_OK;
}

static void poly_mul(const double *a, unsigned na, const double *b, unsigned nb, double *out)
{
  for (unsigned i = 0; i < na + nb - 1; i++)
    out[i] = 0.0;
  for (unsigned i = 0; i < na; i++)
    for (unsigned j = 0; j < nb; j++)
      out[i + j] += a[i] * b[j];
}

int tb_ctl_tf_series(struct tb_ctl_tf *out, const struct tb_ctl_tf *a, const struct tb_ctl_tf *b)
{
  if (!out || !a || !b || a->n_den + b->n_den - 1 > TB_CTL_MAX_ORDER + 1)
    return TB_EINVAL;
  double num[2 * TB_CTL_MAX_ORDER + 1], den[2 * TB_CTL_MAX_ORDER + 1];
  poly_mul(a->num, a->n_num, b->num, b->n_num, num);
  poly_mul(a->den, a->n_den, b->den, b->n_den, den);
  return tb_ctl_tf_set(out, num, a->n_num + b->n_num - 1, den, a->n_den + b->n_den - 1);
}

int tb_ctl_tf_binomial(struct tb_ctl_tf *tf, unsigned order, double tau_s)
{
  if (!tf || order < 1 || order > TB_CTL_MAX_ORDER || !(tau_s > 0.0) || !isfinite(tau_s))
    return TB_EINVAL;
  double den[TB_CTL_MAX_ORDER + 1] = {1.0};
  const double lin[2] = {1.0, tau_s};
  double tmp[TB_CTL_MAX_ORDER + 1];
  for (unsigned k = 0; k < order; k++) {
    poly_mul(den, k + 1, lin, 2, tmp);
    memcpy(den, tmp, (k + 2) * sizeof tmp[0]);
  }
  const double one = 1.0;
  return tb_ctl_tf_set(tf, &one, 1, den, order + 1);
}

static double complex poly_eval(const double *p, unsigned n, double complex s)
{
  double complex v = 0.0;
  for (unsigned i = n; i-- > 0;)
    v = v * s + p[i];
  return v;
}

void tb_ctl_tf_freq(const struct tb_ctl_tf *tf, double w_rad_s, double *mag, double *phase_rad)
{
  const double complex s = I * w_rad_s;
  const double complex h = poly_eval(tf->num, tf->n_num, s) / poly_eval(tf->den, tf->n_den, s);
  if (mag)
    *mag = cabs(h);
  if (phase_rad)
    *phase_rad = carg(h);
}

/* Controllable canonical form of a proper tf: x' = A x + B u, y = C x + D u. */
struct css {
  unsigned n;
  tb_la_mat a;
  double b[TB_LA_MAX], c[TB_LA_MAX], d;
};

static void css_from_tf(struct css *ss, const struct tb_ctl_tf *tf)
{
  memset(ss, 0, sizeof *ss);
  const unsigned n = tf->n_den - 1;
  const double lead = tf->den[n];
  double b[TB_CTL_MAX_ORDER + 1] = {0};
  for (unsigned i = 0; i < tf->n_num; i++)
    b[i] = tf->num[i] / lead;
  ss->n = n;
  ss->d = b[n];
  if (n == 0)
    return;
  /* Companion form scaled by the pole magnitude w0 = |a0|^(1/n) (x̃_i = x_i / w0^i), so
   * that every entry of A is of order w0: the plain companion form of a 5th-order
   * binomial at tau = 3 ms spans 1 .. 4e12 and cannot be inverted reliably. */
  double w0 = fabs(tf->den[0] / lead);
  w0 = w0 > 0.0 ? pow(w0, 1.0 / (double)n) : 1.0;
  for (unsigned i = 0; i + 1 < n; i++)
    ss->a[i][i + 1] = w0;
  for (unsigned j = 0; j < n; j++) {
    const double aj = tf->den[j] / lead;
    ss->a[n - 1][j] = -aj * pow(w0, (double)j - (double)(n - 1));
    ss->c[j] = (b[j] - b[n] * aj) * pow(w0, (double)j);
  }
  ss->b[n - 1] = pow(w0, -(double)(n - 1));
}

static void dss_finish(struct tb_ctl_dss *blk)
{
  /* Steady state per unit input: xss = (I − Φ)⁻¹ Γ, if it exists. */
  tb_la_mat m, inv;
  const unsigned n = blk->n;
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++)
      m[i][j] = (i == j ? 1.0 : 0.0) - blk->phi[i][j];
  memset(blk->xss, 0, sizeof blk->xss);
  blk->has_ss = n == 0 || tb_la_inverse(m, n, inv) == 0;
  if (n > 0 && blk->has_ss)
    for (unsigned i = 0; i < n; i++) {
      double s = 0.0;
      for (unsigned j = 0; j < n; j++)
        s += inv[i][j] * blk->gam[j];
      blk->xss[i] = s;
    }
  memset(blk->x, 0, sizeof blk->x);
}

static int tf_ok(const struct tb_ctl_tf *tf)
{
  return tf && tf->n_den >= 1 && tf->n_den <= TB_CTL_MAX_ORDER + 1 && tf->n_num >= 1 &&
         tf->n_num <= tf->n_den && tf->den[tf->n_den - 1] != 0.0;
}

int tb_ctl_dss_init_tustin(struct tb_ctl_dss *blk, const struct tb_ctl_tf *tf, double dt_s,
                           double prewarp_rad_s)
{
  if (!blk || !tf_ok(tf) || !(dt_s > 0.0) || !isfinite(dt_s) || !(prewarp_rad_s >= 0.0) ||
      prewarp_rad_s * dt_s >= M_PI)
    return TB_EINVAL;
  const double k =
      prewarp_rad_s > 0.0 ? prewarp_rad_s / tan(prewarp_rad_s * dt_s / 2.0) : 2.0 / dt_s;
  struct css ss;
  css_from_tf(&ss, tf);
  const unsigned n = ss.n;
  memset(blk, 0, sizeof *blk);
  blk->n = n;
  if (n == 0) {
    blk->d = ss.d;
    dss_finish(blk);
    return TB_OK;
  }
  /* With s = k (z − 1)/(z + 1) and N = (kI − A)⁻¹: Φ = N (kI + A), Γ = N B,
   * C_d = 2k C N, D_d = D + C N B (derived from (sI − A)⁻¹ = (z + 1)(zI − Φ)⁻¹ N). */
  tb_la_mat km, kp, nm;
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++) {
      km[i][j] = (i == j ? k : 0.0) - ss.a[i][j];
      kp[i][j] = (i == j ? k : 0.0) + ss.a[i][j];
    }
  if (tb_la_inverse(km, n, nm) != 0)
    return TB_EINVAL;
  tb_la_mat phi;
  tb_la_mul(nm, kp, n, phi);
  for (unsigned i = 0; i < n; i++)
    for (unsigned j = 0; j < n; j++)
      blk->phi[i][j] = phi[i][j];
  double cnb = 0.0;
  for (unsigned i = 0; i < n; i++) {
    double g = 0.0, cd = 0.0;
    for (unsigned j = 0; j < n; j++) {
      g += nm[i][j] * ss.b[j];
      cd += ss.c[j] * nm[j][i];
    }
    blk->gam[i] = g;
    blk->c[i] = 2.0 * k * cd;
    cnb += ss.c[i] * g;
  }
  blk->d = ss.d + cnb;
  dss_finish(blk);
  return TB_OK;
}

int tb_ctl_dss_init_zoh(struct tb_ctl_dss *blk, const struct tb_ctl_tf *tf, double dt_s)
{
  if (!blk || !tf_ok(tf) || !(dt_s > 0.0) || !isfinite(dt_s))
    return TB_EINVAL;
  struct css ss;
  css_from_tf(&ss, tf);
  const unsigned n = ss.n;
  memset(blk, 0, sizeof *blk);
  blk->n = n;
  blk->d = ss.d;
  if (n > 0) {
    /* e^{[A B; 0 0] dt} = [Φ Γ; 0 1]. */
    tb_la_mat aug = {{0}}, e;
    for (unsigned i = 0; i < n; i++) {
      for (unsigned j = 0; j < n; j++)
        aug[i][j] = ss.a[i][j] * dt_s;
      aug[i][n] = ss.b[i] * dt_s;
    }
    tb_la_expm(aug, n + 1, e);
    for (unsigned i = 0; i < n; i++) {
      for (unsigned j = 0; j < n; j++)
        blk->phi[i][j] = e[i][j];
      blk->gam[i] = e[i][n];
      blk->c[i] = ss.c[i];
    }
  }
  dss_finish(blk);
  return TB_OK;
}

double tb_ctl_dss_output(const struct tb_ctl_dss *blk, double u)
{
  double y = blk->d * u;
  for (unsigned i = 0; i < blk->n; i++)
    y += blk->c[i] * blk->x[i];
  return y;
}

double tb_ctl_dss_step(struct tb_ctl_dss *blk, double u)
{
  const unsigned n = blk->n;
  const double y = tb_ctl_dss_output(blk, u);
  double xn[TB_CTL_MAX_ORDER];
  for (unsigned i = 0; i < n; i++) {
    double s = blk->gam[i] * u;
    for (unsigned j = 0; j < n; j++)
      s += blk->phi[i][j] * blk->x[j];
    xn[i] = s;
  }
  for (unsigned i = 0; i < n; i++)
    blk->x[i] = xn[i];
  return y;
}

void tb_ctl_dss_reset(struct tb_ctl_dss *blk, double u)
{
  for (unsigned i = 0; i < blk->n; i++)
    blk->x[i] = blk->has_ss ? blk->xss[i] * u : 0.0;
}

int tb_ctl_pi_init(struct tb_ctl_pi *pi, const struct tb_ctl_pi_cfg *cfg)
{
  if (!pi || !cfg || !(cfg->kp >= 0.0) || !isfinite(cfg->kp) || !(cfg->ki >= 0.0) ||
      !isfinite(cfg->ki) || isnan(cfg->u_min) || isnan(cfg->u_max) || !(cfg->u_min < cfg->u_max))
    return TB_EINVAL;
  pi->cfg = *cfg;
  pi->integ = 0.0;
  return TB_OK;
}

double tb_ctl_pi_step(struct tb_ctl_pi *pi, double err, double dt_s, int *saturated)
{
  const double p = pi->cfg.kp * err;
  const double di = pi->cfg.ki * err * dt_s;
  double integ = pi->integ + di;
  double u = p + integ;
  int sat = 0;
  if (u > pi->cfg.u_max) {
    sat = 1;
    /* Conditional integration: do not integrate further upwards; keep the integrator where
     * it was unless it moves down, and never above what the limit needs. */
    if (di > 0.0)
      integ = pi->integ;
    u = pi->cfg.u_max;
  } else if (u < pi->cfg.u_min) {
    sat = -1;
    if (di < 0.0)
      integ = pi->integ;
    u = pi->cfg.u_min;
  }
  pi->integ = integ;
  if (saturated)
    *saturated = sat;
  return u;
}

void tb_ctl_pi_reset(struct tb_ctl_pi *pi, double u)
{
  pi->integ = u;
}

int tb_ctl_rate_init(struct tb_ctl_rate *r, double rate_max, double y0)
{
  if (!r || !(rate_max > 0.0) || !isfinite(y0))
    return TB_EINVAL;
  r->rate_max = rate_max;
  r->y = y0;
  return TB_OK;
}

double tb_ctl_rate_step(struct tb_ctl_rate *r, double u, double dt_s, int *limited)
{
  const double max_step = r->rate_max * dt_s;
  double y = u;
  int lim = 0;
  if (u - r->y > max_step) {
    y = r->y + max_step;
    lim = 1;
  } else if (r->y - u > max_step) {
    y = r->y - max_step;
    lim = 1;
  }
  r->y = y;
  if (limited)
    *limited = lim;
  return y;
}
