/* SPDX-License-Identifier: Apache-2.0 */
/* The recorder's ingest of sample batches: run changes, resume points, gaps, late samples. */
#include <stdio.h>
#include <string.h>

#include "store_priv.h"

void tb_store_ingest_init(struct tb_store_ingest *in, tb_store *s, tb_store_event_fn on_event,
                          void *event_arg)
{
  *in = (struct tb_store_ingest){.store = s, .on_event = on_event, .event_arg = event_arg};
  for (int k = 0; k < 2; k++)
    tb_seq_tracker_init(&in->side[k].seq, false, 0);
}

static void event(const struct tb_store_ingest *in, enum tb_store_event_kind kind,
                  const tb_StationSampleBatch *b, uint64_t from, uint64_t to)
{
  if (!in->on_event)
    return;
  struct tb_store_event ev = {
      .kind = kind, .run_id = b->run_id, .side = (int)b->side, .from_seq = from, .to_seq = to};
  in->on_event(in->event_arg, &ev);
}

/* A batch of another run than the side's last: take that run up where the database has it. */
static int take_up_run(struct tb_store_ingest *in, struct tb_store_side_state *t,
                       const tb_StationSampleBatch *b)
{
  bool found = false;
  uint64_t next = 0;
  int ret = tb_store_resume_point(in->store, b->run_id, b->side, &found, &next);
  if (ret != TB_OK)
    return ret;
  snprintf(t->run_id, sizeof t->run_id, "%s", b->run_id);
  tb_seq_tracker_init(&t->seq, found, next);
  t->stored = 0;
  t->last_seq = 0;
  if (found)
    event(in, TB_STORE_EV_RESUME, b, next, next);
  return TB_OK;
}

/* Late samples are reported as runs of consecutive sequence numbers, not one by one. */
struct late_run {
  bool open;
  uint64_t from, to;
};

static void late_flush(const struct tb_store_ingest *in, const tb_StationSampleBatch *b,
                       struct late_run *l)
{
  if (l->open)
    event(in, TB_STORE_EV_LATE, b, l->from, l->to);
  l->open = false;
}

static void late_add(const struct tb_store_ingest *in, const tb_StationSampleBatch *b,
                     struct late_run *l, uint64_t seq)
{
  if (l->open && seq == l->to + 1) {
    l->to = seq;
    return;
  }
  late_flush(in, b, l);
  *l = (struct late_run){.open = true, .from = seq, .to = seq};
}

int tb_store_ingest_batch(struct tb_store_ingest *in, const tb_StationSampleBatch *b,
                          int64_t rx_realtime_ns, unsigned *inserted)
{
  if (!in || !in->store || !b || (b->samples._length > 0 && !b->samples._buffer))
    return TB_EINVAL;
  if (in->store->read_only)
    return TB_ESTATE;
  if (inserted)
    *inserted = 0;
  if ((unsigned)b->side > tb_SIDE_RIGHT) {
    in->ignored_batches++;
    event(in, TB_STORE_EV_BAD_SIDE, b, (uint64_t)(unsigned)b->side, (uint64_t)(unsigned)b->side);
    return TB_OK;
  }
  struct tb_store_side_state *t = &in->side[b->side];
  int ret = TB_OK;
  if (strcmp(t->run_id, b->run_id) != 0 && (ret = take_up_run(in, t, b)) != TB_OK)
    return ret;
  unsigned n_new = 0;
  struct late_run late = {0};
  for (uint32_t i = 0; i < b->samples._length && ret == TB_OK; i++) {
    const tb_StationSample *x = &b->samples._buffer[i];
    uint64_t from = 0, to = 0;
    int order = tb_seq_tracker_update(&t->seq, x->seq, &from, &to);
    if (order == 1) {
      late_flush(in, b, &late);
      event(in, TB_STORE_EV_GAP, b, from, to);
      ret = tb_store_add_gap(in->store, b->run_id, b->side, from, to, rx_realtime_ns);
      if (ret != TB_OK)
        break;
      in->gap_rows++;
    }
    bool added = false;
    ret = store_insert_sample(in->store, b->run_id, b->side, x, &added);
    if (ret != TB_OK)
      break;
    n_new += added ? 1u : 0u;
    if (added && order < 0) {
      /* Below the expected point and new: it came after a later one, out of order. Its gap
       * was reported; the gaps table is to list only what is missing. */
      ret = store_gap_fill(in->store, b->run_id, b->side, x->seq);
      tb_seq_tracker_filled(&t->seq);
      late_add(in, b, &late, x->seq);
    }
    if (x->seq >= t->last_seq) {
      t->last_seq = x->seq;
      t->newest_t_real_ns = x->t_real_ns;
    }
  }
  late_flush(in, b, &late);
  t->stored += n_new;
  if (inserted)
    *inserted = n_new;
  return ret;
}
