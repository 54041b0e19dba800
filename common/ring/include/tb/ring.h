/* SPDX-License-Identifier: Apache-2.0 */
/* tb_ring: a lock-free single-producer / single-consumer ring of fixed-size records. */
#ifndef TB_RING_H
#define TB_RING_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * The control thread (producer) hands records to a writer thread (consumer) through
 * this ring. Storage is the caller's; nothing allocates. One producer thread and one
 * consumer thread at a time; push and pop are wait-free and cycle-safe.
 * A push into a full ring fails and is counted in `overflows`: never silent.
 */
typedef struct tb_ring {
  unsigned char *buf;
  size_t record_size;
  size_t capacity;                    /* a power of two */
  _Alignas(64) _Atomic uint64_t head; /* written by the producer */
  _Alignas(64) _Atomic uint64_t tail; /* written by the consumer */
  _Alignas(64) _Atomic uint64_t overflows;
} tb_ring;

/**
 * Set up a ring over caller memory of capacity * record_size bytes.
 * @param capacity records, a power of two >= 2
 * @return TB_OK or TB_EINVAL. Does not allocate.
 */
TB_MUST_CHECK int tb_ring_init(tb_ring *r, void *storage, size_t capacity, size_t record_size);

/** Producer: copy one record in. @return TB_OK or TB_ENOSPC (full; counted). Cycle-safe. */
TB_MUST_CHECK int tb_ring_push(tb_ring *r, const void *record);

/** Consumer: copy one record out. @return TB_OK or TB_EAGAIN (empty). Cycle-safe. */
TB_MUST_CHECK int tb_ring_pop(tb_ring *r, void *record);

/** Consumer: pop up to max records into out (contiguous). @return the number popped. */
size_t tb_ring_pop_many(tb_ring *r, void *out, size_t max);

/** Records waiting (a snapshot; exact when called from either end). */
size_t tb_ring_count(const tb_ring *r);

/** Pushes refused because the ring was full, since init. */
uint64_t tb_ring_overflows(const tb_ring *r);

#ifdef __cplusplus
}
#endif
#endif
