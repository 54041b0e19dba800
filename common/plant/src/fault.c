/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_fault: parse, keep and evaluate the fault-injection schedule. */
#include "tb/plant_fault.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/plant.h"

static const char *const kind_names[TB_PLANT_FAULT_KINDS] = {
    "frame-drop", "frame-delay", "stuck-sensor", "silent-node",
    "bus-off",    "drive-fault", "torque-spike",
};

/* EMCY error code used when none is given: CiA 301 0x5000, "device hardware". */
#define DEFAULT_EMCY 0x5000u

const char *tb_plant_fault_kind_name(enum tb_plant_fault_kind kind)
{
  if ((unsigned)kind >= TB_PLANT_FAULT_KINDS)
    return "unknown";
  return kind_names[kind];
}

__attribute__((format(printf, 3, 4))) static void set_err(char *err, size_t errlen, const char *fmt,
                                                          ...)
{
  if (err == NULL || errlen == 0)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
}

static int parse_double(const char *s, double *out)
{
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !isfinite(v))
    return TB_EPARSE;
  *out = v;
  return TB_OK;
}

static int check_fault(const struct tb_plant_fault *f, char *err, size_t errlen)
{
  if (!(f->t_s >= 0.0 && f->t_s < 1e9)) {
    set_err(err, errlen, "t: %g: allowed 0..1e9 s", f->t_s);
    return TB_ERANGE;
  }
  if (!(f->duration_s >= 0.0 && f->duration_s < 1e9)) {
    set_err(err, errlen, "dur: %g: allowed 0..1e9 s", f->duration_s);
    return TB_ERANGE;
  }
  if ((unsigned)f->kind >= TB_PLANT_FAULT_KINDS) {
    set_err(err, errlen, "kind: %d: unknown", (int)f->kind);
    return TB_ERANGE;
  }
  if (f->side < TB_PLANT_BOTH || f->side > TB_PLANT_RIGHT) {
    set_err(err, errlen, "side: %d: allowed left, right, both", f->side);
    return TB_ERANGE;
  }
  if ((unsigned)f->node >= TB_PLANT_NODES) {
    set_err(err, errlen, "node: %d: allowed drive, torque, encoder, all", (int)f->node);
    return TB_ERANGE;
  }
  if (!(f->rate >= 0.0 && f->rate <= 1.0)) {
    set_err(err, errlen, "rate: %g: allowed 0..1", f->rate);
    return TB_ERANGE;
  }
  if (!(f->delay_s >= 0.0 && f->delay_s <= 1.0)) {
    set_err(err, errlen, "delay: %g: allowed 0..1 s", f->delay_s);
    return TB_ERANGE;
  }
  if (!(fabs(f->torque_nm) <= 1e6)) {
    set_err(err, errlen, "torque: %g: allowed -1e6..1e6 N*m", f->torque_nm);
    return TB_ERANGE;
  }
  return TB_OK;
}

static int parse_key(struct tb_plant_fault *f, const char *key, const char *val, bool *have_t,
                     char *err, size_t errlen)
{
  double v;
  if (strcmp(key, "side") == 0) {
    if (strcmp(val, "left") == 0)
      f->side = TB_PLANT_LEFT;
    else if (strcmp(val, "right") == 0)
      f->side = TB_PLANT_RIGHT;
    else if (strcmp(val, "both") == 0)
      f->side = TB_PLANT_BOTH;
    else {
      set_err(err, errlen, "side: '%s': allowed left, right, both", val);
      return TB_EPARSE;
    }
    return TB_OK;
  }
  if (strcmp(key, "node") == 0) {
    if (strcmp(val, "drive") == 0)
      f->node = TB_PLANT_NODE_DRIVE;
    else if (strcmp(val, "torque") == 0)
      f->node = TB_PLANT_NODE_TORQUE;
    else if (strcmp(val, "encoder") == 0)
      f->node = TB_PLANT_NODE_ENCODER;
    else if (strcmp(val, "all") == 0)
      f->node = TB_PLANT_NODE_ALL;
    else {
      set_err(err, errlen, "node: '%s': allowed drive, torque, encoder, all", val);
      return TB_EPARSE;
    }
    return TB_OK;
  }
  if (strcmp(key, "code") == 0) {
    char *end;
    errno = 0;
    unsigned long c = strtoul(val, &end, 0);
    if (end == val || *end != '\0' || errno != 0 || c > 0xffffu || val[0] == '-') {
      set_err(err, errlen, "code: '%s': allowed 0..0xffff", val);
      return TB_EPARSE;
    }
    f->emcy_code = (uint16_t)c;
    return TB_OK;
  }
  static const char *const numeric[] = {"t", "dur", "rate", "delay", "torque"};
  bool known = false;
  for (size_t i = 0; i < sizeof numeric / sizeof numeric[0]; i++)
    known |= strcmp(key, numeric[i]) == 0;
  if (!known) {
    set_err(err, errlen, "%s: unknown key (t, side, node, dur, rate, delay, code, torque)", key);
    return TB_EPARSE;
  }
  if (parse_double(val, &v) != TB_OK) {
    set_err(err, errlen, "%s: '%s': not a number", key, val);
    return TB_EPARSE;
  }
  if (strcmp(key, "t") == 0) {
    f->t_s = v;
    *have_t = true;
  } else if (strcmp(key, "dur") == 0)
    f->duration_s = v;
  else if (strcmp(key, "rate") == 0)
    f->rate = v;
  else if (strcmp(key, "delay") == 0)
    f->delay_s = v;
  else
    f->torque_nm = v;
  return TB_OK;
}

int tb_plant_fault_parse(const char *text, struct tb_plant_fault *out, char *err, size_t errlen)
{
  if (text == NULL || out == NULL)
    return TB_EINVAL;
  char buf[256];
  size_t len = strlen(text);
  if (len >= sizeof buf) {
    set_err(err, errlen, "fault text: %zu characters: allowed up to %zu", len, sizeof buf - 1);
    return TB_EPARSE;
  }
  memcpy(buf, text, len + 1);

  struct tb_plant_fault f = {
      .side = TB_PLANT_BOTH, .node = TB_PLANT_NODE_ALL, .emcy_code = DEFAULT_EMCY};
  bool have_t = false, have_kind = false;
  char *save = NULL;
  for (char *tok = strtok_r(buf, ":", &save); tok != NULL; tok = strtok_r(NULL, ":", &save)) {
    char *eq = strchr(tok, '=');
    if (eq == NULL) {
      if (have_kind) {
        set_err(err, errlen, "'%s': a second fault kind (use key=value)", tok);
        return TB_EPARSE;
      }
      int k = -1;
      for (int i = 0; i < TB_PLANT_FAULT_KINDS; i++)
        if (strcmp(tok, kind_names[i]) == 0)
          k = i;
      if (k < 0) {
        set_err(err, errlen,
                "kind: '%s': allowed frame-drop, frame-delay, stuck-sensor, silent-node, "
                "bus-off, drive-fault, torque-spike",
                tok);
        return TB_EPARSE;
      }
      f.kind = (enum tb_plant_fault_kind)k;
      have_kind = true;
      continue;
    }
    *eq = '\0';
    int ret = parse_key(&f, tok, eq + 1, &have_t, err, errlen);
    if (ret != TB_OK)
      return ret;
  }
  if (!have_t) {
    set_err(err, errlen, "t: missing (e.g. t=2.5:stuck-sensor:node=torque)");
    return TB_EPARSE;
  }
  if (!have_kind) {
    set_err(err, errlen, "kind: missing (e.g. t=2.5:stuck-sensor:node=torque)");
    return TB_EPARSE;
  }
  int ret = check_fault(&f, err, errlen);
  if (ret != TB_OK)
    return ret;
  *out = f;
  return TB_OK;
}

void tb_plant_faults_clear(struct tb_plant_faults *s)
{
  if (s != NULL)
    s->n = 0;
}

int tb_plant_faults_add(struct tb_plant_faults *s, const struct tb_plant_fault *f)
{
  if (s == NULL || f == NULL || check_fault(f, NULL, 0) != TB_OK)
    return TB_EINVAL;
  if (s->n >= TB_PLANT_FAULTS_MAX)
    return TB_ENOSPC;
  s->item[s->n++] = *f;
  return TB_OK;
}

int tb_plant_faults_parse_list(struct tb_plant_faults *s, const char *text, char *err,
                               size_t errlen)
{
  if (s == NULL || text == NULL)
    return TB_EINVAL;
  const char *p = text;
  while (*p != '\0') {
    size_t n = strcspn(p, ",;");
    char one[256];
    if (n >= sizeof one) {
      set_err(err, errlen, "fault text: %zu characters: allowed up to %zu", n, sizeof one - 1);
      return TB_EPARSE;
    }
    memcpy(one, p, n);
    one[n] = '\0';
    if (n > 0) {
      struct tb_plant_fault f;
      int ret = tb_plant_fault_parse(one, &f, err, errlen);
      if (ret != TB_OK)
        return ret;
      if (s->n >= TB_PLANT_FAULTS_MAX) {
        set_err(err, errlen, "faults: more than %d", TB_PLANT_FAULTS_MAX);
        return TB_ENOSPC;
      }
      s->item[s->n++] = f;
    }
    p += n;
    if (*p != '\0')
      p++;
  }
  return TB_OK;
}

bool tb_plant_fault_is_active(const struct tb_plant_fault *f, double t_s)
{
  if (f == NULL || t_s < f->t_s)
    return false;
  return f->duration_s == 0.0 || t_s < f->t_s + f->duration_s;
}

static void apply_side(struct tb_plant_fault_side *sd, const struct tb_plant_fault *f,
                       double *emcy_t_s)
{
  size_t lo = f->node == TB_PLANT_NODE_ALL ? 1 : (size_t)f->node;
  size_t hi = f->node == TB_PLANT_NODE_ALL ? TB_PLANT_NODES - 1 : (size_t)f->node;
  switch (f->kind) {
  case TB_PLANT_FAULT_FRAME_DROP:
    for (size_t n = lo; n <= hi; n++)
      sd->drop_rate[n] = fmax(sd->drop_rate[n], f->rate);
    break;
  case TB_PLANT_FAULT_FRAME_DELAY:
    for (size_t n = lo; n <= hi; n++)
      sd->delay_s[n] = fmax(sd->delay_s[n], f->delay_s);
    break;
  case TB_PLANT_FAULT_STUCK_SENSOR:
    for (size_t n = lo; n <= hi; n++)
      sd->stuck[n] = true;
    break;
  case TB_PLANT_FAULT_SILENT_NODE:
    for (size_t n = lo; n <= hi; n++)
      sd->silent[n] = true;
    break;
  case TB_PLANT_FAULT_BUS_OFF: sd->bus_off = true; break;
  case TB_PLANT_FAULT_DRIVE_FAULT:
    sd->drive_fault = true;
    if (f->t_s >= *emcy_t_s) {
      sd->emcy_code = f->emcy_code;
      *emcy_t_s = f->t_s;
    }
    break;
  case TB_PLANT_FAULT_TORQUE_SPIKE: sd->spike_nm += f->torque_nm; break;
  case TB_PLANT_FAULT_KINDS: break;
  }
}

void tb_plant_faults_eval(const struct tb_plant_faults *s, double t_s,
                          struct tb_plant_fault_state *out)
{
  if (out == NULL)
    return;
  memset(out, 0, sizeof *out);
  if (s == NULL)
    return;
  /* The EMCY code reported is that of the drive fault that started last. */
  double emcy_t_s[2] = {-1.0, -1.0};
  for (size_t i = 0; i < s->n; i++) {
    const struct tb_plant_fault *f = &s->item[i];
    if (!tb_plant_fault_is_active(f, t_s))
      continue;
    out->n_active++;
    for (int side = 0; side < 2; side++)
      if (f->side == TB_PLANT_BOTH || f->side == side)
        apply_side(&out->side[side], f, &emcy_t_s[side]);
  }
}

double tb_plant_faults_next_change(const struct tb_plant_faults *s, double t_s)
{
  double next = INFINITY;
  if (s == NULL)
    return next;
  for (size_t i = 0; i < s->n; i++) {
    const struct tb_plant_fault *f = &s->item[i];
    if (f->t_s > t_s)
      next = fmin(next, f->t_s);
    double end = f->t_s + f->duration_s;
    if (f->duration_s > 0.0 && end > t_s)
      next = fmin(next, end);
  }
  return next;
}

static bool node_ok(const struct tb_plant_fault_state *st, int side, enum tb_plant_node node)
{
  return st != NULL && (side == TB_PLANT_LEFT || side == TB_PLANT_RIGHT) &&
         node >= TB_PLANT_NODE_DRIVE && node <= TB_PLANT_NODE_ENCODER;
}

bool tb_plant_fault_drop_frame(const struct tb_plant_fault_state *st, int side,
                               enum tb_plant_node node, struct tb_sig_rng *rng)
{
  if (!node_ok(st, side, node))
    return false;
  const struct tb_plant_fault_side *sd = &st->side[side];
  if (sd->bus_off || sd->silent[node])
    return true;
  double rate = sd->drop_rate[node];
  if (rate <= 0.0 || rng == NULL)
    return false;
  return tb_sig_rng_uniform(rng) < rate;
}

double tb_plant_fault_frame_delay_s(const struct tb_plant_fault_state *st, int side,
                                    enum tb_plant_node node)
{
  return node_ok(st, side, node) ? st->side[side].delay_s[node] : 0.0;
}
