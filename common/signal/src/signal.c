/* SPDX-License-Identifier: Apache-2.0 */
/* tb_sig: xoshiro256** PRNG, polar-method Gaussian noise, step, ramp and sum-of-sines signals. */
#include "tb/signal.h"

#include <math.h>
#include <stdio.h>

static uint64_t splitmix64(uint64_t *x)
{
  uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
  return (x << k) | (x >> (64 - k));
}

void tb_sig_rng_seed(struct tb_sig_rng *rng, uint64_t seed)
{
  uint64_t x = seed;
  for (int i = 0; i < 4; i++)
    rng->s[i] = splitmix64(&x);
  rng->spare = 0.0;
  rng->has_spare = 0;
}

uint64_t tb_sig_rng_u64(struct tb_sig_rng *rng)
{
  uint64_t *s = rng->s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9;
  const uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double tb_sig_rng_uniform(struct tb_sig_rng *rng)
{
  return (double)(tb_sig_rng_u64(rng) >> 11) * 0x1.0p-53;
}

double tb_sig_rng_gauss(struct tb_sig_rng *rng)
{
  if (rng->has_spare) {
    rng->has_spare = 0;
    return rng->spare;
  }
  double u, v, s;
  do {
    u = 2.0 * tb_sig_rng_uniform(rng) - 1.0;
    v = 2.0 * tb_sig_rng_uniform(rng) - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = sqrt(-2.0 * log(s) / s);
  rng->spare = v * f;
  rng->has_spare = 1;
  return u * f;
}

double tb_sig_noise(struct tb_sig_rng *rng, double stddev)
{
  return stddev * tb_sig_rng_gauss(rng);
}

double tb_sig_step_value(const struct tb_sig_step_cfg *cfg, double t_s)
{
  return t_s >= cfg->t0_s ? cfg->after : cfg->before;
}

double tb_sig_ramp_value(const struct tb_sig_ramp_cfg *cfg, double t_s)
{
  if (t_s <= cfg->t0_s)
    return t_s < cfg->t0_s || cfg->t1_s > cfg->t0_s ? cfg->v0 : cfg->v1;
  if (t_s >= cfg->t1_s)
    return cfg->v1;
  return cfg->v0 + (cfg->v1 - cfg->v0) * (t_s - cfg->t0_s) / (cfg->t1_s - cfg->t0_s);
}

static int fail(char *msg, size_t len, const char *field, double v, const char *allowed)
{
  if (msg && len > 0)
    snprintf(msg, len, "%s: %g is outside the allowed range %s", field, v, allowed);
  return TB_EINVAL;
}

int tb_sig_bandrand_validate(const struct tb_sig_bandrand_cfg *cfg, char *msg, size_t msg_len)
{
  if (msg && msg_len > 0)
    msg[0] = '\0';
  if (!cfg) {
    if (msg && msg_len > 0)
      snprintf(msg, msg_len, "bandrand: no configuration");
    return TB_EINVAL;
  }
  if (!isfinite(cfg->mean))
    return fail(msg, msg_len, "mean", cfg->mean, "(finite)");
  if (!(cfg->rms >= 0.0) || !isfinite(cfg->rms))
    return fail(msg, msg_len, "rms", cfg->rms, "[0, inf)");
  if (!(cfg->bandwidth_hz > 0.0 && cfg->bandwidth_hz <= 1e6))
    return fail(msg, msg_len, "bandwidth_hz", cfg->bandwidth_hz, "(0, 1e6]");
  if (!(cfg->f_min_hz >= 0.0 && cfg->f_min_hz <= cfg->bandwidth_hz))
    return fail(msg, msg_len, "f_min_hz", cfg->f_min_hz, "[0, bandwidth_hz]");
  if (cfg->n_sines < 1 || cfg->n_sines > TB_SIG_BANDRAND_MAX_SINES)
    return fail(msg, msg_len, "n_sines", (double)cfg->n_sines, "[1, 256]");
  if (!(cfg->fade_in_s >= 0.0) || !isfinite(cfg->fade_in_s))
    return fail(msg, msg_len, "fade_in_s", cfg->fade_in_s, "[0, inf)");
  return TB_OK;
}

int tb_sig_bandrand_init(struct tb_sig_bandrand *sig, const struct tb_sig_bandrand_cfg *cfg)
{
  if (!sig || tb_sig_bandrand_validate(cfg, NULL, 0) != TB_OK)
    return TB_EINVAL;
  struct tb_sig_rng rng;
  tb_sig_rng_seed(&rng, cfg->seed);
  sig->mean = cfg->mean;
  sig->n = cfg->n_sines;
  sig->amp = cfg->rms * sqrt(2.0 / (double)cfg->n_sines);
  sig->fade_in_s = cfg->fade_in_s;
  const double span = cfg->bandwidth_hz - cfg->f_min_hz;
  for (unsigned k = 0; k < sig->n; k++) {
    const double f = cfg->f_min_hz + span * tb_sig_rng_uniform(&rng);
    sig->w_rad_s[k] = 2.0 * M_PI * f;
    sig->phase_rad[k] = 2.0 * M_PI * tb_sig_rng_uniform(&rng);
  }
  return TB_OK;
}

/* Smoothstep fade-in weight w(t) = u²(3 − 2u), u = t / fade_in_s, and its derivative. */
static double fade(const struct tb_sig_bandrand *sig, double t_s, double *rate)
{
  *rate = 0.0;
  if (sig->fade_in_s <= 0.0)
    return t_s < 0.0 ? 0.0 : 1.0;
  if (t_s <= 0.0)
    return 0.0;
  if (t_s >= sig->fade_in_s)
    return 1.0;
  const double u = t_s / sig->fade_in_s;
  *rate = 6.0 * u * (1.0 - u) / sig->fade_in_s;
  return u * u * (3.0 - 2.0 * u);
}

double tb_sig_bandrand_value(const struct tb_sig_bandrand *sig, double t_s)
{
  double wr;
  const double w = fade(sig, t_s, &wr);
  if (w == 0.0)
    return sig->mean;
  double sum = 0.0;
  for (unsigned k = 0; k < sig->n; k++)
    sum += sin(sig->w_rad_s[k] * t_s + sig->phase_rad[k]);
  return sig->mean + w * sig->amp * sum;
}

double tb_sig_bandrand_rate(const struct tb_sig_bandrand *sig, double t_s)
{
  double wr;
  const double w = fade(sig, t_s, &wr);
  if (w == 0.0 && wr == 0.0)
    return 0.0;
  double s = 0.0, c = 0.0;
  for (unsigned k = 0; k < sig->n; k++) {
    const double arg = sig->w_rad_s[k] * t_s + sig->phase_rad[k];
    s += sin(arg);
    c += sig->w_rad_s[k] * cos(arg);
  }
  return sig->amp * (wr * s + w * c);
}
