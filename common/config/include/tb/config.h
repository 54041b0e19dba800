/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cfg: YAML files as a node tree with line numbers, and typed getters with ranges. */
#ifndef TB_CONFIG_H
#define TB_CONFIG_H

/*
 * A configuration file is loaded once (libyaml parses it) into a tree of mappings,
 * sequences and scalars; every node remembers its line and its path ("track.mass_kg",
 * "segments[3].length_m"). Typed getters read a value from a mapping and check it
 * against an allowed range. The first failure is kept in the document as a message of
 * the form
 *
 *   tracked-30t.yaml:14: track.upper_mass_kg: -3 is below 0 (allowed 0..20000)
 *
 * so a loader can call getters one after another, jump to its error label on the first
 * negative return and print tb_cfg_error(). Keys that a loader does not know are errors
 * too: call tb_cfg_check_keys() on each mapping with the list of allowed keys.
 *
 * Typical use:
 *
 *   tb_cfg_doc *doc;
 *   if (tb_cfg_load_file(&doc, path) < 0) { fprintf(stderr, "%s\n", tb_cfg_error(doc)); ...}
 *   const tb_cfg_node *root = tb_cfg_root(doc);
 *   static const char *const keys[] = {"mass_kg", "track", NULL};
 *   if (tb_cfg_check_keys(doc, root, keys) < 0 ||
 *       tb_cfg_get_double(doc, root, "mass_kg", 1, 200000, &mass_kg) < 0) goto fail;
 *   ...
 *   tb_cfg_free(&doc);
 *
 * Everything here allocates or may allocate (loading) or touches files: none of it is
 * meant for a control cycle. Getters do not allocate. Not thread-safe on one document.
 */

#include <stddef.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct tb_cfg_doc tb_cfg_doc;
typedef struct tb_cfg_node tb_cfg_node;

enum tb_cfg_kind { TB_CFG_SCALAR, TB_CFG_MAP, TB_CFG_SEQ };

/** Longest error message kept (longer ones are cut). */
#define TB_CFG_ERR_MAX 512

/**
 * Load and parse a YAML file (one document; anchors/aliases are rejected).
 * *out is always set (to a document holding only an error message if loading failed),
 * so tb_cfg_error(*out) can be printed; free it with tb_cfg_free() in every case, except
 * when *out is NULL (only on TB_ENOMEM with no memory even for the message).
 * Messages name the file by the path given. Allocates.
 * @return TB_OK, TB_EINVAL (NULL argument), TB_EIO (cannot read), TB_EPARSE (not YAML,
 *         duplicate key, alias, empty file) or TB_ENOMEM.
 */
TB_MUST_CHECK int tb_cfg_load_file(tb_cfg_doc **out, const char *path);

/**
 * As tb_cfg_load_file() but from memory; name is used in messages in place of a file
 * name. Allocates.
 */
TB_MUST_CHECK int tb_cfg_load_string(tb_cfg_doc **out, const char *name, const char *text,
                                     size_t len);

/** Free a document and clear *doc; NULL and *doc == NULL are accepted. */
void tb_cfg_free(tb_cfg_doc **doc);

/** The first error recorded (load or getter), "" when there was none. Never NULL. */
const char *tb_cfg_error(const tb_cfg_doc *doc);

/** The name given at load (the file path). */
const char *tb_cfg_name(const tb_cfg_doc *doc);

/**
 * Record an error at a node, formatted as "NAME:LINE: PATH: " followed by the printf
 * text, unless an error is already recorded (the first one is kept).
 * @return TB_ERANGE always, so that `return tb_cfg_fail(...)` reads naturally.
 */
int tb_cfg_fail(tb_cfg_doc *doc, const tb_cfg_node *node, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/** Root node of a loaded document (NULL if loading failed). */
const tb_cfg_node *tb_cfg_root(const tb_cfg_doc *doc);

enum tb_cfg_kind tb_cfg_kind(const tb_cfg_node *node);
/** 1-based line of the node in the file. */
unsigned long tb_cfg_line(const tb_cfg_node *node);
/** Path of the node from the root: "a.b", "a[2].c"; "" for the root. */
const char *tb_cfg_path(const tb_cfg_node *node);
/** Text of a scalar, NULL for mappings and sequences. */
const char *tb_cfg_scalar(const tb_cfg_node *node);
/** Number of entries of a mapping or sequence, 0 for scalars. */
size_t tb_cfg_len(const tb_cfg_node *node);
/** i-th value of a sequence or mapping (in file order), NULL when out of range. */
const tb_cfg_node *tb_cfg_at(const tb_cfg_node *node, size_t i);
/** i-th key of a mapping, NULL when out of range or not a mapping. */
const char *tb_cfg_key_at(const tb_cfg_node *node, size_t i);
/** Value under key in a mapping, NULL when absent or node is not a mapping. */
const tb_cfg_node *tb_cfg_find(const tb_cfg_node *map, const char *key);

/**
 * Check that map is a mapping whose keys are all in allowed (a NULL-terminated list).
 * An unknown key gives "NAME:LINE: PATH.key: unknown key (allowed: a, b, c)".
 * @return TB_OK, TB_EPARSE (not a mapping) or TB_ERANGE (unknown key).
 */
TB_MUST_CHECK int tb_cfg_check_keys(tb_cfg_doc *doc, const tb_cfg_node *map,
                                    const char *const *allowed);

/**
 * An optional sub-mapping: the value under key (NULL when absent). When present and *ret is
 * TB_OK, its keys are checked against allowed (tb_cfg_check_keys) into *ret; a failed *ret
 * is kept. For chains of optional sections without an if at every step.
 */
const tb_cfg_node *tb_cfg_section(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  const char *const *allowed, int *ret);

/*
 * Typed getters. get_* require the key; opt_* leave *out = def when the key is absent.
 * map must be a mapping. Numbers are parsed in full (strtod/strtol, no trailing text) and
 * must be finite; ranges are inclusive [min, max]. Messages:
 *   "PATH: missing (required, allowed MIN..MAX)"   at the line of the mapping
 *   "PATH: 'abc' is not a number (allowed MIN..MAX)"
 *   "PATH: -3 is below 0 (allowed 0..20000)"
 *   "PATH: 7 is above 5 (allowed 0..5)"
 *   "PATH: expected a scalar" / "expected a mapping" / "expected a sequence"
 * All return TB_OK, or TB_ERANGE / TB_EPARSE with the message recorded. No allocation.
 */
TB_MUST_CHECK int tb_cfg_get_double(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                    double min, double max, double *out);
TB_MUST_CHECK int tb_cfg_opt_double(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                    double min, double max, double def, double *out);
TB_MUST_CHECK int tb_cfg_get_long(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  long min, long max, long *out);
TB_MUST_CHECK int tb_cfg_opt_long(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  long min, long max, long def, long *out);
/** A boolean: true/false, yes/no, on/off (YAML 1.1 words, any case). */
TB_MUST_CHECK int tb_cfg_opt_bool(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key, int def,
                                  int *out);
/**
 * A string of at most max_len bytes; *out points into the document (valid until
 * tb_cfg_free). "PATH: string of N bytes is longer than MAX".
 */
TB_MUST_CHECK int tb_cfg_get_string(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                    size_t max_len, const char **out);
TB_MUST_CHECK int tb_cfg_opt_string(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                    size_t max_len, const char *def, const char **out);
/**
 * One of a NULL-terminated list of names; *out is its index.
 * "PATH: 'x' is not one of a, b, c".
 */
TB_MUST_CHECK int tb_cfg_get_enum(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  const char *const *names, int *out);
TB_MUST_CHECK int tb_cfg_opt_enum(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                  const char *const *names, int def, int *out);
/** A nested mapping (get: required; opt: *out = NULL when absent). */
TB_MUST_CHECK int tb_cfg_get_map(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                 const tb_cfg_node **out);
TB_MUST_CHECK int tb_cfg_opt_map(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                 const tb_cfg_node **out);
/**
 * A nested sequence with min_len..max_len entries.
 * "PATH: 600 entries, more than 512 (allowed 1..512)".
 */
TB_MUST_CHECK int tb_cfg_get_seq(tb_cfg_doc *doc, const tb_cfg_node *map, const char *key,
                                 size_t min_len, size_t max_len, const tb_cfg_node **out);

/**
 * Check a number that the caller has computed or read against a range and record the
 * message at node (for checks that involve several fields, e.g. inner radius <= outer).
 * @return TB_OK or TB_ERANGE.
 */
TB_MUST_CHECK int tb_cfg_check_range(tb_cfg_doc *doc, const tb_cfg_node *node, double value,
                                     double min, double max);

#ifdef __cplusplus
}
#endif
#endif
