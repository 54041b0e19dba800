/* SPDX-License-Identifier: Apache-2.0 */
/* Field-by-field conversion of vehicle parameters and slope profiles to and from DDS. */
#include "tb/wire.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void copy_id(char *dst, size_t cap, const char *src)
{
  snprintf(dst, cap, "%s", src ? src : "");
}

void tb_wire_vehicle_to_dds(const struct tb_veh_params *p, double left_share,
                            const char *vehicle_id, const char *calibration_id,
                            tb_VehicleParams *out)
{
  memset(out, 0, sizeof *out);
  copy_id(out->vehicle_id, sizeof out->vehicle_id, vehicle_id);
  copy_id(out->calibration_id, sizeof out->calibration_id, calibration_id);
  out->mass_kg = p->mass_kg;
  out->sprocket_radius_m = p->sprocket_radius_m;
  out->equivalent_inertia_kgm2 = p->equivalent_inertia_kgm2;
  out->slip_ratio = p->slip_ratio;
  out->left_share = left_share;
  out->road_load_model =
      p->road_load_model == TB_VEH_ROAD_COASTDOWN ? tb_ROAD_LOAD_COASTDOWN : tb_ROAD_LOAD_PHYSICAL;
  out->rolling_resistance_coeff = p->rolling_resistance_coeff;
  out->drag_coefficient = p->drag_coefficient;
  out->frontal_area_m2 = p->frontal_area_m2;
  out->air_density_kg_m3 = p->air_density_kg_m3;
  out->coastdown_a_n = p->coastdown_a_n;
  out->coastdown_b_n_per_m_s = p->coastdown_b_n_per_m_s;
  out->coastdown_c_n_per_m2_s2 = p->coastdown_c_n_per_m2_s2;
  out->gravity_m_s2 = p->gravity_m_s2;
  out->contact_length_m = p->contact_length_m;
  out->centroid_height_m = p->centroid_height_m;
  out->centroid_offset_m = p->centroid_offset_m;
}

int tb_wire_vehicle_from_dds(const tb_VehicleParams *in, struct tb_veh_params *p,
                             double *left_share, char *msg, size_t len)
{
  if (!in || !p || !left_share)
    return TB_EINVAL;
  if (!(in->left_share >= 0.001 && in->left_share <= 0.999)) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.left_share: %g is outside 0.001..0.999", in->left_share);
    return TB_ERANGE;
  }
  if (in->road_load_model != tb_ROAD_LOAD_PHYSICAL &&
      in->road_load_model != tb_ROAD_LOAD_COASTDOWN) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.road_load_model: %d is not 0 (physical) or 1 (coastdown)",
               (int)in->road_load_model);
    return TB_ERANGE;
  }
  struct tb_veh_params q = {
      .mass_kg = in->mass_kg,
      .sprocket_radius_m = in->sprocket_radius_m,
      .equivalent_inertia_kgm2 = in->equivalent_inertia_kgm2,
      .slip_ratio = in->slip_ratio,
      .road_load_model = in->road_load_model == tb_ROAD_LOAD_COASTDOWN ? TB_VEH_ROAD_COASTDOWN
                                                                       : TB_VEH_ROAD_PHYSICAL,
      .rolling_resistance_coeff = in->rolling_resistance_coeff,
      .drag_coefficient = in->drag_coefficient,
      .frontal_area_m2 = in->frontal_area_m2,
      .air_density_kg_m3 = in->air_density_kg_m3,
      .coastdown_a_n = in->coastdown_a_n,
      .coastdown_b_n_per_m_s = in->coastdown_b_n_per_m_s,
      .coastdown_c_n_per_m2_s2 = in->coastdown_c_n_per_m2_s2,
      .gravity_m_s2 = in->gravity_m_s2,
      .contact_length_m = in->contact_length_m,
      .centroid_height_m = in->centroid_height_m,
      .centroid_offset_m = in->centroid_offset_m,
  };
  char why[200] = "";
  int ret = tb_veh_params_validate(&q, why, sizeof why);
  if (ret != TB_OK) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.%s", why);
    return ret;
  }
  *p = q;
  *left_share = in->left_share;
  return TB_OK;
}

void tb_wire_profile_to_dds(const struct tb_veh_profile *p, const char *profile_id,
                            tb_SlopeSegment *buf, tb_SlopeProfile *out)
{
  memset(out, 0, sizeof *out);
  copy_id(out->profile_id, sizeof out->profile_id, profile_id);
  for (size_t i = 0; i < p->n; i++)
    buf[i] = (tb_SlopeSegment){.length_m = p->seg[i].length_m, .grade_rad = p->seg[i].grade_rad};
  out->segments._buffer = buf;
  out->segments._length = out->segments._maximum = (uint32_t)p->n;
  out->segments._release = false;
}

int tb_wire_profile_from_dds(const tb_SlopeProfile *in, double contact_length_m,
                             struct tb_veh_profile *p, char *msg, size_t len)
{
  if (!in || !p)
    return TB_EINVAL;
  size_t n = in->segments._length;
  if (n < 1 || n > TB_VEH_MAX_SEGMENTS || !in->segments._buffer) {
    if (msg && len)
      snprintf(msg, len, "slope_profile.segments: %zu segments (allowed 1..%d)", n,
               TB_VEH_MAX_SEGMENTS);
    return TB_ERANGE;
  }
  /* Copy through the library's own segment type; the layouts need not match. */
  static _Thread_local struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS];
  for (size_t i = 0; i < n; i++)
    seg[i] = (struct tb_veh_segment){.length_m = in->segments._buffer[i].length_m,
                                     .grade_rad = in->segments._buffer[i].grade_rad};
  char why[200] = "";
  int ret = tb_veh_profile_init(p, seg, n, why, sizeof why);
  if (ret == TB_OK && contact_length_m > 0.0)
    ret = tb_veh_profile_check(p, contact_length_m, why, sizeof why);
  if (ret != TB_OK && msg && len)
    snprintf(msg, len, "slope_profile.%s", why);
  return ret;
}

int tb_wire_id_check(const char *id, char *msg, size_t len)
{
  size_t n = id ? strlen(id) : 0;
  const char *bad = NULL;
  if (n == 0)
    bad = "is empty";
  else if (n > 32)
    bad = "is longer than 32 characters";
  for (size_t i = 0; !bad && i < n; i++)
    if (id[i] <= ' ' || id[i] > '~')
      bad = "has a space or a non-printable character";
  if (bad && msg && len)
    snprintf(msg, len, "id '%s' %s", id ? id : "", bad);
  return bad ? TB_ERANGE : TB_OK;
}
