/* SPDX-License-Identifier: Apache-2.0 */
/* Scenario YAML files (tb_config) into a validated step list with criteria and a report. */
#include "tb/scenario.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tb/config.h"
#include "tb/vehicle_file.h"

#define DEG (M_PI / 180.0)

static const char *const kind_names[] = {"configure", "wait_ready", "run", "change_profile",
                                         "pause",     "stop",       NULL};
static const char *const mode_names[] = {"off", "road_load", "torque", "inertia", NULL};
static const char *const sev_names[] = {"info", "warn", "controlled_stop", "estop", NULL};
static const char *const state_names[] = {"idle",     "configured", "ready", "running",
                                          "stopping", "fault",      "estop", NULL};
static const char *const analysis_names[] = {"load_test", "acceleration_bands", "slope_test",
                                             "gear_shift", NULL};

const char *tb_scn_kind_name(enum tb_scn_kind k)
{
  return (unsigned)k < TB_SCN_KIND_COUNT ? kind_names[k] : "?";
}

const char *tb_scn_mode_name(enum tb_scn_mode m)
{
  return (unsigned)m <= TB_SCN_MODE_INERTIA ? mode_names[m] : "?";
}

const char *tb_scn_state_name(enum tb_scn_state s)
{
  return (unsigned)s < TB_SCN_ST_COUNT ? state_names[s] : "?";
}

const char *tb_scn_analysis_name(enum tb_scn_analysis a)
{
  return (unsigned)a < TB_SCN_AN_COUNT ? analysis_names[a] : "?";
}

const char *tb_scn_sev_name(enum tb_scn_sev s)
{
  return (unsigned)s <= TB_SCN_SEV_ESTOP ? sev_names[s] : "?";
}

static void copy_err(char *err, size_t len, const char *msg)
{
  if (err && len > 0)
    snprintf(err, len, "%s", msg);
}

/* A path from the file relative to base_dir (absolute paths stay). */
static int resolve(tb_cfg_doc *doc, const tb_cfg_node *node, const char *base_dir, const char *rel,
                   char *out, size_t len)
{
  int n = rel[0] == '/' ? snprintf(out, len, "%s", rel)
                        : snprintf(out, len, "%s/%s", base_dir ? base_dir : ".", rel);
  if (n < 0 || (size_t)n >= len)
    return tb_cfg_fail(doc, node, "path longer than %zu bytes", len - 1);
  return TB_OK;
}

static int check_id(tb_cfg_doc *doc, const tb_cfg_node *node, const char *id)
{
  size_t n = strlen(id);
  if (n == 0 || n > TB_SCN_ID_MAX)
    return tb_cfg_fail(doc, node, "'%s' must be 1..%d characters", id, TB_SCN_ID_MAX);
  for (size_t i = 0; i < n; i++)
    if (id[i] <= ' ' || id[i] > '~')
      return tb_cfg_fail(doc, node, "'%s' must be printable ASCII without spaces", id);
  return TB_OK;
}

/* Embedded segments: {segments: [{length_m, grade_deg | grade_rad}, ...]}. */
static int load_embedded_profile(tb_cfg_doc *doc, const tb_cfg_node *map, struct tb_veh_profile *p)
{
  static const char *const keys[] = {"segments", NULL};
  static const char *const seg_keys[] = {"length_m", "grade_deg", "grade_rad", NULL};
  const tb_cfg_node *segs;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, map, keys)) < 0 ||
      (ret = tb_cfg_get_seq(doc, map, "segments", 1, TB_VEH_MAX_SEGMENTS, &segs)) < 0)
    return ret;
  size_t n = tb_cfg_len(segs);
  struct tb_veh_segment *seg = calloc(n, sizeof *seg); /* up to 8 KiB: not on the stack */
  if (!seg)
    return TB_ENOMEM;
  for (size_t i = 0; i < n; i++) {
    const tb_cfg_node *e = tb_cfg_at(segs, i);
    if ((ret = tb_cfg_check_keys(doc, e, seg_keys)) < 0 ||
        (ret = tb_cfg_get_double(doc, e, "length_m", 0.01, 1e6, &seg[i].length_m)) < 0)
      goto out_free;
    int has_deg = tb_cfg_find(e, "grade_deg") != NULL;
    int has_rad = tb_cfg_find(e, "grade_rad") != NULL;
    if (has_deg == has_rad) {
      ret = tb_cfg_fail(doc, e, "give exactly one of grade_deg (-60..60) or grade_rad");
      goto out_free;
    }
    if (has_deg) {
      double deg;
      if ((ret = tb_cfg_get_double(doc, e, "grade_deg", -60, 60, &deg)) < 0)
        goto out_free;
      seg[i].grade_rad = deg * DEG;
    } else if ((ret = tb_cfg_get_double(doc, e, "grade_rad", -M_PI / 3, M_PI / 3,
                                        &seg[i].grade_rad)) < 0) {
      goto out_free;
    }
  }
  char msg[256];
  ret = tb_veh_profile_init(p, seg, n, msg, sizeof msg) < 0 ? tb_cfg_fail(doc, segs, "%s", msg)
                                                            : TB_OK;
out_free:
  free(seg);
  return ret;
}

static int load_profiles(tb_cfg_doc *doc, const tb_cfg_node *root, const char *base_dir,
                         struct tb_scn *s, char *err, size_t len)
{
  const tb_cfg_node *map;
  int ret;
  if ((ret = tb_cfg_get_map(doc, root, "profiles", &map)) < 0)
    return ret;
  size_t n = tb_cfg_len(map);
  if (n < 1 || n > TB_SCN_MAX_PROFILES)
    return tb_cfg_fail(doc, map, "%zu profiles (allowed 1..%d)", n, TB_SCN_MAX_PROFILES);
  for (size_t i = 0; i < n; i++) {
    struct tb_scn_profile *p = &s->profiles[i];
    const char *id = tb_cfg_key_at(map, i);
    const tb_cfg_node *v = tb_cfg_at(map, i);
    if ((ret = check_id(doc, v, id)) < 0)
      return ret;
    snprintf(p->id, sizeof p->id, "%s", id);
    if (tb_cfg_kind(v) == TB_CFG_MAP) {
      p->path[0] = '\0';
      if ((ret = load_embedded_profile(doc, v, &p->profile)) < 0)
        return ret;
    } else if (tb_cfg_kind(v) == TB_CFG_SCALAR) {
      if ((ret = resolve(doc, v, base_dir, tb_cfg_scalar(v), p->path, sizeof p->path)) < 0)
        return ret;
      char sub[TB_CFG_ERR_MAX];
      if ((ret = tb_veh_file_load_profile(p->path, &p->profile, NULL, 0, sub, sizeof sub)) < 0) {
        char where[TB_CFG_ERR_MAX];
        tb_cfg_fail(doc, v, "cannot load profile");
        snprintf(where, sizeof where, "%s", tb_cfg_error(doc));
        snprintf(err, len, "%.500s: %.500s", where, sub);
        return ret;
      }
    } else {
      return tb_cfg_fail(doc, v, "expected a file name or a mapping with segments");
    }
    char msg[256];
    if (tb_veh_profile_check(&p->profile, s->vehicle.params.contact_length_m, msg, sizeof msg) < 0)
      return tb_cfg_fail(doc, v, "%s (vehicle contact length %g m)", msg,
                         s->vehicle.params.contact_length_m);
  }
  s->n_profiles = n;
  return TB_OK;
}

static int find_profile(tb_cfg_doc *doc, const tb_cfg_node *step, const struct tb_scn *s,
                        int required, int *out)
{
  const char *id = NULL;
  int ret;
  if ((ret = tb_cfg_opt_string(doc, step, "profile", TB_SCN_ID_MAX, NULL, &id)) < 0)
    return ret;
  if (!id) {
    if (required)
      return tb_cfg_fail(doc, step, "profile: missing (required, one of the profiles: ids)");
    *out = 0;
    return TB_OK;
  }
  for (size_t i = 0; i < s->n_profiles; i++)
    if (strcmp(s->profiles[i].id, id) == 0) {
      *out = (int)i;
      return TB_OK;
    }
  char list[TB_SCN_MAX_PROFILES * (TB_SCN_ID_MAX + 2) + 1] = "";
  for (size_t i = 0; i < s->n_profiles; i++) {
    strcat(list, i ? ", " : "");
    strcat(list, s->profiles[i].id);
  }
  return tb_cfg_fail(doc, tb_cfg_find(step, "profile"), "'%s' is not one of %s", id, list);
}

static int load_side(tb_cfg_doc *doc, const tb_cfg_node *map, struct tb_scn_side *side)
{
  int mode = (int)side->mode, ret;
  if ((ret = tb_cfg_opt_enum(doc, map, "mode", mode_names, mode, &mode)) < 0 ||
      (ret = tb_cfg_opt_double(doc, map, "torque_setpoint_nm", -1e5, 1e5, side->torque_setpoint_nm,
                               &side->torque_setpoint_nm)) < 0 ||
      (ret = tb_cfg_opt_double(doc, map, "inertia_setpoint_kgm2", 0, 1e6,
                               side->inertia_setpoint_kgm2, &side->inertia_setpoint_kgm2)) < 0)
    return ret;
  side->mode = (enum tb_scn_mode)mode;
  return TB_OK;
}

static int load_criteria(tb_cfg_doc *doc, const tb_cfg_node *step, struct tb_scn_criteria *c)
{
  static const char *const keys[] = {"max_alarm_severity",    "running_within_s",
                                     "stopped_within_s",      "min_sample_fraction",
                                     "max_missing_samples",   "max_speed_error_rad_s",
                                     "speed_error_skip_s",    "min_distance_m",
                                     "max_command_limit_pct", "max_command_chatter_nm",
                                     "command_limit_nm",      "command_skip_s",
                                     "command_verdict",       NULL};
  static const char *const verdict_names[] = {"warn", "fail", NULL};
  *c = (struct tb_scn_criteria){.max_alarm_severity = TB_SCN_SEV_WARN,
                                .running_within_s = 3.0,
                                .stopped_within_s = 15.0,
                                .min_sample_fraction = 0.95,
                                .max_missing_samples = 0,
                                .max_speed_error_rad_s = -1.0,
                                .speed_error_skip_s = 0.0,
                                .min_distance_m = -1.0,
                                .max_command_limit_pct = 0.1,
                                .max_command_chatter_nm = 500.0,
                                .command_limit_nm = 40000.0,
                                .command_skip_s = 1.0,
                                .command_fc_hz = 20.0,
                                .command_verdict_fail = 0};
  const tb_cfg_node *m;
  int ret, sev = (int)c->max_alarm_severity;
  if ((ret = tb_cfg_opt_map(doc, step, "criteria", &m)) < 0 || !m)
    return ret;
  if ((ret = tb_cfg_check_keys(doc, m, keys)) < 0 ||
      (ret = tb_cfg_opt_enum(doc, m, "max_alarm_severity", sev_names, sev, &sev)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "running_within_s", 0.1, 60, c->running_within_s,
                               &c->running_within_s)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "stopped_within_s", 0.1, 300, c->stopped_within_s,
                               &c->stopped_within_s)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "min_sample_fraction", 0, 1, c->min_sample_fraction,
                               &c->min_sample_fraction)) < 0 ||
      (ret = tb_cfg_opt_long(doc, m, "max_missing_samples", 0, 1000000000, c->max_missing_samples,
                             &c->max_missing_samples)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "max_speed_error_rad_s", 0, 1000, c->max_speed_error_rad_s,
                               &c->max_speed_error_rad_s)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "speed_error_skip_s", 0, 3600, c->speed_error_skip_s,
                               &c->speed_error_skip_s)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "min_distance_m", 0, 1e6, c->min_distance_m,
                               &c->min_distance_m)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "max_command_limit_pct", 0, 100, c->max_command_limit_pct,
                               &c->max_command_limit_pct)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "max_command_chatter_nm", 0, 1e7, c->max_command_chatter_nm,
                               &c->max_command_chatter_nm)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "command_limit_nm", 1, 1e7, c->command_limit_nm,
                               &c->command_limit_nm)) < 0 ||
      (ret = tb_cfg_opt_double(doc, m, "command_skip_s", 0, 3600, c->command_skip_s,
                               &c->command_skip_s)) < 0 ||
      (ret = tb_cfg_opt_enum(doc, m, "command_verdict", verdict_names, c->command_verdict_fail,
                             &c->command_verdict_fail)) < 0)
    return ret;
  if (sev > TB_SCN_SEV_CONTROLLED_STOP)
    return tb_cfg_fail(doc, tb_cfg_find(m, "max_alarm_severity"),
                       "estop is not allowed (allowed info, warn, controlled_stop)");
  c->max_alarm_severity = (enum tb_scn_sev)sev;
  return TB_OK;
}

static int load_step(tb_cfg_doc *doc, const tb_cfg_node *e, size_t index, struct tb_scn *s)
{
  static const char *const k_configure[] = {"kind", "name", "profile", "timeout_s", NULL};
  static const char *const k_wait[] = {"kind", "name", "timeout_s", NULL};
  static const char *const k_run[] = {
      "kind",      "name",  "mode",       "torque_setpoint_nm", "inertia_setpoint_kgm2",
      "left",      "right", "duration_s", "distance_m",         "criteria",
      "timeout_s", NULL};
  static const char *const k_pause[] = {"kind", "name", "duration_s", NULL};
  static const char *const *const keys[] = {k_configure, k_wait,  k_run,
                                            k_configure, k_pause, k_wait};
  struct tb_scn_step *st = &s->steps[index];
  memset(st, 0, sizeof *st);
  int kind = 0, ret;
  if (tb_cfg_kind(e) != TB_CFG_MAP)
    return tb_cfg_fail(doc, e,
                       "expected a mapping with kind: (one of configure, wait_ready, "
                       "run, change_profile, pause, stop)");
  if ((ret = tb_cfg_get_enum(doc, e, "kind", kind_names, &kind)) < 0)
    return ret;
  st->kind = (enum tb_scn_kind)kind;
  st->line = tb_cfg_line(e);
  const char *name = NULL;
  if ((ret = tb_cfg_check_keys(doc, e, keys[kind])) < 0 ||
      (ret = tb_cfg_opt_string(doc, e, "name", TB_SCN_ID_MAX, NULL, &name)) < 0)
    return ret;
  if (name) {
    if ((ret = check_id(doc, tb_cfg_find(e, "name"), name)) < 0)
      return ret;
    for (size_t i = 0; i < index; i++)
      if (strcmp(s->steps[i].name, name) == 0)
        return tb_cfg_fail(doc, tb_cfg_find(e, "name"), "'%s' is the name of steps[%zu] too", name,
                           i);
    snprintf(st->name, sizeof st->name, "%s", name);
  } else {
    snprintf(st->name, sizeof st->name, "%s-%zu", kind_names[kind], index + 1);
  }
  switch (st->kind) {
  case TB_SCN_CONFIGURE:
  case TB_SCN_CHANGE_PROFILE:
    if ((ret = find_profile(doc, e, s, st->kind == TB_SCN_CHANGE_PROFILE, &st->profile)) < 0)
      return ret;
    /* fall through */
  case TB_SCN_WAIT_READY:
  case TB_SCN_STOP: return tb_cfg_opt_double(doc, e, "timeout_s", 0.1, 600, 10.0, &st->timeout_s);
  case TB_SCN_PAUSE: return tb_cfg_get_double(doc, e, "duration_s", 0.01, 86400, &st->duration_s);
  case TB_SCN_RUN: break;
  case TB_SCN_KIND_COUNT: return TB_ERANGE;
  }
  struct tb_scn_side both = {.mode = TB_SCN_MODE_ROAD_LOAD};
  if ((ret = load_side(doc, e, &both)) < 0)
    return ret;
  static const char *const side_keys[] = {"mode", "torque_setpoint_nm", "inertia_setpoint_kgm2",
                                          NULL};
  static const char *const side_names[] = {"left", "right"};
  for (int k = 0; k < 2; k++) {
    const tb_cfg_node *m;
    st->side[k] = both;
    if ((ret = tb_cfg_opt_map(doc, e, side_names[k], &m)) < 0)
      return ret;
    if (m && ((ret = tb_cfg_check_keys(doc, m, side_keys)) < 0 ||
              (ret = load_side(doc, m, &st->side[k])) < 0))
      return ret;
  }
  if ((ret = tb_cfg_opt_double(doc, e, "duration_s", 0.01, 86400, 0, &st->duration_s)) < 0 ||
      (ret = tb_cfg_opt_double(doc, e, "distance_m", 0.01, 1e6, 0, &st->distance_m)) < 0 ||
      (ret = load_criteria(doc, e, &st->crit)) < 0)
    return ret;
  /* Wall-clock guard: a station that stops sampling must not hold the run forever. */
  double def_timeout = st->duration_s > 0 ? 2 * st->duration_s + 10 : 600;
  if ((ret = tb_cfg_opt_double(doc, e, "timeout_s", 1, 2 * 86400 + 10, def_timeout,
                               &st->timeout_s)) < 0)
    return ret;
  if (st->duration_s == 0 && st->distance_m == 0)
    return tb_cfg_fail(doc, e,
                       "duration_s or distance_m: missing (a run needs at least one; "
                       "allowed 0.01..86400 s, 0.01..1e6 m)");
  if (st->side[0].mode == TB_SCN_MODE_OFF && st->side[1].mode == TB_SCN_MODE_OFF)
    return tb_cfg_fail(doc, e, "mode: both sides off (allowed road_load, torque, inertia)");
  if (st->distance_m > 0 &&
      (st->side[0].mode != TB_SCN_MODE_ROAD_LOAD || st->side[1].mode != TB_SCN_MODE_ROAD_LOAD))
    return tb_cfg_fail(doc, tb_cfg_find(e, "distance_m"),
                       "needs road_load on both sides (distance comes from the vehicle model)");
  if (s->n_runs >= TB_SCN_MAX_RUNS)
    return tb_cfg_fail(doc, e, "more than %d runs", TB_SCN_MAX_RUNS);
  st->run_index = (int)++s->n_runs;
  return TB_OK;
}

/* Order rules: a run needs configure (or change_profile) and then wait_ready since the
 * previous run, because a stopped station is CONFIGURED with its drive disabled. */
static int check_order(tb_cfg_doc *doc, const tb_cfg_node *steps, const struct tb_scn *s)
{
  int configured = 0, ready = 0;
  for (size_t i = 0; i < s->n_steps; i++) {
    const struct tb_scn_step *st = &s->steps[i];
    const tb_cfg_node *e = tb_cfg_at(steps, i);
    switch (st->kind) {
    case TB_SCN_CONFIGURE:
    case TB_SCN_CHANGE_PROFILE:
      configured = 1;
      ready = 0;
      break;
    case TB_SCN_WAIT_READY:
      if (!configured)
        return tb_cfg_fail(doc, e, "wait_ready before any configure");
      ready = 1;
      break;
    case TB_SCN_RUN:
      if (!configured || !ready)
        return tb_cfg_fail(doc, e,
                           "run needs configure (or change_profile) and then wait_ready "
                           "before it, since the previous run");
      configured = ready = 0;
      break;
    case TB_SCN_STOP: configured = ready = 0; break;
    case TB_SCN_PAUSE:
    case TB_SCN_KIND_COUNT: break;
    }
  }
  if (s->n_runs == 0)
    return tb_cfg_fail(doc, steps, "no run step (a scenario needs at least one)");
  return TB_OK;
}

/* ---- the report: section ------------------------------------------------------------ */

struct thr_def {
  const char *name;
  double min, max;
};

struct analysis_def {
  const char *const *window_keys;
  int time_window;     /* from_s/to_s required */
  int distance_window; /* from_m/to_m required */
  int speed_band;      /* min/max_speed_km_h required */
  const struct thr_def *thresholds;
};

static const char *const w_time[] = {"name", "run", "from_s", "to_s", "expected_torque_nm", NULL};
static const char *const w_shift[] = {"name", "run", "from_s", "to_s", NULL};
static const char *const w_dist[] = {"name", "run", "from_m", "to_m", "expected_torque_nm", NULL};
static const char *const w_band[] = {
    "name", "run", "min_speed_km_h", "max_speed_km_h", "expected_time_s", "expected_accel_m_s2",
    NULL};
static const struct thr_def t_load[] = {{"max_error_pct", 0, 100}, {NULL, 0, 0}};
static const struct thr_def t_band[] = {
    {"max_time_error_pct", 0, 100}, {"max_accel_error_pct", 0, 100}, {NULL, 0, 0}};
static const struct thr_def t_shift[] = {
    {"max_speed_error_km_h", 0, 100}, {"max_settle_s", 0, 60}, {NULL, 0, 0}};

static const struct analysis_def analyses[TB_SCN_AN_COUNT] = {
    [TB_SCN_AN_LOAD_TEST] = {w_time, 1, 0, 0, t_load},
    [TB_SCN_AN_ACCELERATION_BANDS] = {w_band, 0, 0, 1, t_band},
    [TB_SCN_AN_SLOPE_TEST] = {w_dist, 0, 1, 0, t_load},
    [TB_SCN_AN_GEAR_SHIFT] = {w_shift, 1, 0, 0, t_shift},
};

static int load_window(tb_cfg_doc *doc, const tb_cfg_node *e, size_t i,
                       const struct analysis_def *def, struct tb_scn *s, struct tb_scn_window *w)
{
  const char *name = NULL, *run = NULL;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, e, def->window_keys)) < 0 ||
      (ret = tb_cfg_opt_string(doc, e, "name", TB_SCN_ID_MAX, NULL, &name)) < 0 ||
      (ret = tb_cfg_get_string(doc, e, "run", TB_SCN_ID_MAX, &run)) < 0)
    return ret;
  if (name)
    snprintf(w->name, sizeof w->name, "%s", name);
  else
    snprintf(w->name, sizeof w->name, "window-%zu", i + 1);
  w->run_step = -1;
  for (size_t k = 0; k < s->n_steps; k++)
    if (strcmp(s->steps[k].name, run) == 0 && s->steps[k].kind == TB_SCN_RUN)
      w->run_step = (int)k;
  if (w->run_step < 0)
    return tb_cfg_fail(doc, tb_cfg_find(e, "run"), "'%s' is not the name of a run step", run);
  const struct tb_scn_step *rs = &s->steps[w->run_step];
  double t_max = rs->duration_s > 0 ? rs->duration_s : 86400;
  double d_max = rs->distance_m > 0 ? rs->distance_m : 1e6;
  w->from_s = w->to_s = w->from_m = w->to_m = NAN;
  w->min_speed_km_h = w->max_speed_km_h = w->expected_time_s = w->expected_accel_m_s2 = NAN;
  w->expected_torque_nm = NAN;
  if (def->time_window &&
      ((ret = tb_cfg_get_double(doc, e, "from_s", 0, t_max, &w->from_s)) < 0 ||
       (ret = tb_cfg_get_double(doc, e, "to_s", w->from_s + 0.001, t_max, &w->to_s)) < 0))
    return ret;
  if (def->distance_window &&
      ((ret = tb_cfg_get_double(doc, e, "from_m", 0, d_max, &w->from_m)) < 0 ||
       (ret = tb_cfg_get_double(doc, e, "to_m", w->from_m + 0.001, d_max, &w->to_m)) < 0))
    return ret;
  if (def->speed_band &&
      ((ret = tb_cfg_get_double(doc, e, "min_speed_km_h", 0, 200, &w->min_speed_km_h)) < 0 ||
       (ret = tb_cfg_get_double(doc, e, "max_speed_km_h", w->min_speed_km_h + 0.1, 200,
                                &w->max_speed_km_h)) < 0 ||
       (ret = tb_cfg_opt_double(doc, e, "expected_time_s", 0.01, 3600, NAN, &w->expected_time_s)) <
           0 ||
       (ret = tb_cfg_opt_double(doc, e, "expected_accel_m_s2", 0.001, 20, NAN,
                                &w->expected_accel_m_s2)) < 0))
    return ret;
  if (tb_cfg_find(e, "expected_torque_nm") &&
      (ret = tb_cfg_get_double(doc, e, "expected_torque_nm", -1e6, 1e6, &w->expected_torque_nm)) <
          0)
    return ret;
  return TB_OK;
}

static int load_report(tb_cfg_doc *doc, const tb_cfg_node *root, struct tb_scn *s)
{
  static const char *const keys[] = {"analysis", "windows", "thresholds", NULL};
  const tb_cfg_node *m, *wins, *thr;
  int ret, an = 0;
  struct tb_scn_report *r = &s->report;
  memset(r, 0, sizeof *r);
  if ((ret = tb_cfg_opt_map(doc, root, "report", &m)) < 0 || !m)
    return ret;
  if ((ret = tb_cfg_check_keys(doc, m, keys)) < 0 ||
      (ret = tb_cfg_get_enum(doc, m, "analysis", analysis_names, &an)) < 0 ||
      (ret = tb_cfg_get_seq(doc, m, "windows", 1, TB_SCN_MAX_WINDOWS, &wins)) < 0)
    return ret;
  r->present = 1;
  r->analysis = (enum tb_scn_analysis)an;
  const struct analysis_def *def = &analyses[an];
  r->n_windows = tb_cfg_len(wins);
  for (size_t i = 0; i < r->n_windows; i++)
    if ((ret = load_window(doc, tb_cfg_at(wins, i), i, def, s, &r->window[i])) < 0)
      return ret;
  if ((ret = tb_cfg_opt_map(doc, m, "thresholds", &thr)) < 0)
    return ret;
  if (!thr)
    return TB_OK;
  const char *allowed[TB_SCN_MAX_THRESHOLDS + 1];
  size_t na = 0;
  for (const struct thr_def *t = def->thresholds; t->name && na < TB_SCN_MAX_THRESHOLDS; t++)
    allowed[na++] = t->name;
  allowed[na] = NULL;
  if ((ret = tb_cfg_check_keys(doc, thr, allowed)) < 0)
    return ret;
  for (const struct thr_def *t = def->thresholds; t->name; t++) {
    if (!tb_cfg_find(thr, t->name))
      continue;
    struct tb_scn_threshold *o = &r->threshold[r->n_thresholds];
    if ((ret = tb_cfg_get_double(doc, thr, t->name, t->min, t->max, &o->value)) < 0)
      return ret;
    o->name = t->name;
    r->n_thresholds++;
  }
  return TB_OK;
}

static int parse_doc(tb_cfg_doc *doc, const char *base_dir, struct tb_scn *s, char *err, size_t len)
{
  static const char *const keys[] = {"name",     "description", "vehicle",
                                     "profiles", "bench",       "control_rate_hz",
                                     "steps",    "report",      NULL};
  const tb_cfg_node *root = tb_cfg_root(doc), *steps;
  const char *name, *desc, *veh, *bench;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, root, keys)) < 0 ||
      (ret = tb_cfg_get_string(doc, root, "name", TB_SCN_NAME_MAX, &name)) < 0 ||
      (ret = check_id(doc, tb_cfg_find(root, "name"), name)) < 0 ||
      (ret = tb_cfg_opt_string(doc, root, "description", TB_SCN_MSG_MAX - 1, "", &desc)) < 0 ||
      (ret = tb_cfg_get_string(doc, root, "vehicle", TB_SCN_PATH_MAX - 1, &veh)) < 0 ||
      (ret = tb_cfg_opt_string(doc, root, "bench", TB_SCN_PATH_MAX - 1, "", &bench)) < 0 ||
      (ret = tb_cfg_get_double(doc, root, "control_rate_hz", 100, 10000, &s->control_rate_hz)) < 0)
    return ret;
  snprintf(s->name, sizeof s->name, "%s", name);
  snprintf(s->description, sizeof s->description, "%s", desc);
  if (fmod(s->control_rate_hz, 100.0) != 0.0)
    return tb_cfg_fail(doc, tb_cfg_find(root, "control_rate_hz"),
                       "%g is not a multiple of 100 (allowed 100..10000 in steps of 100: the "
                       "stations publish 100 batches per second)",
                       s->control_rate_hz);
  if ((ret = resolve(doc, tb_cfg_find(root, "vehicle"), base_dir, veh, s->vehicle_path,
                     sizeof s->vehicle_path)) < 0)
    return ret;
  if (bench[0] && (ret = resolve(doc, tb_cfg_find(root, "bench"), base_dir, bench, s->bench_path,
                                 sizeof s->bench_path)) < 0)
    return ret;
  char sub[TB_CFG_ERR_MAX];
  if ((ret = tb_veh_file_load_vehicle(s->vehicle_path, &s->vehicle, sub, sizeof sub)) < 0) {
    tb_cfg_fail(doc, tb_cfg_find(root, "vehicle"), "cannot load vehicle");
    snprintf(err, len, "%.500s: %.500s", tb_cfg_error(doc), sub);
    return ret;
  }
  if ((ret = load_profiles(doc, root, base_dir, s, err, len)) < 0)
    return ret;
  if ((ret = tb_cfg_get_seq(doc, root, "steps", 1, TB_SCN_MAX_STEPS, &steps)) < 0)
    return ret;
  s->n_steps = tb_cfg_len(steps);
  s->n_runs = 0;
  for (size_t i = 0; i < s->n_steps; i++)
    if ((ret = load_step(doc, tb_cfg_at(steps, i), i, s)) < 0)
      return ret;
  if ((ret = check_order(doc, steps, s)) < 0)
    return ret;
  return load_report(doc, root, s);
}

static int finish(tb_cfg_doc **doc, int ret, const char *base_dir, struct tb_scn *s, char *err,
                  size_t len)
{
  if (ret >= 0) {
    char own[2 * TB_CFG_ERR_MAX + 16] = "";
    ret = parse_doc(*doc, base_dir, s, own, sizeof own);
    if (ret < 0)
      copy_err(err, len, own[0] ? own : tb_cfg_error(*doc));
  } else {
    copy_err(err, len, *doc ? tb_cfg_error(*doc) : "out of memory");
  }
  tb_cfg_free(doc);
  return ret < 0 ? ret : TB_OK;
}

int tb_scn_parse(struct tb_scn *s, const char *name, const char *text, size_t text_len,
                 const char *base_dir, char *err, size_t len)
{
  if (!s || !name || !text)
    return TB_EINVAL;
  memset(s, 0, sizeof *s);
  snprintf(s->path, sizeof s->path, "%s", name);
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_string(&doc, name, text, text_len);
  return finish(&doc, ret, base_dir, s, err, len);
}

int tb_scn_load(struct tb_scn *s, const char *path, char *err, size_t len)
{
  if (!s || !path)
    return TB_EINVAL;
  memset(s, 0, sizeof *s);
  snprintf(s->path, sizeof s->path, "%s", path);
  char base[TB_SCN_PATH_MAX];
  snprintf(base, sizeof base, "%s", path);
  char *slash = strrchr(base, '/');
  if (slash == base)
    base[1] = '\0';
  else if (slash)
    *slash = '\0';
  else
    snprintf(base, sizeof base, ".");
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  return finish(&doc, ret, base, s, err, len);
}

int tb_scn_run_id(const struct tb_scn *s, size_t step, const char *base, char *out, size_t len)
{
  if (!s || !base || !out || step >= s->n_steps || s->steps[step].kind != TB_SCN_RUN)
    return TB_EINVAL;
  int n = snprintf(out, len, "%s-r%d", base, s->steps[step].run_index);
  if (n < 0 || (size_t)n >= len || n > TB_SCN_ID_MAX)
    return TB_ENOSPC;
  return TB_OK;
}

void tb_scn_default_run_base(const struct tb_scn *s, int64_t realtime_s, char *out, size_t len)
{
  time_t t = (time_t)realtime_s;
  struct tm tm;
  gmtime_r(&t, &tm);
  char stamp[32];
  strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  snprintf(out, len, "%.12s-%s", s ? s->name : "run", stamp);
}
