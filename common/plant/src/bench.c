/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_bench: bench YAML files to tb_plant_cfg through tb_config (line-numbered errors). */
#include "tb/plant_bench.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/config.h"

/* Each getter leaves the default (the current value) when its key is absent. */
#define OPT_D(map, key, lo, hi, field)                                                             \
  do {                                                                                             \
    int r_ = tb_cfg_opt_double(doc, map, key, lo, hi, field, &(field));                            \
    if (r_ < 0)                                                                                    \
      return r_;                                                                                   \
  } while (0)

#define KEYS(map, ...)                                                                             \
  do {                                                                                             \
    static const char *const keys_[] = {__VA_ARGS__, NULL};                                        \
    int r_ = tb_cfg_check_keys(doc, map, keys_);                                                   \
    if (r_ < 0)                                                                                    \
      return r_;                                                                                   \
  } while (0)

#define SUB(map, key, out)                                                                         \
  do {                                                                                             \
    int r_ = tb_cfg_opt_map(doc, map, key, &(out));                                                \
    if (r_ < 0)                                                                                    \
      return r_;                                                                                   \
  } while (0)

static int opt_bool(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, bool *field)
{
  int v;
  int ret = tb_cfg_opt_bool(doc, map, key, *field ? 1 : 0, &v);
  if (ret < 0)
    return ret;
  *field = v != 0;
  return TB_OK;
}

static int scalar_double(tb_cfg_doc *doc, const tb_cfg_node *n, double lo, double hi, double *out)
{
  const char *s = tb_cfg_scalar(n);
  if (s == NULL)
    return tb_cfg_fail(doc, n, "expected a number");
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !isfinite(v))
    return tb_cfg_fail(doc, n, "'%s' is not a number (allowed %g..%g)", s, lo, hi);
  int ret = tb_cfg_check_range(doc, n, v, lo, hi);
  if (ret < 0)
    return ret;
  *out = v;
  return TB_OK;
}

/* A curve: [[x, y], ...] with 2..TB_PLANT_CURVE_MAX points and increasing x. */
static int opt_curve(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, double ylo,
                     struct tb_plant_curve *c)
{
  if (tb_cfg_find(map, key) == NULL)
    return TB_OK;
  const tb_cfg_node *seq;
  int ret = tb_cfg_get_seq(doc, map, key, 2, TB_PLANT_CURVE_MAX, &seq);
  if (ret < 0)
    return ret;
  c->n = tb_cfg_len(seq);
  for (size_t i = 0; i < c->n; i++) {
    const tb_cfg_node *pt = tb_cfg_at(seq, i);
    if (tb_cfg_kind(pt) != TB_CFG_SEQ || tb_cfg_len(pt) != 2)
      return tb_cfg_fail(doc, pt, "expected a pair [x, y]");
    if ((ret = scalar_double(doc, tb_cfg_at(pt, 0), -1e6, 1e6, &c->x[i])) < 0 ||
        (ret = scalar_double(doc, tb_cfg_at(pt, 1), ylo, 1e7, &c->y[i])) < 0)
      return ret;
    if (i > 0 && !(c->x[i] > c->x[i - 1]))
      return tb_cfg_fail(doc, tb_cfg_at(pt, 0), "%g is not above the previous x %g", c->x[i],
                         c->x[i - 1]);
  }
  return TB_OK;
}

/* A script: [[t_s, value], ...] with 1..TB_PLANT_SCRIPT_MAX points and increasing times. */
static int opt_script(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, double lo,
                      double hi, bool whole, struct tb_plant_script *sc)
{
  if (tb_cfg_find(map, key) == NULL)
    return TB_OK;
  const tb_cfg_node *seq;
  int ret = tb_cfg_get_seq(doc, map, key, 1, TB_PLANT_SCRIPT_MAX, &seq);
  if (ret < 0)
    return ret;
  sc->n = tb_cfg_len(seq);
  for (size_t i = 0; i < sc->n; i++) {
    const tb_cfg_node *pt = tb_cfg_at(seq, i);
    if (tb_cfg_kind(pt) != TB_CFG_SEQ || tb_cfg_len(pt) != 2)
      return tb_cfg_fail(doc, pt, "expected a pair [t_s, value]");
    if ((ret = scalar_double(doc, tb_cfg_at(pt, 0), 0.0, 1e9, &sc->t_s[i])) < 0 ||
        (ret = scalar_double(doc, tb_cfg_at(pt, 1), lo, hi, &sc->value[i])) < 0)
      return ret;
    if (i > 0 && !(sc->t_s[i] > sc->t_s[i - 1]))
      return tb_cfg_fail(doc, tb_cfg_at(pt, 0), "%g is not after the previous time %g", sc->t_s[i],
                         sc->t_s[i - 1]);
    if (whole && sc->value[i] != floor(sc->value[i]))
      return tb_cfg_fail(doc, tb_cfg_at(pt, 1), "%g is not a whole number", sc->value[i]);
  }
  return TB_OK;
}

/* run_speed_traces: [{trace: [[t_s, rad/s], ...]}, ...]: one speed trace per run. */
static int run_traces(tb_cfg_doc *doc, const tb_cfg_node *map, struct tb_plant_vehicle *v)
{
  if (tb_cfg_find(map, "run_speed_traces") == NULL)
    return TB_OK;
  const tb_cfg_node *seq;
  int ret = tb_cfg_get_seq(doc, map, "run_speed_traces", 1, TB_PLANT_RUN_TRACES, &seq);
  if (ret < 0)
    return ret;
  v->n_run_traces = tb_cfg_len(seq);
  static const char *const keys[] = {"trace", NULL};
  for (size_t i = 0; i < v->n_run_traces; i++) {
    const tb_cfg_node *e = tb_cfg_at(seq, i);
    if ((ret = tb_cfg_check_keys(doc, e, keys)) < 0)
      return ret;
    if (tb_cfg_find(e, "trace") == NULL)
      return tb_cfg_fail(doc, e, "trace: missing (required)");
    if ((ret = opt_script(doc, e, "trace", -1e4, 1e4, false, &v->run_traces[i])) < 0)
      return ret;
  }
  return TB_OK;
}

static int friction(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                    struct tb_plant_friction *f)
{
  const tb_cfg_node *m = NULL;
  SUB(map, key, m);
  if (m == NULL)
    return TB_OK;
  KEYS(m, "viscous_nms_rad", "coulomb_nm", "coulomb_eps_rad_s", "curve_nm");
  OPT_D(m, "viscous_nms_rad", 0.0, 1e6, f->viscous_nms_rad);
  OPT_D(m, "coulomb_nm", 0.0, 1e6, f->coulomb_nm);
  OPT_D(m, "coulomb_eps_rad_s", 1e-6, 10.0, f->coulomb_eps_rad_s);
  return opt_curve(doc, m, "curve_nm", 0.0, &f->curve);
}

static int sensor(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, bool is_encoder,
                  struct tb_plant_sensor *s)
{
  const tb_cfg_node *m = NULL;
  SUB(map, key, m);
  if (m == NULL)
    return TB_OK;
  if (is_encoder) {
    KEYS(m, "noise_sd_rad", "offset_rad", "gain_error", "counts_per_rev", "frame_period_s",
         "phase_s");
    OPT_D(m, "noise_sd_rad", 0.0, 1e6, s->noise_sd);
    OPT_D(m, "offset_rad", -1e6, 1e6, s->offset);
    long cpr;
    int ret = tb_cfg_opt_long(doc, m, "counts_per_rev", 1, 1L << 31, (long)s->counts_per_rev, &cpr);
    if (ret < 0)
      return ret;
    s->counts_per_rev = (uint32_t)cpr;
  } else {
    KEYS(m, "noise_sd_nm", "offset_nm", "gain_error", "lsb_nm", "frame_period_s", "phase_s");
    OPT_D(m, "noise_sd_nm", 0.0, 1e6, s->noise_sd);
    OPT_D(m, "offset_nm", -1e6, 1e6, s->offset);
    OPT_D(m, "lsb_nm", 0.0, 1e4, s->lsb);
  }
  OPT_D(m, "gain_error", -0.5, 0.5, s->gain_error);
  OPT_D(m, "frame_period_s", 1e-5, 10.0, s->frame_period_s);
  OPT_D(m, "phase_s", 0.0, s->frame_period_s, s->phase_s);
  if (s->phase_s >= s->frame_period_s)
    return tb_cfg_fail(doc, tb_cfg_find(m, "phase_s"), "%g is not below frame_period_s %g",
                       s->phase_s, s->frame_period_s);
  return TB_OK;
}

static int station(tb_cfg_doc *doc, const tb_cfg_node *m, struct tb_plant_station *st)
{
  int ret;
  const tb_cfg_node *x;
  KEYS(m, "present", "powered", "motor", "reducer", "bench", "shaft", "thermal", "torque_meter",
       "encoder");
  if ((ret = opt_bool(doc, m, "present", &st->present)) < 0 ||
      (ret = opt_bool(doc, m, "powered", &st->powered)) < 0)
    return ret;
  x = NULL;
  SUB(m, "motor", x);
  if (x != NULL) {
    KEYS(x, "a2_s2", "a1_s", "gain", "torque_max_nm");
    OPT_D(x, "a2_s2", 0.0, 10.0, st->motor_a2_s2);
    OPT_D(x, "a1_s", 1e-6, 10.0, st->motor_a1_s);
    OPT_D(x, "gain", 0.01, 100.0, st->motor_gain);
    OPT_D(x, "torque_max_nm", 1e-3, 1e7, st->motor_torque_max_nm);
  }
  x = NULL;
  SUB(m, "reducer", x);
  if (x != NULL) {
    KEYS(x, "ratio", "efficiency");
    OPT_D(x, "ratio", 1e-3, 1e3, st->reducer_ratio);
    OPT_D(x, "efficiency", 0.1, 1.0, st->reducer_efficiency);
  }
  x = NULL;
  SUB(m, "bench", x);
  if (x != NULL) {
    KEYS(x, "inertia_kgm2", "friction");
    OPT_D(x, "inertia_kgm2", 1e-4, 1e7, st->bench_inertia_kgm2);
    if ((ret = friction(doc, x, "friction", &st->bench_friction)) < 0)
      return ret;
  }
  x = NULL;
  SUB(m, "shaft", x);
  if (x != NULL) {
    KEYS(x, "stiffness_nm_rad", "damping_nms_rad", "backlash_rad");
    OPT_D(x, "stiffness_nm_rad", 0.0, 1e10, st->shaft_stiffness_nm_rad);
    OPT_D(x, "damping_nms_rad", 0.0, 1e8, st->shaft_damping_nms_rad);
    OPT_D(x, "backlash_rad", 0.0, 1.0, st->shaft_backlash_rad);
  }
  x = NULL;
  SUB(m, "thermal", x);
  if (x != NULL) {
    struct tb_plant_thermal *t = &st->thermal;
    KEYS(x, "capacity_j_k", "conductance_w_k", "ambient_c", "initial_c", "ref_c", "friction_per_k",
         "motor_gain_per_k");
    OPT_D(x, "capacity_j_k", 0.0, 1e12, t->capacity_j_k);
    OPT_D(x, "conductance_w_k", 0.0, 1e9, t->conductance_w_k);
    OPT_D(x, "ambient_c", -60.0, 200.0, t->ambient_c);
    OPT_D(x, "initial_c", -60.0, 200.0, t->initial_c);
    OPT_D(x, "ref_c", -60.0, 200.0, t->ref_c);
    OPT_D(x, "friction_per_k", -1.0, 1.0, t->friction_per_k);
    OPT_D(x, "motor_gain_per_k", -1.0, 1.0, t->motor_gain_per_k);
  }
  if ((ret = sensor(doc, m, "torque_meter", false, &st->torque_meter)) < 0)
    return ret;
  return sensor(doc, m, "encoder", true, &st->encoder);
}

static int source(tb_cfg_doc *doc, const tb_cfg_node *m, struct tb_plant_torque_source *src)
{
  static const char *const kinds[] = {"input", "step", "ramp", "bandrand", NULL};
  KEYS(m, "kind", "t0_s", "t1_s", "before_nm", "after_nm", "v0_nm", "v1_nm", "mean_nm", "rms_nm",
       "f_min_hz", "bandwidth_hz", "n_sines", "seed", "fade_in_s");
  int kind, ret;
  if ((ret = tb_cfg_get_enum(doc, m, "kind", kinds, &kind)) < 0)
    return ret;
  src->kind = (enum tb_plant_source_kind)kind;
  switch (src->kind) {
  case TB_PLANT_SOURCE_INPUT: break;
  case TB_PLANT_SOURCE_STEP:
    OPT_D(m, "t0_s", 0.0, 1e9, src->step.t0_s);
    OPT_D(m, "before_nm", -1e7, 1e7, src->step.before);
    OPT_D(m, "after_nm", -1e7, 1e7, src->step.after);
    break;
  case TB_PLANT_SOURCE_RAMP:
    OPT_D(m, "t0_s", 0.0, 1e9, src->ramp.t0_s);
    OPT_D(m, "t1_s", src->ramp.t0_s, 1e9, src->ramp.t1_s);
    OPT_D(m, "v0_nm", -1e7, 1e7, src->ramp.v0);
    OPT_D(m, "v1_nm", -1e7, 1e7, src->ramp.v1);
    break;
  case TB_PLANT_SOURCE_BANDRAND: {
    struct tb_sig_bandrand_cfg *b = &src->bandrand;
    long n = 32, seed = 1;
    OPT_D(m, "mean_nm", -1e7, 1e7, b->mean);
    OPT_D(m, "rms_nm", 0.0, 1e7, b->rms);
    OPT_D(m, "f_min_hz", 0.0, 1e6, b->f_min_hz);
    OPT_D(m, "bandwidth_hz", 1e-6, 1e6, b->bandwidth_hz);
    OPT_D(m, "fade_in_s", 0.0, 1e6, b->fade_in_s);
    if ((ret = tb_cfg_opt_long(doc, m, "n_sines", 1, TB_SIG_BANDRAND_MAX_SINES, n, &n)) < 0 ||
        (ret = tb_cfg_opt_long(doc, m, "seed", 0, 0x7fffffffL, seed, &seed)) < 0)
      return ret;
    b->n_sines = (unsigned)n;
    b->seed = (uint64_t)seed;
    char msg[160];
    if (tb_sig_bandrand_validate(b, msg, sizeof msg) != TB_OK)
      return tb_cfg_fail(doc, m, "%s", msg);
    break;
  }
  }
  return TB_OK;
}

static int vehicle(tb_cfg_doc *doc, const tb_cfg_node *m, struct tb_plant_vehicle *v)
{
  static const char *const drives[] = {"engine", "torque", NULL};
  static const char *const drivers[] = {"throttle", "speed", NULL};
  int ret, e;
  const tb_cfg_node *x;
  KEYS(m, "drive", "driver", "sprocket", "engine", "gearbox", "clutch", "speed_driver", "sources",
       "throttle_script", "gear_script", "speed_trace", "run_speed_traces");
  if ((ret = tb_cfg_opt_enum(doc, m, "drive", drives, (int)v->drive, &e)) < 0)
    return ret;
  v->drive = (enum tb_plant_drive)e;
  if ((ret = tb_cfg_opt_enum(doc, m, "driver", drivers, (int)v->driver, &e)) < 0)
    return ret;
  v->driver = (enum tb_plant_driver)e;
  x = NULL;
  SUB(m, "sprocket", x);
  if (x != NULL) {
    KEYS(x, "inertia_kgm2", "friction");
    OPT_D(x, "inertia_kgm2", 1e-4, 1e6, v->sprocket_inertia_kgm2);
    if ((ret = friction(doc, x, "friction", &v->sprocket_friction)) < 0)
      return ret;
  }
  x = NULL;
  SUB(m, "engine", x);
  if (x != NULL) {
    KEYS(x, "inertia_kgm2", "full_load_nm", "drag_nms_rad", "idle_speed_rad_s",
         "idle_gain_per_rad_s", "max_speed_rad_s", "initial_speed_rad_s");
    OPT_D(x, "inertia_kgm2", 1e-3, 1e4, v->engine_inertia_kgm2);
    if ((ret = opt_curve(doc, x, "full_load_nm", 0.0, &v->full_load_nm)) < 0)
      return ret;
    OPT_D(x, "drag_nms_rad", 0.0, 1e4, v->engine_drag_nms_rad);
    OPT_D(x, "idle_speed_rad_s", 0.0, 1e4, v->idle_speed_rad_s);
    OPT_D(x, "idle_gain_per_rad_s", 0.0, 100.0, v->idle_gain_per_rad_s);
    OPT_D(x, "max_speed_rad_s", 0.0, 1e4, v->max_speed_rad_s);
    OPT_D(x, "initial_speed_rad_s", -1e4, 1e4, v->initial_engine_speed_rad_s);
  }
  x = NULL;
  SUB(m, "gearbox", x);
  if (x != NULL) {
    KEYS(x, "ratios", "final_drive_ratio", "efficiency", "initial_gear");
    if (tb_cfg_find(x, "ratios") != NULL) {
      const tb_cfg_node *seq;
      if ((ret = tb_cfg_get_seq(doc, x, "ratios", 1, TB_PLANT_GEARS_MAX, &seq)) < 0)
        return ret;
      v->n_gears = tb_cfg_len(seq);
      for (size_t i = 0; i < v->n_gears; i++)
        if ((ret = scalar_double(doc, tb_cfg_at(seq, i), 0.01, 100.0, &v->gear_ratio[i])) < 0)
          return ret;
    }
    OPT_D(x, "final_drive_ratio", 0.01, 1000.0, v->final_drive_ratio);
    OPT_D(x, "efficiency", 0.1, 1.0, v->gearbox_efficiency);
    long g;
    if ((ret = tb_cfg_opt_long(doc, x, "initial_gear", 1, (long)v->n_gears, (long)v->initial_gear,
                               &g)) < 0)
      return ret;
    v->initial_gear = (size_t)g;
  }
  x = NULL;
  SUB(m, "clutch", x);
  if (x != NULL) {
    KEYS(x, "capacity_nm", "slip_ref_rad_s", "release_s", "pause_s", "engage_s");
    OPT_D(x, "capacity_nm", 1.0, 1e6, v->clutch_capacity_nm);
    OPT_D(x, "slip_ref_rad_s", 1e-3, 100.0, v->clutch_slip_ref_rad_s);
    OPT_D(x, "release_s", 1e-3, 10.0, v->shift_release_s);
    OPT_D(x, "pause_s", 0.0, 10.0, v->shift_pause_s);
    OPT_D(x, "engage_s", 1e-3, 10.0, v->shift_engage_s);
  }
  x = NULL;
  SUB(m, "speed_driver", x);
  if (x != NULL) {
    KEYS(x, "kp_per_rad_s", "ki_per_rad", "upshift_rad_s", "downshift_rad_s", "brake_max_nm");
    OPT_D(x, "brake_max_nm", 0.0, 1e6, v->brake_max_nm);
    OPT_D(x, "kp_per_rad_s", 0.0, 100.0, v->driver_kp_per_rad_s);
    OPT_D(x, "ki_per_rad", 0.0, 100.0, v->driver_ki_per_rad);
    OPT_D(x, "upshift_rad_s", 0.0, 1e4, v->upshift_rad_s);
    OPT_D(x, "downshift_rad_s", 0.0, v->upshift_rad_s, v->downshift_rad_s);
  }
  if ((ret = opt_script(doc, m, "throttle_script", 0.0, 1.0, false, &v->throttle_script)) < 0 ||
      (ret = opt_script(doc, m, "gear_script", 1.0, (double)v->n_gears, true, &v->gear_script)) <
          0 ||
      (ret = opt_script(doc, m, "speed_trace", -1e4, 1e4, false, &v->speed_trace)) < 0 ||
      (ret = run_traces(doc, m, v)) < 0)
    return ret;
  x = NULL;
  SUB(m, "sources", x);
  if (x != NULL) {
    KEYS(x, "left", "right");
    static const char *const sides[] = {"left", "right"};
    for (int s = 0; s < TB_PLANT_SIDES; s++) {
      const tb_cfg_node *y = NULL;
      SUB(x, sides[s], y);
      if (y != NULL && (ret = source(doc, y, &v->source[s])) < 0)
        return ret;
    }
  }
  return TB_OK;
}

static int faults_list(tb_cfg_doc *doc, const tb_cfg_node *root, struct tb_plant_faults *faults)
{
  if (tb_cfg_find(root, "faults") == NULL)
    return TB_OK;
  const tb_cfg_node *seq;
  int ret = tb_cfg_get_seq(doc, root, "faults", 0, TB_PLANT_FAULTS_MAX, &seq);
  if (ret < 0)
    return ret;
  for (size_t i = 0; i < tb_cfg_len(seq); i++) {
    const tb_cfg_node *n = tb_cfg_at(seq, i);
    const char *text = tb_cfg_scalar(n);
    if (text == NULL)
      return tb_cfg_fail(doc, n, "expected a fault string such as t=2.5:stuck-sensor:node=torque");
    struct tb_plant_fault f;
    char msg[200];
    if ((ret = tb_plant_fault_parse(text, &f, msg, sizeof msg)) != TB_OK)
      return tb_cfg_fail(doc, n, "%s", msg);
    if (faults != NULL && (ret = tb_plant_faults_add(faults, &f)) != TB_OK)
      return tb_cfg_fail(doc, n, "more than %d faults", TB_PLANT_FAULTS_MAX);
  }
  return TB_OK;
}

static int bench(tb_cfg_doc *doc, struct tb_plant_cfg *cfg, struct tb_plant_faults *faults)
{
  static const char *const rigs[] = {"vehicle", "flywheel", "back-to-back", NULL};
  const tb_cfg_node *root = tb_cfg_root(doc);
  int ret, rig;
  KEYS(root, "name", "description", "rig", "seed", "rtol", "solver", "initial_speed_rad_s",
       "drive_fault_torque_off", "stations", "flywheel", "vehicle", "faults");
  const char *s;
  if ((ret = tb_cfg_opt_string(doc, root, "name", 64, "", &s)) < 0 ||
      (ret = tb_cfg_opt_string(doc, root, "description", 1024, "", &s)) < 0 ||
      (ret = tb_cfg_get_enum(doc, root, "rig", rigs, &rig)) < 0)
    return ret;
  if ((ret = tb_plant_cfg_default(cfg, (enum tb_plant_rig)rig)) != TB_OK)
    return ret;
  long seed = 1;
  if ((ret = tb_cfg_opt_long(doc, root, "seed", 0, 0x7fffffffL, seed, &seed)) < 0)
    return ret;
  cfg->seed = (uint64_t)seed;
  OPT_D(root, "rtol", 1e-12, 1e-3, cfg->rtol);
  static const char *const solvers[] = {"dirk", "bdf", NULL};
  int solver;
  if ((ret = tb_cfg_opt_enum(doc, root, "solver", solvers, (int)cfg->solver, &solver)) < 0)
    return ret;
  cfg->solver = (enum tb_plant_solver)solver;
  if ((ret = opt_bool(doc, root, "drive_fault_torque_off", &cfg->drive_fault_torque_off)) < 0)
    return ret;
  OPT_D(root, "initial_speed_rad_s", -1e4, 1e4, cfg->initial_speed_rad_s);

  const tb_cfg_node *st = NULL;
  SUB(root, "stations", st);
  if (st != NULL) {
    KEYS(st, "both", "left", "right");
    const tb_cfg_node *both = NULL, *side[2] = {NULL, NULL};
    SUB(st, "both", both);
    SUB(st, "left", side[0]);
    SUB(st, "right", side[1]);
    for (int i = 0; i < TB_PLANT_SIDES; i++) {
      if (both != NULL && (ret = station(doc, both, &cfg->station[i])) < 0)
        return ret;
      if (side[i] != NULL && (ret = station(doc, side[i], &cfg->station[i])) < 0)
        return ret;
    }
  }
  const tb_cfg_node *fw = NULL;
  SUB(root, "flywheel", fw);
  if (fw != NULL) {
    KEYS(fw, "plate_inertia_kgm2", "gear_ratio", "friction");
    OPT_D(fw, "plate_inertia_kgm2", 50.0, 1000.0, cfg->flywheel.plate_inertia_kgm2);
    OPT_D(fw, "gear_ratio", 1.0, 100.0, cfg->flywheel.gear_ratio);
    if ((ret = friction(doc, fw, "friction", &cfg->flywheel.friction)) < 0)
      return ret;
  }
  const tb_cfg_node *veh = NULL;
  SUB(root, "vehicle", veh);
  if (veh != NULL && (ret = vehicle(doc, veh, &cfg->vehicle)) < 0)
    return ret;
  if ((ret = faults_list(doc, root, faults)) < 0)
    return ret;
  /* Checks across fields (e.g. the right station of a flywheel rig). */
  char msg[200];
  if (tb_plant_cfg_check(cfg, msg, sizeof msg) != TB_OK)
    return tb_cfg_fail(doc, root, "%s", msg);
  return TB_OK;
}

static int finish(tb_cfg_doc **doc, int ret, char *err, size_t errlen)
{
  if (ret < 0 && err != NULL && errlen > 0)
    snprintf(err, errlen, "%s", *doc != NULL ? tb_cfg_error(*doc) : "out of memory");
  tb_cfg_free(doc);
  return ret < 0 ? ret : TB_OK;
}

int tb_plant_bench_load(const char *path, struct tb_plant_cfg *cfg, struct tb_plant_faults *faults,
                        char *err, size_t errlen)
{
  if (path == NULL || cfg == NULL)
    return TB_EINVAL;
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret == TB_OK)
    ret = bench(doc, cfg, faults);
  return finish(&doc, ret, err, errlen);
}

int tb_plant_bench_parse(const char *name, const char *text, size_t len, struct tb_plant_cfg *cfg,
                         struct tb_plant_faults *faults, char *err, size_t errlen)
{
  if (name == NULL || text == NULL || cfg == NULL)
    return TB_EINVAL;
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_string(&doc, name, text, len);
  if (ret == TB_OK)
    ret = bench(doc, cfg, faults);
  return finish(&doc, ret, err, errlen);
}

int tb_plant_faults_load(const char *path, struct tb_plant_faults *faults, char *err, size_t errlen)
{
  if (path == NULL || faults == NULL)
    return TB_EINVAL;
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret == TB_OK) {
    static const char *const keys[] = {"faults", NULL};
    ret = tb_cfg_check_keys(doc, tb_cfg_root(doc), keys);
    if (ret == TB_OK)
      ret = faults_list(doc, tb_cfg_root(doc), faults);
  }
  return finish(&doc, ret, err, errlen);
}
