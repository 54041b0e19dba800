/* SPDX-License-Identifier: Apache-2.0 */
/* One run of the database as an MCAP file for Foxglove: a channel per table and side, JSON
 * messages (jansson) with a JSON Schema per channel, log_time on station time. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "mcap.h"
#include "store_priv.h"
#include "tb/svc.h"

/* How a source's rows are placed on station time. */
enum time_kind {
  TIME_SEQ,  /* the column is a seq of the row's side: station time = seq / rate */
  TIME_WALL, /* the column is a wall-clock stamp: mapped through the side's samples */
  TIME_STEP, /* the column counts the simulator's periods: seq = steps + the run's offset */
};

struct enum_col {
  const char *column;
  enum tb_svc_names names;
};

/* One channel: its query (run id as ?1, side as ?2), how its rows are timed, its enums. */
struct source_def {
  const char *topic, *schema_name, *table, *sql;
  int side;                /* 0, 1: one side's rows; -1: both (the side column says) or none */
  const char *time_column; /* seq or a wall-clock column */
  enum time_kind time_kind;
  const char *publish_column; /* the wall-clock stamp for publish_time */
  struct enum_col enums[4];
};

static const struct source_def defs[] = {
    {"/left/samples",
     "tb.StationSample",
     "samples",
     "SELECT * FROM samples WHERE run_id = ?1 AND side = 0 ORDER BY seq",
     0,
     "seq",
     TIME_SEQ,
     "t_real_ns",
     {{"side", TB_SVC_NAMES_SIDE}}},
    {"/right/samples",
     "tb.StationSample",
     "samples",
     "SELECT * FROM samples WHERE run_id = ?1 AND side = 1 ORDER BY seq",
     1,
     "seq",
     TIME_SEQ,
     "t_real_ns",
     {{"side", TB_SVC_NAMES_SIDE}}},
    {"/left/status",
     "tb.StationStatus",
     "status",
     "SELECT * FROM status WHERE run_id = ?1 AND side = 0 ORDER BY rx_realtime_ns",
     0,
     "rx_realtime_ns",
     TIME_WALL,
     "rx_realtime_ns",
     {{"side", TB_SVC_NAMES_SIDE}, {"state", TB_SVC_NAMES_STATE}, {"mode", TB_SVC_NAMES_MODE}}},
    {"/right/status",
     "tb.StationStatus",
     "status",
     "SELECT * FROM status WHERE run_id = ?1 AND side = 1 ORDER BY rx_realtime_ns",
     1,
     "rx_realtime_ns",
     TIME_WALL,
     "rx_realtime_ns",
     {{"side", TB_SVC_NAMES_SIDE}, {"state", TB_SVC_NAMES_STATE}, {"mode", TB_SVC_NAMES_MODE}}},
    {"/alarms",
     "tb.Alarm",
     "alarms",
     "SELECT * FROM alarms WHERE run_id = ?1 ORDER BY t_real_ns",
     -1,
     "t_real_ns",
     TIME_WALL,
     "t_real_ns",
     {{"side", TB_SVC_NAMES_SIDE},
      {"code", TB_SVC_NAMES_ALARM},
      {"severity", TB_SVC_NAMES_SEVERITY}}},
    {"/run_control",
     "tb.RunControl",
     "run_control",
     "SELECT * FROM run_control WHERE run_id = ?1 ORDER BY rx_realtime_ns",
     -1,
     "rx_realtime_ns",
     TIME_WALL,
     "rx_realtime_ns",
     {{"command", TB_SVC_NAMES_COMMAND},
      {"left_mode", TB_SVC_NAMES_MODE},
      {"right_mode", TB_SVC_NAMES_MODE}}},
    {"/gaps",
     "tb.Gap",
     "gaps",
     "SELECT * FROM gaps WHERE run_id = ?1 ORDER BY from_seq",
     -1,
     "from_seq",
     TIME_SEQ,
     "rx_realtime_ns",
     {{"side", TB_SVC_NAMES_SIDE}}},
    /* The simulator's truth has no run id: the rows received while the run's samples were. */
    {"/simulator_truth",
     "tb.BenchTruth",
     "simulator_truth",
     "SELECT * FROM simulator_truth WHERE rx_realtime_ns BETWEEN ?2 AND ?3 ORDER BY rowid",
     -1,
     "steps",
     TIME_STEP,
     "rx_realtime_ns",
     {{NULL, 0}}},
};
#define N_SOURCES (sizeof defs / sizeof defs[0])

struct source {
  const struct source_def *def;
  sqlite3_stmt *st;
  int time_col, publish_col, side_col;
  int enum_col[4];
  uint16_t channel;
  bool has_row;
  uint64_t log_time, publish_time;
  uint32_t sequence;
  double t_station_s;
};

/* Station time of each side: the rate and the (seq, t_real_ns) of every sample. */
struct timeline {
  double rate_hz[2];
  struct tb_store_series series[2];
  int64_t origin_ns;   /* log_time of station time 0 */
  int64_t step_offset; /* seq of the simulator's step 0 (TIME_STEP) */
};

static bool has_table(sqlite3 *db, const char *name)
{
  sqlite3_stmt *st = NULL;
  bool found = false;
  if (sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE name = ?1", -1, &st, NULL) ==
      SQLITE_OK) {
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    found = sqlite3_step(st) == SQLITE_ROW;
  }
  sqlite3_finalize(st);
  return found;
}

static int column_index(sqlite3_stmt *st, const char *name)
{
  if (!name)
    return -1;
  for (int i = 0; i < sqlite3_column_count(st); i++)
    if (strcmp(sqlite3_column_name(st, i), name) == 0)
      return i;
  return -1;
}

/* The side whose samples time a row of no side: left, or right when left has none. */
static int any_side(const struct timeline *tl)
{
  return tl->series[0].n > 0 ? 0 : 1;
}

/* Station time in ns of a seq of a side. */
static double seq_ns(const struct timeline *tl, int side, double seq)
{
  return seq * 1e9 / tl->rate_hz[side];
}

/* Station time in ns of a wall-clock stamp: that of the side's last sample stamped at or
 * before it (its first sample for a stamp before the run's first cycle). */
static double wall_ns_to_station(const struct timeline *tl, int side, int64_t wall_ns)
{
  const struct tb_store_series *x = &tl->series[side];
  if (x->n == 0)
    return 0.0;
  size_t lo = 0, hi = x->n; /* the first sample stamped after wall_ns */
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (x->t_real_ns[mid] <= wall_ns)
      lo = mid + 1;
    else
      hi = mid;
  }
  return seq_ns(tl, side, (double)x->seq[lo ? lo - 1 : 0]);
}

/* Advance a source to its next row and compute its times. */
static int source_step(struct source *src, const struct timeline *tl)
{
  int rc = sqlite3_step(src->st);
  src->has_row = rc == SQLITE_ROW;
  if (!src->has_row)
    return rc == SQLITE_DONE ? TB_OK : TB_EIO;
  int side = src->def->side;
  if (side < 0)
    side = src->side_col >= 0 ? sqlite3_column_int(src->st, src->side_col) : any_side(tl);
  if (side < 0 || side > 1)
    side = any_side(tl);
  int64_t t = sqlite3_column_int64(src->st, src->time_col);
  double station_ns = src->def->time_kind == TIME_SEQ ? seq_ns(tl, side, (double)t)
                      : src->def->time_kind == TIME_STEP
                          ? seq_ns(tl, side, (double)(t + tl->step_offset))
                          : wall_ns_to_station(tl, side, t);
  /* In integers: a double holds a 2026 time in ns to 256 ns only. */
  int64_t log = tl->origin_ns + (int64_t)llround(station_ns);
  src->log_time = log > 0 ? (uint64_t)log : 0;
  src->t_station_s = station_ns * 1e-9;
  int64_t pub = src->publish_col >= 0 ? sqlite3_column_int64(src->st, src->publish_col) : 0;
  src->publish_time = pub > 0 ? (uint64_t)pub : src->log_time;
  src->sequence = src->def->time_kind != TIME_WALL ? (uint32_t)t : src->sequence + 1;
  return TB_OK;
}

/* The row as a JSON object: every column by name (REAL with 17 digits by the dump flags; a
 * NaN or infinity as null), the enums' names beside them, station time in seconds. */
static json_t *row_json(const struct source *src, double t_station_s)
{
  json_t *o = json_object();
  if (!o)
    return NULL;
  sqlite3_stmt *st = src->st;
  int bad = 0;
  for (int i = 0; i < sqlite3_column_count(st); i++) {
    json_t *v = NULL;
    switch (sqlite3_column_type(st, i)) {
    case SQLITE_INTEGER: v = json_integer(sqlite3_column_int64(st, i)); break;
    case SQLITE_FLOAT: {
      double d = sqlite3_column_double(st, i);
      v = isfinite(d) ? json_real(d) : json_null();
      break;
    }
    case SQLITE_TEXT: v = json_string((const char *)sqlite3_column_text(st, i)); break;
    case SQLITE_NULL: v = json_null(); break;
    default: continue; /* no BLOB columns in the schema */
    }
    bad |= json_object_set_new(o, sqlite3_column_name(st, i), v);
  }
  for (int k = 0; k < 4 && src->def->enums[k].column; k++) {
    if (src->enum_col[k] < 0)
      continue;
    char key[64];
    snprintf(key, sizeof key, "%s_name", src->def->enums[k].column);
    bad |= json_object_set_new(o, key,
                               json_string(tb_svc_name(src->def->enums[k].names,
                                                       sqlite3_column_int(st, src->enum_col[k]))));
  }
  bad |= json_object_set_new(o, "t_station_s", json_real(t_station_s));
  if (bad) {
    json_decref(o);
    return NULL;
  }
  return o;
}

/* The JSON Schema of a source's messages, from its columns' declared types. */
static char *schema_json(const struct source *src)
{
  json_t *props = json_object();
  sqlite3_stmt *st = src->st;
  for (int i = 0; i < sqlite3_column_count(st); i++) {
    const char *decl = sqlite3_column_decltype(st, i);
    const char *type = !decl                              ? NULL
                       : strcasecmp(decl, "INTEGER") == 0 ? "integer"
                       : strcasecmp(decl, "REAL") == 0    ? "number"
                       : strcasecmp(decl, "TEXT") == 0    ? "string"
                                                          : NULL;
    json_t *p = type ? json_pack("{s:[s,s]}", "type", type, "null") : json_object();
    json_object_set_new(props, sqlite3_column_name(st, i), p);
  }
  for (int k = 0; k < 4 && src->def->enums[k].column; k++) {
    char key[64];
    snprintf(key, sizeof key, "%s_name", src->def->enums[k].column);
    json_object_set_new(props, key,
                        json_pack("{s:s,s:s}", "type", "string", "description",
                                  "the name of the value (idl/tb.idl)"));
  }
  json_object_set_new(props, "t_station_s",
                      json_pack("{s:s,s:s}", "type", "number", "description",
                                "station time in seconds: seq / control rate"));
  json_t *schema =
      json_pack("{s:s,s:s,s:s,s:o}", "$schema", "https://json-schema.org/draft/2020-12/schema",
                "title", src->def->schema_name, "type", "object", "properties", props);
  char *text = schema ? json_dumps(schema, JSON_COMPACT | JSON_SORT_KEYS) : NULL;
  json_decref(schema);
  return text;
}

/* The run's row of the runs table and the time line as a metadata record. */
static int write_run_metadata(tb_store *s, struct tb_mcap *m, const char *run_id,
                              const struct timeline *tl)
{
  enum { MAX_KV = 24 };
  const char *keys[MAX_KV];
  char *values[MAX_KV];
  size_t n = 0;
  char num[5][64];
  snprintf(num[0], sizeof num[0], "%lld", (long long)tl->origin_ns);
  snprintf(num[1], sizeof num[1], "%.17g", tl->rate_hz[0]);
  snprintf(num[2], sizeof num[2], "%.17g", tl->rate_hz[1]);
  snprintf(num[3], sizeof num[3], "%s", TB_SOFTWARE_VERSION);
  snprintf(num[4], sizeof num[4], "%lld", (long long)tl->step_offset);
  keys[n] = "run_id", values[n++] = strdup(run_id);
  keys[n] = "log_time_origin_ns", values[n++] = strdup(num[0]);
  keys[n] = "control_rate_hz_left", values[n++] = strdup(num[1]);
  keys[n] = "control_rate_hz_right", values[n++] = strdup(num[2]);
  keys[n] = "exported_by", values[n++] = strdup(num[3]);
  keys[n] = "simulator_step_offset", values[n++] = strdup(num[4]);
  keys[n] = "time_axis",
  values[n++] = strdup("log_time = log_time_origin_ns + station time (seq / control rate); "
                       "publish_time = the wall clock (t_real_ns, rx_realtime_ns); "
                       "simulator_truth: seq = steps + simulator_step_offset");
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(s->db, "SELECT * FROM runs WHERE run_id = ?1", -1, &st, NULL) ==
      SQLITE_OK) {
    sqlite3_bind_text(st, 1, run_id, -1, SQLITE_STATIC);
    if (sqlite3_step(st) == SQLITE_ROW)
      for (int i = 0; i < sqlite3_column_count(st) && n < MAX_KV; i++)
        if (strcmp(sqlite3_column_name(st, i), "run_id") != 0) {
          const unsigned char *t = sqlite3_column_text(st, i);
          keys[n] = sqlite3_column_name(st, i);
          values[n++] = strdup(t ? (const char *)t : "");
        }
  }
  int ret = TB_OK;
  for (size_t i = 0; i < n; i++)
    if (!values[i])
      ret = TB_ENOMEM;
  if (ret == TB_OK)
    ret = tb_mcap_add_metadata(m, "trackbench_run", keys, (const char *const *)values, n);
  sqlite3_finalize(st); /* after: keys point into its column names */
  for (size_t i = 0; i < n; i++)
    free(values[i]);
  return ret;
}

static int timeline_init(tb_store *s, const char *run_id, struct timeline *tl, char *err,
                         size_t err_len)
{
  for (int side = 0; side < 2; side++) {
    int ret = tb_store_read_series(s, run_id, side, 0.0, &tl->series[side], err, err_len);
    if (ret != TB_OK)
      return ret;
    tl->rate_hz[side] = tl->series[side].rate_hz;
  }
  /* A side without a rate (no samples) takes the other's, so its rows still have a time. */
  for (int side = 0; side < 2; side++)
    if (!(tl->rate_hz[side] > 0.0))
      tl->rate_hz[side] = tl->rate_hz[1 - side];
  if (!(tl->rate_hz[0] > 0.0)) {
    store_set_err(err, err_len,
                  "run %s: no control rate (no samples, or no status rows and one sample)", run_id);
    return TB_ENOENT;
  }
  struct tb_store_run info;
  if (tb_store_run_info(s, run_id, &info) == TB_OK && info.started_known) {
    tl->origin_ns = info.started_realtime_ns;
  } else {
    int side = any_side(tl);
    const struct tb_store_series *x = &tl->series[side];
    tl->origin_ns =
        x->n ? x->t_real_ns[0] - (int64_t)llround(seq_ns(tl, side, (double)x->seq[0])) : 0;
  }
  return TB_OK;
}

int tb_store_export_mcap(tb_store *s, const char *run_id, const char *path, double from_s,
                         double to_s, uint64_t *messages, char *err, size_t err_len)
{
  if (!s || !run_id || !path)
    return TB_EINVAL;
  struct timeline tl = {0};
  struct source src[N_SOURCES];
  memset(src, 0, sizeof src);
  struct tb_mcap *m = NULL;
  /* One read transaction: every channel sees one state of a database being recorded. */
  int ret = sqlite3_exec(s->db, "BEGIN", NULL, NULL, NULL) == SQLITE_OK ? TB_OK : TB_EIO;
  if (ret != TB_OK) {
    store_set_err(err, err_len, "%s", sqlite3_errmsg(s->db));
    return ret;
  }
  ret = timeline_init(s, run_id, &tl, err, err_len);
  if (ret != TB_OK)
    goto out;
  ret = tb_mcap_open(&m, path, TB_SOFTWARE_VERSION " tb-recorder export", err, err_len);
  if (ret != TB_OK)
    goto out;

  /* The wall-clock span of the run's samples, for the tables without a run id. */
  int64_t wall_from = INT64_MAX, wall_to = INT64_MIN;
  for (int side = 0; side < 2; side++)
    if (tl.series[side].n) {
      const struct tb_store_series *x = &tl.series[side];
      wall_from = x->t_real_ns[0] < wall_from ? x->t_real_ns[0] : wall_from;
      wall_to = x->t_real_ns[x->n - 1] > wall_to ? x->t_real_ns[x->n - 1] : wall_to;
    }
  /* The truth's steps on the run's seq: each row is received after its step, so the
   * station time of the last sample stamped before its receipt is at or after the step;
   * the smallest difference over the run (a row received at once) is the offset. A burst
   * of rows received together (a loaded recorder) then keeps its steps apart. */
  if (has_table(s->db, "simulator_truth")) {
    sqlite3_stmt *st = NULL;
    int side = any_side(&tl);
    bool first = true;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT rx_realtime_ns, steps FROM simulator_truth"
                           " WHERE rx_realtime_ns BETWEEN ?1 AND ?2",
                           -1, &st, NULL) == SQLITE_OK) {
      sqlite3_bind_int64(st, 1, wall_from);
      sqlite3_bind_int64(st, 2, wall_to);
      while (sqlite3_step(st) == SQLITE_ROW) {
        double seq =
            wall_ns_to_station(&tl, side, sqlite3_column_int64(st, 0)) * tl.rate_hz[side] * 1e-9;
        int64_t off = llround(seq) - sqlite3_column_int64(st, 1);
        if (first || off < tl.step_offset)
          tl.step_offset = off;
        first = false;
      }
    }
    sqlite3_finalize(st);
  }
  ret = write_run_metadata(s, m, run_id, &tl);
  uint16_t schema_ids[N_SOURCES] = {0};
  for (size_t i = 0; i < N_SOURCES && ret == TB_OK; i++) {
    src[i].def = &defs[i];
    if (!has_table(s->db, defs[i].table))
      continue; /* simulator_truth: only a simulated bench has it */
    if (sqlite3_prepare_v2(s->db, defs[i].sql, -1, &src[i].st, NULL) != SQLITE_OK) {
      store_set_err(err, err_len, "%s: %s", defs[i].topic, sqlite3_errmsg(s->db));
      ret = TB_EIO;
      break;
    }
    sqlite3_bind_text(src[i].st, 1, run_id, -1, SQLITE_STATIC);
    if (sqlite3_bind_parameter_count(src[i].st) >= 3) {
      sqlite3_bind_int64(src[i].st, 2, wall_from);
      sqlite3_bind_int64(src[i].st, 3, wall_to);
    }
    src[i].time_col = column_index(src[i].st, defs[i].time_column);
    src[i].publish_col = column_index(src[i].st, defs[i].publish_column);
    src[i].side_col = column_index(src[i].st, "side");
    for (int k = 0; k < 4; k++)
      src[i].enum_col[k] = column_index(src[i].st, defs[i].enums[k].column);
    if (src[i].time_col < 0) {
      store_set_err(err, err_len, "%s: no column %s", defs[i].table, defs[i].time_column);
      ret = TB_EIO;
      break;
    }
    /* One schema per type: the two sides' channels share theirs. */
    for (size_t j = 0; j < i; j++)
      if (src[j].st && strcmp(defs[j].schema_name, defs[i].schema_name) == 0)
        schema_ids[i] = schema_ids[j];
    if (!schema_ids[i]) {
      char *schema = schema_json(&src[i]);
      ret = schema ? tb_mcap_add_schema(m, defs[i].schema_name, "jsonschema", schema,
                                        strlen(schema), &schema_ids[i])
                   : TB_ENOMEM;
      free(schema);
    }
    if (ret == TB_OK)
      ret = tb_mcap_add_channel(m, schema_ids[i], defs[i].topic, "json", &src[i].channel);
    if (ret == TB_OK && source_step(&src[i], &tl) != TB_OK) {
      store_set_err(err, err_len, "%s: %s", defs[i].topic, sqlite3_errmsg(s->db));
      ret = TB_EIO;
    }
  }

  /* Merge the channels on log_time (each is in its own time order). */
  uint64_t from_ns = isfinite(from_s) ? (uint64_t)(tl.origin_ns + llround(from_s * 1e9)) : 0;
  uint64_t to_ns = isfinite(to_s) ? (uint64_t)(tl.origin_ns + llround(to_s * 1e9)) : UINT64_MAX;
  uint64_t written = 0;
  while (ret == TB_OK) {
    struct source *next = NULL;
    for (size_t i = 0; i < N_SOURCES; i++)
      if (src[i].st && src[i].has_row && (!next || src[i].log_time < next->log_time))
        next = &src[i];
    if (!next)
      break;
    if (next->log_time >= from_ns && next->log_time <= to_ns) {
      json_t *o = row_json(next, next->t_station_s);
      char *text = o ? json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
      json_decref(o);
      ret = text ? tb_mcap_write(m, next->channel, next->sequence, next->log_time,
                                 next->publish_time, text, strlen(text))
                 : TB_ENOMEM;
      free(text);
      written++;
    }
    if (ret == TB_OK && source_step(next, &tl) != TB_OK) {
      store_set_err(err, err_len, "%s: %s", next->def->topic, sqlite3_errmsg(s->db));
      ret = TB_EIO;
    }
  }
  if (ret == TB_OK) {
    ret = tb_mcap_close(&m, err, err_len);
  }
  if (messages)
    *messages = written;
out:
  tb_mcap_abort(&m);
  for (size_t i = 0; i < N_SOURCES; i++)
    sqlite3_finalize(src[i].st);
  tb_store_series_free(&tl.series[0]);
  tb_store_series_free(&tl.series[1]);
  sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
  return ret;
}
