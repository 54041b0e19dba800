/* SPDX-License-Identifier: Apache-2.0 */
/* The other station's readings per cycle for the coupled hull (tb/station_peer.h). */
#include "tb/station_peer.h"

#include <math.h>
#include <string.h>

int tb_stc_peer_init(struct tb_stc_peer *p, const struct tb_stc_peer_cfg *cfg)
{
  if (!p || !cfg || cfg->max_late_cycles >= TB_STC_PEER_SLOTS)
    return TB_EINVAL;
  memset(p, 0, sizeof *p);
  p->cfg = *cfg;
  return TB_OK;
}

void tb_stc_peer_reset(struct tb_stc_peer *p)
{
  struct tb_stc_peer_cfg cfg = p->cfg;
  memset(p, 0, sizeof *p);
  p->cfg = cfg;
}

int tb_stc_peer_put(struct tb_stc_peer *p, uint64_t cycle, double torque_nm, double speed_rad_s)
{
  if (!p || !isfinite(torque_nm) || !isfinite(speed_rad_s))
    return TB_EINVAL;
  if (p->any && cycle + TB_STC_PEER_SLOTS <= p->newest)
    return TB_ERANGE; /* older than anything kept */
  unsigned i = (unsigned)(cycle % TB_STC_PEER_SLOTS);
  p->slot[i].cycle = cycle;
  p->slot[i].torque_nm = torque_nm;
  p->slot[i].speed_rad_s = speed_rad_s;
  p->slot[i].used = true;
  if (!p->any || cycle > p->newest)
    p->newest = cycle;
  p->any = true;
  return TB_OK;
}

enum tb_stc_peer_state tb_stc_peer_get(struct tb_stc_peer *p, uint64_t cycle, double *torque_nm,
                                       double *speed_rad_s, uint32_t *age_cycles)
{
  unsigned i = (unsigned)(cycle % TB_STC_PEER_SLOTS);
  if (p->slot[i].used && p->slot[i].cycle == cycle) {
    *torque_nm = p->slot[i].torque_nm;
    *speed_rad_s = p->slot[i].speed_rad_s;
    *age_cycles = 0;
    return TB_STC_PEER_FRESH;
  }
  if (p->cfg.lockstep)
    return TB_STC_PEER_WAIT;
  /* Real time: the newest value before cycle, if it is recent enough. */
  for (uint32_t age = 1; age <= p->cfg.max_late_cycles && age <= cycle; age++) {
    uint64_t c = cycle - age;
    unsigned j = (unsigned)(c % TB_STC_PEER_SLOTS);
    if (p->slot[j].used && p->slot[j].cycle == c) {
      *torque_nm = p->slot[j].torque_nm;
      *speed_rad_s = p->slot[j].speed_rad_s;
      *age_cycles = age;
      p->held++;
      if (age > p->worst_age)
        p->worst_age = age;
      return TB_STC_PEER_HELD;
    }
  }
  return TB_STC_PEER_LOST;
}
