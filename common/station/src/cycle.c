/* SPDX-License-Identifier: Apache-2.0 */
/* One control cycle of a load station (tb/station_cycle.h). */
#include "tb/station_cycle.h"

#include <stdio.h>
#include <string.h>

#include "tb/can.h"

static void count(struct tb_stc_cycle *c, int ret)
{
  if (ret < 0)
    c->call_errors++;
}

int tb_stc_cycle_init(struct tb_stc_cycle *c, struct tb_stc *core, struct tb_co_master *co,
                      double dt_s)
{
  if (!c || !core || !co || !(dt_s > 0))
    return TB_EINVAL;
  memset(c, 0, sizeof *c);
  c->core = core;
  c->co = co;
  c->dt_s = dt_s;
  return TB_OK;
}

void tb_stc_cycle_rx(struct tb_stc_cycle *c, const struct can_frame *f, int64_t t_co_ns)
{
  if (!c || !f || tb_can_lockstep_mark(f, NULL))
    return;
  count(c, tb_co_master_process_rx(c->co, f, t_co_ns));
}

static enum tb_co_master_request drive_request(enum tb_stc_drive d)
{
  switch (d) {
  case TB_STC_DRIVE_ENABLE: return TB_CO_REQ_ENABLE;
  case TB_STC_DRIVE_QUICK_STOP: return TB_CO_REQ_QUICK_STOP;
  case TB_STC_DRIVE_DISABLE: break;
  }
  return TB_CO_REQ_DISABLE;
}

/* The fault policy: which CANopen faults are the core's drive fault and lost heartbeat. */
static void inputs(const struct tb_co_master_status *ms, const struct tb_stc_cycle_in *in,
                   double dt_s, struct tb_stc_in *out)
{
  *out = (struct tb_stc_in){
      .dt_s = dt_s,
      .speed_rad_s = ms->shaft_speed_rad_s,
      .torque_nm = ms->shaft_torque_nm,
      .sensor_missing = ms->sensor_pdo_t_ns < 0, /* placeholders until the first TPDO */
      .drive_enabled = ms->drive_state == TB_CO402_OPERATION_ENABLED,
      .drive_fault = (ms->faults & (TB_CO_FAULT_DRIVE_EMCY | TB_CO_FAULT_DRIVE_STATE |
                                    TB_CO_FAULT_SENSOR_EMCY | TB_CO_FAULT_STARTUP)) != 0,
      .heartbeat_lost = (ms->faults & (TB_CO_FAULT_DRIVE_HB | TB_CO_FAULT_SENSOR_HB)) != 0,
      .bus_off = in->bus_off,
      .master_alive = in->master_alive,
      .new_overruns = in->new_overruns,
      .new_ring_overflows = in->new_ring_overflows,
      .peer_valid = in->peer_valid,
      .peer_torque_nm = in->peer_torque_nm,
      .peer_speed_rad_s = in->peer_speed_rad_s,
  };
}

static void apply(struct tb_stc_cycle *c, const struct tb_stc_command *cmd,
                  const struct tb_stc_in *now)
{
  struct tb_stc *core = c->core;
  int ret = TB_OK;
  switch (cmd->kind) {
  case TB_STC_CMD_CONFIGURE:
    ret = cmd->vehicle ? tb_stc_cmd_configure(core, cmd->vehicle) : TB_EINVAL;
    break;
  case TB_STC_CMD_REJECT: ret = tb_stc_cmd_reject(core, cmd->text); break;
  case TB_STC_CMD_START:
    ret = tb_stc_cmd_start(core, cmd->mode, cmd->torque_nm, cmd->inertia_kgm2, now->speed_rad_s);
    if (ret == TB_OK)
      memcpy(c->run_id, cmd->run_id, sizeof c->run_id);
    break;
  case TB_STC_CMD_STOP: ret = tb_stc_cmd_stop(core); break;
  case TB_STC_CMD_ESTOP: ret = tb_stc_cmd_estop(core); break;
  case TB_STC_CMD_RESET:
    ret = tb_stc_cmd_reset(core, now);
    if (ret == TB_OK)
      ret = tb_co_master_fault_reset(c->co);
    break;
  }
  /* A stop for a station that is not running has nothing to do: it keeps its message (the
   * master stops both sides after one rejected the parameters; the reason must stay). */
  enum tb_st_state now_state = core->sm.state;
  bool stopped = now_state == TB_ST_IDLE || now_state == TB_ST_ESTOP || now_state == TB_ST_FAULT;
  bool nothing_to_stop = (cmd->kind == TB_STC_CMD_STOP && stopped) ||
                         (cmd->kind == TB_STC_CMD_ESTOP && now_state == TB_ST_ESTOP);
  bool named = ret == TB_ERANGE && core->setpoint_rejected; /* msg names field and range */
  if (ret != TB_OK && cmd->kind != TB_STC_CMD_REJECT && !nothing_to_stop && !named)
    snprintf(core->msg, sizeof core->msg, "command refused in state %s: %s",
             tb_st_state_name(core->sm.state), tb_strerror(ret));
  c->command_taken = cmd->command_seq;
}

static void tick(struct tb_stc_cycle *c, int64_t t_co_ns, struct tb_stc_cycle_out *out)
{
  size_t n = 0;
  count(c, tb_co_master_tick(c->co, t_co_ns, out->frames, TB_STC_CYCLE_FRAMES_MAX, &n));
  out->n_frames = n;
  out->sync_sent = false;
  for (size_t i = 0; i < n; i++)
    if (tb_co_sync_decode(&out->frames[i]) == 0)
      out->sync_sent = true;
}

int tb_stc_cycle_step(struct tb_stc_cycle *c, int64_t t_co_ns, int64_t stamp_ns,
                      const struct tb_stc_cycle_in *in, const struct tb_stc_command *cmds, size_t n,
                      struct tb_stc_cycle_out *out)
{
  if (!c || !in || !out || (n > 0 && !cmds))
    return TB_EINVAL;
  c->t_co_ns = t_co_ns;
  tb_co_master_status(c->co, &out->co);
  struct tb_stc_in sin;
  inputs(&out->co, in, c->dt_s, &sin);
  for (size_t i = 0; i < n; i++)
    apply(c, &cmds[i], &sin);
  int ret = tb_stc_step(c->core, &sin, &out->core);
  if (ret != TB_OK)
    out->core.drive = TB_STC_DRIVE_QUICK_STOP; /* the core has e-stopped itself */
  for (int a = 0; a < TB_ALARM_COUNT; a++)
    if (out->core.raised_alarms & (1u << a))
      c->alarm_stamp_ns[a] = stamp_ns;
  count(c, tb_co_master_request(c->co, drive_request(out->core.drive)));
  count(c, tb_co_master_set_command(c->co, out->core.torque_cmd_nm, 0.0));
  tick(c, t_co_ns, out);
  c->cycles++;
  return ret == TB_OK ? TB_OK : ret;
}

void tb_stc_cycle_wind_down(struct tb_stc_cycle *c, int64_t t_co_ns, bool stop_bus,
                            struct tb_stc_cycle_out *out)
{
  if (!c || !out)
    return;
  if (stop_bus) {
    count(c, tb_co_master_stop(c->co));
  } else {
    count(c, tb_co_master_set_command(c->co, 0.0, 0.0));
    count(c, tb_co_master_request(c->co, TB_CO_REQ_DISABLE));
  }
  tick(c, t_co_ns, out);
}
