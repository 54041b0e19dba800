/* SPDX-License-Identifier: Apache-2.0 */
/* tb_sig: deterministic test signals (seeded PRNG, Gaussian noise, step, ramp, band-limited
 * random). */
#ifndef TB_SIGNAL_H
#define TB_SIGNAL_H

#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Every object lives in caller memory. No function here allocates, locks or does I/O;
 * all but the init and validate functions are safe in the control cycle. Values carry
 * the unit of whatever they stand for (the caller's choice: N·m for a torque, rad/s for a
 * speed); times are seconds.
 */

/* ---------------------------------------------------------------------------------------
 * Seeded pseudo-random generator: xoshiro256** (Blackman & Vigna), seeded by splitmix64.
 * The same seed gives the same sequence on every platform.
 */
struct tb_sig_rng {
  uint64_t s[4]; /**< generator state; never all zero */
  double spare;  /**< second normal deviate of the last polar-method pair */
  int has_spare; /**< 1 when spare holds an unused deviate */
};

/** Seed the generator; any 64-bit seed (0 included) is valid. Cycle-safe. */
void tb_sig_rng_seed(struct tb_sig_rng *rng, uint64_t seed);

/** Next 64 uniformly distributed bits. Cycle-safe. */
uint64_t tb_sig_rng_u64(struct tb_sig_rng *rng);

/** Uniform deviate in [0, 1) with 53 random bits. Cycle-safe. */
double tb_sig_rng_uniform(struct tb_sig_rng *rng);

/** Standard normal deviate N(0, 1) (Marsaglia polar method). Cycle-safe. */
double tb_sig_rng_gauss(struct tb_sig_rng *rng);

/** Gaussian white noise sample with standard deviation stddev (>= 0). Cycle-safe. */
double tb_sig_noise(struct tb_sig_rng *rng, double stddev);

/* ---------------------------------------------------------------------------------------
 * Step and ramp: stateless functions of time.
 */
struct tb_sig_step_cfg {
  double t0_s;   /**< step time; the value is `after` for t >= t0_s */
  double before; /**< value before t0_s */
  double after;  /**< value from t0_s on */
};

/** Step value at t_s. Cycle-safe. */
double tb_sig_step_value(const struct tb_sig_step_cfg *cfg, double t_s);

struct tb_sig_ramp_cfg {
  double t0_s; /**< ramp start; value v0 before */
  double t1_s; /**< ramp end, >= t0_s; value v1 after (t1_s == t0_s is a step) */
  double v0;   /**< start value */
  double v1;   /**< end value */
};

/** Ramp value at t_s: v0, then linear from (t0_s, v0) to (t1_s, v1), then v1. Cycle-safe. */
double tb_sig_ramp_value(const struct tb_sig_ramp_cfg *cfg, double t_s);

/* ---------------------------------------------------------------------------------------
 * Band-limited random signal (a random driving torque as in paper Fig. 12):
 *   x(t) = mean + w(t) · a · Σ_k sin(2π f_k t + φ_k),   k = 1..n_sines
 * with f_k drawn uniformly in [f_min_hz, bandwidth_hz], φ_k uniform in [0, 2π), and
 * a = rms · sqrt(2 / n_sines), so that the long-run RMS of x − mean is `rms`. w(t) is a
 * smooth fade-in from 0 at t = 0 to 1 at t = fade_in_s (1 throughout if fade_in_s = 0).
 * x is a smooth function of continuous time (no sample rate): an ODE right-hand side may
 * evaluate it at any t, and a sampled controller at its own rate, and both see the same
 * signal. The spectrum has no content above bandwidth_hz (apart from the fade-in). With
 * many sines the amplitude distribution is close to Gaussian: peaks reach about 3·rms.
 */
#define TB_SIG_BANDRAND_MAX_SINES 256

struct tb_sig_bandrand_cfg {
  double mean;         /**< mean value, any finite number */
  double rms;          /**< RMS of the fluctuation, >= 0 */
  double f_min_hz;     /**< lowest component frequency, >= 0 and <= bandwidth_hz */
  double bandwidth_hz; /**< highest component frequency, in (0, 1e6] */
  unsigned n_sines;    /**< number of components, 1..TB_SIG_BANDRAND_MAX_SINES */
  uint64_t seed;       /**< PRNG seed for frequencies and phases */
  double fade_in_s;    /**< fade-in duration, >= 0 */
};

struct tb_sig_bandrand {
  double mean;
  double amp; /**< amplitude of each component */
  double fade_in_s;
  unsigned n;
  double w_rad_s[TB_SIG_BANDRAND_MAX_SINES];
  double phase_rad[TB_SIG_BANDRAND_MAX_SINES];
};

/**
 * Check a configuration. On failure writes "field: value is ...; allowed ..." into msg
 * (if msg != NULL and msg_len > 0; always NUL-terminated) for the caller to prefix with
 * the file and line the value came from. Does not allocate.
 * @return TB_OK or TB_EINVAL.
 */
TB_MUST_CHECK int tb_sig_bandrand_validate(const struct tb_sig_bandrand_cfg *cfg, char *msg,
                                           size_t msg_len);

/**
 * Draw frequencies and phases from cfg->seed. Does not allocate; O(n_sines).
 * @return TB_OK, or TB_EINVAL (NULL argument or a cfg that fails validation).
 */
TB_MUST_CHECK int tb_sig_bandrand_init(struct tb_sig_bandrand *sig,
                                       const struct tb_sig_bandrand_cfg *cfg);

/** Value at t_s (>= 0 meaningful; the fade-in weight is 0 for t_s <= 0). O(n_sines). Cycle-safe. */
double tb_sig_bandrand_value(const struct tb_sig_bandrand *sig, double t_s);

/** Time derivative of the value at t_s, per second. O(n_sines). Cycle-safe. */
double tb_sig_bandrand_rate(const struct tb_sig_bandrand *sig, double t_s);

#ifdef __cplusplus
}
#endif
#endif
