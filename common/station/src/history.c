/* SPDX-License-Identifier: Apache-2.0 */
/* The station's durable sample history against the recorder's acknowledgement. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "tb/station_history.h"

int tb_sth_init(struct tb_sth *h, struct tb_sth_batch *ring, uint32_t depth)
{
  if (!h || !ring || depth == 0)
    return TB_EINVAL;
  memset(h, 0, sizeof *h);
  h->ring = ring;
  h->depth = depth;
  return TB_OK;
}

void tb_sth_written(struct tb_sth *h, const char *run_id, uint64_t first_seq, uint32_t n)
{
  if (!h || !run_id || n == 0)
    return;
  if (h->written == 0 || strncmp(h->run_id, run_id, TB_STH_ID_MAX) != 0) {
    snprintf(h->run_id, sizeof h->run_id, "%s", run_id);
    h->run_gen++;
    h->run_batches = h->run_samples = 0;
  }
  h->ring[h->written % h->depth] =
      (struct tb_sth_batch){.run_gen = h->run_gen, .n = n, .first_seq = first_seq};
  h->written++;
  h->run_batches++;
  h->run_samples += n;
}

uint64_t tb_sth_first_seq(const struct tb_sth *h)
{
  if (!h || h->written <= h->depth)
    return 0; /* nothing has left it yet */
  /* the oldest batch held is the depth-th from the newest */
  const struct tb_sth_batch *oldest = &h->ring[h->written % h->depth];
  return oldest->run_gen == h->run_gen ? oldest->first_seq : 0;
}

uint64_t tb_sth_capacity(const struct tb_sth *h)
{
  if (!h || h->run_batches == 0)
    return 0;
  return (uint64_t)h->depth * h->run_samples / h->run_batches;
}

int tb_sth_record_lost(const struct tb_sth *h, const struct tb_sth_ack *ack, char *why, size_t len)
{
  if (!h || !ack || !ack->matched || h->run_batches == 0)
    return 0;
  if (ack->reported && ack->gaps > 0) {
    snprintf(why, len, "recorder %.32s: %" PRIu64 " samples missing in %" PRIu64 " gaps",
             ack->recorder, ack->missing, ack->gaps);
    return 1;
  }
  uint64_t first = tb_sth_first_seq(h), acked = ack->reported ? ack->committed_until : 0;
  if (first > acked) {
    snprintf(why, len, "seq %" PRIu64 "..%" PRIu64 " left the history uncommitted (recorder %.32s)",
             acked, first - 1, ack->recorder[0] ? ack->recorder : "?");
    return 1;
  }
  return 0;
}
