/* SPDX-License-Identifier: Apache-2.0 */
/* tb_veh_file: vehicle, slope-profile and torque-profile YAML files into tb_veh structs. */
#ifndef TB_VEHICLE_FILE_H
#define TB_VEHICLE_FILE_H

/*
 * File formats (all keys in SI units with the unit in the name; angles in degrees for
 * human input, converted to radians). See deploy/vehicles/tracked-30t.yaml and
 * deploy/profiles/ for commented examples and docs/vehicle.md for every field and range.
 * Unknown keys are errors. Every bad field gives "FILE:LINE: field: problem (allowed ..)".
 *
 * All loaders read files and allocate while parsing (tb_config); none is cycle-safe.
 * Outputs are caller-owned structs without heap pointers.
 */

#include <stddef.h>

#include "tb/error.h"
#include "tb/hull.h"
#include "tb/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TB_VEH_NAME_MAX 32 /**< as string<32> in idl/tb.idl */

/** What a vehicle file describes. */
struct tb_veh_file {
  char name[TB_VEH_NAME_MAX + 1];
  struct tb_veh_build build;     /**< components, for the inertia breakdown */
  struct tb_veh_params params;   /**< J_e computed from build at params.slip_ratio */
  double left_share;             /**< fraction carried by the left station, 0..1 */
  struct tb_veh_inertia inertia; /**< the breakdown at params.slip_ratio */
  enum tb_veh_kind model;        /**< `model:` per_side (default) or hull */
  struct tb_hull_params hull;    /**< the `hull:` section (model hull); hull.veh = params */
};

/**
 * Load a vehicle file, compute J_e, validate everything. err (len bytes) receives the
 * first problem as "FILE:LINE: field: ...".
 * @return TB_OK, TB_EINVAL (NULL), TB_EIO, TB_EPARSE, TB_ERANGE or TB_ENOMEM.
 */
TB_MUST_CHECK int tb_veh_file_load_vehicle(const char *path, struct tb_veh_file *out, char *err,
                                           size_t len);

/**
 * Load a slope profile file into p (and its name, name_len bytes, may be NULL).
 * @return as tb_veh_file_load_vehicle.
 */
TB_MUST_CHECK int tb_veh_file_load_profile(const char *path, struct tb_veh_profile *p, char *name,
                                           size_t name_len, char *err, size_t len);

#define TB_VEH_MAX_TORQUE_POINTS 4096

/** Driving torque against time, linearly interpolated, held beyond the ends. */
struct tb_veh_torque_profile {
  size_t n; /**< 1..TB_VEH_MAX_TORQUE_POINTS */
  double t_s[TB_VEH_MAX_TORQUE_POINTS];
  double torque_nm[TB_VEH_MAX_TORQUE_POINTS];
};

/**
 * Load a torque profile file ("points: [{t_s: 0, torque_nm: 5000}, ...]", times strictly
 * increasing, from 0 up).
 * @return as tb_veh_file_load_vehicle.
 */
TB_MUST_CHECK int tb_veh_file_load_torque(const char *path, struct tb_veh_torque_profile *tp,
                                          char *err, size_t len);

/** A torque profile that is the constant torque_nm. */
void tb_veh_torque_constant(struct tb_veh_torque_profile *tp, double torque_nm);

/**
 * Torque at t_s (linear between points, first/last value outside). hint (may be NULL)
 * remembers the interval: amortised O(1) for increasing t. Cycle-safe, no allocation.
 */
double tb_veh_torque_at(const struct tb_veh_torque_profile *tp, double t_s, size_t *hint);

#ifdef __cplusplus
}
#endif
#endif
