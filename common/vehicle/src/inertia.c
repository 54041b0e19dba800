/* SPDX-License-Identifier: Apache-2.0 */
/* Equivalent inertia at the drive sprocket, Lv et al. 2019 eq. (7)-(34), corrected. */
#include "tb/vehicle.h"

#include <math.h>
#include <stdio.h>

#include "check.h"

double tb_veh_wheel_inertia(const struct tb_veh_wheel *w)
{
  if (w->inertia_kgm2 > 0.0)
    return w->inertia_kgm2;
  /* Annulus about its axis: J = m (R1² + R2²) / 2. The paper's eq. (29) has a minus sign
   * and its eq. (31) drops the ½; see docs/vehicle.md. */
  return 0.5 * w->mass_kg *
         (w->outer_radius_m * w->outer_radius_m + w->inner_radius_m * w->inner_radius_m);
}

static int wheel_validate(const struct tb_veh_wheel *w, const char *name, int is_drive, char *msg,
                          size_t len)
{
  char f[64];
  int ret;
#define CHECK(field, v, lo, hi)                                                                    \
  do {                                                                                             \
    snprintf(f, sizeof(f), "%s.%s", name, field);                                                  \
    ret = tb_veh_check(msg, len, f, v, lo, hi);                                                    \
    if (ret < 0)                                                                                   \
      return ret;                                                                                  \
  } while (0)
  CHECK("count", (double)w->count, 0, 64);
  CHECK("inertia_kgm2", w->inertia_kgm2, 0, 1e4);
  CHECK("mass_kg", w->mass_kg, 0, 5000);
  CHECK("outer_radius_m", w->outer_radius_m, 0, 3);
  CHECK("inner_radius_m", w->inner_radius_m, 0, w->outer_radius_m);
  CHECK("rolling_radius_m", w->rolling_radius_m, 0, 3);
  if (w->count > 0 && !is_drive) {
    double r = w->rolling_radius_m > 0.0 ? w->rolling_radius_m : w->outer_radius_m;
    /* A wheel with inertia needs a radius at which the track drives it. */
    if (tb_veh_wheel_inertia(w) > 0.0)
      CHECK("rolling_radius_m", r, 0.01, 3);
  }
#undef CHECK
  return TB_OK;
}

int tb_veh_build_validate(const struct tb_veh_build *b, char *msg, size_t len)
{
  if (!b)
    return TB_EINVAL;
  int ret;
  if ((ret = tb_veh_check(msg, len, "mass_kg", b->mass_kg, 100, 500000)) < 0 ||
      (ret = tb_veh_check(msg, len, "sprocket_radius_m", b->sprocket_radius_m, 0.05, 3)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.upper_mass_kg", b->track.upper_mass_kg, 0, 20000)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.lower_mass_kg", b->track.lower_mass_kg, 0, 20000)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.front_mass_kg", b->track.front_mass_kg, 0, 20000)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.rear_mass_kg", b->track.rear_mass_kg, 0, 20000)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.front_angle_rad", b->track.front_angle_rad, 0,
                          M_PI / 2)) < 0 ||
      (ret = tb_veh_check(msg, len, "track.rear_angle_rad", b->track.rear_angle_rad, 0, M_PI / 2)) <
          0)
    return ret;
  double track_kg = b->track.upper_mass_kg + b->track.lower_mass_kg + b->track.front_mass_kg +
                    b->track.rear_mass_kg;
  /* The hull (with the wheels) must keep some mass: m_v = m - m_t > 0. */
  if ((ret = tb_veh_check(msg, len, "track (sum of the four part masses)", track_kg, 0,
                          0.9 * b->mass_kg)) < 0)
    return ret;
  if ((ret = wheel_validate(&b->road_wheels, "road_wheels", 0, msg, len)) < 0 ||
      (ret = wheel_validate(&b->idlers, "idlers", 0, msg, len)) < 0 ||
      (ret = wheel_validate(&b->support_rollers, "support_rollers", 0, msg, len)) < 0 ||
      (ret = wheel_validate(&b->drive_wheels, "drive_wheels", 1, msg, len)) < 0)
    return ret;
  return TB_OK;
}

/* n J (R / r)²: a wheel driven by the track at radius r turns at ω_d R / r. */
static double wheel_equiv(const struct tb_veh_wheel *w, double r_sprocket, int is_drive)
{
  if (w->count == 0)
    return 0.0;
  double j = tb_veh_wheel_inertia(w);
  if (is_drive)
    return w->count * j;
  double r = w->rolling_radius_m > 0.0 ? w->rolling_radius_m : w->outer_radius_m;
  double k = r_sprocket / r;
  return w->count * j * k * k;
}

int tb_veh_equivalent_inertia(const struct tb_veh_build *b, double slip, struct tb_veh_inertia *out)
{
  if (!b || !out)
    return TB_EINVAL;
  if (tb_veh_build_validate(b, NULL, 0) < 0 || !(slip >= 0.0 && slip <= 0.99))
    return TB_ERANGE;
  const struct tb_veh_track *t = &b->track;
  double r = b->sprocket_radius_m;
  double r2 = r * r;
  double e = 1.0 - slip; /* body speed over ω_d R, eq. (9) */
  double m_t = t->upper_mass_kg + t->lower_mass_kg + t->front_mass_kg + t->rear_mass_kg;
  double m_v = b->mass_kg - m_t;

  out->body_kgm2 = m_v * r2 * e * e;                                     /* eq. (11) */
  out->track_upper_kgm2 = t->upper_mass_kg * r2 * (1.0 + e) * (1.0 + e); /* eq. (18) */
  out->track_lower_kgm2 = t->lower_mass_kg * r2 * slip * slip;           /* eq. (25) */
  out->track_front_kgm2 =
      t->front_mass_kg * r2 * (e * e + 1.0 - 2.0 * e * cos(t->front_angle_rad)); /* eq. (24) */
  out->track_rear_kgm2 =
      t->rear_mass_kg * r2 * (e * e + 1.0 - 2.0 * e * cos(t->rear_angle_rad)); /* eq. (26) */
  out->road_wheels_kgm2 = wheel_equiv(&b->road_wheels, r, 0);
  out->idlers_kgm2 = wheel_equiv(&b->idlers, r, 0);
  out->support_rollers_kgm2 = wheel_equiv(&b->support_rollers, r, 0);
  out->drive_wheels_kgm2 = wheel_equiv(&b->drive_wheels, r, 1);
  out->total_kgm2 = out->body_kgm2 + out->track_upper_kgm2 + out->track_lower_kgm2 +
                    out->track_front_kgm2 + out->track_rear_kgm2 + out->road_wheels_kgm2 +
                    out->idlers_kgm2 + out->support_rollers_kgm2 + out->drive_wheels_kgm2;
  return TB_OK;
}
