/* SPDX-License-Identifier: Apache-2.0 */
/* Vehicle, slope-profile and torque-profile YAML files (tb_config) into tb_veh structs. */
#include "tb/vehicle_file.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/config.h"

#define DEG (M_PI / 180.0)

static void copy_err(char *err, size_t len, const char *msg)
{
  if (err && len > 0)
    snprintf(err, len, "%s", msg);
}

static int load_doc(const char *path, tb_cfg_doc **doc, char *err, size_t len)
{
  int ret = tb_cfg_load_file(doc, path);
  if (ret < 0) {
    copy_err(err, len, tb_cfg_error(*doc));
    tb_cfg_free(doc);
  }
  return ret;
}

static int load_wheel(tb_cfg_doc *doc, const tb_cfg_node *root, const char *key,
                      struct tb_veh_wheel *w, int is_drive)
{
  static const char *const keys[] = {
      "count",          "inertia_kgm2",     "mass_kg", "outer_radius_m",
      "inner_radius_m", "rolling_radius_m", NULL};
  const tb_cfg_node *n;
  long count = 0;
  int ret;
  memset(w, 0, sizeof(*w));
  if ((ret = tb_cfg_opt_map(doc, root, key, &n)) < 0 || !n)
    return ret;
  if ((ret = tb_cfg_check_keys(doc, n, keys)) < 0 ||
      (ret = tb_cfg_get_long(doc, n, "count", 0, 64, &count)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "inertia_kgm2", 0, 1e4, 0, &w->inertia_kgm2)) < 0)
    return ret;
  w->count = (unsigned)count;
  if (w->inertia_kgm2 > 0.0) {
    /* Given as an inertia: the track drives it at rolling_radius_m (not for drive wheels,
     * which turn at ω_d by definition). */
    if (tb_cfg_find(n, "mass_kg") || tb_cfg_find(n, "inner_radius_m"))
      return tb_cfg_fail(doc,
                         tb_cfg_find(n, "mass_kg") ? tb_cfg_find(n, "mass_kg")
                                                   : tb_cfg_find(n, "inner_radius_m"),
                         "give either inertia_kgm2 or mass_kg with radii, not both");
    if (is_drive)
      return tb_cfg_opt_double(doc, n, "rolling_radius_m", 0.01, 3, 0, &w->rolling_radius_m);
    double outer = 0;
    if ((ret = tb_cfg_opt_double(doc, n, "outer_radius_m", 0.01, 3, 0, &outer)) < 0)
      return ret;
    w->outer_radius_m = outer;
    if (outer > 0.0)
      return tb_cfg_opt_double(doc, n, "rolling_radius_m", 0.01, 3, 0, &w->rolling_radius_m);
    return tb_cfg_get_double(doc, n, "rolling_radius_m", 0.01, 3, &w->rolling_radius_m);
  }
  if ((ret = tb_cfg_get_double(doc, n, "mass_kg", 0, 5000, &w->mass_kg)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "outer_radius_m", 0.01, 3, &w->outer_radius_m)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "inner_radius_m", 0, w->outer_radius_m, 0,
                               &w->inner_radius_m)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "rolling_radius_m", 0.01, 3, 0, &w->rolling_radius_m)) < 0)
    return ret;
  return TB_OK;
}

/* `model:` and the `hull:` section (docs/vehicle.md, "The coupled hull"). */
static int load_hull(tb_cfg_doc *doc, const tb_cfg_node *root, struct tb_veh_file *out)
{
  static const char *const kinds[] = {"per_side", "hull", NULL};
  static const char *const tractions[] = {"rigid", "shear", NULL};
  static const char *const keys[] = {
      "traction",           "track_gauge_m",           "yaw_inertia_kgm2", "pitch_inertia_kgm2",
      "pitch_frequency_hz", "pitch_damping_ratio",     "adhesion_coeff",   "shear_modulus_m",
      "lateral_coeff_max",  "rolling_speed_coeff_s_m", "speed_eps_m_s",    NULL};
  struct tb_hull_params *h = &out->hull;
  const tb_cfg_node *n;
  int ret, kind = 0, traction = 1;
  double f_hz, zeta;
  tb_hull_params_default(h);
  h->veh = out->params;
  if ((ret = tb_cfg_opt_enum(doc, root, "model", kinds, 0, &kind)) < 0 ||
      (ret = tb_cfg_opt_map(doc, root, "hull", &n)) < 0)
    return ret;
  out->model = kind == 1 ? TB_VEH_HULL : TB_VEH_PER_SIDE;
  if (!n) {
    if (out->model == TB_VEH_HULL)
      return tb_cfg_fail(doc, tb_cfg_find(root, "model"), "model hull needs a hull: section");
    return TB_OK;
  }
  if ((ret = tb_cfg_check_keys(doc, n, keys)) < 0 ||
      (ret = tb_cfg_opt_enum(doc, n, "traction", tractions, 1, &traction)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "track_gauge_m", 0.5, 10, &h->track_gauge_m)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "yaw_inertia_kgm2", 1, 1e8, &h->yaw_inertia_kgm2)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "pitch_inertia_kgm2", 1, 1e8, &h->pitch_inertia_kgm2)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "pitch_frequency_hz", 0.05, 50, &f_hz)) < 0 ||
      (ret = tb_cfg_get_double(doc, n, "pitch_damping_ratio", 0, 2, &zeta)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "adhesion_coeff", 0.05, 2, 0.8, &h->adhesion_coeff)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "shear_modulus_m", 0.001, 0.5, 0.025, &h->shear_modulus_m)) <
          0 ||
      (ret = tb_cfg_get_double(doc, n, "lateral_coeff_max", 0, 2, &h->lateral_coeff_max)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "rolling_speed_coeff_s_m", 0, 0.1, 0,
                               &h->rolling_speed_coeff_s_m)) < 0 ||
      (ret = tb_cfg_opt_double(doc, n, "speed_eps_m_s", 1e-4, 1, 0.01, &h->speed_eps_m_s)) < 0)
    return ret;
  h->traction = traction == 0 ? TB_HULL_TRACTION_RIGID : TB_HULL_TRACTION_SHEAR;
  /* I_y θ'' + c θ' + k θ: ω_n = 2π f = √(k / I_y), ζ = c / (2 √(k I_y)). */
  double wn = 2.0 * M_PI * f_hz;
  h->pitch_stiffness_nm_rad = h->pitch_inertia_kgm2 * wn * wn;
  h->pitch_damping_nms_rad = 2.0 * zeta * h->pitch_inertia_kgm2 * wn;
  if (out->model == TB_VEH_HULL) {
    char msg[TB_CFG_ERR_MAX];
    if ((ret = tb_hull_params_validate(h, msg, sizeof(msg))) < 0)
      return tb_cfg_fail(doc, n, "%s", msg);
  }
  return TB_OK;
}

static int load_vehicle_doc(tb_cfg_doc *doc, struct tb_veh_file *out)
{
  static const char *const top[] = {"name",
                                    "mass_kg",
                                    "sprocket_radius_m",
                                    "slip_ratio",
                                    "left_share",
                                    "gravity_m_s2",
                                    "track",
                                    "road_wheels",
                                    "idlers",
                                    "support_rollers",
                                    "drive_wheels",
                                    "road_load",
                                    "contact",
                                    "model",
                                    "hull",
                                    NULL};
  static const char *const track_keys[] = {"upper_mass_kg",
                                           "lower_mass_kg",
                                           "front_mass_kg",
                                           "rear_mass_kg",
                                           "front_angle_deg",
                                           "rear_angle_deg",
                                           NULL};
  static const char *const load_keys[] = {"model",
                                          "rolling_resistance_coeff",
                                          "drag_coefficient",
                                          "frontal_area_m2",
                                          "air_density_kg_m3",
                                          "coastdown_a_n",
                                          "coastdown_b_n_per_m_s",
                                          "coastdown_c_n_per_m2_s2",
                                          NULL};
  static const char *const contact_keys[] = {"length_m", "centroid_height_m", "centroid_offset_m",
                                             NULL};
  static const char *const models[] = {"physical", "coastdown", NULL};
  const tb_cfg_node *root = tb_cfg_root(doc);
  const tb_cfg_node *track, *load, *contact;
  const char *name;
  struct tb_veh_build *b = &out->build;
  struct tb_veh_params *p = &out->params;
  int ret, model = 0;
  double front_deg, rear_deg;

  memset(out, 0, sizeof(*out));
  tb_veh_params_default(p);
  if ((ret = tb_cfg_check_keys(doc, root, top)) < 0 ||
      (ret = tb_cfg_get_string(doc, root, "name", TB_VEH_NAME_MAX, &name)) < 0 ||
      (ret = tb_cfg_get_double(doc, root, "mass_kg", 100, 500000, &b->mass_kg)) < 0 ||
      (ret = tb_cfg_get_double(doc, root, "sprocket_radius_m", 0.05, 3, &b->sprocket_radius_m)) <
          0 ||
      (ret = tb_cfg_opt_double(doc, root, "slip_ratio", 0, 0.99, 0, &p->slip_ratio)) < 0 ||
      (ret = tb_cfg_opt_double(doc, root, "left_share", 0, 1, 0.5, &out->left_share)) < 0 ||
      (ret = tb_cfg_opt_double(doc, root, "gravity_m_s2", 1, 20, 9.81, &p->gravity_m_s2)) < 0)
    return ret;
  snprintf(out->name, sizeof(out->name), "%s", name);

  if ((ret = tb_cfg_get_map(doc, root, "track", &track)) < 0 ||
      (ret = tb_cfg_check_keys(doc, track, track_keys)) < 0 ||
      (ret = tb_cfg_get_double(doc, track, "upper_mass_kg", 0, 20000, &b->track.upper_mass_kg)) <
          0 ||
      (ret = tb_cfg_get_double(doc, track, "lower_mass_kg", 0, 20000, &b->track.lower_mass_kg)) <
          0 ||
      (ret = tb_cfg_get_double(doc, track, "front_mass_kg", 0, 20000, &b->track.front_mass_kg)) <
          0 ||
      (ret = tb_cfg_get_double(doc, track, "rear_mass_kg", 0, 20000, &b->track.rear_mass_kg)) < 0 ||
      (ret = tb_cfg_get_double(doc, track, "front_angle_deg", 0, 90, &front_deg)) < 0 ||
      (ret = tb_cfg_get_double(doc, track, "rear_angle_deg", 0, 90, &rear_deg)) < 0)
    return ret;
  b->track.front_angle_rad = front_deg * DEG;
  b->track.rear_angle_rad = rear_deg * DEG;
  double track_kg = b->track.upper_mass_kg + b->track.lower_mass_kg + b->track.front_mass_kg +
                    b->track.rear_mass_kg;
  if (track_kg > 0.9 * b->mass_kg)
    return tb_cfg_fail(doc, track, "the four parts weigh %g kg, more than 0.9 mass_kg = %g kg",
                       track_kg, 0.9 * b->mass_kg);

  if ((ret = load_wheel(doc, root, "road_wheels", &b->road_wheels, 0)) < 0 ||
      (ret = load_wheel(doc, root, "idlers", &b->idlers, 0)) < 0 ||
      (ret = load_wheel(doc, root, "support_rollers", &b->support_rollers, 0)) < 0 ||
      (ret = load_wheel(doc, root, "drive_wheels", &b->drive_wheels, 1)) < 0)
    return ret;

  if ((ret = tb_cfg_get_map(doc, root, "road_load", &load)) < 0 ||
      (ret = tb_cfg_check_keys(doc, load, load_keys)) < 0 ||
      (ret = tb_cfg_opt_enum(doc, load, "model", models, 0, &model)) < 0)
    return ret;
  p->road_load_model = model == 1 ? TB_VEH_ROAD_COASTDOWN : TB_VEH_ROAD_PHYSICAL;
  if (p->road_load_model == TB_VEH_ROAD_PHYSICAL) {
    if ((ret = tb_cfg_get_double(doc, load, "rolling_resistance_coeff", 0, 1,
                                 &p->rolling_resistance_coeff)) < 0 ||
        (ret = tb_cfg_opt_double(doc, load, "drag_coefficient", 0, 5, 0, &p->drag_coefficient)) <
            0 ||
        (ret = tb_cfg_opt_double(doc, load, "frontal_area_m2", 0, 100, 0, &p->frontal_area_m2)) <
            0 ||
        (ret = tb_cfg_opt_double(doc, load, "air_density_kg_m3", 0, 5, 1.2258,
                                 &p->air_density_kg_m3)) < 0)
      return ret;
  } else {
    if ((ret = tb_cfg_get_double(doc, load, "coastdown_a_n", 0, 1e6, &p->coastdown_a_n)) < 0 ||
        (ret = tb_cfg_get_double(doc, load, "coastdown_b_n_per_m_s", 0, 1e6,
                                 &p->coastdown_b_n_per_m_s)) < 0 ||
        (ret = tb_cfg_get_double(doc, load, "coastdown_c_n_per_m2_s2", 0, 1e5,
                                 &p->coastdown_c_n_per_m2_s2)) < 0)
      return ret;
  }

  if ((ret = tb_cfg_get_map(doc, root, "contact", &contact)) < 0 ||
      (ret = tb_cfg_check_keys(doc, contact, contact_keys)) < 0 ||
      (ret = tb_cfg_get_double(doc, contact, "length_m", 0.1, 20, &p->contact_length_m)) < 0 ||
      (ret = tb_cfg_get_double(doc, contact, "centroid_height_m", 0, 5, &p->centroid_height_m)) <
          0 ||
      (ret = tb_cfg_opt_double(doc, contact, "centroid_offset_m", -0.49 * p->contact_length_m,
                               0.49 * p->contact_length_m, 0, &p->centroid_offset_m)) < 0)
    return ret;

  p->mass_kg = b->mass_kg;
  p->sprocket_radius_m = b->sprocket_radius_m;
  char msg[TB_CFG_ERR_MAX];
  if ((ret = tb_veh_equivalent_inertia(b, p->slip_ratio, &out->inertia)) < 0) {
    if (tb_veh_build_validate(b, msg, sizeof(msg)) < 0)
      return tb_cfg_fail(doc, root, "%s", msg);
    return tb_cfg_fail(doc, root, "cannot compute the equivalent inertia");
  }
  p->equivalent_inertia_kgm2 = out->inertia.total_kgm2;
  if ((ret = tb_veh_params_validate(p, msg, sizeof(msg))) < 0)
    return tb_cfg_fail(doc, root, "%s", msg);
  return load_hull(doc, root, out);
}

int tb_veh_file_load_vehicle(const char *path, struct tb_veh_file *out, char *err, size_t len)
{
  if (!path || !out)
    return TB_EINVAL;
  tb_cfg_doc *doc;
  int ret = load_doc(path, &doc, err, len);
  if (ret < 0)
    return ret;
  ret = load_vehicle_doc(doc, out);
  if (ret < 0)
    copy_err(err, len, tb_cfg_error(doc));
  tb_cfg_free(&doc);
  return ret;
}

static int load_profile_doc(tb_cfg_doc *doc, struct tb_veh_profile *p, char *name, size_t name_len)
{
  static const char *const top[] = {"name", "segments", NULL};
  static const char *const seg_keys[] = {"length_m", "grade_deg", "grade_rad", NULL};
  struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS]; /* 8 KiB on the stack */
  const tb_cfg_node *root = tb_cfg_root(doc);
  const tb_cfg_node *segs;
  const char *s;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, root, top)) < 0 ||
      (ret = tb_cfg_get_string(doc, root, "name", TB_VEH_NAME_MAX, &s)) < 0 ||
      (ret = tb_cfg_get_seq(doc, root, "segments", 1, TB_VEH_MAX_SEGMENTS, &segs)) < 0)
    return ret;
  if (name && name_len > 0)
    snprintf(name, name_len, "%s", s);
  size_t n = tb_cfg_len(segs);
  for (size_t i = 0; i < n; i++) {
    const tb_cfg_node *e = tb_cfg_at(segs, i);
    if ((ret = tb_cfg_check_keys(doc, e, seg_keys)) < 0 ||
        (ret = tb_cfg_get_double(doc, e, "length_m", 0.01, 1e6, &seg[i].length_m)) < 0)
      return ret;
    int has_deg = tb_cfg_find(e, "grade_deg") != NULL;
    int has_rad = tb_cfg_find(e, "grade_rad") != NULL;
    if (has_deg == has_rad)
      return tb_cfg_fail(doc, e,
                         "give exactly one of grade_deg (-60..60) or grade_rad "
                         "(-1.0472..1.0472)");
    if (has_deg) {
      double deg;
      if ((ret = tb_cfg_get_double(doc, e, "grade_deg", -60, 60, &deg)) < 0)
        return ret;
      seg[i].grade_rad = deg * DEG;
    } else if ((ret = tb_cfg_get_double(doc, e, "grade_rad", -M_PI / 3, M_PI / 3,
                                        &seg[i].grade_rad)) < 0) {
      return ret;
    }
  }
  char msg[TB_CFG_ERR_MAX];
  if ((ret = tb_veh_profile_init(p, seg, n, msg, sizeof(msg))) < 0)
    return tb_cfg_fail(doc, segs, "%s", msg);
  return TB_OK;
}

int tb_veh_file_load_profile(const char *path, struct tb_veh_profile *p, char *name,
                             size_t name_len, char *err, size_t len)
{
  if (!path || !p)
    return TB_EINVAL;
  tb_cfg_doc *doc;
  int ret = load_doc(path, &doc, err, len);
  if (ret < 0)
    return ret;
  ret = load_profile_doc(doc, p, name, name_len);
  if (ret < 0)
    copy_err(err, len, tb_cfg_error(doc));
  tb_cfg_free(&doc);
  return ret;
}

static int load_torque_doc(tb_cfg_doc *doc, struct tb_veh_torque_profile *tp)
{
  static const char *const top[] = {"name", "points", NULL};
  static const char *const pt_keys[] = {"t_s", "torque_nm", NULL};
  const tb_cfg_node *root = tb_cfg_root(doc);
  const tb_cfg_node *pts;
  const char *s;
  int ret;
  if ((ret = tb_cfg_check_keys(doc, root, top)) < 0 ||
      (ret = tb_cfg_opt_string(doc, root, "name", TB_VEH_NAME_MAX, "", &s)) < 0 ||
      (ret = tb_cfg_get_seq(doc, root, "points", 1, TB_VEH_MAX_TORQUE_POINTS, &pts)) < 0)
    return ret;
  tp->n = tb_cfg_len(pts);
  for (size_t i = 0; i < tp->n; i++) {
    const tb_cfg_node *e = tb_cfg_at(pts, i);
    /* Times strictly increase: each must be above the one before. */
    double t_min = i == 0 ? 0.0 : nextafter(tp->t_s[i - 1], INFINITY);
    if ((ret = tb_cfg_check_keys(doc, e, pt_keys)) < 0 ||
        (ret = tb_cfg_get_double(doc, e, "t_s", t_min, 1e7, &tp->t_s[i])) < 0 ||
        (ret = tb_cfg_get_double(doc, e, "torque_nm", -1e6, 1e6, &tp->torque_nm[i])) < 0)
      return ret;
  }
  return TB_OK;
}

int tb_veh_file_load_torque(const char *path, struct tb_veh_torque_profile *tp, char *err,
                            size_t len)
{
  if (!path || !tp)
    return TB_EINVAL;
  tb_cfg_doc *doc;
  int ret = load_doc(path, &doc, err, len);
  if (ret < 0)
    return ret;
  ret = load_torque_doc(doc, tp);
  if (ret < 0)
    copy_err(err, len, tb_cfg_error(doc));
  tb_cfg_free(&doc);
  return ret;
}

void tb_veh_torque_constant(struct tb_veh_torque_profile *tp, double torque_nm)
{
  tp->n = 1;
  tp->t_s[0] = 0.0;
  tp->torque_nm[0] = torque_nm;
}

double tb_veh_torque_at(const struct tb_veh_torque_profile *tp, double t_s, size_t *hint)
{
  size_t n = tp->n;
  if (n == 1 || t_s <= tp->t_s[0])
    return tp->torque_nm[0];
  if (t_s >= tp->t_s[n - 1])
    return tp->torque_nm[n - 1];
  size_t i = hint && *hint + 1 < n ? *hint : 0;
  if (tp->t_s[i] > t_s)
    i = 0;
  while (tp->t_s[i + 1] <= t_s) /* forward scan: amortised O(1) for increasing t */
    i++;
  if (hint)
    *hint = i;
  double f = (t_s - tp->t_s[i]) / (tp->t_s[i + 1] - tp->t_s[i]);
  return tp->torque_nm[i] + f * (tp->torque_nm[i + 1] - tp->torque_nm[i]);
}
