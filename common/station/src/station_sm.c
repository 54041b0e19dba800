/* SPDX-License-Identifier: Apache-2.0 */
/* Load-station state machine as a transition table: (state, event) → (state, action). */
#include "tb/station.h"

#include <stdbool.h>

struct edge {
  bool allowed;
  enum tb_st_state to;
  enum tb_st_action action;
};

#define E(to_, act_)                                                                               \
  {                                                                                                \
    true, TB_ST_##to_, TB_ACT_##act_                                                               \
  }

/* Rows: states; columns: events. Absent entries are illegal. E-stop is accepted from every
 * state; a fault-stop while not running goes straight to FAULT with the drive disabled. */
static const struct edge table[TB_ST_COUNT][TB_EV_COUNT] =
    {
        [TB_ST_IDLE] =
            {
                [TB_EV_CONFIGURE_OK] = E(CONFIGURED, ENABLE_DRIVE),
                [TB_EV_CONFIGURE_REJECTED] = E(IDLE, NONE),
                [TB_EV_FAULT_STOP] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
            },
        [TB_ST_CONFIGURED] =
            {
                [TB_EV_CONFIGURE_OK] = E(CONFIGURED, ENABLE_DRIVE),
                [TB_EV_CONFIGURE_REJECTED] = E(IDLE, DISABLE_DRIVE),
                [TB_EV_DRIVE_ENABLED] = E(READY, NONE),
                [TB_EV_FAULT_STOP] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
            },
        [TB_ST_READY] =
            {
                [TB_EV_CONFIGURE_OK] = E(READY, NONE),
                [TB_EV_CONFIGURE_REJECTED] = E(IDLE, DISABLE_DRIVE),
                [TB_EV_DRIVE_ENABLED] = E(READY, NONE),
                [TB_EV_DRIVE_DISABLED] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_START] = E(RUNNING, START_CONTROL),
                [TB_EV_STOP] = E(CONFIGURED, DISABLE_DRIVE),
                [TB_EV_FAULT_STOP] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
            },
        [TB_ST_RUNNING] =
            {
                [TB_EV_DRIVE_DISABLED] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_START] = E(RUNNING, NONE),
                [TB_EV_STOP] = E(STOPPING, CONTROLLED_STOP),
                [TB_EV_FAULT_STOP] = E(STOPPING, CONTROLLED_STOP),
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
            },
        [TB_ST_STOPPING] =
            {
                [TB_EV_DRIVE_DISABLED] = E(FAULT, DISABLE_DRIVE),
                [TB_EV_STOP] = E(STOPPING, NONE),
                [TB_EV_STOP_DONE] = E(CONFIGURED, DISABLE_DRIVE),
                [TB_EV_FAULT_STOP] = E(STOPPING, NONE),
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
            },
        [TB_ST_FAULT] =
            {
                [TB_EV_ESTOP] = E(ESTOP, QUICK_STOP),
                [TB_EV_RESET] = E(IDLE, NONE),
                [TB_EV_FAULT_STOP] = E(FAULT, NONE),
                [TB_EV_DRIVE_DISABLED] = E(FAULT, NONE),
                [TB_EV_STOP] = E(FAULT, NONE),
            },
        [TB_ST_ESTOP] =
            {
                [TB_EV_ESTOP] = E(ESTOP, NONE),
                [TB_EV_RESET] = E(IDLE, NONE),
                [TB_EV_FAULT_STOP] = E(ESTOP, NONE),
                [TB_EV_DRIVE_DISABLED] = E(ESTOP, NONE),
                [TB_EV_STOP] = E(ESTOP, NONE),
            },
};

void tb_st_init(struct tb_st_machine *m)
{
  m->state = TB_ST_IDLE;
  m->stop_is_fault = 0;
}

int tb_st_handle(struct tb_st_machine *m, enum tb_st_event ev, enum tb_st_action *action)
{
  *action = TB_ACT_NONE;
  if ((unsigned)ev >= TB_EV_COUNT || (unsigned)m->state >= TB_ST_COUNT)
    return TB_EINVAL;
  const struct edge *e = &table[m->state][ev];
  if (!e->allowed)
    return TB_ESTATE;
  enum tb_st_state to = e->to;
  if (m->state == TB_ST_RUNNING && ev == TB_EV_FAULT_STOP)
    m->stop_is_fault = 1;
  if (m->state == TB_ST_STOPPING && ev == TB_EV_FAULT_STOP)
    m->stop_is_fault = 1;
  if (m->state == TB_ST_STOPPING && ev == TB_EV_STOP_DONE && m->stop_is_fault)
    to = TB_ST_FAULT; /* a stop caused by a fault ends in FAULT, awaiting a reset */
  if (to != TB_ST_STOPPING)
    m->stop_is_fault = 0;
  m->state = to;
  *action = e->action;
  return TB_OK;
}

const char *tb_st_state_name(enum tb_st_state s)
{
  static const char *const names[TB_ST_COUNT] = {"idle",     "configured", "ready", "running",
                                                 "stopping", "fault",      "e-stop"};
  return (unsigned)s < TB_ST_COUNT ? names[s] : "unknown";
}

const char *tb_st_event_name(enum tb_st_event e)
{
  static const char *const names[TB_EV_COUNT] = {
      "configure", "configure rejected", "drive enabled", "drive disabled", "start",
      "stop",      "stop done",          "fault stop",    "e-stop",         "reset"};
  return (unsigned)e < TB_EV_COUNT ? names[e] : "unknown";
}
