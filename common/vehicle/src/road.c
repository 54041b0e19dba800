/* SPDX-License-Identifier: Apache-2.0 */
/* Road load at the sprocket (paper eq. 3-5, corrected) and the parameter checks. */
#include "tb/vehicle.h"

#include <math.h>
#include <string.h>

#include "check.h"

void tb_veh_params_default(struct tb_veh_params *p)
{
  memset(p, 0, sizeof(*p));
  p->road_load_model = TB_VEH_ROAD_PHYSICAL;
  p->gravity_m_s2 = 9.81;
  p->air_density_kg_m3 = 1.2258;
}

int tb_veh_params_validate(const struct tb_veh_params *p, char *msg, size_t len)
{
  if (!p)
    return TB_EINVAL;
  int ret;
  if ((ret = tb_veh_check(msg, len, "mass_kg", p->mass_kg, 100, 500000)) < 0 ||
      (ret = tb_veh_check(msg, len, "sprocket_radius_m", p->sprocket_radius_m, 0.05, 3)) < 0 ||
      (ret = tb_veh_check(msg, len, "equivalent_inertia_kgm2", p->equivalent_inertia_kgm2, 1,
                          1e6)) < 0 ||
      (ret = tb_veh_check(msg, len, "slip_ratio", p->slip_ratio, 0, 0.99)) < 0 ||
      (ret = tb_veh_check(msg, len, "road_load_model", (double)p->road_load_model, 0, 1)) < 0 ||
      (ret = tb_veh_check(msg, len, "rolling_resistance_coeff", p->rolling_resistance_coeff, 0,
                          1)) < 0 ||
      (ret = tb_veh_check(msg, len, "drag_coefficient", p->drag_coefficient, 0, 5)) < 0 ||
      (ret = tb_veh_check(msg, len, "frontal_area_m2", p->frontal_area_m2, 0, 100)) < 0 ||
      (ret = tb_veh_check(msg, len, "air_density_kg_m3", p->air_density_kg_m3, 0, 5)) < 0 ||
      (ret = tb_veh_check(msg, len, "coastdown_a_n", p->coastdown_a_n, 0, 1e6)) < 0 ||
      (ret = tb_veh_check(msg, len, "coastdown_b_n_per_m_s", p->coastdown_b_n_per_m_s, 0, 1e6)) <
          0 ||
      (ret = tb_veh_check(msg, len, "coastdown_c_n_per_m2_s2", p->coastdown_c_n_per_m2_s2, 0,
                          1e5)) < 0 ||
      (ret = tb_veh_check(msg, len, "gravity_m_s2", p->gravity_m_s2, 1, 20)) < 0 ||
      (ret = tb_veh_check(msg, len, "contact_length_m", p->contact_length_m, 0.1, 20)) < 0 ||
      (ret = tb_veh_check(msg, len, "centroid_height_m", p->centroid_height_m, 0, 5)) < 0 ||
      (ret = tb_veh_check(msg, len, "centroid_offset_m", p->centroid_offset_m,
                          -0.49 * p->contact_length_m, 0.49 * p->contact_length_m)) < 0)
    return ret;
  return TB_OK;
}

double tb_veh_air_kmh_constant(double air_density_kg_m3)
{
  /* ½ ρ v² with v = V / 3.6 (V in km/h) is V² / (2 · 3.6² / ρ). */
  return 2.0 * 3.6 * 3.6 / air_density_kg_m3;
}

static double sgn(double v)
{
  return (v > 0.0) - (v < 0.0);
}

double tb_veh_rolling_limit_nm(const struct tb_veh_params *p, double gamma_rad)
{
  double r = p->sprocket_radius_m;
  if (p->road_load_model == TB_VEH_ROAD_COASTDOWN)
    return r * p->coastdown_a_n;
  return r * p->mass_kg * p->gravity_m_s2 * p->rolling_resistance_coeff * cos(gamma_rad);
}

void tb_veh_road_load(const struct tb_veh_params *p, double gamma_rad, double speed_m_s,
                      struct tb_veh_road_load *out)
{
  double r = p->sprocket_radius_m;
  double v = speed_m_s;
  /* Slope, eq. (3) without the stray factor s: T_s = R m g sin γ. */
  out->slope_nm = r * p->mass_kg * p->gravity_m_s2 * sin(gamma_rad);
  /* Rolling, T_f = R m g f cos γ against the motion; coastdown: R A against the motion. */
  out->rolling_nm = sgn(v) * tb_veh_rolling_limit_nm(p, gamma_rad);
  if (p->road_load_model == TB_VEH_ROAD_COASTDOWN)
    out->air_nm = r * (p->coastdown_b_n_per_m_s * v + p->coastdown_c_n_per_m2_s2 * v * fabs(v));
  else /* eq. (4) in SI units: T_w = R ½ ρ C_D A v |v|. */
    out->air_nm =
        r * 0.5 * p->air_density_kg_m3 * p->drag_coefficient * p->frontal_area_m2 * v * fabs(v);
  out->total_nm = out->slope_nm + out->rolling_nm + out->air_nm;
}
