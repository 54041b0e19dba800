/* SPDX-License-Identifier: Apache-2.0 */
/* A small MCAP writer (MCAP format specification, major version 0: foxglove/mcap
 * website/docs/spec): schemas, channels, messages in zstd-compressed chunks with message
 * indexes, a metadata record, and the summary (schemas, channels, statistics, chunk and
 * metadata indexes, summary offsets) with CRC-32s. Written by hand: Debian has no MCAP C
 * library (docs/recorder.md). One thread; allocates; blocks on the disk. */
#ifndef TB_STORE_MCAP_H
#define TB_STORE_MCAP_H

#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"

struct tb_mcap;

/** Chunk size before compression at which a chunk is closed. */
#define TB_MCAP_CHUNK_BYTES (1u << 20)

/**
 * Create path and write the magic and the header (profile "" : none, library: the writer).
 * @return TB_OK, TB_EINVAL, TB_ENOMEM, TB_EIO (err says why).
 */
TB_MUST_CHECK int tb_mcap_open(struct tb_mcap **m, const char *path, const char *library, char *err,
                               size_t err_len);

/** A schema (e.g. encoding "jsonschema", data the JSON Schema); *id from 1 up. */
TB_MUST_CHECK int tb_mcap_add_schema(struct tb_mcap *m, const char *name, const char *encoding,
                                     const char *data, size_t len, uint16_t *id);

/** A channel on a topic with its message encoding (e.g. "json"); *id from 1 up. */
TB_MUST_CHECK int tb_mcap_add_channel(struct tb_mcap *m, uint16_t schema_id, const char *topic,
                                      const char *message_encoding, uint16_t *id);

/** A metadata record (name, key-value pairs keys[i] = values[i]), before the first message
 * or between chunks: it is written to the data section at once. */
TB_MUST_CHECK int tb_mcap_add_metadata(struct tb_mcap *m, const char *name, const char *const *keys,
                                       const char *const *values, size_t n);

/** One message into the open chunk (closed and compressed at TB_MCAP_CHUNK_BYTES). Times
 * in ns since the epoch of the file. */
TB_MUST_CHECK int tb_mcap_write(struct tb_mcap *m, uint16_t channel_id, uint32_t sequence,
                                uint64_t log_time_ns, uint64_t publish_time_ns, const void *data,
                                size_t len);

/** Messages written so far on a channel (0 for an unknown id). */
uint64_t tb_mcap_channel_count(const struct tb_mcap *m, uint16_t channel_id);

/**
 * Close the last chunk, write the data end, the summary, the summary offsets, the footer
 * and the magic, close the file and free *m (NULL-safe; clears it).
 * @return TB_OK, TB_EIO or TB_ENOMEM, also for an error of an earlier call (err says which).
 */
TB_MUST_CHECK int tb_mcap_close(struct tb_mcap **m, char *err, size_t err_len);

/** Close and free without finishing the file (an error path); NULL-safe, clears *m. */
void tb_mcap_abort(struct tb_mcap **m);

#endif
