/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cal_file: reads and writes the calibration-table YAML file through tb_config. */
#include "tb/calib_file.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "tb/config.h"

static int parse_doc(tb_cfg_doc *doc, struct tb_cal_table *t)
{
  static const char *const keys[] = {"id", "basic_inertia_kgm2", "points", NULL};
  static const char *const pkeys[] = {"setpoint_kgm2", "measured_kgm2", NULL};
  const tb_cfg_node *root = tb_cfg_root(doc), *pts = NULL;
  const char *id = NULL;
  double jba = 0.0;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, root, keys)) < 0 ||
      (ret = tb_cfg_get_string(doc, root, "id", sizeof t->id - 1, &id)) < 0)
    return ret;
  if (id[0] == '\0')
    return tb_cfg_fail(doc, tb_cfg_find(root, "id"),
                       "'' is empty (allowed 1..31 printable "
                       "characters, no spaces)");
  for (const char *c = id; *c; c++)
    if (!isgraph((unsigned char)*c))
      return tb_cfg_fail(doc, tb_cfg_find(root, "id"),
                         "'%s' has a space or control character (allowed 1..31 printable "
                         "characters, no spaces)",
                         id);
  if ((ret = tb_cfg_get_double(doc, root, "basic_inertia_kgm2", 0.0, 1e5, &jba)) < 0 ||
      (ret = tb_cfg_get_seq(doc, root, "points", 1, TB_CAL_TABLE_MAX, &pts)) < 0)
    return ret;
  tb_cal_table_init(t, id, jba);
  for (size_t i = 0; i < tb_cfg_len(pts); i++) {
    const tb_cfg_node *p = tb_cfg_at(pts, i);
    double sp = 0.0, me = 0.0;
    if ((ret = tb_cfg_check_keys(doc, p, pkeys)) < 0 ||
        (ret = tb_cfg_get_double(doc, p, "setpoint_kgm2", 1.0, 1e6, &sp)) < 0 ||
        (ret = tb_cfg_get_double(doc, p, "measured_kgm2", 1.0, 1e6, &me)) < 0)
      return ret;
    if (sp <= jba)
      return tb_cfg_fail(doc, tb_cfg_find(p, "setpoint_kgm2"),
                         "%g is not above basic_inertia_kgm2 %g (the electrical part J_a = "
                         "J_s - J_ba must be positive)",
                         sp, jba);
    if (i > 0 && !(sp > t->pt[i - 1].setpoint_kgm2))
      return tb_cfg_fail(doc, tb_cfg_find(p, "setpoint_kgm2"),
                         "%g is not above the previous point's %g (allowed: increasing)", sp,
                         t->pt[i - 1].setpoint_kgm2);
    if (i > 0 && !(me > t->pt[i - 1].measured_kgm2))
      return tb_cfg_fail(doc, tb_cfg_find(p, "measured_kgm2"),
                         "%g is not above the previous point's %g (allowed: increasing, so "
                         "the correction is unique)",
                         me, t->pt[i - 1].measured_kgm2);
    t->pt[i] = (struct tb_cal_point){sp, me};
    t->n = i + 1;
  }
  return TB_OK;
}

static int finish(tb_cfg_doc *doc, int ret, struct tb_cal_table *t, char *err, size_t err_len)
{
  if (ret == TB_OK && tb_cal_table_check(t) != TB_OK)
    ret = TB_EINVAL;
  if (ret != TB_OK && err && err_len)
    snprintf(err, err_len, "%s",
             doc && tb_cfg_error(doc)[0] ? tb_cfg_error(doc) : tb_strerror(ret));
  tb_cfg_free(&doc);
  return ret;
}

int tb_cal_table_load(const char *path, struct tb_cal_table *t, char *err, size_t err_len)
{
  if (!path || !t)
    return TB_EINVAL;
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret == TB_OK)
    ret = parse_doc(doc, t);
  return finish(doc, ret, t, err, err_len);
}

int tb_cal_table_parse(const char *name, const char *text, size_t len, struct tb_cal_table *t,
                       char *err, size_t err_len)
{
  if (!name || !text || !t)
    return TB_EINVAL;
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_string(&doc, name, text, len);
  if (ret == TB_OK)
    ret = parse_doc(doc, t);
  return finish(doc, ret, t, err, err_len);
}

int tb_cal_table_write(const struct tb_cal_table *t, FILE *out)
{
  if (!t || !out || tb_cal_table_check(t) != TB_OK || t->n == 0)
    return TB_EINVAL;
  int bad = fprintf(out,
                    "# SPDX-License-Identifier: Apache-2.0\n"
                    "# Electrical-inertia calibration table (tb-calib electrical; docs/"
                    "calibration.md).\n"
                    "id: %s\nbasic_inertia_kgm2: %.17g\npoints:\n",
                    t->id, t->basic_inertia_kgm2) < 0;
  for (size_t i = 0; i < t->n && !bad; i++) {
    double dev = 0.0;
    bad =
        tb_cal_table_deviation(t, i, &dev) != TB_OK ||
        fprintf(out, "  - {setpoint_kgm2: %.17g, measured_kgm2: %.17g}  # J_a deviation %+.3f %%\n",
                t->pt[i].setpoint_kgm2, t->pt[i].measured_kgm2, 100.0 * dev) < 0;
  }
  return bad || fflush(out) != 0 ? TB_EIO : TB_OK;
}
