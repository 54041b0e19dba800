/* SPDX-License-Identifier: Apache-2.0 */
/* Lock-free SPSC ring: head and tail only grow; acquire/release pairs order the copies. */
#include "tb/ring.h"

#include <string.h>

int tb_ring_init(tb_ring *r, void *storage, size_t capacity, size_t record_size)
{
  if (!r || !storage || record_size == 0 || capacity < 2 || (capacity & (capacity - 1)) != 0)
    return TB_EINVAL;
  r->buf = storage;
  r->record_size = record_size;
  r->capacity = capacity;
  atomic_init(&r->head, 0);
  atomic_init(&r->tail, 0);
  atomic_init(&r->overflows, 0);
  return TB_OK;
}

int tb_ring_push(tb_ring *r, const void *record)
{
  uint64_t head = atomic_load_explicit(&r->head, memory_order_relaxed);
  uint64_t tail = atomic_load_explicit(&r->tail, memory_order_acquire);
  if (head - tail >= r->capacity) {
    atomic_fetch_add_explicit(&r->overflows, 1, memory_order_relaxed);
    return TB_ENOSPC;
  }
  size_t slot = (size_t)(head & (r->capacity - 1));
  memcpy(r->buf + slot * r->record_size, record, r->record_size);
  atomic_store_explicit(&r->head, head + 1, memory_order_release);
  return TB_OK;
}

int tb_ring_pop(tb_ring *r, void *record)
{
  return tb_ring_pop_many(r, record, 1) == 1 ? TB_OK : TB_EAGAIN;
}

size_t tb_ring_pop_many(tb_ring *r, void *out, size_t max)
{
  uint64_t tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
  uint64_t head = atomic_load_explicit(&r->head, memory_order_acquire);
  size_t n = (size_t)(head - tail);
  if (n > max)
    n = max;
  unsigned char *dst = out;
  for (size_t i = 0; i < n; i++) {
    size_t slot = (size_t)((tail + i) & (r->capacity - 1));
    memcpy(dst + i * r->record_size, r->buf + slot * r->record_size, r->record_size);
  }
  atomic_store_explicit(&r->tail, tail + n, memory_order_release);
  return n;
}

size_t tb_ring_count(const tb_ring *r)
{
  uint64_t tail = atomic_load_explicit(&((tb_ring *)r)->tail, memory_order_acquire);
  uint64_t head = atomic_load_explicit(&((tb_ring *)r)->head, memory_order_acquire);
  return (size_t)(head - tail);
}

uint64_t tb_ring_overflows(const tb_ring *r)
{
  return atomic_load_explicit(&((tb_ring *)r)->overflows, memory_order_relaxed);
}
