/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: one run read from the recorder's SQLite database (schema in common/store). */
#include <jansson.h>
#include <math.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "report.h"
#include "tb/svc.h"

static void copy_text(char *dst, size_t len, sqlite3_stmt *st, int col)
{
  const unsigned char *t = sqlite3_column_text(st, col);
  snprintf(dst, len, "%s", t ? (const char *)t : "");
}

static double column_or_nan(sqlite3_stmt *st, int col)
{
  return sqlite3_column_type(st, col) == SQLITE_NULL ? NAN : sqlite3_column_double(st, col);
}

static int series_alloc(struct rep_series *s, size_t n, bool vehicle)
{
  memset(s, 0, sizeof *s);
  s->n = n;
  size_t m = n ? n : 1;
  s->seq = calloc(m, sizeof *s->seq);
  s->t_ns = calloc(m, sizeof *s->t_ns);
  double **d[] = {&s->t_s,  &s->speed, &s->target, &s->taccel,         &s->torque,        &s->road,
                  &s->dist, &s->grade, &s->incl,   &s->torque_side[0], &s->torque_side[1]};
  size_t nd = vehicle ? 11 : 9;
  bool ok = s->seq && s->t_ns;
  for (size_t i = 0; i < nd; i++)
    ok = (*d[i] = calloc(m, sizeof(double))) != NULL && ok;
  return ok ? 0 : -1;
}

static void series_free(struct rep_series *s)
{
  free(s->seq);
  free(s->t_ns);
  double *d[] = {s->t_s,  s->speed, s->target, s->taccel,         s->torque,        s->road,
                 s->dist, s->grade, s->incl,   s->torque_side[0], s->torque_side[1]};
  for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
    free(d[i]);
  memset(s, 0, sizeof *s);
}

void rep_run_free(struct rep_run *r)
{
  series_free(&r->side[0]);
  series_free(&r->side[1]);
  series_free(&r->veh);
}

void rep_series_view(const struct rep_series *s, struct tb_an_series *v)
{
  *v = (struct tb_an_series){.n = s->n,
                             .t_s = s->t_s,
                             .speed_rad_s = s->speed,
                             .target_speed_rad_s = s->target,
                             .target_accel_rad_s2 = s->taccel,
                             .torque_meas_nm = s->torque,
                             .road_torque_nm = s->road,
                             .distance_m = s->dist};
}

static int load_side(sqlite3 *db, const char *run_id, int side, double rate_hz,
                     struct rep_series *s, char *err, size_t len)
{
  sqlite3_stmt *st = NULL;
  int ret = -1;
  size_t n = 0;
  if (sqlite3_prepare_v2(db, "SELECT count(*) FROM samples WHERE run_id = ?1 AND side = ?2", -1,
                         &st, NULL) != SQLITE_OK)
    return tb_svc_fail(err, len, -1, "%s", sqlite3_errmsg(db));
  sqlite3_bind_text(st, 1, run_id, -1, SQLITE_STATIC);
  sqlite3_bind_int(st, 2, side);
  if (sqlite3_step(st) == SQLITE_ROW)
    n = (size_t)sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  if (series_alloc(s, n, false) < 0) {
    tb_svc_fail(err, len, -1, "out of memory for %zu samples", n);
    goto out;
  }
  if (sqlite3_prepare_v2(db,
                         "SELECT seq, t_mono_ns, speed_meas_rad_s, target_speed_rad_s,"
                         " target_accel_rad_s2, torque_meas_nm, road_torque_nm, distance_m,"
                         " grade_rad, inclination_rad FROM samples"
                         " WHERE run_id = ?1 AND side = ?2 ORDER BY seq",
                         -1, &st, NULL) != SQLITE_OK) {
    tb_svc_fail(err, len, -1, "%s", sqlite3_errmsg(db));
    goto out;
  }
  sqlite3_bind_text(st, 1, run_id, -1, SQLITE_STATIC);
  sqlite3_bind_int(st, 2, side);
  size_t i = 0;
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW && i < n) {
    s->seq[i] = (uint64_t)sqlite3_column_int64(st, 0);
    s->t_ns[i] = sqlite3_column_int64(st, 1);
    s->speed[i] = sqlite3_column_double(st, 2);
    s->target[i] = sqlite3_column_double(st, 3);
    s->taccel[i] = sqlite3_column_double(st, 4);
    s->torque[i] = sqlite3_column_double(st, 5);
    s->road[i] = sqlite3_column_double(st, 6);
    s->dist[i] = sqlite3_column_double(st, 7);
    s->grade[i] = sqlite3_column_double(st, 8);
    s->incl[i] = sqlite3_column_double(st, 9);
    i++;
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE && rc != SQLITE_ROW) {
    tb_svc_fail(err, len, -1, "reading samples: %s", sqlite3_errmsg(db));
    goto out;
  }
  s->n = i;
  /* Time since the station's run start in station time: cycles / control rate. It is the
   * clock the station's model and the master's durations run on, in real time and on the
   * lock-step simulator alike (where wall time runs faster). Without a known rate, the
   * monotonic time stamps. */
  for (i = 0; i < s->n; i++)
    s->t_s[i] = rate_hz > 0.0 ? (double)(s->seq[i] - s->seq[0]) / rate_hz
                              : (double)(s->t_ns[i] - s->t_ns[0]) * 1e-9;
  for (i = 1; i < s->n; i++)
    if (!(s->t_s[i] > s->t_s[i - 1])) {
      tb_svc_fail(err, len, -1, "side %d: sample time does not increase at seq %llu", side,
                  (unsigned long long)s->seq[i]);
      goto out;
    }
  ret = 0;
out:
  return ret;
}

/* Both sides on the cycles present on both (sequence numbers count cycles from the run
 * start on each station): speeds averaged, torques summed, times from the left side. */
static int join_sides(struct rep_run *r, char *err, size_t len)
{
  const struct rep_series *a = &r->side[0], *b = &r->side[1];
  if (r->n_sides == 1) {
    const struct rep_series *o = a->n ? a : b;
    if (series_alloc(&r->veh, o->n, true) < 0)
      return tb_svc_fail(err, len, -1, "out of memory");
    for (size_t i = 0; i < o->n; i++) {
      r->veh.seq[i] = o->seq[i];
      r->veh.t_ns[i] = o->t_ns[i];
      r->veh.t_s[i] = o->t_s[i];
      r->veh.speed[i] = o->speed[i];
      r->veh.target[i] = o->target[i];
      r->veh.taccel[i] = o->taccel[i];
      r->veh.torque[i] = o->torque[i];
      r->veh.road[i] = o->road[i];
      r->veh.dist[i] = o->dist[i];
      r->veh.grade[i] = o->grade[i];
      r->veh.incl[i] = o->incl[i];
      r->veh.torque_side[a->n ? 0 : 1][i] = o->torque[i];
    }
    return 0;
  }
  if (series_alloc(&r->veh, a->n < b->n ? a->n : b->n, true) < 0)
    return tb_svc_fail(err, len, -1, "out of memory");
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
    struct rep_series *v = &r->veh;
    v->seq[k] = a->seq[i];
    v->t_ns[k] = a->t_ns[i];
    v->t_s[k] = a->t_s[i];
    v->speed[k] = 0.5 * (a->speed[i] + b->speed[j]);
    v->target[k] = 0.5 * (a->target[i] + b->target[j]);
    v->taccel[k] = 0.5 * (a->taccel[i] + b->taccel[j]);
    v->torque[k] = a->torque[i] + b->torque[j];
    v->road[k] = a->road[i] + b->road[j];
    v->dist[k] = 0.5 * (a->dist[i] + b->dist[j]);
    v->grade[k] = 0.5 * (a->grade[i] + b->grade[j]);
    v->incl[k] = 0.5 * (a->incl[i] + b->incl[j]);
    v->torque_side[0][k] = a->torque[i];
    v->torque_side[1][k] = b->torque[j];
    i++, j++, k++;
  }
  r->veh.n = k;
  return 0;
}

int rep_run_load(struct rep_run *r, const char *db_path, const char *run_id, char *err, size_t len)
{
  memset(r, 0, sizeof *r);
  r->inertia_kgm2 = r->radius_m = r->slip = r->left_share = NAN;
  r->rate_hz[0] = r->rate_hz[1] = NAN;
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  int ret = -1;
  if (sqlite3_open_v2(db_path, &db, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
    tb_svc_fail(err, len, -1, "%s: cannot open: %s", db_path,
                db ? sqlite3_errmsg(db) : "no memory");
    goto err_open;
  }
  sqlite3_busy_timeout(db, 5000);
  if (sqlite3_prepare_v2(db,
                         "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'samples'",
                         -1, &st, NULL) != SQLITE_OK ||
      sqlite3_step(st) != SQLITE_ROW) {
    tb_svc_fail(err, len, -1, "%s: not a trackbench recorder database (no samples table)", db_path);
    goto err_query;
  }
  sqlite3_finalize(st);
  st = NULL;

  if (!run_id) {
    /* the latest run: by start time in runs; with no runs rows, by the newest sample */
    static const char *const latest[2] = {
        "SELECT run_id FROM runs ORDER BY started_realtime_ns DESC LIMIT 1",
        "SELECT run_id FROM samples GROUP BY run_id ORDER BY max(t_real_ns) DESC LIMIT 1"};
    int found = 0;
    for (int q = 0; q < 2 && !found; q++) {
      sqlite3_finalize(st);
      st = NULL;
      if (sqlite3_prepare_v2(db, latest[q], -1, &st, NULL) != SQLITE_OK) {
        tb_svc_fail(err, len, -1, "%s: %s", db_path, sqlite3_errmsg(db));
        goto err_query;
      }
      found = sqlite3_step(st) == SQLITE_ROW;
    }
    if (!found) {
      tb_svc_fail(err, len, -1, "%s: no runs recorded", db_path);
      goto err_query;
    }
    copy_text(r->run_id, sizeof r->run_id, st, 0);
    sqlite3_finalize(st);
    st = NULL;
  } else {
    snprintf(r->run_id, sizeof r->run_id, "%s", run_id);
  }

  if (sqlite3_prepare_v2(db,
                         "SELECT scenario, vehicle_id, end_command,"
                         " json_extract(params_json, '$.equivalent_inertia_kgm2'),"
                         " json_extract(params_json, '$.sprocket_radius_m'),"
                         " json_extract(params_json, '$.slip_ratio'),"
                         " json_extract(params_json, '$.left_share')"
                         " FROM runs WHERE run_id = ?1",
                         -1, &st, NULL) != SQLITE_OK) {
    tb_svc_fail(err, len, -1, "%s: %s", db_path, sqlite3_errmsg(db));
    goto err_query;
  }
  sqlite3_bind_text(st, 1, r->run_id, -1, SQLITE_STATIC);
  if (sqlite3_step(st) == SQLITE_ROW) {
    copy_text(r->scenario, sizeof r->scenario, st, 0);
    copy_text(r->vehicle_id, sizeof r->vehicle_id, st, 1);
    copy_text(r->end_command, sizeof r->end_command, st, 2);
    r->inertia_kgm2 = column_or_nan(st, 3);
    r->radius_m = column_or_nan(st, 4);
    r->slip = column_or_nan(st, 5);
    r->left_share = column_or_nan(st, 6);
  }
  sqlite3_finalize(st);
  st = NULL;

  for (int side = 0; side < 2; side++) {
    if (sqlite3_prepare_v2(db,
                           "SELECT (SELECT avg(control_rate_hz) FROM status WHERE run_id = ?1"
                           " AND side = ?2 AND control_rate_hz > 0),"
                           " (SELECT count(*) FROM gaps WHERE run_id = ?1 AND side = ?2),"
                           " (SELECT max(abs(wakeup_latency_ns)) FROM samples"
                           "  WHERE run_id = ?1 AND side = ?2)",
                           -1, &st, NULL) != SQLITE_OK) {
      tb_svc_fail(err, len, -1, "%s: %s", db_path, sqlite3_errmsg(db));
      goto err_query;
    }
    sqlite3_bind_text(st, 1, r->run_id, -1, SQLITE_STATIC);
    sqlite3_bind_int(st, 2, side);
    if (sqlite3_step(st) == SQLITE_ROW) {
      r->rate_hz[side] = column_or_nan(st, 0);
      r->gap_rows[side] = (uint64_t)sqlite3_column_int64(st, 1);
      /* A lock-step station does not sleep: its wake-up latency is exactly 0 throughout. */
      r->lockstep[side] =
          sqlite3_column_type(st, 2) != SQLITE_NULL && sqlite3_column_int64(st, 2) == 0;
    }
    sqlite3_finalize(st);
    st = NULL;
    if (load_side(db, r->run_id, side, r->rate_hz[side], &r->side[side], err, len) < 0)
      goto err_query;
    if (r->side[side].n > 0)
      r->n_sides++;
  }
  if (r->n_sides == 0) {
    tb_svc_fail(err, len, -1, "%s: run '%s' has no samples", db_path, r->run_id);
    goto err_query;
  }
  if (join_sides(r, err, len) < 0)
    goto err_query;
  if (r->veh.n < 2) {
    tb_svc_fail(err, len, -1, "%s: run '%s': fewer than 2 cycles recorded on both sides", db_path,
                r->run_id);
    goto err_query;
  }
  ret = 0;
err_query:
  sqlite3_finalize(st);
  if (ret < 0)
    rep_run_free(r);
err_open:
  sqlite3_close(db);
  return ret;
}

/* The runs: those in the runs table, and any others that only have samples. */
static const char list_sql[] =
    "SELECT run_id, scenario, vehicle_id, started_realtime_ns, end_command,"
    " (SELECT count(*) FROM samples s WHERE s.run_id = r.run_id AND s.side = 0),"
    " (SELECT count(*) FROM samples s WHERE s.run_id = r.run_id AND s.side = 1)"
    " FROM (SELECT run_id, scenario, vehicle_id, started_realtime_ns, end_command FROM runs"
    "  UNION ALL SELECT DISTINCT run_id, NULL, NULL, NULL, NULL FROM samples"
    "  WHERE run_id NOT IN (SELECT run_id FROM runs)) r"
    " ORDER BY started_realtime_ns IS NULL, started_realtime_ns, run_id";

int rep_list_runs(const char *db_path, bool json, FILE *out, char *err, size_t len)
{
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  int ret = -1;
  json_t *list = NULL;
  if (sqlite3_open_v2(db_path, &db, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
    tb_svc_fail(err, len, -1, "%s: cannot open: %s", db_path,
                db ? sqlite3_errmsg(db) : "no memory");
    goto out;
  }
  if (sqlite3_prepare_v2(db, list_sql, -1, &st, NULL) != SQLITE_OK) {
    tb_svc_fail(err, len, -1, "%s: not a trackbench recorder database (%s)", db_path,
                sqlite3_errmsg(db));
    goto out;
  }
  if (json)
    list = json_array();
  else
    fprintf(out, "%-32s %-24s %-16s %-20s %-8s %10s %10s\n", "run", "scenario", "vehicle",
            "started (UTC)", "end", "left", "right");
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    char id[64], scn[96], veh[64], end[32], when[32] = "-";
    copy_text(id, sizeof id, st, 0);
    copy_text(scn, sizeof scn, st, 1);
    copy_text(veh, sizeof veh, st, 2);
    copy_text(end, sizeof end, st, 4);
    bool have_t = sqlite3_column_type(st, 3) != SQLITE_NULL;
    int64_t t_ns = sqlite3_column_int64(st, 3);
    if (have_t) {
      time_t secs = (time_t)(t_ns / 1000000000);
      struct tm tm;
      if (gmtime_r(&secs, &tm))
        strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    }
    long long n0 = sqlite3_column_int64(st, 5), n1 = sqlite3_column_int64(st, 6);
    if (json) {
      json_t *o = json_object();
      json_object_set_new(o, "run_id", json_string(id));
      json_object_set_new(o, "scenario", json_string(scn));
      json_object_set_new(o, "vehicle_id", json_string(veh));
      json_object_set_new(o, "started_realtime_ns", have_t ? json_integer(t_ns) : json_null());
      json_object_set_new(o, "end_command", json_string(end));
      json_object_set_new(o, "samples_left", json_integer(n0));
      json_object_set_new(o, "samples_right", json_integer(n1));
      json_array_append_new(list, o);
    } else {
      fprintf(out, "%-32s %-24s %-16s %-20s %-8s %10lld %10lld\n", id, scn[0] ? scn : "-",
              veh[0] ? veh : "-", when, end[0] ? end : "-", n0, n1);
    }
  }
  if (rc != SQLITE_DONE) {
    tb_svc_fail(err, len, -1, "%s: %s", db_path, sqlite3_errmsg(db));
    goto out;
  }
  if (json) {
    json_t *root = json_object();
    json_object_set_new(root, "runs", list);
    list = NULL;
    if (json_dumpf(root, out, JSON_PRESERVE_ORDER) == 0)
      fputc('\n', out);
    json_decref(root);
  }
  ret = 0;
out:
  json_decref(list);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return ret;
}
