/* SPDX-License-Identifier: Apache-2.0 */
/* tb_cal_file: the calibration-table file (YAML, read with tb_config) and its writer. */
#ifndef TB_CALIB_FILE_H
#define TB_CALIB_FILE_H

/*
 * File form (deploy/calibration/NAME.yaml; written by tb-calib electrical --table-out):
 *
 *   id: cal-b2b-paper            # 1..31 printable characters, no spaces
 *   basic_inertia_kgm2: 523.96   # J_ba (eq. 48), 0..1e5
 *   points:                      # 1..64, set point strictly increasing, measured too
 *     - {setpoint_kgm2: 1523.96, measured_kgm2: 1529.2}
 *
 * Unknown keys are errors; every error says "file:line: field: value (allowed ...)".
 * Both functions allocate only inside the call (the YAML document), do I/O, and are not
 * for the control cycle.
 */

#include <stddef.h>
#include <stdio.h>

#include "tb/calib.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Read a table. @return TB_OK, TB_EINVAL (NULL), TB_EIO, TB_EPARSE, TB_ERANGE (a field out
 * of range or the points not increasing); err gets the message.
 */
TB_MUST_CHECK int tb_cal_table_load(const char *path, struct tb_cal_table *t, char *err,
                                    size_t err_len);

/** As tb_cal_table_load, from text; name stands for the file in messages. */
TB_MUST_CHECK int tb_cal_table_parse(const char *name, const char *text, size_t len,
                                     struct tb_cal_table *t, char *err, size_t err_len);

/** Write t in the file form (with %.17g numbers, so it reads back exactly).
 * @return TB_OK, TB_EINVAL (NULL, a bad table), TB_EIO. */
TB_MUST_CHECK int tb_cal_table_write(const struct tb_cal_table *t, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
