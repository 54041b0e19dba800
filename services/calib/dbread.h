/* SPDX-License-Identifier: Apache-2.0 */
/* tb-calib: reads one side of a recorded run from the recorder's database. */
#ifndef TB_CALIB_DBREAD_H
#define TB_CALIB_DBREAD_H

#include <stddef.h>

/** One side of one run: time = seq / rate (station time), speed, torque meter. Heap. */
struct db_series {
  size_t n;
  double *t_s, *speed_rad_s, *torque_nm;
};

/** Read (run_id, side) ordered by seq, torque multiplied by sign. Allocates.
 * @return TB_OK, TB_EIO (database), TB_ENOENT (no samples), TB_ENOMEM; err says which. */
int db_read_series(const char *path, const char *run_id, int side, double rate_hz, double sign,
                   struct db_series *out, char *err, size_t err_len);
void db_series_free(struct db_series *s);

#endif
