/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cfg: libyaml event stream to a node tree with lines and paths; typed getters. */
#include "tb/config.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <yaml.h>

#define MAX_DEPTH 64

struct tb_cfg_node {
  enum tb_cfg_kind kind;
  unsigned long line;
  char *path;
  char *value; /* scalars */
  size_t n;    /* entries of a mapping or sequence */
  size_t cap;
  char **keys; /* mapping keys, n of them */
  tb_cfg_node **items;
};

struct tb_cfg_doc {
  char *name;
  tb_cfg_node *root;
  char err[TB_CFG_ERR_MAX];
};

static void node_free(tb_cfg_node *node)
{
  if (!node)
    return;
  for (size_t i = 0; i < node->n; i++) {
    node_free(node->items[i]);
    if (node->keys)
      free(node->keys[i]);
  }
  free(node->items);
  free(node->keys);
  free(node->value);
  free(node->path);
  free(node);
}

static char *dup_str(const char *s)
{
  size_t len = strlen(s);
  char *d = malloc(len + 1);
  if (d)
    memcpy(d, s, len + 1);
  return d;
}

static void doc_err(tb_cfg_doc *doc, unsigned long line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void doc_err(tb_cfg_doc *doc, unsigned long line, const char *fmt, ...)
{
  if (doc->err[0])
    return;
  int k = snprintf(doc->err, sizeof(doc->err), "%s:%lu: ", doc->name, line);
  if (k < 0 || (size_t)k >= sizeof(doc->err))
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(doc->err + k, sizeof(doc->err) - (size_t)k, fmt, ap);
  va_end(ap);
}

/* Path of a child: parent "a" + key "b" -> "a.b"; parent "a" + index 2 -> "a[2]". */
static char *child_path(const char *parent, const char *key, size_t index)
{
  char buf[32];
  size_t plen = strlen(parent);
  size_t klen;
  if (key) {
    klen = strlen(key);
  } else {
    snprintf(buf, sizeof(buf), "[%zu]", index);
    klen = strlen(buf);
  }
  char *p = malloc(plen + klen + 2);
  if (!p)
    return NULL;
  memcpy(p, parent, plen);
  size_t at = plen;
  if (key && plen > 0)
    p[at++] = '.';
  memcpy(p + at, key ? key : buf, klen);
  p[at + klen] = '\0';
  return p;
}

static int node_push(tb_cfg_node *parent, char *key, tb_cfg_node *child)
{
  if (parent->n == parent->cap) {
    size_t cap = parent->cap ? 2 * parent->cap : 8;
    tb_cfg_node **items = realloc(parent->items, cap * sizeof(*items));
    if (!items)
      return TB_ENOMEM;
    parent->items = items;
    if (parent->kind == TB_CFG_MAP) {
      char **keys = realloc(parent->keys, cap * sizeof(*keys));
      if (!keys)
        return TB_ENOMEM;
      parent->keys = keys;
    }
    parent->cap = cap;
  }
  if (parent->kind == TB_CFG_MAP)
    parent->keys[parent->n] = key;
  parent->items[parent->n++] = child;
  return TB_OK;
}

struct parse {
  tb_cfg_doc *doc;
  yaml_parser_t parser;
};

static int next_event(struct parse *ps, yaml_event_t *ev)
{
  if (!yaml_parser_parse(&ps->parser, ev)) {
    doc_err(ps->doc, (unsigned long)ps->parser.problem_mark.line + 1, "YAML syntax: %s",
            ps->parser.problem ? ps->parser.problem : "unknown problem");
    return TB_EPARSE;
  }
  return TB_OK;
}

static int parse_node(struct parse *ps, yaml_event_t *ev, const char *path, int depth,
                      tb_cfg_node **out);

/* Parses the entries after a MAPPING-START or SEQUENCE-START event up to its end. */
static int parse_children(struct parse *ps, tb_cfg_node *node, int depth)
{
  for (;;) {
    yaml_event_t ev;
    int ret = next_event(ps, &ev);
    if (ret < 0)
      return ret;
    if (ev.type == YAML_MAPPING_END_EVENT || ev.type == YAML_SEQUENCE_END_EVENT) {
      yaml_event_delete(&ev);
      return TB_OK;
    }
    char *key = NULL;
    char *path;
    unsigned long key_line = 0;
    if (node->kind == TB_CFG_MAP) {
      unsigned long line = (unsigned long)ev.start_mark.line + 1;
      key_line = line;
      if (ev.type != YAML_SCALAR_EVENT) {
        yaml_event_delete(&ev);
        doc_err(ps->doc, line, "%s: mapping keys must be plain scalars",
                node->path[0] ? node->path : "(root)");
        return TB_EPARSE;
      }
      key = dup_str((const char *)ev.data.scalar.value);
      yaml_event_delete(&ev);
      if (!key)
        return TB_ENOMEM;
      if (tb_cfg_find(node, key)) {
        char *kp = child_path(node->path, key, 0);
        doc_err(ps->doc, line, "%s: duplicate key", kp ? kp : key);
        free(kp);
        free(key);
        return TB_EPARSE;
      }
      path = child_path(node->path, key, 0);
      if (!path) {
        free(key);
        return TB_ENOMEM;
      }
      ret = next_event(ps, &ev);
      if (ret < 0) {
        free(path);
        free(key);
        return ret;
      }
    } else {
      path = child_path(node->path, NULL, node->n);
      if (!path) {
        yaml_event_delete(&ev);
        return TB_ENOMEM;
      }
    }
    tb_cfg_node *child = NULL;
    ret = parse_node(ps, &ev, path, depth + 1, &child);
    free(path);
    /* A nested block mapping or sequence starts on the line after its key; messages about
     * it as a whole (a missing field) read better at the key's line. */
    if (ret == TB_OK && key && child->kind != TB_CFG_SCALAR)
      child->line = key_line;
    if (ret == TB_OK)
      ret = node_push(node, key, child);
    if (ret < 0) {
      node_free(child);
      free(key);
      return ret;
    }
  }
}

/* Takes ownership of *ev (deletes it). */
static int parse_node(struct parse *ps, yaml_event_t *ev, const char *path, int depth,
                      tb_cfg_node **out)
{
  unsigned long line = (unsigned long)ev->start_mark.line + 1;
  int ret = TB_OK;
  tb_cfg_node *node = NULL;

  if (depth > MAX_DEPTH) {
    doc_err(ps->doc, line, "%s: nested deeper than %d levels", path, MAX_DEPTH);
    ret = TB_EPARSE;
    goto fail_event;
  }
  if (ev->type == YAML_ALIAS_EVENT) {
    doc_err(ps->doc, line, "%s: aliases are not supported", path[0] ? path : "(root)");
    ret = TB_EPARSE;
    goto fail_event;
  }
  node = calloc(1, sizeof(*node));
  if (!node || !(node->path = dup_str(path))) {
    ret = TB_ENOMEM;
    goto fail_node;
  }
  node->line = line;
  switch (ev->type) {
  case YAML_SCALAR_EVENT:
    node->kind = TB_CFG_SCALAR;
    node->value = dup_str((const char *)ev->data.scalar.value);
    if (!node->value) {
      ret = TB_ENOMEM;
      goto fail_node;
    }
    yaml_event_delete(ev);
    break;
  case YAML_MAPPING_START_EVENT:
  case YAML_SEQUENCE_START_EVENT:
    node->kind = ev->type == YAML_MAPPING_START_EVENT ? TB_CFG_MAP : TB_CFG_SEQ;
    yaml_event_delete(ev);
    ret = parse_children(ps, node, depth);
    if (ret < 0)
      goto fail_node_only;
    break;
  default:
    doc_err(ps->doc, line, "%s: unexpected YAML event", path);
    ret = TB_EPARSE;
    goto fail_node;
  }
  *out = node;
  return TB_OK;

fail_node:
  node_free(node);
fail_event:
  yaml_event_delete(ev);
  return ret;
fail_node_only:
  node_free(node);
  return ret;
}

static int parse_stream(struct parse *ps)
{
  yaml_event_t ev;
  int ret;
  int in_doc = 0;
  for (;;) {
    ret = next_event(ps, &ev);
    if (ret < 0)
      return ret;
    switch (ev.type) {
    case YAML_STREAM_START_EVENT: yaml_event_delete(&ev); break;
    case YAML_DOCUMENT_START_EVENT:
      if (in_doc++) {
        doc_err(ps->doc, (unsigned long)ev.start_mark.line + 1,
                "only one YAML document per file is allowed");
        yaml_event_delete(&ev);
        return TB_EPARSE;
      }
      yaml_event_delete(&ev);
      ret = next_event(ps, &ev);
      if (ret < 0)
        return ret;
      ret = parse_node(ps, &ev, "", 0, &ps->doc->root);
      if (ret < 0)
        return ret;
      break;
    case YAML_DOCUMENT_END_EVENT: yaml_event_delete(&ev); break;
    case YAML_STREAM_END_EVENT:
      yaml_event_delete(&ev);
      if (!ps->doc->root) {
        doc_err(ps->doc, 1, "empty file");
        return TB_EPARSE;
      }
      return TB_OK;
    default:
      yaml_event_delete(&ev);
      doc_err(ps->doc, 1, "unexpected YAML event");
      return TB_EPARSE;
    }
  }
}

static tb_cfg_doc *doc_new(const char *name)
{
  tb_cfg_doc *doc = calloc(1, sizeof(*doc));
  if (!doc)
    return NULL;
  doc->name = dup_str(name);
  if (!doc->name) {
    free(doc);
    return NULL;
  }
  return doc;
}

static int load(tb_cfg_doc *doc, FILE *f, const char *text, size_t len)
{
  struct parse ps = {.doc = doc};
  if (!yaml_parser_initialize(&ps.parser))
    return TB_ENOMEM;
  if (f)
    yaml_parser_set_input_file(&ps.parser, f);
  else
    yaml_parser_set_input_string(&ps.parser, (const unsigned char *)text, len);
  int ret = parse_stream(&ps);
  yaml_parser_delete(&ps.parser);
  if (ret < 0) {
    node_free(doc->root);
    doc->root = NULL;
  }
  return ret;
}

int tb_cfg_load_file(tb_cfg_doc **out, const char *path)
{
  if (!out)
    return TB_EINVAL;
  *out = NULL;
  if (!path)
    return TB_EINVAL;
  tb_cfg_doc *doc = doc_new(path);
  if (!doc)
    return TB_ENOMEM;
  *out = doc;
  FILE *f = fopen(path, "rb");
  if (!f) {
    snprintf(doc->err, sizeof(doc->err), "%s: cannot open: %s", path, strerror(errno));
    return TB_EIO;
  }
  int ret = load(doc, f, NULL, 0);
  if (ferror(f) && ret == TB_OK) {
    snprintf(doc->err, sizeof(doc->err), "%s: read error", path);
    ret = TB_EIO;
  }
  fclose(f);
  return ret;
}

int tb_cfg_load_string(tb_cfg_doc **out, const char *name, const char *text, size_t len)
{
  if (!out)
    return TB_EINVAL;
  *out = NULL;
  if (!name || !text)
    return TB_EINVAL;
  tb_cfg_doc *doc = doc_new(name);
  if (!doc)
    return TB_ENOMEM;
  *out = doc;
  return load(doc, NULL, text, len);
}

void tb_cfg_free(tb_cfg_doc **doc)
{
  if (!doc || !*doc)
    return;
  node_free((*doc)->root);
  free((*doc)->name);
  free(*doc);
  *doc = NULL;
}

const char *tb_cfg_error(const tb_cfg_doc *doc)
{
  return doc ? doc->err : "out of memory";
}

const char *tb_cfg_name(const tb_cfg_doc *doc)
{
  return doc ? doc->name : "";
}

int tb_cfg_fail(tb_cfg_doc *doc, const tb_cfg_node *node, const char *fmt, ...)
{
  if (!doc || doc->err[0])
    return TB_ERANGE;
  const char *path = node && node->path[0] ? node->path : "(root)";
  int k = snprintf(doc->err, sizeof(doc->err), "%s:%lu: %s: ", doc->name, node ? node->line : 0UL,
                   path);
  if (k < 0 || (size_t)k >= sizeof(doc->err))
    return TB_ERANGE;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(doc->err + k, sizeof(doc->err) - (size_t)k, fmt, ap);
  va_end(ap);
  return TB_ERANGE;
}

const tb_cfg_node *tb_cfg_root(const tb_cfg_doc *doc)
{
  return doc ? doc->root : NULL;
}

enum tb_cfg_kind tb_cfg_kind(const tb_cfg_node *node)
{
  return node->kind;
}

unsigned long tb_cfg_line(const tb_cfg_node *node)
{
  return node->line;
}

const char *tb_cfg_path(const tb_cfg_node *node)
{
  return node->path;
}

const char *tb_cfg_scalar(const tb_cfg_node *node)
{
  return node && node->kind == TB_CFG_SCALAR ? node->value : NULL;
}

size_t tb_cfg_len(const tb_cfg_node *node)
{
  return node && node->kind != TB_CFG_SCALAR ? node->n : 0;
}

const tb_cfg_node *tb_cfg_at(const tb_cfg_node *node, size_t i)
{
  return node && node->kind != TB_CFG_SCALAR && i < node->n ? node->items[i] : NULL;
}

const char *tb_cfg_key_at(const tb_cfg_node *node, size_t i)
{
  return node && node->kind == TB_CFG_MAP && i < node->n ? node->keys[i] : NULL;
}

const tb_cfg_node *tb_cfg_find(const tb_cfg_node *map, const char *key)
{
  if (!map || map->kind != TB_CFG_MAP || !key)
    return NULL;
  for (size_t i = 0; i < map->n; i++)
    if (strcmp(map->keys[i], key) == 0)
      return map->items[i];
  return NULL;
}

static int need_map(tb_cfg_doc *doc, const tb_cfg_node *map)
{
  if (!doc || !map)
    return TB_EINVAL;
  if (map->kind != TB_CFG_MAP) {
    tb_cfg_fail(doc, map, "expected a mapping");
    return TB_EPARSE;
  }
  return TB_OK;
}

int tb_cfg_check_keys(tb_cfg_doc *doc, const tb_cfg_node *map, const char *const *allowed)
{
  int ret = need_map(doc, map);
  if (ret < 0 || !allowed)
    return ret < 0 ? ret : TB_EINVAL;
  for (size_t i = 0; i < map->n; i++) {
    int ok = 0;
    for (const char *const *a = allowed; *a; a++)
      if (strcmp(*a, map->keys[i]) == 0)
        ok = 1;
    if (ok)
      continue;
    char list[TB_CFG_ERR_MAX / 2];
    size_t at = 0;
    list[0] = '\0';
    for (const char *const *a = allowed; *a && at < sizeof(list); a++) {
      int k = snprintf(list + at, sizeof(list) - at, "%s%s", a == allowed ? "" : ", ", *a);
      if (k < 0)
        break;
      at += (size_t)k;
    }
    /* Report at the key's own line: the value node carries it. */
    char *path = child_path(map->path, map->keys[i], 0);
    if (!doc->err[0])
      snprintf(doc->err, sizeof(doc->err), "%s:%lu: %s: unknown key (allowed: %s)", doc->name,
               map->items[i]->line, path ? path : map->keys[i], list);
    free(path);
    return TB_ERANGE;
  }
  return TB_OK;
}

static int range_msg(tb_cfg_doc *doc, const tb_cfg_node *node, const char *text, double value,
                     double min, double max)
{
  if (value < min)
    return tb_cfg_fail(doc, node, "%s is below %g (allowed %g..%g)", text, min, min, max);
  if (value > max)
    return tb_cfg_fail(doc, node, "%s is above %g (allowed %g..%g)", text, max, min, max);
  return TB_OK;
}

int tb_cfg_check_range(tb_cfg_doc *doc, const tb_cfg_node *node, double value, double min,
                       double max)
{
  if (!doc || !node)
    return TB_EINVAL;
  char text[32];
  snprintf(text, sizeof(text), "%g", value);
  if (!isfinite(value))
    return tb_cfg_fail(doc, node, "%s is not finite (allowed %g..%g)", text, min, max);
  return range_msg(doc, node, text, value, min, max);
}

static int scalar_at(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                     const tb_cfg_node **out)
{
  int ret = need_map(doc, map);
  if (ret < 0 || !key)
    return ret < 0 ? ret : TB_EINVAL;
  const tb_cfg_node *v = tb_cfg_find(map, key);
  *out = v;
  if (v && v->kind != TB_CFG_SCALAR) {
    tb_cfg_fail(doc, v, "expected a scalar");
    return TB_EPARSE;
  }
  return TB_OK;
}

static int missing(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, const char *what)
{
  char *path = child_path(map->path, key, 0);
  if (!doc->err[0])
    snprintf(doc->err, sizeof(doc->err), "%s:%lu: %s: missing (required%s%s)", doc->name, map->line,
             path ? path : key, what[0] ? ", " : "", what);
  free(path);
  return TB_ERANGE;
}

static int parse_double(tb_cfg_doc *doc, const tb_cfg_node *v, double min, double max, double *out)
{
  const char *s = v->value;
  char *end;
  errno = 0;
  double d = strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !isfinite(d))
    return tb_cfg_fail(doc, v, "'%s' is not a number (allowed %g..%g)", s, min, max);
  int ret = range_msg(doc, v, s, d, min, max);
  if (ret < 0)
    return ret;
  *out = d;
  return TB_OK;
}

int tb_cfg_get_double(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, double min,
                      double max, double *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    char what[80];
    snprintf(what, sizeof(what), "allowed %g..%g", min, max);
    return missing(doc, map, key, what);
  }
  return parse_double(doc, v, min, max, out);
}

int tb_cfg_opt_double(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, double min,
                      double max, double def, double *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    *out = def;
    return TB_OK;
  }
  return parse_double(doc, v, min, max, out);
}

static int parse_long(tb_cfg_doc *doc, const tb_cfg_node *v, long min, long max, long *out)
{
  const char *s = v->value;
  char *end;
  errno = 0;
  long l = strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE)
    return tb_cfg_fail(doc, v, "'%s' is not an integer (allowed %ld..%ld)", s, min, max);
  if (l < min)
    return tb_cfg_fail(doc, v, "%s is below %ld (allowed %ld..%ld)", s, min, min, max);
  if (l > max)
    return tb_cfg_fail(doc, v, "%s is above %ld (allowed %ld..%ld)", s, max, min, max);
  *out = l;
  return TB_OK;
}

int tb_cfg_get_long(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, long min, long max,
                    long *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    char what[80];
    snprintf(what, sizeof(what), "allowed %ld..%ld", min, max);
    return missing(doc, map, key, what);
  }
  return parse_long(doc, v, min, max, out);
}

int tb_cfg_opt_long(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, long min, long max,
                    long def, long *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    *out = def;
    return TB_OK;
  }
  return parse_long(doc, v, min, max, out);
}

int tb_cfg_opt_bool(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, int def, int *out)
{
  static const char *const yes[] = {"true", "yes", "on", NULL};
  static const char *const no[] = {"false", "no", "off", NULL};
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    *out = def;
    return TB_OK;
  }
  for (int i = 0; yes[i]; i++) {
    if (strcasecmp(v->value, yes[i]) == 0) {
      *out = 1;
      return TB_OK;
    }
    if (strcasecmp(v->value, no[i]) == 0) {
      *out = 0;
      return TB_OK;
    }
  }
  return tb_cfg_fail(doc, v, "'%s' is not a boolean (allowed true, false)", v->value);
}

static int check_string(tb_cfg_doc *doc, const tb_cfg_node *v, size_t max_len, const char **out)
{
  size_t len = strlen(v->value);
  if (len > max_len)
    return tb_cfg_fail(doc, v, "string of %zu bytes is longer than %zu", len, max_len);
  *out = v->value;
  return TB_OK;
}

int tb_cfg_get_string(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, size_t max_len,
                      const char **out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    char what[64];
    snprintf(what, sizeof(what), "a string of at most %zu bytes", max_len);
    return missing(doc, map, key, what);
  }
  return check_string(doc, v, max_len, out);
}

int tb_cfg_opt_string(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, size_t max_len,
                      const char *def, const char **out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    *out = def;
    return TB_OK;
  }
  return check_string(doc, v, max_len, out);
}

static void list_names(char *buf, size_t len, const char *const *names)
{
  size_t at = 0;
  buf[0] = '\0';
  for (const char *const *n = names; *n && at < len; n++) {
    int k = snprintf(buf + at, len - at, "%s%s", n == names ? "" : ", ", *n);
    if (k < 0)
      break;
    at += (size_t)k;
  }
}

static int match_enum(tb_cfg_doc *doc, const tb_cfg_node *v, const char *const *names, int *out)
{
  for (int i = 0; names[i]; i++) {
    if (strcmp(v->value, names[i]) == 0) {
      *out = i;
      return TB_OK;
    }
  }
  char list[TB_CFG_ERR_MAX / 2];
  list_names(list, sizeof(list), names);
  return tb_cfg_fail(doc, v, "'%s' is not one of %s", v->value, list);
}

int tb_cfg_get_enum(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                    const char *const *names, int *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out || !names)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    char list[TB_CFG_ERR_MAX / 2];
    char what[TB_CFG_ERR_MAX / 2 + 16];
    list_names(list, sizeof(list), names);
    snprintf(what, sizeof(what), "one of %s", list);
    return missing(doc, map, key, what);
  }
  return match_enum(doc, v, names, out);
}

int tb_cfg_opt_enum(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                    const char *const *names, int def, int *out)
{
  const tb_cfg_node *v;
  int ret = scalar_at(doc, map, key, &v);
  if (ret < 0 || !out || !names)
    return ret < 0 ? ret : TB_EINVAL;
  if (!v) {
    *out = def;
    return TB_OK;
  }
  return match_enum(doc, v, names, out);
}

static int get_kind(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, enum tb_cfg_kind kind,
                    int required, const tb_cfg_node **out)
{
  int ret = need_map(doc, map);
  if (ret < 0 || !key || !out)
    return ret < 0 ? ret : TB_EINVAL;
  const tb_cfg_node *v = tb_cfg_find(map, key);
  *out = NULL;
  if (!v)
    return required ? missing(doc, map, key, kind == TB_CFG_MAP ? "a mapping" : "a sequence")
                    : TB_OK;
  if (v->kind != kind) {
    tb_cfg_fail(doc, v, "expected a %s", kind == TB_CFG_MAP ? "mapping" : "sequence");
    return TB_EPARSE;
  }
  *out = v;
  return TB_OK;
}

int tb_cfg_get_map(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                   const tb_cfg_node **out)
{
  return get_kind(doc, map, key, TB_CFG_MAP, 1, out);
}

int tb_cfg_opt_map(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                   const tb_cfg_node **out)
{
  return get_kind(doc, map, key, TB_CFG_MAP, 0, out);
}

int tb_cfg_get_seq(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, size_t min_len,
                   size_t max_len, const tb_cfg_node **out)
{
  int ret = get_kind(doc, map, key, TB_CFG_SEQ, 1, out);
  if (ret < 0)
    return ret;
  size_t n = (*out)->n;
  if (n < min_len)
    return tb_cfg_fail(doc, *out, "%zu entries, fewer than %zu (allowed %zu..%zu)", n, min_len,
                       min_len, max_len);
  if (n > max_len)
    return tb_cfg_fail(doc, *out, "%zu entries, more than %zu (allowed %zu..%zu)", n, max_len,
                       min_len, max_len);
  return TB_OK;
}

const tb_cfg_node *tb_cfg_section(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  const char *const *allowed, int *ret)
{
  const tb_cfg_node *n = tb_cfg_find(map, key);
  if (n && *ret == TB_OK)
    *ret = tb_cfg_check_keys(doc, n, allowed);
  return n;
}
