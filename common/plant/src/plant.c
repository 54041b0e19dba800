/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant: bench, rig and vehicle physics integrated with tb_ode; sensors and faults. */
#include "tb/plant.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/ode.h"
#include "tb/signal.h"

/* Bodies that may exist; which do depends on the rig. */
enum body_id { B_BENCH_L, B_BENCH_R, B_LOAD_L, B_LOAD_R, B_ENGINE, N_BODIES };

#define NO_STATE            ((size_t)-1)
#define MAX_EVENTS          64
#define BACKLASH_RAMP_RAD   1e-4
#define GEAR_LOSS_EPS_RAD_S 0.05

struct body {
  bool present;
  double j_kgm2;
  const struct tb_plant_friction *fr;
  int station; /* whose thermal scale applies to the friction, -1 none */
  size_t grp;  /* rigid group */
};

struct shaft {
  bool present;
  enum body_id a, b; /* a: bench side, b: sprocket side (torque meter, encoder) */
  bool rigid;
  double k, c, backlash;
  size_t i_twist; /* state of a compliant shaft */
};

enum angle_kind {
  ANGLE_STATE,   /* the group's angle is state i_th */
  ANGLE_DERIVED, /* group th_base's angle plus the twist of shaft th_shaft */
  ANGLE_NONE     /* no output shows it (the engine's) */
};

struct group {
  double j_kgm2, inv_j;
  size_t i_w, i_th;
  enum angle_kind angle;
  size_t th_base;
  int th_shaft;
};

/* Derived quantities of one right-hand-side evaluation, for outputs and sensors. */
struct diag {
  double w[N_BODIES], th[N_BODIES];
  double shaft_nm[TB_PLANT_SIDES];
  double motor_nm[TB_PLANT_SIDES];
  double temp_c[TB_PLANT_SIDES], fscale[TB_PLANT_SIDES], gscale[TB_PLANT_SIDES];
  double engine_nm, clutch_nm, throttle;
  double drive_nm[TB_PLANT_SIDES]; /* the vehicle's net driving torque at each sprocket */
  double stored_j;
};

struct sensor_state {
  uint64_t k_next; /* index of the next frame */
  double t_next_s;
  struct tb_plant_reading r;
  int64_t prev_count;
  double prev_t_s;
  bool have_prev;
};

/* Everything the right-hand side holds over a step; a change is a jump. */
struct held {
  double cmd_nm[TB_PLANT_SIDES], spike_nm[TB_PLANT_SIDES], drive_in_nm[TB_PLANT_SIDES];
  double throttle, step_source_nm[TB_PLANT_SIDES];
  double shifting, gear, pedal;
};

struct tb_plant {
  struct tb_plant_cfg cfg;
  struct tb_plant_faults faults;
  tb_ode *ode;
  size_t n;
  double y[TB_ODE_MAX_STATES];
  struct body body[N_BODIES];
  struct shaft shaft[TB_PLANT_SIDES];
  struct group grp[N_BODIES];
  size_t n_grp;
  size_t n_live; /* present bodies, as the model's loops use them */
  struct live {
    enum body_id b;
    size_t i_w, grp;
    const struct tb_plant_friction *fr;
    double inv_eps; /* 1 / fr->coulomb_eps_rad_s */
    int station;
  } live[N_BODIES];
  double inv_a2[TB_PLANT_SIDES], inv_c[TB_PLANT_SIDES], inv_slip_ref; /* model constants */
  double inv_stall_band; /* 1 / (0.15 idle speed), the anti-stall clutch's band */
  size_t n_angle;        /* angle states: th' = w */
  struct {
    size_t i_th, i_w;
  } angle[N_BODIES];
  size_t i_motor[TB_PLANT_SIDES], i_temp[TB_PLANT_SIDES], i_ein, i_ediss;
  struct tb_sig_bandrand bandrand[TB_PLANT_SIDES];
  struct tb_sig_rng rng;
  int64_t t_ns; /* simulated time, whole nanoseconds: steps add up exactly */
  double t_s;
  /* Held over a step. */
  double cmd_nm[TB_PLANT_SIDES];
  double spike_nm[TB_PLANT_SIDES];
  double drive_in_nm[TB_PLANT_SIDES];
  double throttle_cmd;
  double brake_cmd; /* 0..1 of brake_max_nm, speed driver only */
  struct tb_plant_fault_state fs;
  /* Gearbox and driver. */
  int gear;        /* engaged gear before/after a shift */
  int gear_target; /* gear after the shift in progress */
  bool shifting;
  double shift_t0_s;
  double last_shift_end_s;
  double driver_integral;
  /* The driver's clutch pedal (either driver): pressed when the vehicle is braked to rest in
   * gear and the engine lugs, released again when the driver moves off. 1 engaged. */
  double pedal;
  bool declutch;
  double declutch_t0_s;
  struct sensor_state torque_sensor[TB_PLANT_SIDES], encoder_sensor[TB_PLANT_SIDES];
  double stored0_j;
  struct held last_held;
  long restarts; /* tb_ode_reset at held-input changes (BDF) */
};

/* ---------------------------------------------------------------------------------------
 * Configuration. */

const char *tb_plant_solver_name(enum tb_plant_solver solver)
{
  switch (solver) {
  case TB_PLANT_SOLVER_DIRK: return "dirk";
  case TB_PLANT_SOLVER_BDF: return "bdf";
  }
  return "unknown";
}

const char *tb_plant_rig_name(enum tb_plant_rig rig)
{
  switch (rig) {
  case TB_PLANT_RIG_VEHICLE: return "vehicle";
  case TB_PLANT_RIG_FLYWHEEL: return "flywheel";
  case TB_PLANT_RIG_BACK_TO_BACK: return "back-to-back";
  }
  return "unknown";
}

static void station_default(struct tb_plant_station *s)
{
  *s = (struct tb_plant_station){
      .present = true,
      .powered = true,
      .motor_a2_s2 = 0.000743, /* eq. 39 */
      .motor_a1_s = 0.00726,   /* eq. 39 */
      .motor_gain = 1.0,
      .motor_torque_max_nm = 40000.0,
      .reducer_ratio = 1.0,
      .reducer_efficiency = 1.0,
      .bench_inertia_kgm2 = 507.0,                                            /* eq. 40 */
      .bench_friction = {.viscous_nms_rad = 24.0, .coulomb_eps_rad_s = 0.01}, /* eq. 40 */
      .thermal = {.ambient_c = 20.0,
                  .initial_c = 20.0,
                  .ref_c = 20.0,
                  .friction_per_k = -0.01,
                  .motor_gain_per_k = 0.002},
      .torque_meter = {.frame_period_s = 0.001, .counts_per_rev = 1},
      .encoder = {.frame_period_s = 0.001, .counts_per_rev = 65536},
  };
}

int tb_plant_cfg_default(struct tb_plant_cfg *cfg, enum tb_plant_rig rig)
{
  if (cfg == NULL)
    return TB_EINVAL;
  if (rig != TB_PLANT_RIG_VEHICLE && rig != TB_PLANT_RIG_FLYWHEEL &&
      rig != TB_PLANT_RIG_BACK_TO_BACK)
    return TB_EINVAL;
  memset(cfg, 0, sizeof *cfg);
  cfg->rig = rig;
  station_default(&cfg->station[0]);
  station_default(&cfg->station[1]);
  if (rig == TB_PLANT_RIG_FLYWHEEL)
    cfg->station[1].present = false;
  if (rig == TB_PLANT_RIG_BACK_TO_BACK)
    cfg->station[1].bench_inertia_kgm2 = 523.96; /* paper §4.2, calibrated basic inertia */
  cfg->flywheel = (struct tb_plant_flywheel){
      .plate_inertia_kgm2 = 400.0,
      .gear_ratio = 2.36,
      .friction = {.viscous_nms_rad = 0.5, .coulomb_nm = 20.0, .coulomb_eps_rad_s = 0.01},
  };
  struct tb_plant_vehicle *v = &cfg->vehicle;
  v->drive = TB_PLANT_DRIVE_ENGINE;
  v->driver = TB_PLANT_DRIVER_THROTTLE;
  v->sprocket_inertia_kgm2 = 8.9; /* the drive wheel of deploy/vehicles/tracked-30t.yaml */
  v->sprocket_friction = (struct tb_plant_friction){
      .viscous_nms_rad = 2.0, .coulomb_nm = 50.0, .coulomb_eps_rad_s = 0.01};
  v->engine_inertia_kgm2 = 3.0;
  /* Below 30 rad/s (about 290 r/min) the engine gives nothing: dragged down, it stalls. */
  static const double ld_w[] = {30.0, 73.3, 104.7, 146.6, 188.5, 230.4, 272.3};
  static const double ld_t[] = {0.0, 1500.0, 1800.0, 2300.0, 2400.0, 2200.0, 1800.0};
  v->full_load_nm.n = 7;
  for (size_t i = 0; i < 7; i++) {
    v->full_load_nm.x[i] = ld_w[i];
    v->full_load_nm.y[i] = ld_t[i];
  }
  v->engine_drag_nms_rad = 0.5;
  v->idle_speed_rad_s = 73.3;
  v->idle_gain_per_rad_s = 0.05;
  v->max_speed_rad_s = 272.3;
  v->initial_engine_speed_rad_s = 73.3;
  static const double gears[] = {3.5, 2.2, 1.5, 1.0, 0.75, 0.6};
  v->n_gears = 6;
  v->initial_gear = 1;
  memcpy(v->gear_ratio, gears, sizeof gears);
  v->final_drive_ratio = 8.0;
  v->gearbox_efficiency = 0.95;
  v->clutch_capacity_nm = 3600.0;
  v->clutch_slip_ref_rad_s = 1.0;
  v->shift_release_s = 0.15;
  v->shift_pause_s = 0.2;
  v->shift_engage_s = 0.3;
  v->driver_kp_per_rad_s = 0.2;
  v->driver_ki_per_rad = 0.05;
  v->upshift_rad_s = 240.0;
  v->downshift_rad_s = 110.0;
  for (int s = 0; s < TB_PLANT_SIDES; s++)
    v->source[s].kind = TB_PLANT_SOURCE_INPUT;
  cfg->initial_speed_rad_s = 0.0;
  cfg->seed = 1;
  cfg->drive_fault_torque_off = true;
  cfg->rtol = 1e-8;
  cfg->solver = TB_PLANT_SOLVER_DIRK;
  return TB_OK;
}

__attribute__((format(printf, 3, 4))) static int bad(char *err, size_t errlen, const char *fmt, ...)
{
  if (err != NULL && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return TB_EINVAL;
}

/* A value in [lo, hi] (NaN fails). */
#define RANGE(v, lo, hi, name)                                                                     \
  do {                                                                                             \
    if (!((v) >= (lo) && (v) <= (hi)))                                                             \
      return bad(err, errlen, "%s: %g: allowed %g..%g", name, (double)(v), (double)(lo),           \
                 (double)(hi));                                                                    \
  } while (0)

static int check_curve(const struct tb_plant_curve *c, const char *name, bool nonneg, char *err,
                       size_t errlen)
{
  if (c->n == 1 || c->n > TB_PLANT_CURVE_MAX)
    return bad(err, errlen, "%s.n: %zu: allowed 0 or 2..%d", name, c->n, TB_PLANT_CURVE_MAX);
  for (size_t i = 0; i < c->n; i++) {
    if (!isfinite(c->x[i]) || !isfinite(c->y[i]) || (nonneg && c->y[i] < 0.0))
      return bad(err, errlen, "%s[%zu]: (%g, %g): allowed finite%s", name, i, c->x[i], c->y[i],
                 nonneg ? ", y >= 0" : "");
    if (i > 0 && !(c->x[i] > c->x[i - 1]))
      return bad(err, errlen, "%s[%zu].x: %g: must be above the previous %g", name, i, c->x[i],
                 c->x[i - 1]);
  }
  if (nonneg && c->n > 0 && c->x[0] < 0.0)
    return bad(err, errlen, "%s[0].x: %g: allowed >= 0 (speeds are |w|)", name, c->x[0]);
  return TB_OK;
}

static int check_friction(const struct tb_plant_friction *f, const char *name, char *err,
                          size_t errlen)
{
  char n[96];
  snprintf(n, sizeof n, "%s.viscous_nms_rad", name);
  RANGE(f->viscous_nms_rad, 0.0, 1e6, n);
  snprintf(n, sizeof n, "%s.coulomb_nm", name);
  RANGE(f->coulomb_nm, 0.0, 1e6, n);
  snprintf(n, sizeof n, "%s.coulomb_eps_rad_s", name);
  RANGE(f->coulomb_eps_rad_s, 1e-6, 10.0, n);
  snprintf(n, sizeof n, "%s.curve", name);
  return check_curve(&f->curve, n, true, err, errlen);
}

static int check_sensor(const struct tb_plant_sensor *s, const char *name, char *err, size_t errlen)
{
  char n[96];
  snprintf(n, sizeof n, "%s.noise_sd", name);
  RANGE(s->noise_sd, 0.0, 1e6, n);
  snprintf(n, sizeof n, "%s.offset", name);
  RANGE(s->offset, -1e6, 1e6, n);
  snprintf(n, sizeof n, "%s.gain_error", name);
  RANGE(s->gain_error, -0.5, 0.5, n);
  snprintf(n, sizeof n, "%s.lsb", name);
  RANGE(s->lsb, 0.0, 1e4, n);
  snprintf(n, sizeof n, "%s.counts_per_rev", name);
  RANGE((double)s->counts_per_rev, 1.0, 4294967295.0, n);
  snprintf(n, sizeof n, "%s.frame_period_s", name);
  RANGE(s->frame_period_s, 1e-5, 10.0, n);
  snprintf(n, sizeof n, "%s.phase_s", name);
  if (!(s->phase_s >= 0.0 && s->phase_s < s->frame_period_s))
    return bad(err, errlen, "%s: %g: allowed 0 <= phase < frame_period_s (%g)", n, s->phase_s,
               s->frame_period_s);
  return TB_OK;
}

static int check_station(const struct tb_plant_station *s, const char *name, char *err,
                         size_t errlen)
{
  char n[96];
  int ret;
#define SRANGE(field, lo, hi)                                                                      \
  do {                                                                                             \
    snprintf(n, sizeof n, "%s.%s", name, #field);                                                  \
    RANGE(s->field, lo, hi, n);                                                                    \
  } while (0)
  SRANGE(motor_a2_s2, 0.0, 10.0);
  SRANGE(motor_a1_s, 1e-6, 10.0);
  SRANGE(motor_gain, 0.01, 100.0);
  SRANGE(motor_torque_max_nm, 1e-3, 1e7);
  SRANGE(reducer_ratio, 1e-3, 1e3);
  SRANGE(reducer_efficiency, 0.1, 1.0);
  SRANGE(bench_inertia_kgm2, 1e-4, 1e7);
  SRANGE(shaft_stiffness_nm_rad, 0.0, 1e10);
  SRANGE(shaft_damping_nms_rad, 0.0, 1e8);
  SRANGE(shaft_backlash_rad, 0.0, 1.0);
  SRANGE(thermal.capacity_j_k, 0.0, 1e12);
  SRANGE(thermal.conductance_w_k, 0.0, 1e9);
  SRANGE(thermal.ambient_c, -60.0, 200.0);
  SRANGE(thermal.initial_c, -60.0, 200.0);
  SRANGE(thermal.ref_c, -60.0, 200.0);
  SRANGE(thermal.friction_per_k, -1.0, 1.0);
  SRANGE(thermal.motor_gain_per_k, -1.0, 1.0);
#undef SRANGE
  snprintf(n, sizeof n, "%s.bench_friction", name);
  if ((ret = check_friction(&s->bench_friction, n, err, errlen)) != TB_OK)
    return ret;
  snprintf(n, sizeof n, "%s.torque_meter", name);
  if ((ret = check_sensor(&s->torque_meter, n, err, errlen)) != TB_OK)
    return ret;
  snprintf(n, sizeof n, "%s.encoder", name);
  return check_sensor(&s->encoder, n, err, errlen);
}

static int check_source(const struct tb_plant_torque_source *src, const char *name, char *err,
                        size_t errlen)
{
  char n[96], msg[160];
  switch (src->kind) {
  case TB_PLANT_SOURCE_INPUT: return TB_OK;
  case TB_PLANT_SOURCE_STEP:
    snprintf(n, sizeof n, "%s.step.before", name);
    RANGE(src->step.before, -1e7, 1e7, n);
    snprintf(n, sizeof n, "%s.step.after", name);
    RANGE(src->step.after, -1e7, 1e7, n);
    snprintf(n, sizeof n, "%s.step.t0_s", name);
    RANGE(src->step.t0_s, 0.0, 1e9, n);
    return TB_OK;
  case TB_PLANT_SOURCE_RAMP:
    snprintf(n, sizeof n, "%s.ramp.v0", name);
    RANGE(src->ramp.v0, -1e7, 1e7, n);
    snprintf(n, sizeof n, "%s.ramp.v1", name);
    RANGE(src->ramp.v1, -1e7, 1e7, n);
    snprintf(n, sizeof n, "%s.ramp.t0_s", name);
    RANGE(src->ramp.t0_s, 0.0, 1e9, n);
    snprintf(n, sizeof n, "%s.ramp.t1_s", name);
    RANGE(src->ramp.t1_s, src->ramp.t0_s, 1e9, n);
    return TB_OK;
  case TB_PLANT_SOURCE_BANDRAND:
    if (tb_sig_bandrand_validate(&src->bandrand, msg, sizeof msg) != TB_OK)
      return bad(err, errlen, "%s.bandrand.%s", name, msg);
    return TB_OK;
  }
  return bad(err, errlen, "%s.kind: %d: allowed input, step, ramp, bandrand", name, (int)src->kind);
}

static int check_script(const struct tb_plant_script *sc, const char *name, double lo, double hi,
                        char *err, size_t errlen)
{
  if (sc->n > TB_PLANT_SCRIPT_MAX)
    return bad(err, errlen, "%s.n: %zu: allowed 0..%d", name, sc->n, TB_PLANT_SCRIPT_MAX);
  for (size_t i = 0; i < sc->n; i++) {
    if (!(sc->t_s[i] >= 0.0 && sc->t_s[i] <= 1e9) || (i > 0 && !(sc->t_s[i] > sc->t_s[i - 1])))
      return bad(err, errlen, "%s[%zu].t_s: %g: allowed 0..1e9, above the previous time", name, i,
                 sc->t_s[i]);
    if (!(sc->value[i] >= lo && sc->value[i] <= hi))
      return bad(err, errlen, "%s[%zu]: %g: allowed %g..%g", name, i, sc->value[i], lo, hi);
  }
  return TB_OK;
}

static int check_vehicle(const struct tb_plant_vehicle *v, char *err, size_t errlen)
{
  int ret;
  if (v->drive != TB_PLANT_DRIVE_ENGINE && v->drive != TB_PLANT_DRIVE_TORQUE)
    return bad(err, errlen, "vehicle.drive: %d: allowed engine, torque", (int)v->drive);
  if (v->driver != TB_PLANT_DRIVER_THROTTLE && v->driver != TB_PLANT_DRIVER_SPEED)
    return bad(err, errlen, "vehicle.driver: %d: allowed throttle, speed", (int)v->driver);
  RANGE(v->sprocket_inertia_kgm2, 1e-4, 1e6, "vehicle.sprocket_inertia_kgm2");
  if ((ret = check_friction(&v->sprocket_friction, "vehicle.sprocket_friction", err, errlen)))
    return ret;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    char n[48];
    snprintf(n, sizeof n, "vehicle.source[%d]", s);
    if (v->drive == TB_PLANT_DRIVE_TORQUE && (ret = check_source(&v->source[s], n, err, errlen)))
      return ret;
  }
  if (v->drive == TB_PLANT_DRIVE_TORQUE)
    return TB_OK;
  RANGE(v->engine_inertia_kgm2, 1e-3, 1e4, "vehicle.engine_inertia_kgm2");
  if ((ret = check_curve(&v->full_load_nm, "vehicle.full_load_nm", true, err, errlen)))
    return ret;
  if (v->full_load_nm.n < 2)
    return bad(err, errlen, "vehicle.full_load_nm.n: %zu: allowed 2..%d", v->full_load_nm.n,
               TB_PLANT_CURVE_MAX);
  RANGE(v->engine_drag_nms_rad, 0.0, 1e4, "vehicle.engine_drag_nms_rad");
  RANGE(v->idle_speed_rad_s, 0.0, 1e4, "vehicle.idle_speed_rad_s");
  RANGE(v->idle_gain_per_rad_s, 0.0, 100.0, "vehicle.idle_gain_per_rad_s");
  RANGE(v->max_speed_rad_s, v->idle_speed_rad_s + 1.0, 1e4, "vehicle.max_speed_rad_s");
  RANGE(v->initial_engine_speed_rad_s, -1e4, 1e4, "vehicle.initial_engine_speed_rad_s");
  RANGE((double)v->n_gears, 1.0, (double)TB_PLANT_GEARS_MAX, "vehicle.n_gears");
  RANGE((double)v->initial_gear, 1.0, (double)v->n_gears, "vehicle.initial_gear");
  for (size_t g = 0; g < v->n_gears; g++) {
    char n[48];
    snprintf(n, sizeof n, "vehicle.gear_ratio[%zu]", g);
    RANGE(v->gear_ratio[g], 0.01, 100.0, n);
  }
  RANGE(v->final_drive_ratio, 0.01, 1000.0, "vehicle.final_drive_ratio");
  RANGE(v->gearbox_efficiency, 0.1, 1.0, "vehicle.gearbox_efficiency");
  RANGE(v->clutch_capacity_nm, 1.0, 1e6, "vehicle.clutch_capacity_nm");
  RANGE(v->clutch_slip_ref_rad_s, 1e-3, 100.0, "vehicle.clutch_slip_ref_rad_s");
  RANGE(v->shift_release_s, 1e-3, 10.0, "vehicle.shift_release_s");
  RANGE(v->shift_pause_s, 0.0, 10.0, "vehicle.shift_pause_s");
  RANGE(v->shift_engage_s, 1e-3, 10.0, "vehicle.shift_engage_s");
  RANGE(v->driver_kp_per_rad_s, 0.0, 100.0, "vehicle.driver_kp_per_rad_s");
  RANGE(v->driver_ki_per_rad, 0.0, 100.0, "vehicle.driver_ki_per_rad");
  RANGE(v->brake_max_nm, 0.0, 1e6, "vehicle.brake_max_nm");
  RANGE(v->upshift_rad_s, 0.0, 1e4, "vehicle.upshift_rad_s");
  RANGE(v->downshift_rad_s, 0.0, v->upshift_rad_s, "vehicle.downshift_rad_s");
  if ((ret = check_script(&v->throttle_script, "vehicle.throttle_script", 0.0, 1.0, err, errlen)))
    return ret;
  if ((ret = check_script(&v->gear_script, "vehicle.gear_script", 1.0, (double)v->n_gears, err,
                          errlen)))
    return ret;
  for (size_t i = 0; i < v->gear_script.n; i++)
    if (v->gear_script.value[i] != floor(v->gear_script.value[i]))
      return bad(err, errlen, "vehicle.gear_script[%zu]: %g: a gear is a whole number", i,
                 v->gear_script.value[i]);
  if (v->n_run_traces > TB_PLANT_RUN_TRACES)
    return bad(err, errlen, "vehicle.n_run_traces: %zu is above %d", v->n_run_traces,
               TB_PLANT_RUN_TRACES);
  for (size_t i = 0; i < v->n_run_traces; i++)
    if ((ret = check_script(&v->run_traces[i], "vehicle.run_speed_traces[].trace", -1e4, 1e4, err,
                            errlen)))
      return ret;
  return check_script(&v->speed_trace, "vehicle.speed_trace", -1e4, 1e4, err, errlen);
}

int tb_plant_cfg_check(const struct tb_plant_cfg *cfg, char *err, size_t errlen)
{
  int ret;
  if (cfg == NULL)
    return bad(err, errlen, "cfg: NULL");
  if (cfg->rig != TB_PLANT_RIG_VEHICLE && cfg->rig != TB_PLANT_RIG_FLYWHEEL &&
      cfg->rig != TB_PLANT_RIG_BACK_TO_BACK)
    return bad(err, errlen, "rig: %d: allowed vehicle, flywheel, back-to-back", (int)cfg->rig);
  if (!cfg->station[0].present)
    return bad(err, errlen, "station.left.present: false: the left station is required");
  if (cfg->rig == TB_PLANT_RIG_FLYWHEEL && cfg->station[1].present)
    return bad(err, errlen, "station.right.present: true: the flywheel rig has one station");
  if (cfg->rig != TB_PLANT_RIG_FLYWHEEL && !cfg->station[1].present)
    return bad(err, errlen, "station.right.present: false: the %s rig needs both stations",
               tb_plant_rig_name(cfg->rig));
  static const char *const names[] = {"station.left", "station.right"};
  for (int s = 0; s < TB_PLANT_SIDES; s++)
    if (cfg->station[s].present && (ret = check_station(&cfg->station[s], names[s], err, errlen)))
      return ret;
  if (cfg->rig == TB_PLANT_RIG_FLYWHEEL) {
    RANGE(cfg->flywheel.plate_inertia_kgm2, 50.0, 1000.0, "flywheel.plate_inertia_kgm2");
    RANGE(cfg->flywheel.gear_ratio, 1.0, 100.0, "flywheel.gear_ratio");
    if ((ret = check_friction(&cfg->flywheel.friction, "flywheel.friction", err, errlen)))
      return ret;
  }
  if (cfg->rig == TB_PLANT_RIG_VEHICLE && (ret = check_vehicle(&cfg->vehicle, err, errlen)))
    return ret;
  RANGE(cfg->initial_speed_rad_s, -1e4, 1e4, "initial_speed_rad_s");
  RANGE(cfg->rtol, 1e-12, 1e-3, "rtol");
  if (cfg->solver != TB_PLANT_SOLVER_DIRK && cfg->solver != TB_PLANT_SOLVER_BDF)
    return bad(err, errlen, "solver: %d: allowed dirk, bdf", (int)cfg->solver);
  return TB_OK;
}

double tb_plant_load_inertia_kgm2(const struct tb_plant_cfg *cfg)
{
  if (cfg == NULL)
    return 0.0;
  switch (cfg->rig) {
  case TB_PLANT_RIG_FLYWHEEL:
    return cfg->flywheel.plate_inertia_kgm2 * cfg->flywheel.gear_ratio * cfg->flywheel.gear_ratio;
  case TB_PLANT_RIG_BACK_TO_BACK: return cfg->station[1].bench_inertia_kgm2;
  case TB_PLANT_RIG_VEHICLE: return cfg->vehicle.sprocket_inertia_kgm2;
  }
  return 0.0;
}

/* ---------------------------------------------------------------------------------------
 * Model pieces. */

static double clampd(double v, double lo, double hi)
{
  return v < lo ? lo : (v > hi ? hi : v);
}

static double curve_eval(const struct tb_plant_curve *c, double x)
{
  if (c->n == 0)
    return 0.0;
  if (x <= c->x[0])
    return c->y[0];
  for (size_t i = 1; i < c->n; i++)
    if (x <= c->x[i]) {
      double f = (x - c->x[i - 1]) / (c->x[i] - c->x[i - 1]);
      return c->y[i - 1] + f * (c->y[i] - c->y[i - 1]);
    }
  return c->y[c->n - 1];
}

static double script_linear(const struct tb_plant_script *sc, double t)
{
  if (t <= sc->t_s[0])
    return sc->value[0];
  for (size_t i = 1; i < sc->n; i++)
    if (t <= sc->t_s[i])
      return sc->value[i - 1] + (t - sc->t_s[i - 1]) / (sc->t_s[i] - sc->t_s[i - 1]) *
                                    (sc->value[i] - sc->value[i - 1]);
  return sc->value[sc->n - 1];
}

static double script_held(const struct tb_plant_script *sc, double t)
{
  double v = sc->value[0];
  for (size_t i = 0; i < sc->n && sc->t_s[i] <= t; i++)
    v = sc->value[i];
  return v;
}

/* Friction torque opposing w: B w + Tc tanh(w/eps) + tanh(w/eps) curve(|w|); inv_eps = 1/eps.
 * (The model multiplies by precomputed reciprocals where it would divide by a constant: the
 * same equations, a division's latency less, a rounding apart.) */
static double friction_nm(const struct tb_plant_friction *f, double inv_eps, double w)
{
  if (f->coulomb_nm == 0.0 && f->curve.n == 0)
    return f->viscous_nms_rad * w; /* the terms below are zero: no tanh to evaluate */
  double sg = tanh(w * inv_eps);
  return f->viscous_nms_rad * w + f->coulomb_nm * sg + sg * curve_eval(&f->curve, fabs(w));
}

/* Clutch capacity factor 0..1 and the gear whose ratio applies at t. */
static double shift_factor(const struct tb_plant *p, double t_s, int *gear_out)
{
  const struct tb_plant_vehicle *v = &p->cfg.vehicle;
  *gear_out = p->gear;
  if (!p->shifting)
    return 1.0;
  double tau = t_s - p->shift_t0_s;
  if (tau < v->shift_release_s)
    return 1.0 - tau / v->shift_release_s;
  *gear_out = p->gear_target;
  tau -= v->shift_release_s + v->shift_pause_s;
  if (tau <= 0.0)
    return 0.0;
  if (tau < v->shift_engage_s)
    return tau / v->shift_engage_s;
  return 1.0;
}

static double shift_end_s(const struct tb_plant *p)
{
  const struct tb_plant_vehicle *v = &p->cfg.vehicle;
  return p->shift_t0_s + v->shift_release_s + v->shift_pause_s + v->shift_engage_s;
}

static double source_nm(const struct tb_plant *p, int s, double t_s)
{
  const struct tb_plant_torque_source *src = &p->cfg.vehicle.source[s];
  switch (src->kind) {
  case TB_PLANT_SOURCE_INPUT: return p->drive_in_nm[s];
  case TB_PLANT_SOURCE_STEP: /* a jump: held over the step, like the inputs */
    return tb_sig_step_value(&src->step, p->t_s);
  case TB_PLANT_SOURCE_RAMP: return tb_sig_ramp_value(&src->ramp, t_s);
  case TB_PLANT_SOURCE_BANDRAND: return tb_sig_bandrand_value(&p->bandrand[s], t_s);
  }
  return 0.0;
}

/*
 * Gear mesh loss: the output torque is the input torque times the ratio less a loss torque
 * (1 - eff) |T_in ratio| that opposes the output speed, smoothed near standstill as the
 * Coulomb friction is. Forward power flow gives eff * T_in ratio; the loss never feeds
 * energy in (loss * w_out >= 0). A plain switch between eff and 1/eff on the sign of the
 * power makes the right-hand side jump where the power crosses zero, and the solver then
 * crawls (sliding on the switch); this form is continuous.
 */
static double through(double torque_in_ratio, double w_out, double eff)
{
  if (eff == 1.0)
    return torque_in_ratio; /* no loss: no tanh to evaluate */
  return torque_in_ratio -
         (1.0 - eff) * fabs(torque_in_ratio) * tanh(w_out * (1.0 / GEAR_LOSS_EPS_RAD_S));
}

/*
 * The model. ydot may be NULL (outputs only); d may be NULL (integration only).
 * Equations (docs/plant.md):
 *   motor, eq. 39:  a2 Tm'' + a1 Tm' + Tm = K g(T) u
 *   body groups:    sum(J) w' = sum of motor, drive, shaft, spike and friction torques
 *   friction:       f(T) (B w + Tc tanh(w/eps) + curve), eq. 40 B with a drift scale
 *   shaft:          T_sh = k dz(phi) + c (w_b - w_a) while in contact, phi' = w_b - w_a
 *   clutch:         T_c = cap(t) tanh((w_e - w_in) / w_ref), w_in = i (w_L + w_R) / 2
 *   thermal:        C T' = P_friction(bench) - G (T - T_amb)
 */
/* Inlined into its two callers (rhs: ydot only; outputs: d only), so that each gets a copy
 * without the other's work and branches. */
__attribute__((always_inline)) static inline void
model(const struct tb_plant *p, double t_s, const double *y, double *ydot, struct diag *d)
{
  const struct tb_plant_cfg *cfg = &p->cfg;
  double w[N_BODIES] = {0}, th[N_BODIES] = {0}, torque[N_BODIES] = {0};
  double p_in = 0.0, p_diss = 0.0, heat[TB_PLANT_SIDES] = {0};
  double fscale[TB_PLANT_SIDES] = {1.0, 1.0}, gscale[TB_PLANT_SIDES] = {1.0, 1.0};
  double temp[TB_PLANT_SIDES] = {0}, motor_nm[TB_PLANT_SIDES] = {0};

  for (size_t k = 0; k < p->n_live; k++)
    w[p->live[k].b] = y[p->live[k].i_w];
  /* Angles, stored energy and the rigid-shaft torques are outputs only: nothing in ydot
   * depends on them (the integrator's Jacobian columns for the angles are zero). */
  if (d != NULL) {
    double gth[N_BODIES] = {0};
    for (size_t g = 0; g < p->n_grp; g++)
      if (p->grp[g].angle == ANGLE_STATE)
        gth[g] = y[p->grp[g].i_th];
    for (size_t g = 0; g < p->n_grp; g++)
      if (p->grp[g].angle == ANGLE_DERIVED)
        gth[g] = gth[p->grp[g].th_base] + y[p->shaft[p->grp[g].th_shaft].i_twist];
    for (size_t b = 0; b < N_BODIES; b++)
      if (p->body[b].present)
        th[b] = gth[p->body[b].grp];
  }

  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct tb_plant_station *st = &cfg->station[s];
    if (!st->present)
      continue;
    temp[s] = p->i_temp[s] != NO_STATE ? y[p->i_temp[s]] : st->thermal.initial_c;
    double dt = temp[s] - st->thermal.ref_c;
    fscale[s] = clampd(1.0 + st->thermal.friction_per_k * dt, 0.4, 2.0);
    gscale[s] = clampd(1.0 + st->thermal.motor_gain_per_k * dt, 0.7, 1.3);
    /* Motor torque (eq. 39) and reducer. */
    double tm = y[p->i_motor[s]], dtm = y[p->i_motor[s] + 1];
    motor_nm[s] = tm;
    if (ydot != NULL) {
      double u = st->motor_gain * gscale[s] * p->cmd_nm[s];
      if (st->motor_a2_s2 > 0.0) {
        ydot[p->i_motor[s]] = dtm;
        ydot[p->i_motor[s] + 1] = (u - tm - st->motor_a1_s * dtm) * p->inv_a2[s];
      } else { /* a2 = 0: first order, a1 Tm' + Tm = K g u */
        ydot[p->i_motor[s]] = (u - tm) / st->motor_a1_s;
        ydot[p->i_motor[s] + 1] = 0.0;
      }
    }
    enum body_id bb = s == 0 ? B_BENCH_L : B_BENCH_R;
    double t_red = tm * st->reducer_ratio; /* at the sprocket side before losses */
    double t_out = through(t_red, w[bb], st->reducer_efficiency);
    torque[bb] += t_out;
    p_in += t_red * w[bb];
    p_diss += (t_red - t_out) * w[bb];
  }

  /* Friction of every body. */
  double fric_nm[N_BODIES] = {0};
  for (size_t k = 0; k < p->n_live; k++) {
    const struct live *lb = &p->live[k];
    if (lb->fr == NULL)
      continue;
    const enum body_id b = lb->b;
    double f = friction_nm(lb->fr, lb->inv_eps, w[b]);
    if (lb->station >= 0)
      f *= fscale[lb->station];
    fric_nm[b] = f;
    torque[b] -= f;
    p_diss += f * w[b];
    if (lb->station >= 0)
      heat[lb->station] += f * w[b];
  }

  /* Torque spikes on the sprocket side of each station's shaft. */
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct shaft *sh = &p->shaft[s];
    if (p->spike_nm[s] != 0.0) {
      enum body_id tb = sh->present ? sh->b : (s == 0 ? B_BENCH_L : B_BENCH_R);
      if (cfg->rig == TB_PLANT_RIG_BACK_TO_BACK && s == 1)
        tb = B_BENCH_R;
      torque[tb] += p->spike_nm[s];
      p_in += p->spike_nm[s] * w[tb];
    }
  }

  /* The vehicle. drive_nm: what its driveline puts on each sprocket (after the gearbox's
   * losses, with the brake), less the sprocket's own friction: the driving torque T_e of the
   * paper's eq. 6, which on the road would move the vehicle (the truth topic's). */
  double engine_nm = 0.0, clutch_nm = 0.0, thr = 0.0, drive_nm[TB_PLANT_SIDES] = {0};
  if (cfg->rig == TB_PLANT_RIG_VEHICLE) {
    const struct tb_plant_vehicle *v = &cfg->vehicle;
    if (v->drive == TB_PLANT_DRIVE_TORQUE) {
      for (int s = 0; s < TB_PLANT_SIDES; s++) {
        enum body_id lb = s == 0 ? B_LOAD_L : B_LOAD_R;
        double tq = source_nm(p, s, t_s);
        torque[lb] += tq;
        drive_nm[s] = tq - fric_nm[lb];
        p_in += tq * w[lb];
      }
    } else {
      int gear;
      double cap = shift_factor(p, t_s, &gear);
      double we = w[B_ENGINE];
      /* Anti-stall: the clutch lets go as the engine is pulled far below its idle speed
       * (full capacity at 60 % of idle, none at 45 %), as a driver or an automated clutch
       * does; otherwise stopping the vehicle in gear would stall the engine for good. */
      cap *= clampd((we - 0.45 * v->idle_speed_rad_s) * p->inv_stall_band, 0.0, 1.0);
      cap *= p->pedal;             /* the driver's clutch pedal (drive_logic) */
      thr = p->throttle_cmd * cap; /* the driver lifts off while the clutch is open */
      const double idle_thr = v->idle_gain_per_rad_s * (v->idle_speed_rad_s - we);
      thr = idle_thr > thr ? idle_thr : thr;
      if (we > v->max_speed_rad_s) {
        const double cut = 1.0 - (we - v->max_speed_rad_s) / (0.05 * v->max_speed_rad_s);
        thr *= cut > 0.0 ? cut : 0.0;
      }
      thr = clampd(thr, 0.0, 1.0);
      double t_full = thr * curve_eval(&v->full_load_nm, we);
      double drag = v->engine_drag_nms_rad * we;
      engine_nm = t_full - drag;
      p_in += t_full * we;
      p_diss += drag * we;
      double ratio = v->gear_ratio[gear - 1] * v->final_drive_ratio;
      double w_out = 0.5 * (w[B_LOAD_L] + w[B_LOAD_R]);
      double w_in = ratio * w_out;
      clutch_nm = cap * v->clutch_capacity_nm * tanh((we - w_in) * p->inv_slip_ref);
      double t_out = through(clutch_nm * ratio, w_out, v->gearbox_efficiency);
      torque[B_ENGINE] += engine_nm - clutch_nm;
      torque[B_LOAD_L] += 0.5 * t_out; /* equal-torque differential */
      torque[B_LOAD_R] += 0.5 * t_out;
      drive_nm[0] = 0.5 * t_out - fric_nm[B_LOAD_L];
      drive_nm[1] = 0.5 * t_out - fric_nm[B_LOAD_R];
      /* The driver's service brake on each sprocket (a smooth Coulomb torque). */
      for (int s = 0; s < TB_PLANT_SIDES && p->brake_cmd != 0.0; s++) {
        enum body_id lb = s == 0 ? B_LOAD_L : B_LOAD_R;
        double tb = p->brake_cmd * v->brake_max_nm * tanh(w[lb] / 0.05);
        torque[lb] -= tb;
        drive_nm[s] -= tb;
        p_diss += tb * w[lb];
      }
      p_diss += clutch_nm * (we - w_in) + (clutch_nm * w_in - t_out * w_out);
    }
  }

  /* Compliant shafts. */
  double shaft_nm[TB_PLANT_SIDES] = {0}, elastic = 0.0;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct shaft *sh = &p->shaft[s];
    if (!sh->present || sh->rigid)
      continue;
    double phi = y[sh->i_twist], half = 0.5 * sh->backlash, dz = 0.0;
    bool contact = true;
    if (phi > half)
      dz = phi - half;
    else if (phi < -half)
      dz = phi + half;
    else
      contact = half == 0.0;
    double dw = w[sh->b] - w[sh->a];
    /* The damping builds up over the first BACKLASH_RAMP_RAD of contact so that the torque
     * is continuous when the play closes (a jump there makes the solver crawl). */
    double ramp = fabs(dz) * (1.0 / BACKLASH_RAMP_RAD);
    double engage = half > 0.0 && ramp < 1.0 ? ramp : 1.0;
    double damp = contact ? engage * sh->c * dw : 0.0;
    double tsh = sh->k * dz + damp;
    torque[sh->a] += tsh;
    torque[sh->b] -= tsh;
    p_diss += damp * dw;
    if (d != NULL)
      elastic += 0.5 * sh->k * dz * dz;
    shaft_nm[s] = tsh;
    if (ydot != NULL)
      ydot[sh->i_twist] = dw;
  }

  /* Groups. */
  double alpha[N_BODIES] = {0}, kinetic = 0.0;
  double gsum[N_BODIES] = {0};
  for (size_t k = 0; k < p->n_live; k++)
    gsum[p->live[k].grp] += torque[p->live[k].b];
  for (size_t g = 0; g < p->n_grp; g++) {
    double wg = y[p->grp[g].i_w];
    alpha[g] = gsum[g] * p->grp[g].inv_j;
    if (d != NULL)
      kinetic += 0.5 * p->grp[g].j_kgm2 * wg * wg;
    if (ydot != NULL)
      ydot[p->grp[g].i_w] = alpha[g];
  }
  for (size_t k = 0; k < p->n_angle && ydot != NULL; k++)
    ydot[p->angle[k].i_th] = y[p->angle[k].i_w];

  /* Rigid shafts: the torque the sprocket side must give the bench for its acceleration. */
  for (int s = 0; s < TB_PLANT_SIDES && d != NULL; s++) {
    const struct shaft *sh = &p->shaft[s];
    if (sh->present && sh->rigid)
      shaft_nm[s] = p->body[sh->a].j_kgm2 * alpha[p->body[sh->a].grp] - torque[sh->a];
  }

  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct tb_plant_station *st = &cfg->station[s];
    if (p->i_temp[s] != NO_STATE && ydot != NULL)
      ydot[p->i_temp[s]] =
          (heat[s] - st->thermal.conductance_w_k * (temp[s] - st->thermal.ambient_c)) * p->inv_c[s];
  }
  if (ydot != NULL) {
    ydot[p->i_ein] = p_in;
    ydot[p->i_ediss] = p_diss;
  }

  if (d != NULL) {
    memcpy(d->w, w, sizeof w);
    memcpy(d->th, th, sizeof th);
    memcpy(d->shaft_nm, shaft_nm, sizeof shaft_nm);
    memcpy(d->motor_nm, motor_nm, sizeof motor_nm);
    memcpy(d->temp_c, temp, sizeof temp);
    memcpy(d->fscale, fscale, sizeof fscale);
    memcpy(d->gscale, gscale, sizeof gscale);
    d->engine_nm = engine_nm;
    d->clutch_nm = clutch_nm;
    memcpy(d->drive_nm, drive_nm, sizeof drive_nm);
    d->throttle = thr;
    d->stored_j = kinetic + elastic;
  }
}

static int rhs(double t_s, const double *y, double *ydot, void *user)
{
  model(user, t_s, y, ydot, NULL);
  return 0;
}

/* The model's outputs at (t_s, y), for sensors and outputs. */
static void outputs_at(const struct tb_plant *p, double t_s, const double *y, struct diag *d)
{
  model(p, t_s, y, NULL, d);
}

/* ---------------------------------------------------------------------------------------
 * Life cycle. */

static void add_body(struct tb_plant *p, enum body_id b, double j,
                     const struct tb_plant_friction *fr, int station)
{
  p->body[b] = (struct body){.present = true, .j_kgm2 = j, .fr = fr, .station = station};
}

static void layout(struct tb_plant *p)
{
  const struct tb_plant_cfg *cfg = &p->cfg;
  const struct tb_plant_station *L = &cfg->station[0], *R = &cfg->station[1];
  memset(p->body, 0, sizeof p->body);
  memset(p->shaft, 0, sizeof p->shaft);
  add_body(p, B_BENCH_L, L->bench_inertia_kgm2, &L->bench_friction, 0);
  switch (cfg->rig) {
  case TB_PLANT_RIG_FLYWHEEL:
    add_body(p, B_LOAD_L, tb_plant_load_inertia_kgm2(cfg), &cfg->flywheel.friction, -1);
    p->shaft[0] = (struct shaft){.present = true, .a = B_BENCH_L, .b = B_LOAD_L};
    break;
  case TB_PLANT_RIG_BACK_TO_BACK:
    add_body(p, B_BENCH_R, R->bench_inertia_kgm2, &R->bench_friction, 1);
    p->shaft[0] = (struct shaft){.present = true, .a = B_BENCH_L, .b = B_BENCH_R};
    break;
  case TB_PLANT_RIG_VEHICLE:
    add_body(p, B_BENCH_R, R->bench_inertia_kgm2, &R->bench_friction, 1);
    add_body(p, B_LOAD_L, cfg->vehicle.sprocket_inertia_kgm2, &cfg->vehicle.sprocket_friction, -1);
    add_body(p, B_LOAD_R, cfg->vehicle.sprocket_inertia_kgm2, &cfg->vehicle.sprocket_friction, -1);
    if (cfg->vehicle.drive == TB_PLANT_DRIVE_ENGINE)
      add_body(p, B_ENGINE, cfg->vehicle.engine_inertia_kgm2, NULL, -1);
    p->shaft[0] = (struct shaft){.present = true, .a = B_BENCH_L, .b = B_LOAD_L};
    p->shaft[1] = (struct shaft){.present = true, .a = B_BENCH_R, .b = B_LOAD_R};
    break;
  }
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    struct shaft *sh = &p->shaft[s];
    if (!sh->present)
      continue;
    sh->k = cfg->station[s].shaft_stiffness_nm_rad;
    sh->c = cfg->station[s].shaft_damping_nms_rad;
    sh->backlash = cfg->station[s].shaft_backlash_rad;
    sh->rigid = sh->k == 0.0;
    sh->i_twist = NO_STATE;
  }

  /* Rigid groups: each body its own group, then rigid shafts merge pairs. */
  size_t n = 0;
  p->n_grp = 0;
  for (size_t b = 0; b < N_BODIES; b++)
    p->body[b].grp = NO_STATE;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    struct shaft *sh = &p->shaft[s];
    if (sh->present && sh->rigid) {
      p->body[sh->a].grp = p->body[sh->b].grp = p->n_grp;
      p->grp[p->n_grp++].j_kgm2 = p->body[sh->a].j_kgm2 + p->body[sh->b].j_kgm2;
    }
  }
  for (size_t b = 0; b < N_BODIES; b++)
    if (p->body[b].present && p->body[b].grp == NO_STATE) {
      p->body[b].grp = p->n_grp;
      p->grp[p->n_grp++].j_kgm2 = p->body[b].j_kgm2;
    }
  p->n_live = 0;
  /* The far side of a compliant shaft turns through the near side's angle plus the twist
   * (phi' = w_b - w_a integrates to th_b - th_a): its angle is no state of its own. */
  /* Angles are outputs: the benches' and the shaft ends' (encoders, truth). */
  for (size_t g = 0; g < p->n_grp; g++)
    p->grp[g].angle = ANGLE_NONE;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    enum body_id bench = s == 0 ? B_BENCH_L : B_BENCH_R;
    if (p->body[bench].present)
      p->grp[p->body[bench].grp].angle = ANGLE_STATE;
    if (p->shaft[s].present) {
      p->grp[p->body[p->shaft[s].a].grp].angle = ANGLE_STATE;
      p->grp[p->body[p->shaft[s].b].grp].angle = ANGLE_STATE;
    }
  }
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct shaft *sh = &p->shaft[s];
    if (!sh->present || sh->rigid)
      continue;
    size_t ga = p->body[sh->a].grp, gb = p->body[sh->b].grp, in_gb = 0;
    for (size_t b = 0; b < N_BODIES; b++)
      in_gb += p->body[b].present && p->body[b].grp == gb;
    if (ga != gb && in_gb == 1 && p->grp[ga].angle == ANGLE_STATE) {
      p->grp[gb].angle = ANGLE_DERIVED;
      p->grp[gb].th_base = ga;
      p->grp[gb].th_shaft = s;
    }
  }
  /* The states that the right-hand side depends on first, then the angles and the energy
   * integrals, which nothing depends on: the integrator's linear algebra takes the first
   * block as one piece (tb_ode, dense.c). */
  for (size_t g = 0; g < p->n_grp; g++)
    p->grp[g].i_w = n++;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    if (p->shaft[s].present && !p->shaft[s].rigid)
      p->shaft[s].i_twist = n++;
    p->i_motor[s] = NO_STATE;
    p->i_temp[s] = NO_STATE;
    if (cfg->station[s].present) {
      p->i_motor[s] = n;
      n += 2;
      if (cfg->station[s].thermal.capacity_j_k > 0.0)
        p->i_temp[s] = n++;
    }
  }
  for (size_t g = 0; g < p->n_grp; g++)
    p->grp[g].i_th = p->grp[g].angle == ANGLE_STATE ? n++ : NO_STATE;
  p->i_ein = n++;
  p->i_ediss = n++;
  p->n = n;
  p->n_angle = 0;
  for (size_t g = 0; g < p->n_grp; g++)
    if (p->grp[g].angle == ANGLE_STATE) {
      p->angle[p->n_angle].i_th = p->grp[g].i_th;
      p->angle[p->n_angle++].i_w = p->grp[g].i_w;
    }
  for (size_t b = 0; b < N_BODIES; b++)
    if (p->body[b].present)
      p->live[p->n_live++] = (struct live){
          .b = (enum body_id)b,
          .i_w = p->grp[p->body[b].grp].i_w,
          .grp = p->body[b].grp,
          .fr = p->body[b].fr,
          .inv_eps = p->body[b].fr != NULL ? 1.0 / p->body[b].fr->coulomb_eps_rad_s : 0.0,
          .station = p->body[b].station};
  for (size_t g = 0; g < p->n_grp; g++)
    p->grp[g].inv_j = 1.0 / p->grp[g].j_kgm2;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct tb_plant_station *st = &cfg->station[s];
    p->inv_a2[s] = st->motor_a2_s2 > 0.0 ? 1.0 / st->motor_a2_s2 : 0.0;
    p->inv_c[s] = st->thermal.capacity_j_k > 0.0 ? 1.0 / st->thermal.capacity_j_k : 0.0;
  }
  p->inv_slip_ref = 1.0 / cfg->vehicle.clutch_slip_ref_rad_s;
  p->inv_stall_band = 1.0 / (0.15 * cfg->vehicle.idle_speed_rad_s);
}

static void initial_state(struct tb_plant *p)
{
  const struct tb_plant_cfg *cfg = &p->cfg;
  memset(p->y, 0, sizeof p->y);
  for (size_t g = 0; g < p->n_grp; g++)
    p->y[p->grp[g].i_w] = cfg->initial_speed_rad_s;
  if (cfg->rig == TB_PLANT_RIG_VEHICLE && cfg->vehicle.drive == TB_PLANT_DRIVE_ENGINE)
    p->y[p->grp[p->body[B_ENGINE].grp].i_w] = cfg->vehicle.initial_engine_speed_rad_s;
  for (int s = 0; s < TB_PLANT_SIDES; s++)
    if (p->i_temp[s] != NO_STATE)
      p->y[p->i_temp[s]] = cfg->station[s].thermal.initial_c;
}

static void sensor_start(struct sensor_state *ss, const struct tb_plant_sensor *cfg)
{
  memset(ss, 0, sizeof *ss);
  ss->k_next = cfg->phase_s > 0.0 ? 0 : 1; /* the first frame after t = 0 */
  ss->t_next_s = (double)ss->k_next * cfg->frame_period_s + cfg->phase_s;
}

int tb_plant_create(tb_plant **out, const struct tb_plant_cfg *cfg,
                    const struct tb_plant_faults *faults, char *err, size_t errlen)
{
  int ret;
  if (out == NULL)
    return bad(err, errlen, "out: NULL");
  *out = NULL;
  if ((ret = tb_plant_cfg_check(cfg, err, errlen)) != TB_OK)
    return ret;
  if (faults != NULL && faults->n > TB_PLANT_FAULTS_MAX)
    return bad(err, errlen, "faults.n: %zu: allowed 0..%d", faults->n, TB_PLANT_FAULTS_MAX);

  struct tb_plant *p = calloc(1, sizeof *p);
  if (p == NULL) {
    bad(err, errlen, "plant: out of memory");
    return TB_ENOMEM;
  }
  p->cfg = *cfg;
  if (faults != NULL)
    p->faults = *faults;
  struct tb_plant_faults checked = {0}; /* tb_plant_faults_add checks each entry */
  for (size_t i = 0; i < p->faults.n; i++)
    if (tb_plant_faults_add(&checked, &p->faults.item[i]) != TB_OK) {
      ret = bad(err, errlen, "faults[%zu]: a field is out of range", i);
      goto free_plant;
    }
  if (cfg->rig == TB_PLANT_RIG_VEHICLE && cfg->vehicle.drive == TB_PLANT_DRIVE_TORQUE)
    for (int s = 0; s < TB_PLANT_SIDES; s++)
      if (cfg->vehicle.source[s].kind == TB_PLANT_SOURCE_BANDRAND &&
          (ret = tb_sig_bandrand_init(&p->bandrand[s], &cfg->vehicle.source[s].bandrand)) !=
              TB_OK) {
        ret = bad(err, errlen, "vehicle.source[%d].bandrand: rejected", s);
        goto free_plant;
      }
  layout(p);
  initial_state(p);
  tb_sig_rng_seed(&p->rng, cfg->seed);
  p->gear = p->gear_target = (int)cfg->vehicle.initial_gear;
  p->pedal = 1.0; /* engaged; the driver presses it when braked to rest (drive_logic) */
  /* The run starts with the clutch engaging, as a driver lets it out: no full-capacity
   * lurch when the engine idles and the vehicle stands. */
  p->shifting = cfg->rig == TB_PLANT_RIG_VEHICLE && cfg->vehicle.drive == TB_PLANT_DRIVE_ENGINE;
  p->shift_t0_s = -(cfg->vehicle.shift_release_s + cfg->vehicle.shift_pause_s);
  p->last_shift_end_s = -1e9;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    sensor_start(&p->torque_sensor[s], &cfg->station[s].torque_meter);
    sensor_start(&p->encoder_sensor[s], &cfg->station[s].encoder);
  }

  struct tb_ode_cfg oc = {
      .n = p->n,
      .rhs = rhs,
      .user = p,
      .method = cfg->solver == TB_PLANT_SOLVER_BDF ? TB_ODE_BDF : TB_ODE_DIRK,
      .rtol = cfg->rtol,
      .atol = cfg->rtol,
      .max_step_s = 0.0,
      .max_steps = 100000,
  };
  if ((ret = tb_ode_create(&p->ode, &oc, 0.0, p->y)) != TB_OK) {
    bad(err, errlen, "integrator: %s", tb_strerror(ret));
    goto free_plant;
  }
  struct diag d;
  outputs_at(p, 0.0, p->y, &d);
  p->stored0_j = d.stored_j;
  *out = p;
  return TB_OK;

free_plant:
  free(p);
  return ret;
}

void tb_plant_destroy(tb_plant **pp)
{
  if (pp == NULL || *pp == NULL)
    return;
  tb_ode_destroy(&(*pp)->ode);
  free(*pp);
  *pp = NULL;
}

double tb_plant_time(const tb_plant *p)
{
  return p != NULL ? p->t_s : 0.0;
}

long tb_plant_solver_steps(const tb_plant *p)
{
  struct tb_ode_stats st;
  return p != NULL && tb_ode_get_stats(p->ode, &st) == TB_OK ? st.steps : 0;
}

int tb_plant_solver_stats(const tb_plant *p, struct tb_plant_solver_stats *st)
{
  if (p == NULL || st == NULL)
    return TB_EINVAL;
  struct tb_ode_stats os;
  if (tb_ode_get_stats(p->ode, &os) != TB_OK)
    return TB_ESOLVER;
  *st = (struct tb_plant_solver_stats){.steps = os.steps,
                                       .rhs_evals = os.rhs_evals,
                                       .jac_evals = os.jac_evals,
                                       .lin_setups = os.lin_setups,
                                       .restarts = p->restarts};
  return TB_OK;
}

const struct tb_plant_cfg *tb_plant_config(const tb_plant *p)
{
  return p != NULL ? &p->cfg : NULL;
}

/* ---------------------------------------------------------------------------------------
 * Stepping. */

static double quantise(double v, double lsb)
{
  return lsb > 0.0 ? lsb * nearbyint(v / lsb) : v;
}

/* Station s's torque meter and encoder see shaft s; the right station of the back-to-back
 * rig sees the one shaft from the other end. */
static void true_meter(const struct tb_plant *p, const struct diag *d, int s, double *torque_nm,
                       double *angle_rad)
{
  if (p->cfg.rig == TB_PLANT_RIG_BACK_TO_BACK && s == 1) {
    *torque_nm = -d->shaft_nm[0];
    *angle_rad = d->th[B_BENCH_R];
    return;
  }
  *torque_nm = d->shaft_nm[s];
  *angle_rad = d->th[p->shaft[s].b];
}

/* Station s's sensors at t_s, from d: the model's outputs at (t_s, p->y). */
static void sample(struct tb_plant *p, const struct diag *d, int s, bool torque, bool encoder,
                   double t_s)
{
  double tq, ang;
  true_meter(p, d, s, &tq, &ang);
  const struct tb_plant_station *st = &p->cfg.station[s];
  const struct tb_plant_fault_side *fs = &p->fs.side[s];
  if (torque) {
    struct sensor_state *ss = &p->torque_sensor[s];
    const struct tb_plant_sensor *c = &st->torque_meter;
    /* The noise is drawn whether or not the sensor is stuck, so that a stuck sensor does not
     * shift the random sequence of the others. */
    double noise = tb_sig_noise(&p->rng, c->noise_sd);
    if (!fs->stuck[TB_PLANT_NODE_TORQUE])
      ss->r.torque_nm = quantise((1.0 + c->gain_error) * tq + c->offset + noise, c->lsb);
    ss->r.torque_time_s = t_s;
    ss->r.torque_new = true;
  }
  if (encoder) {
    struct sensor_state *ss = &p->encoder_sensor[s];
    const struct tb_plant_sensor *c = &st->encoder;
    double noise = tb_sig_noise(&p->rng, c->noise_sd);
    if (!fs->stuck[TB_PLANT_NODE_ENCODER]) {
      double meas = (1.0 + c->gain_error) * ang + c->offset + noise;
      double cpr = (double)c->counts_per_rev;
      int64_t count = (int64_t)floor(meas * cpr / (2.0 * M_PI));
      ss->r.encoder_count = count;
      ss->r.position_rad = (double)count * 2.0 * M_PI / cpr;
      if (ss->have_prev && t_s > ss->prev_t_s)
        ss->r.speed_rad_s =
            (double)(count - ss->prev_count) * 2.0 * M_PI / cpr / (t_s - ss->prev_t_s);
      ss->prev_count = count;
      ss->prev_t_s = t_s;
      ss->have_prev = true;
    }
    ss->r.encoder_time_s = t_s;
    ss->r.encoder_new = true;
  }
}

static int check_inputs(const struct tb_plant *p, double dt_s, const struct tb_plant_inputs *in)
{
  if (!(dt_s >= 1e-6 && dt_s <= 1.0))
    return TB_EINVAL;
  for (int s = 0; s < TB_PLANT_SIDES; s++)
    if (!isfinite(in->motor_cmd_nm[s]) || !isfinite(in->drive_torque_nm[s]))
      return TB_EINVAL;
  if (!isfinite(in->target_speed_rad_s) || (in->script_clock && !isfinite(in->script_time_s)))
    return TB_EINVAL;
  const struct tb_plant_vehicle *v = &p->cfg.vehicle;
  if (p->cfg.rig == TB_PLANT_RIG_VEHICLE && v->drive == TB_PLANT_DRIVE_ENGINE &&
      v->driver == TB_PLANT_DRIVER_THROTTLE) {
    if (v->throttle_script.n == 0 && !(in->throttle >= 0.0 && in->throttle <= 1.0))
      return TB_EINVAL;
    if (v->gear_script.n == 0 && (in->gear < 1 || (size_t)in->gear > v->n_gears))
      return TB_EINVAL;
  }
  return TB_OK;
}

/* Gear changes and the speed driver, decided once per step at its start. */
static void drive_logic(struct tb_plant *p, double dt_s, const struct tb_plant_inputs *in)
{
  const struct tb_plant_vehicle *v = &p->cfg.vehicle;
  double t = p->t_s;
  if (p->shifting && t >= shift_end_s(p)) {
    p->shifting = false;
    p->gear = p->gear_target;
    p->last_shift_end_s = t;
  }
  int want = p->gear;
  /* The scripts run on plant time, or on the caller's clock (the bench simulator starts
   * them with the run, so that a script's t = 0 is the start of the test). */
  const double ts = in->script_clock ? in->script_time_s : t;
  if (v->driver == TB_PLANT_DRIVER_THROTTLE) {
    p->throttle_cmd =
        v->throttle_script.n > 0 ? script_linear(&v->throttle_script, ts) : in->throttle;
    want = v->gear_script.n > 0 ? (int)script_held(&v->gear_script, ts) : in->gear;
  } else {
    double ws =
        0.5 * (p->y[p->grp[p->body[B_LOAD_L].grp].i_w] + p->y[p->grp[p->body[B_LOAD_R].grp].i_w]);
    double we = p->y[p->grp[p->body[B_ENGINE].grp].i_w];
    const struct tb_plant_script *trace =
        v->n_run_traces > 0 ? &v->run_traces[in->script_run % v->n_run_traces] : &v->speed_trace;
    double target = trace->n > 0 ? script_linear(trace, ts) : in->target_speed_rad_s;
    double e = target - ws;
    double u = v->driver_kp_per_rad_s * e + v->driver_ki_per_rad * p->driver_integral;
    /* Below zero the driver brakes, when the vehicle has a brake. Anti-windup: integrate
     * only while the demand is not pushed further into a limit. */
    const bool brake_ok = v->brake_max_nm > 0.0 && ws > 1.0 && target > 0.5;
    double u_min = brake_ok ? -1.0 : 0.0;
    if (!((u >= 1.0 && e > 0.0) || (u <= u_min && e < 0.0)))
      p->driver_integral += e * dt_s;
    p->throttle_cmd = clampd(u, 0.0, 1.0);
    /* The brake holds a commanded speed (target above 0.5 rad/s) and works only above a
     * crawl (1 rad/s): braking a vehicle in gear to a stop would stall the engine, which
     * this model cannot restart. */
    p->brake_cmd = brake_ok ? clampd(-u, 0.0, 1.0) : 0.0;
    if (!p->shifting && t - p->last_shift_end_s > 1.0) {
      if (we > v->upshift_rad_s && (size_t)p->gear < v->n_gears)
        want = p->gear + 1;
      else if (we < v->downshift_rad_s && p->gear > 1)
        want = p->gear - 1;
    }
  }
  /* The clutch pedal. Braked to rest in gear (the sprockets below a crawl, 1 rad/s, the
   * engine dragged below 80 % of its idle speed), the driver declutches, as every driver
   * does, and the idle governor brings the engine back to idle; without it the engine sat at
   * 33.3 rad/s against the anti-stall clutch for good. Moving off (a throttle demand, the
   * engine back near idle, 0.5 s on) the pedal comes up over engage_s: a launch. The pedal
   * moves over release_s and engage_s, held over each step. */
  {
    double ws =
        0.5 * (p->y[p->grp[p->body[B_LOAD_L].grp].i_w] + p->y[p->grp[p->body[B_LOAD_R].grp].i_w]);
    double we = p->y[p->grp[p->body[B_ENGINE].grp].i_w];
    if (!p->declutch && !p->shifting && fabs(ws) < 1.0 && we < 0.8 * v->idle_speed_rad_s) {
      p->declutch = true;
      p->declutch_t0_s = t;
    } else if (p->declutch && t - p->declutch_t0_s > 0.5 && p->throttle_cmd > 0.02 &&
               we > 0.95 * v->idle_speed_rad_s) {
      p->declutch = false;
    }
    if (p->declutch)
      p->pedal = fmax(0.0, p->pedal - dt_s / fmax(v->shift_release_s, 1e-3));
    else
      p->pedal = fmin(1.0, p->pedal + dt_s / fmax(v->shift_engage_s, 1e-3));
  }
  if (!p->shifting && want != p->gear) {
    p->shifting = true;
    p->gear_target = want;
    p->shift_t0_s = t;
  }
}

static void held_get(const struct tb_plant *p, struct held *h)
{
  memset(h, 0, sizeof *h);
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    h->cmd_nm[s] = p->cmd_nm[s];
    h->spike_nm[s] = p->spike_nm[s];
    h->drive_in_nm[s] = p->drive_in_nm[s];
    const struct tb_plant_torque_source *src = &p->cfg.vehicle.source[s];
    if (src->kind == TB_PLANT_SOURCE_STEP)
      h->step_source_nm[s] = tb_sig_step_value(&src->step, p->t_s);
  }
  h->throttle = p->throttle_cmd;
  h->shifting = p->shifting;
  h->gear = p->gear;
  h->pedal = p->pedal;
}

static void add_event(double *ev, size_t *n, double t)
{
  for (size_t i = 0; i < *n; i++)
    if (ev[i] == t)
      return;
  if (*n < MAX_EVENTS)
    ev[(*n)++] = t;
}

/* Ascending order of the few instants of a step (insertion sort: usually one or two). */
static void sort_events(double *ev, size_t n)
{
  for (size_t i = 1; i < n; i++) {
    double v = ev[i];
    size_t j = i;
    for (; j > 0 && ev[j - 1] > v; j--)
      ev[j] = ev[j - 1];
    ev[j] = v;
  }
}

int tb_plant_step(tb_plant *p, double dt_s, const struct tb_plant_inputs *in,
                  struct tb_plant_outputs *out)
{
  if (p == NULL || in == NULL || out == NULL || check_inputs(p, dt_s, in) != TB_OK)
    return TB_EINVAL;
  const struct tb_plant_cfg *cfg = &p->cfg;
  const int64_t t1_ns = p->t_ns + (int64_t)llround(dt_s * 1e9);
  const double t0 = p->t_s, t1 = (double)t1_ns * 1e-9;

  tb_plant_faults_eval(&p->faults, t0, &p->fs);
  bool torque_cut = false; /* a drive switched its torque off: the state jumps */
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    const struct tb_plant_station *st = &cfg->station[s];
    double c = clampd(in->motor_cmd_nm[s], -st->motor_torque_max_nm, st->motor_torque_max_nm);
    bool off = !st->present || !st->powered || !in->drive_enabled[s] ||
               (p->fs.side[s].drive_fault && cfg->drive_fault_torque_off);
    if (off)
      c = 0.0;
    /* A drive that is off produces no torque from the start of the step: its power stage
     * is switched off (CiA 402: the torque is off once "operation enabled" is left). The
     * lag of eq. 39 is the closed current loop's; it does not ring on without power. */
    if (off && st->present && (p->y[p->i_motor[s]] != 0.0 || p->y[p->i_motor[s] + 1] != 0.0)) {
      p->y[p->i_motor[s]] = 0.0;
      p->y[p->i_motor[s] + 1] = 0.0;
      torque_cut = true;
    }
    p->cmd_nm[s] = c;
    p->spike_nm[s] = st->present ? p->fs.side[s].spike_nm : 0.0;
    p->drive_in_nm[s] = in->drive_torque_nm[s];
    p->torque_sensor[s].r.torque_new = false;
    p->encoder_sensor[s].r.encoder_new = false;
  }
  if (cfg->rig == TB_PLANT_RIG_VEHICLE && cfg->vehicle.drive == TB_PLANT_DRIVE_ENGINE)
    drive_logic(p, dt_s, in);

  /* The inputs are held over the step and may jump at its start (zero-order hold), as may a
   * fault or a shift. BDF: when anything held has changed, restart the integrator there
   * rather than let its history step across the jump (SUNDIALS advises a reinit at each
   * discontinuity); unchanged inputs keep the solver's order and step size. DIRK: a step
   * of a one-step method starts from the state alone and the step ends at t0 (the stop
   * time), so the jump needs nothing; only the step size carries over. */
  int ret = TB_OK;
  if (torque_cut && (ret = tb_ode_reset(p->ode, t0, p->y)) != TB_OK)
    return ret;
  if (cfg->solver == TB_PLANT_SOLVER_BDF) {
    struct held now;
    held_get(p, &now);
    if (memcmp(&p->last_held, &now, sizeof now) != 0) {
      p->restarts++;
      if ((ret = tb_ode_reset(p->ode, t0, p->y)) != TB_OK)
        return ret;
    }
    p->last_held = now;
  }

  /* Instants in (t0, t1] where something is sampled or changes. */
  double ev[MAX_EVENTS];
  size_t nev = 0;
  const double snap = 1e-9 * dt_s;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    if (!cfg->station[s].present)
      continue;
    struct sensor_state *ss[2] = {&p->torque_sensor[s], &p->encoder_sensor[s]};
    for (int k = 0; k < 2; k++)
      for (double t = ss[k]->t_next_s; t <= t1 + snap && nev < MAX_EVENTS;
           t += k == 0 ? cfg->station[s].torque_meter.frame_period_s
                       : cfg->station[s].encoder.frame_period_s)
        add_event(ev, &nev, fmin(t, t1));
  }
  if (p->shifting) {
    const struct tb_plant_vehicle *v = &cfg->vehicle;
    double edges[3] = {p->shift_t0_s + v->shift_release_s,
                       p->shift_t0_s + v->shift_release_s + v->shift_pause_s, shift_end_s(p)};
    for (int i = 0; i < 3; i++)
      if (edges[i] > t0 && edges[i] < t1)
        add_event(ev, &nev, edges[i]);
  }
  add_event(ev, &nev, t1);
  if (nev >= MAX_EVENTS)
    return TB_EINVAL; /* sensor frames far shorter than the step */
  sort_events(ev, nev);

  /* The model's outputs are evaluated once per instant that samples a sensor, and those of
   * the last instant (t1) serve the outputs. */
  struct diag d;
  bool d_at_t1 = false;
  for (size_t i = 0; i < nev; i++) {
    double te = ev[i];
    if (te > t0 && (ret = tb_ode_advance(p->ode, te, p->y)) != TB_OK)
      return ret;
    bool have_d = false;
    for (int s = 0; s < TB_PLANT_SIDES; s++) {
      if (!cfg->station[s].present)
        continue;
      struct sensor_state *ts = &p->torque_sensor[s], *es = &p->encoder_sensor[s];
      bool do_t = ts->t_next_s <= te + snap, do_e = es->t_next_s <= te + snap;
      if ((do_t || do_e) && !have_d) {
        outputs_at(p, te, p->y, &d);
        have_d = true;
      }
      if (do_t || do_e)
        sample(p, &d, s, do_t, do_e, te);
      if (do_t) {
        ts->k_next++;
        ts->t_next_s = (double)ts->k_next * cfg->station[s].torque_meter.frame_period_s +
                       cfg->station[s].torque_meter.phase_s;
      }
      if (do_e) {
        es->k_next++;
        es->t_next_s = (double)es->k_next * cfg->station[s].encoder.frame_period_s +
                       cfg->station[s].encoder.phase_s;
      }
    }
    d_at_t1 = have_d && te == t1;
  }
  p->t_ns = t1_ns;
  p->t_s = t1;

  if (!d_at_t1)
    outputs_at(p, t1, p->y, &d);
  memset(out, 0, sizeof *out);
  out->t_s = t1;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    if (!cfg->station[s].present)
      continue;
    out->reading[s] = p->torque_sensor[s].r;
    const struct tb_plant_reading *er = &p->encoder_sensor[s].r;
    out->reading[s].encoder_count = er->encoder_count;
    out->reading[s].position_rad = er->position_rad;
    out->reading[s].speed_rad_s = er->speed_rad_s;
    out->reading[s].encoder_time_s = er->encoder_time_s;
    out->reading[s].encoder_new = er->encoder_new;
    struct tb_plant_truth *tr = &out->truth[s];
    double ang;
    true_meter(p, &d, s, &tr->shaft_torque_nm, &ang);
    tr->motor_torque_nm = d.motor_nm[s];
    tr->bench_speed_rad_s = d.w[s == 0 ? B_BENCH_L : B_BENCH_R];
    tr->bench_position_rad = d.th[s == 0 ? B_BENCH_L : B_BENCH_R];
    tr->load_speed_rad_s =
        cfg->rig == TB_PLANT_RIG_BACK_TO_BACK ? d.w[B_BENCH_R] : d.w[p->shaft[s].b];
    tr->load_position_rad = ang;
    tr->temperature_c = d.temp_c[s];
    tr->friction_scale = d.fscale[s];
    tr->motor_gain_scale = d.gscale[s];
    tr->drive_torque_nm = cfg->rig == TB_PLANT_RIG_VEHICLE ? d.drive_nm[s] : 0.0;
  }
  if (cfg->rig == TB_PLANT_RIG_VEHICLE && cfg->vehicle.drive == TB_PLANT_DRIVE_ENGINE) {
    out->engine_speed_rad_s = d.w[B_ENGINE];
    out->engine_torque_nm = d.engine_nm;
    out->clutch_torque_nm = d.clutch_nm;
    out->throttle = d.throttle;
    out->shifting = p->shifting;
    int g;
    double cap = shift_factor(p, t1, &g);
    out->gear = p->shifting && cap == 0.0 ? 0 : g;
  }
  out->energy_in_j = p->y[p->i_ein];
  out->energy_dissipated_j = p->y[p->i_ediss];
  out->energy_stored_j = d.stored_j - p->stored0_j;
  out->faults = p->fs;
  return TB_OK;
}
