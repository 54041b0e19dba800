/* SPDX-License-Identifier: Apache-2.0 */
/* Sequence-gap tracking of one station's samples: every cycle has seq = previous + 1. */
#include "tb/store.h"

void tb_seq_tracker_init(struct tb_seq_tracker *t, bool resume, uint64_t resume_next_seq)
{
  *t = (struct tb_seq_tracker){.next_seq = resume ? resume_next_seq : 0, .started = resume};
}

int tb_seq_tracker_update(struct tb_seq_tracker *t, uint64_t seq, uint64_t *gap_from,
                          uint64_t *gap_to)
{
  if (!t->started) {
    /* The first sample of a run opens the sequence; a run starts at seq 0, so a first
     * sample above 0 means the beginning was lost. */
    t->started = true;
    t->next_seq = 0;
  }
  if (seq == t->next_seq) {
    t->next_seq = seq + 1;
    return 0;
  }
  if (seq < t->next_seq) {
    t->duplicates++;
    return -1;
  }
  *gap_from = t->next_seq;
  *gap_to = seq - 1;
  t->gaps++;
  t->missing += seq - t->next_seq;
  t->next_seq = seq + 1;
  return 1;
}

void tb_seq_tracker_filled(struct tb_seq_tracker *t)
{
  if (t->duplicates > 0)
    t->duplicates--;
  if (t->missing > 0) /* a gap counted before a restart is not in this tracker's count */
    t->missing--;
  t->late++;
}
