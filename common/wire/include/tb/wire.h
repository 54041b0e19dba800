/* SPDX-License-Identifier: Apache-2.0 */
/* tb_wire: conversions between the DDS wire types (idl/tb.idl) and the library structs,
 * with validation, so that the master and the stations agree field by field. */
#ifndef TB_WIRE_H
#define TB_WIRE_H

#include <stddef.h>

#include "tb.h" /* generated from idl/tb.idl */
#include "tb/error.h"
#include "tb/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Library parameters into a DDS sample. vehicle_id and calibration_id are copied
 * (truncated to the IDL bound, which tb_wire_id_check rejects beforehand).
 * No allocation; cycle-safe.
 */
void tb_wire_vehicle_to_dds(const struct tb_veh_params *p, double left_share,
                            const char *vehicle_id, const char *calibration_id,
                            tb_VehicleParams *out);

/**
 * A received DDS sample into library parameters, validated. A bad value gives TB_ERANGE
 * and msg says "vehicle_params.FIELD: value ... (allowed ...)": a station never runs on
 * invalid parameters. No allocation.
 * @param left_share set to the sample's left_share (validated 0.001..0.999)
 */
TB_MUST_CHECK int tb_wire_vehicle_from_dds(const tb_VehicleParams *in, struct tb_veh_params *p,
                                           double *left_share, char *msg, size_t len);

/**
 * Profile segments into a DDS sample whose segment buffer the caller provides
 * (TB_VEH_MAX_SEGMENTS entries). No allocation.
 */
void tb_wire_profile_to_dds(const struct tb_veh_profile *p, const char *profile_id,
                            tb_SlopeSegment *buf, tb_SlopeProfile *out);

/**
 * A received profile into a library profile, validated (tb_veh_profile_init), and
 * checked against the vehicle's contact length when contact_length_m > 0.
 * msg says "slope_profile.segments[i].FIELD: ...". No allocation.
 */
TB_MUST_CHECK int tb_wire_profile_from_dds(const tb_SlopeProfile *in, double contact_length_m,
                                           struct tb_veh_profile *p, char *msg, size_t len);

/** An id fits a 32-character IDL string and is printable ASCII without spaces. */
TB_MUST_CHECK int tb_wire_id_check(const char *id, char *msg, size_t len);

#ifdef __cplusplus
}
#endif
#endif
