/* SPDX-License-Identifier: Apache-2.0 */
/* tb-master's lock-step pacing (tb/scenario_pace.h, docs/lockstep.md). */
#include "tb/scenario_pace.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The switch from the wall clock: station time goes on from the wall clock's reading. */
static void activate(struct tb_scn_pace *p, int64_t wall_ns, int ahead)
{
  uint64_t c = p->side[0].cycle > p->side[1].cycle ? p->side[0].cycle : p->side[1].cycle;
  p->offset_ns = wall_ns - (int64_t)c * p->period_ns;
  p->active = 1;
  p->last_cycle = c;
  p->granted = ahead ? c + p->grant_cycles : c;
  p->need_grant = ahead || p->side[0].cycle != p->side[1].cycle;
  p->last_sync_wall = wall_ns;
}

int tb_scn_pace_init(struct tb_scn_pace *p, double rate_hz, double grant_s)
{
  if (!p || !(rate_hz >= 1 && rate_hz <= 100000) || !(grant_s > 0 && grant_s <= 3600))
    return TB_EINVAL;
  memset(p, 0, sizeof *p);
  p->period_ns = (int64_t)llround(1e9 / rate_hz);
  p->grant_cycles = (uint64_t)llround(grant_s * rate_hz);
  if (p->grant_cycles < 1)
    p->grant_cycles = 1;
  return TB_OK;
}

void tb_scn_pace_status(struct tb_scn_pace *p, int side, const struct tb_scn_pace_side *s,
                        int64_t wall_ns)
{
  if (!p || !s || side < 0 || side > 1)
    return;
  p->side[side] = *s;
  p->side[side].seen = 1;
  if (p->active || p->ended || !p->side[0].paced || !p->side[1].paced)
    return;
  if (!p->both_paced) {
    p->both_paced = 1;
    p->paced_since_ns = wall_ns;
  }
  /* Pacing begins once both hold, whichever status came first (both hold at their first SYNC
   * cycle until a master grants: the start is the same on any machine). Held at different
   * cycles (two rigs), the earlier is granted up to the later. */
  if (p->side[0].held && p->side[1].held)
    activate(p, wall_ns, 0);
}

void tb_scn_pace_poll(struct tb_scn_pace *p, int64_t wall_ns)
{
  /* Both paced but not both holding for so long: they run freely (an earlier master left
   * them so); grant a grant's length ahead of the later one, where both will hold. */
  if (p && !p->active && !p->ended && p->side[0].paced && p->side[1].paced && p->both_paced &&
      wall_ns - p->paced_since_ns > TB_SCN_PACE_HOLD_WAIT_NS)
    activate(p, wall_ns, 1);
}

int tb_scn_pace_waiting(const struct tb_scn_pace *p)
{
  return p && !p->active && !p->ended && p->side[0].seen && p->side[1].seen && p->side[0].paced &&
         p->side[1].paced;
}

void tb_scn_pace_run(struct tb_scn_pace *p, const char *run_id)
{
  if (p && run_id)
    snprintf(p->own_run, sizeof p->own_run, "%s", run_id);
}

void tb_scn_pace_sample(struct tb_scn_pace *p, int side, const char *run_id, uint64_t seq)
{
  if (!p || !run_id || side < 0 || side > 1)
    return;
  if (strcmp(p->rx[side].run_id, run_id) != 0) {
    snprintf(p->rx[side].run_id, sizeof p->rx[side].run_id, "%s", run_id);
    p->rx[side].next = 0;
  }
  if (seq + 1 > p->rx[side].next)
    p->rx[side].next = seq + 1;
}

int tb_scn_pace_ready(const struct tb_scn_pace *p, uint64_t *cycle)
{
  if (!p || !p->active)
    return 0;
  const struct tb_scn_pace_side *a = &p->side[0], *b = &p->side[1];
  if (!a->held || !b->held || a->cycle < p->granted || b->cycle < p->granted)
    return 0;
  for (int k = 0; k < 2; k++) {
    const struct tb_scn_pace_side *s = &p->side[k];
    if (s->run_samples > 0 && p->own_run[0] && strcmp(s->run_id, p->own_run) == 0 &&
        (strcmp(s->run_id, p->rx[k].run_id) != 0 || p->rx[k].next < s->run_samples))
      return 0; /* samples still on their way */
  }
  if (cycle)
    *cycle = a->cycle > b->cycle ? a->cycle : b->cycle;
  return 1;
}

int64_t tb_scn_pace_now(const struct tb_scn_pace *p, uint64_t cycle, int64_t wall_ns)
{
  if (!p)
    return wall_ns;
  if (p->active)
    return p->offset_ns + (int64_t)cycle * p->period_ns;
  return wall_ns + p->offset_ns;
}

uint64_t tb_scn_pace_grant(struct tb_scn_pace *p, uint64_t cycle, int64_t wall_ns)
{
  p->last_cycle = cycle;
  p->granted = cycle + p->grant_cycles;
  p->last_sync_wall = wall_ns;
  return p->granted;
}

void tb_scn_pace_end(struct tb_scn_pace *p, int64_t wall_ns)
{
  if (!p || !p->active)
    return;
  /* The last sync point's station time, continued on the wall clock. */
  int64_t t = p->offset_ns + (int64_t)p->last_cycle * p->period_ns;
  p->offset_ns = t - wall_ns;
  p->active = 0;
  p->ended = 1;
  p->granted = UINT64_MAX;
}
