/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: one run read from the recorder's database through tb_store's reader. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "report.h"
#include "tb/svc.h"

void rep_run_free(struct rep_run *r)
{
  tb_store_series_free(&r->side[0]);
  tb_store_series_free(&r->side[1]);
  tb_store_series_free(&r->veh);
  free(r->veh_torque_side[0]);
  free(r->veh_torque_side[1]);
  r->veh_torque_side[0] = r->veh_torque_side[1] = NULL;
  rep_truth_free(r);
}

void rep_series_view(const struct tb_store_series *s, struct tb_an_series *v)
{
  *v = (struct tb_an_series){.n = s->n,
                             .t_s = s->t_s,
                             .speed_rad_s = s->speed_meas_rad_s,
                             .target_speed_rad_s = s->target_speed_rad_s,
                             .target_accel_rad_s2 = s->target_accel_rad_s2,
                             .torque_meas_nm = s->torque_meas_nm,
                             .road_torque_nm = s->road_torque_nm,
                             .distance_m = s->distance_m};
}

/* Sample k of the vehicle: one side's sample i (with only one side), or sides a[i] and b[j]
 * of one cycle: speeds, distances and angles averaged, torques summed. */
static void veh_sample(struct rep_run *r, size_t k, const struct tb_store_series *a, size_t i,
                       const struct tb_store_series *b, size_t j)
{
  struct tb_store_series *v = &r->veh;
  v->seq[k] = a->seq[i];
  v->t_mono_ns[k] = a->t_mono_ns[i];
  v->t_s[k] = a->t_s[i];
  if (!b) {
    v->speed_meas_rad_s[k] = a->speed_meas_rad_s[i];
    v->target_speed_rad_s[k] = a->target_speed_rad_s[i];
    v->target_accel_rad_s2[k] = a->target_accel_rad_s2[i];
    v->torque_meas_nm[k] = a->torque_meas_nm[i];
    v->road_torque_nm[k] = a->road_torque_nm[i];
    v->distance_m[k] = a->distance_m[i];
    v->grade_rad[k] = a->grade_rad[i];
    v->inclination_rad[k] = a->inclination_rad[i];
    return;
  }
  v->speed_meas_rad_s[k] = 0.5 * (a->speed_meas_rad_s[i] + b->speed_meas_rad_s[j]);
  v->target_speed_rad_s[k] = 0.5 * (a->target_speed_rad_s[i] + b->target_speed_rad_s[j]);
  v->target_accel_rad_s2[k] = 0.5 * (a->target_accel_rad_s2[i] + b->target_accel_rad_s2[j]);
  v->torque_meas_nm[k] = a->torque_meas_nm[i] + b->torque_meas_nm[j];
  v->road_torque_nm[k] = a->road_torque_nm[i] + b->road_torque_nm[j];
  v->distance_m[k] = 0.5 * (a->distance_m[i] + b->distance_m[j]);
  v->grade_rad[k] = 0.5 * (a->grade_rad[i] + b->grade_rad[j]);
  v->inclination_rad[k] = 0.5 * (a->inclination_rad[i] + b->inclination_rad[j]);
}

static int veh_alloc(struct rep_run *r, size_t n, char *err, size_t len)
{
  if (tb_store_series_alloc(&r->veh, n) != TB_OK ||
      !(r->veh_torque_side[0] = calloc(n ? n : 1, sizeof(double))) ||
      !(r->veh_torque_side[1] = calloc(n ? n : 1, sizeof(double))))
    return tb_svc_fail(err, len, -1, "out of memory");
  return 0;
}

/* Both sides on the cycles present on both (sequence numbers count cycles from the run
 * start on each station): speeds averaged, torques summed, times from the left side. */
static int join_sides(struct rep_run *r, char *err, size_t len)
{
  const struct tb_store_series *a = &r->side[0], *b = &r->side[1];
  if (r->n_sides == 1) {
    const struct tb_store_series *o = a->n ? a : b;
    if (veh_alloc(r, o->n, err, len) < 0)
      return -1;
    for (size_t i = 0; i < o->n; i++) {
      veh_sample(r, i, o, i, NULL, 0);
      r->veh_torque_side[a->n ? 0 : 1][i] = o->torque_meas_nm[i];
    }
    return 0;
  }
  if (veh_alloc(r, a->n < b->n ? a->n : b->n, err, len) < 0)
    return -1;
  size_t i = 0, j = 0, k = 0;
  while (i < a->n && j < b->n) {
    if (a->seq[i] < b->seq[j]) {
      i++;
      continue;
    }
    if (b->seq[j] < a->seq[i]) {
      j++;
      continue;
    }
    veh_sample(r, k, a, i, b, j);
    r->veh_torque_side[0][k] = a->torque_meas_nm[i];
    r->veh_torque_side[1][k] = b->torque_meas_nm[j];
    i++, j++, k++;
  }
  r->veh.n = k;
  return 0;
}

/* One side: its samples on station time, the status rows' rate, gaps, lock-step. */
static int load_side(tb_store *st, struct rep_run *r, int side, char *err, size_t len)
{
  char why[256] = "";
  struct tb_store_series *s = &r->side[side];
  if (tb_store_read_series(st, r->run_id, side, 0.0, s, why, sizeof why) != TB_OK ||
      tb_store_count_gaps(st, r->run_id, side, &r->gap_rows[side]) != TB_OK)
    return tb_svc_fail(err, len, -1, "side %d: %s", side, why[0] ? why : "reading the gaps");
  /* The nominal rate of the sampling check is the stations' own; a rate taken from the
   * stamps would judge the samples against themselves. */
  r->rate_hz[side] = s->rate_source == TB_STORE_RATE_STATUS ? s->rate_hz : NAN;
  /* A lock-step station does not sleep: its wake-up latency is exactly 0 throughout. */
  r->lockstep[side] = s->n > 0;
  for (size_t i = 0; i < s->n && r->lockstep[side]; i++)
    r->lockstep[side] = s->wakeup_latency_ns[i] == 0;
  if (s->n >= 2 && s->rate_source == TB_STORE_RATE_NONE)
    return tb_svc_fail(err, len, -1,
                       "side %d: no control rate (no status rows, and the samples' monotonic "
                       "time stamps do not advance)",
                       side);
  return 0;
}

int rep_run_load(struct rep_run *r, const char *db_path, const char *run_id, char *err, size_t len)
{
  memset(r, 0, sizeof *r);
  r->ended_realtime_ns = -1;
  r->rate_hz[0] = r->rate_hz[1] = NAN;
  tb_store *st = NULL;
  int ret = -1;
  char why[384] = "";
  if (tb_store_open_read(&st, db_path, why, sizeof why) != TB_OK)
    return tb_svc_fail(err, len, -1, "%s", why);
  if (!run_id) {
    /* the latest run: by start time in runs; with no runs rows, by the newest sample */
    int rc = tb_store_latest_run(st, r->run_id, sizeof r->run_id);
    if (rc != TB_OK) {
      tb_svc_fail(err, len, -1, "%s: %s", db_path,
                  rc == TB_ENOENT ? "no runs recorded" : tb_strerror(rc));
      goto out;
    }
  } else {
    snprintf(r->run_id, sizeof r->run_id, "%s", run_id);
  }
  if (tb_store_run_info(st, r->run_id, &r->info) != TB_OK) {
    tb_svc_fail(err, len, -1, "%s: reading run '%s' failed", db_path, r->run_id);
    goto out;
  }
  for (int side = 0; side < 2; side++) {
    if (load_side(st, r, side, why, sizeof why) < 0) {
      tb_svc_fail(err, len, -1, "%s: run '%s': %s", db_path, r->run_id, why);
      goto out;
    }
    if (r->side[side].n > 0)
      r->n_sides++;
  }
  if (r->n_sides == 0) {
    tb_svc_fail(err, len, -1, "%s: run '%s' has no samples", db_path, r->run_id);
    goto out;
  }
  if (join_sides(r, err, len) < 0)
    goto out;
  if (r->veh.n < 2) {
    tb_svc_fail(err, len, -1, "%s: run '%s': fewer than 2 cycles recorded on both sides", db_path,
                r->run_id);
    goto out;
  }
  if (rep_truth_load(st, r, why, sizeof why) < 0) {
    tb_svc_fail(err, len, -1, "%s: run '%s': %s", db_path, r->run_id, why);
    goto out;
  }
  ret = 0;
out:
  if (ret < 0)
    rep_run_free(r);
  tb_store_close(&st);
  return ret;
}

int rep_list_runs(const char *db_path, bool json, FILE *out, char *err, size_t len)
{
  tb_store *st = NULL;
  struct tb_store_run *runs = NULL;
  size_t n = 0;
  char why[384] = "";
  if (tb_store_open_read(&st, db_path, why, sizeof why) != TB_OK)
    return tb_svc_fail(err, len, -1, "%s", why);
  if (tb_store_list_runs(st, &runs, &n, why, sizeof why) != TB_OK) {
    tb_store_close(&st);
    return tb_svc_fail(err, len, -1, "%s: %s", db_path, why);
  }
  tb_store_close(&st);
  json_t *list = json ? json_array() : NULL;
  if (!json)
    fprintf(out, "%-32s %-24s %-16s %-20s %-8s %10s %10s\n", "run", "scenario", "vehicle",
            "started (UTC)", "end", "left", "right");
  for (size_t i = 0; i < n; i++) {
    const struct tb_store_run *r = &runs[i];
    char when[32] = "-";
    if (r->started_known) {
      time_t secs = (time_t)(r->started_realtime_ns / 1000000000);
      struct tm tm;
      if (gmtime_r(&secs, &tm))
        strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    }
    long long n0 = (long long)r->samples[0], n1 = (long long)r->samples[1];
    if (json) {
      json_t *o = json_object();
      json_object_set_new(o, "run_id", json_string(r->run_id));
      json_object_set_new(o, "scenario", json_string(r->scenario));
      json_object_set_new(o, "vehicle_id", json_string(r->vehicle_id));
      json_object_set_new(o, "started_realtime_ns",
                          r->started_known ? json_integer(r->started_realtime_ns) : json_null());
      json_object_set_new(o, "end_command", json_string(r->end_command));
      json_object_set_new(o, "samples_left", json_integer(n0));
      json_object_set_new(o, "samples_right", json_integer(n1));
      json_array_append_new(list, o);
    } else {
      fprintf(out, "%-32s %-24s %-16s %-20s %-8s %10lld %10lld\n", r->run_id,
              r->scenario[0] ? r->scenario : "-", r->vehicle_id[0] ? r->vehicle_id : "-", when,
              r->end_command[0] ? r->end_command : "-", n0, n1);
    }
  }
  free(runs);
  if (json) {
    json_t *root = json_object();
    json_object_set_new(root, "runs", list);
    if (json_dumpf(root, out, JSON_PRESERVE_ORDER) == 0)
      fputc('\n', out);
    json_decref(root);
  }
  return 0;
}
