/* SPDX-License-Identifier: Apache-2.0 */
/* tb_plant_bench: read a bench configuration file (deploy/benches/) into a tb_plant_cfg. */
#ifndef TB_PLANT_BENCH_H
#define TB_PLANT_BENCH_H

#include <stddef.h>

#include "tb/error.h"
#include "tb/plant.h"
#include "tb/plant_fault.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A bench file names its rig and overrides any of that rig's defaults
 * (tb_plant_cfg_default); docs/plant.md lists every key. Unknown keys are errors.
 * Faults are a list of strings in the text form of tb/plant_fault.h.
 * Messages have the form "flywheel.yaml:12: stations.left.bench.inertia_kgm2: -3 is below
 * 0.0001 (allowed 0.0001..1e+07)".
 */

/**
 * Load a bench file. faults may be NULL (a faults: list is then still checked). Allocates
 * while parsing (libyaml); not cycle-safe.
 * @param err receives "file:line: path: problem" on failure
 * @return TB_OK, TB_EINVAL (NULL argument), TB_EIO (cannot read), TB_EPARSE, TB_ERANGE,
 *         TB_ENOMEM
 */
TB_MUST_CHECK int tb_plant_bench_load(const char *path, struct tb_plant_cfg *cfg,
                                      struct tb_plant_faults *faults, char *err, size_t errlen);

/** As tb_plant_bench_load, from text; name stands for the file in messages. */
TB_MUST_CHECK int tb_plant_bench_parse(const char *name, const char *text, size_t len,
                                       struct tb_plant_cfg *cfg, struct tb_plant_faults *faults,
                                       char *err, size_t errlen);

/**
 * Load a faults file: a YAML mapping with one key, faults:, a list of text-form strings.
 * Appends to *faults. Allocates; not cycle-safe. @return as tb_plant_bench_load.
 */
TB_MUST_CHECK int tb_plant_faults_load(const char *path, struct tb_plant_faults *faults, char *err,
                                       size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
