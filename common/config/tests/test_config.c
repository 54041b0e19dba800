/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_cfg: tree, lines, paths, typed getters and the exact error messages. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/config.h"

static const char text[] = "name: tracked-30t\n"            /* 1 */
                           "mass_kg: 30000\n"               /* 2 */
                           "track:\n"                       /* 3 */
                           "  upper_mass_kg: -3\n"          /* 4 */
                           "  angle_deg: 30\n"              /* 5 */
                           "segments:\n"                    /* 6 */
                           "  - {length_m: 10, grade: 1}\n" /* 7 */
                           "  - length_m: abc\n"            /* 8 */
                           "model: physical\n"              /* 9 */
                           "count: 6\n"                     /* 10 */
                           "flag: yes\n";                   /* 11 */

static tb_cfg_doc *load(const char *s)
{
  tb_cfg_doc *doc;
  int ret = tb_cfg_load_string(&doc, "v.yaml", s, strlen(s));
  assert_int_equal(ret, TB_OK);
  assert_string_equal(tb_cfg_error(doc), "");
  return doc;
}

static void test_tree_lines_paths(void **state)
{
  (void)state;
  tb_cfg_doc *doc = load(text);
  const tb_cfg_node *root = tb_cfg_root(doc);
  assert_int_equal(tb_cfg_kind(root), TB_CFG_MAP);
  assert_int_equal(tb_cfg_len(root), 7);
  assert_string_equal(tb_cfg_key_at(root, 2), "track");
  const tb_cfg_node *track = tb_cfg_find(root, "track");
  assert_non_null(track);
  const tb_cfg_node *upper = tb_cfg_find(track, "upper_mass_kg");
  assert_int_equal(tb_cfg_line(upper), 4);
  assert_string_equal(tb_cfg_path(upper), "track.upper_mass_kg");
  assert_string_equal(tb_cfg_scalar(upper), "-3");
  const tb_cfg_node *seg = tb_cfg_find(root, "segments");
  assert_int_equal(tb_cfg_kind(seg), TB_CFG_SEQ);
  assert_int_equal(tb_cfg_len(seg), 2);
  const tb_cfg_node *s1 = tb_cfg_at(seg, 1);
  assert_string_equal(tb_cfg_path(tb_cfg_find(s1, "length_m")), "segments[1].length_m");
  assert_int_equal(tb_cfg_line(tb_cfg_find(s1, "length_m")), 8);
  assert_null(tb_cfg_at(seg, 2));
  assert_null(tb_cfg_find(root, "nope"));
  tb_cfg_free(&doc);
  assert_null(doc);
  tb_cfg_free(&doc); /* second free of a cleared pointer is a no-op */
}

static void test_getters_ok(void **state)
{
  (void)state;
  tb_cfg_doc *doc = load(text);
  const tb_cfg_node *root = tb_cfg_root(doc);
  double m = 0, d = 0;
  long c = 0;
  int b = 0, e = -1;
  const char *name = NULL;
  static const char *const models[] = {"physical", "coastdown", NULL};
  assert_int_equal(tb_cfg_get_double(doc, root, "mass_kg", 1, 1e6, &m), TB_OK);
  assert_true(m == 30000.0); /* exact: a short decimal integer parses exactly */
  assert_int_equal(tb_cfg_opt_double(doc, root, "absent", 0, 1, 0.25, &d), TB_OK);
  assert_true(d == 0.25);
  assert_int_equal(tb_cfg_get_long(doc, root, "count", 0, 100, &c), TB_OK);
  assert_int_equal(c, 6);
  assert_int_equal(tb_cfg_opt_bool(doc, root, "flag", 0, &b), TB_OK);
  assert_int_equal(b, 1);
  assert_int_equal(tb_cfg_get_enum(doc, root, "model", models, &e), TB_OK);
  assert_int_equal(e, 0);
  assert_int_equal(tb_cfg_get_string(doc, root, "name", 32, &name), TB_OK);
  assert_string_equal(name, "tracked-30t");
  const tb_cfg_node *seq;
  assert_int_equal(tb_cfg_get_seq(doc, root, "segments", 1, 512, &seq), TB_OK);
  static const char *const keys[] = {"name",  "mass_kg", "track", "segments",
                                     "model", "count",   "flag",  NULL};
  assert_int_equal(tb_cfg_check_keys(doc, root, keys), TB_OK);
  assert_string_equal(tb_cfg_error(doc), "");
  tb_cfg_free(&doc);
}

/* Runs one failing getter on a fresh document and compares the whole message. */
static void expect_msg(int (*fn)(tb_cfg_doc *, const tb_cfg_node *), const char *want)
{
  tb_cfg_doc *doc = load(text);
  assert_true(fn(doc, tb_cfg_root(doc)) < 0);
  assert_string_equal(tb_cfg_error(doc), want);
  tb_cfg_free(&doc);
}

static int below(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  double v;
  const tb_cfg_node *track;
  int ret = tb_cfg_get_map(doc, root, "track", &track);
  if (ret < 0)
    return ret;
  return tb_cfg_get_double(doc, track, "upper_mass_kg", 0, 20000, &v);
}

static int above(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  double v;
  return tb_cfg_get_double(doc, root, "mass_kg", 1, 20000, &v);
}

static int not_number(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  double v;
  const tb_cfg_node *seq = tb_cfg_find(root, "segments");
  return tb_cfg_get_double(doc, tb_cfg_at(seq, 1), "length_m", 0.001, 1e5, &v);
}

static int missing_key(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  double v;
  return tb_cfg_get_double(doc, tb_cfg_find(root, "track"), "lower_mass_kg", 0, 20000, &v);
}

static int unknown_key(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  static const char *const keys[] = {"length_m", "grade_deg", NULL};
  return tb_cfg_check_keys(doc, tb_cfg_at(tb_cfg_find(root, "segments"), 0), keys);
}

static int bad_enum(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  static const char *const names[] = {"a", "b", NULL};
  int e;
  return tb_cfg_get_enum(doc, root, "model", names, &e);
}

static int not_map(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  const tb_cfg_node *m;
  return tb_cfg_get_map(doc, root, "mass_kg", &m);
}

static int long_range(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  long c;
  return tb_cfg_get_long(doc, root, "count", 8, 16, &c);
}

static int seq_too_long(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  const tb_cfg_node *s;
  return tb_cfg_get_seq(doc, root, "segments", 1, 1, &s);
}

static int string_long(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  const char *s;
  return tb_cfg_get_string(doc, root, "name", 4, &s);
}

static int first_error_kept(tb_cfg_doc *doc, const tb_cfg_node *root)
{
  int r1 = above(doc, root);
  int r2 = below(doc, root);
  return r1 < 0 && r2 < 0 ? -1 : 0;
}

static void test_error_messages(void **state)
{
  (void)state;
  expect_msg(below, "v.yaml:4: track.upper_mass_kg: -3 is below 0 (allowed 0..20000)");
  expect_msg(above, "v.yaml:2: mass_kg: 30000 is above 20000 (allowed 1..20000)");
  expect_msg(not_number,
             "v.yaml:8: segments[1].length_m: 'abc' is not a number (allowed 0.001..100000)");
  expect_msg(missing_key, "v.yaml:3: track.lower_mass_kg: missing (required, allowed 0..20000)");
  expect_msg(unknown_key,
             "v.yaml:7: segments[0].grade: unknown key (allowed: length_m, grade_deg)");
  expect_msg(bad_enum, "v.yaml:9: model: 'physical' is not one of a, b");
  expect_msg(not_map, "v.yaml:2: mass_kg: expected a mapping");
  expect_msg(long_range, "v.yaml:10: count: 6 is below 8 (allowed 8..16)");
  expect_msg(seq_too_long, "v.yaml:6: segments: 2 entries, more than 1 (allowed 1..1)");
  expect_msg(string_long, "v.yaml:1: name: string of 11 bytes is longer than 4");
  expect_msg(first_error_kept, "v.yaml:2: mass_kg: 30000 is above 20000 (allowed 1..20000)");
}

static void expect_load_fail(const char *s, int code, const char *want)
{
  tb_cfg_doc *doc;
  assert_int_equal(tb_cfg_load_string(&doc, "bad.yaml", s, strlen(s)), code);
  assert_non_null(doc);
  assert_null(tb_cfg_root(doc));
  assert_string_equal(tb_cfg_error(doc), want);
  tb_cfg_free(&doc);
}

static void test_load_errors(void **state)
{
  (void)state;
  expect_load_fail("a: 1\na: 2\n", TB_EPARSE, "bad.yaml:2: a: duplicate key");
  expect_load_fail("a: &x 1\nb: *x\n", TB_EPARSE, "bad.yaml:2: b: aliases are not supported");
  expect_load_fail("", TB_EPARSE, "bad.yaml:1: empty file");
  expect_load_fail("a: 1\n---\nb: 2\n", TB_EPARSE,
                   "bad.yaml:2: only one YAML document per file is allowed");
  /* Syntax errors carry libyaml's own text; check the prefix only. */
  tb_cfg_doc *doc;
  const char *bad = "a: [1, 2\nb: 3\n";
  assert_int_equal(tb_cfg_load_string(&doc, "bad.yaml", bad, strlen(bad)), TB_EPARSE);
  assert_true(strncmp(tb_cfg_error(doc), "bad.yaml:", 9) == 0);
  assert_non_null(strstr(tb_cfg_error(doc), "YAML syntax"));
  tb_cfg_free(&doc);

  assert_int_equal(tb_cfg_load_file(&doc, "/nonexistent/x.yaml"), TB_EIO);
  assert_string_equal(tb_cfg_error(doc),
                      "/nonexistent/x.yaml: cannot open: No such file or directory");
  tb_cfg_free(&doc);
  assert_int_equal(tb_cfg_load_file(NULL, "x"), TB_EINVAL);
}

/* Optional sections: absent is NULL with ret untouched; present has its keys checked; a
 * failure already in ret is kept (and the section still found). */
static void test_sections(void **state)
{
  (void)state;
  const char *s = "a:\n  x: 1\nb:\n  y: 2\n";
  tb_cfg_doc *doc = NULL;
  assert_int_equal(tb_cfg_load_string(&doc, "s.yaml", s, strlen(s)), TB_OK);
  static const char *const xs[] = {"x", NULL};
  int ret = TB_OK;
  assert_null(tb_cfg_section(doc, tb_cfg_root(doc), "c", xs, &ret));
  assert_int_equal(ret, TB_OK);
  assert_non_null(tb_cfg_section(doc, tb_cfg_root(doc), "a", xs, &ret));
  assert_int_equal(ret, TB_OK);
  assert_non_null(tb_cfg_section(doc, tb_cfg_root(doc), "b", xs, &ret));
  assert_int_equal(ret, TB_ERANGE);
  assert_non_null(strstr(tb_cfg_error(doc), "s.yaml:4: b.y: unknown key"));
  ret = TB_EPARSE;
  assert_non_null(tb_cfg_section(doc, tb_cfg_root(doc), "a", xs, &ret));
  assert_int_equal(ret, TB_EPARSE);
  tb_cfg_free(&doc);
}

static void test_load_file(void **state)
{
  (void)state;
  char path[] = "/tmp/test_config_XXXXXX.yaml";
  int fd = mkstemps(path, 5);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  fputs("# comment\nx:\n  y: 2.5\n", f);
  fclose(f);
  tb_cfg_doc *doc;
  assert_int_equal(tb_cfg_load_file(&doc, path), TB_OK);
  double y = 0;
  const tb_cfg_node *x;
  assert_int_equal(tb_cfg_get_map(doc, tb_cfg_root(doc), "x", &x), TB_OK);
  assert_int_equal(tb_cfg_get_double(doc, x, "y", 0, 3, &y), TB_OK);
  assert_true(y == 2.5);
  assert_int_equal(tb_cfg_line(tb_cfg_find(x, "y")), 3);
  assert_int_equal(tb_cfg_check_range(doc, x, 4.0, 0, 3), TB_ERANGE);
  char want[128];
  snprintf(want, sizeof(want), "%s:2: x: 4 is above 3 (allowed 0..3)", path);
  assert_string_equal(tb_cfg_error(doc), want);
  tb_cfg_free(&doc);
  remove(path);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_tree_lines_paths), cmocka_unit_test(test_getters_ok),
      cmocka_unit_test(test_error_messages),   cmocka_unit_test(test_load_errors),
      cmocka_unit_test(test_load_file),        cmocka_unit_test(test_sections),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
