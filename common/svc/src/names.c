/* SPDX-License-Identifier: Apache-2.0 */
/* The names of the wire enums, one table each, indexed by the IDL values; and the check
 * that the libraries' own enums carry the IDL's values (compile time). */
#include "tb/svc.h"

#include <string.h>

#include "tb.h" /* idl/tb.idl through idlc: headers only, nothing of DDS is linked */

#define N(a) ((int)(sizeof(a) / sizeof((a)[0])))
/* Two enums' values compared as numbers (-Wenum-compare warns of the types otherwise). */
#define EQ(a, b) ((int)(a) == (int)(b))

static const char *const side_names[] = {[tb_SIDE_LEFT] = "left", [tb_SIDE_RIGHT] = "right"};

static const char *const state_names[] = {
    [tb_STATE_IDLE] = "idle",         [tb_STATE_CONFIGURED] = "configured",
    [tb_STATE_READY] = "ready",       [tb_STATE_RUNNING] = "running",
    [tb_STATE_STOPPING] = "stopping", [tb_STATE_FAULT] = "fault",
    [tb_STATE_ESTOP] = "estop"};

static const char *const mode_names[] = {[tb_MODE_OFF] = "off",
                                         [tb_MODE_ROAD_LOAD] = "road_load",
                                         [tb_MODE_TORQUE] = "torque",
                                         [tb_MODE_INERTIA] = "inertia"};

static const char *const severity_names[] = {[tb_SEV_INFO] = "info",
                                             [tb_SEV_WARN] = "warn",
                                             [tb_SEV_CONTROLLED_STOP] = "controlled_stop",
                                             [tb_SEV_ESTOP] = "estop"};

static const char *const alarm_names[] = {[tb_ALARM_NONE] = "NONE",
                                          [tb_ALARM_PARAM_REJECTED] = "PARAM_REJECTED",
                                          [tb_ALARM_OVERSPEED] = "OVERSPEED",
                                          [tb_ALARM_OVERTORQUE] = "OVERTORQUE",
                                          [tb_ALARM_TRACKING_ERROR] = "TRACKING_ERROR",
                                          [tb_ALARM_SENSOR_IMPLAUSIBLE] = "SENSOR_IMPLAUSIBLE",
                                          [tb_ALARM_DRIVE_FAULT] = "DRIVE_FAULT",
                                          [tb_ALARM_HEARTBEAT_LOST] = "HEARTBEAT_LOST",
                                          [tb_ALARM_BUS_OFF] = "BUS_OFF",
                                          [tb_ALARM_CYCLE_OVERRUN] = "CYCLE_OVERRUN",
                                          [tb_ALARM_MASTER_LOST] = "MASTER_LOST",
                                          [tb_ALARM_RING_OVERFLOW] = "RING_OVERFLOW",
                                          [tb_ALARM_STOP_TIMEOUT] = "STOP_TIMEOUT",
                                          [tb_ALARM_RECORD_LOST] = "RECORD_LOST"};

static const char *const command_names[] = {
    [tb_CMD_IDLE] = "idle", [tb_CMD_CONFIGURE] = "configure", [tb_CMD_START] = "start",
    [tb_CMD_STOP] = "stop", [tb_CMD_ESTOP] = "estop",         [tb_CMD_RESET] = "reset"};

/* Each table ends at the IDL enum's last value (idlc defines no count). */
_Static_assert(N(side_names) == tb_SIDE_RIGHT + 1, "tb::Side");
_Static_assert(N(state_names) == tb_STATE_ESTOP + 1, "tb::StationState");
_Static_assert(N(mode_names) == tb_MODE_INERTIA + 1, "tb::StationMode");
_Static_assert(N(severity_names) == tb_SEV_ESTOP + 1, "tb::Severity");
_Static_assert(N(alarm_names) == tb_ALARM_RECORD_LOST + 1, "tb::AlarmCode");
_Static_assert(N(command_names) == tb_CMD_RESET + 1, "tb::RunCommand");

static const struct {
  const char *const *names;
  int n;
} tables[TB_SVC_NAMES_COUNT] = {
    [TB_SVC_NAMES_SIDE] = {side_names, N(side_names)},
    [TB_SVC_NAMES_STATE] = {state_names, N(state_names)},
    [TB_SVC_NAMES_MODE] = {mode_names, N(mode_names)},
    [TB_SVC_NAMES_SEVERITY] = {severity_names, N(severity_names)},
    [TB_SVC_NAMES_ALARM] = {alarm_names, N(alarm_names)},
    [TB_SVC_NAMES_COMMAND] = {command_names, N(command_names)},
};

const char *tb_svc_name(enum tb_svc_names table, int value)
{
  if ((unsigned)table >= TB_SVC_NAMES_COUNT || value < 0 || value >= tables[table].n)
    return "?";
  const char *name = tables[table].names[value];
  return name ? name : "?";
}

int tb_svc_name_count(enum tb_svc_names table)
{
  return (unsigned)table < TB_SVC_NAMES_COUNT ? tables[table].n : 0;
}

int tb_svc_name_find(enum tb_svc_names table, const char *name, int *value)
{
  if ((unsigned)table >= TB_SVC_NAMES_COUNT || !name || !value)
    return TB_EINVAL;
  for (int i = 0; i < tables[table].n; i++)
    if (tables[table].names[i] && strcmp(tables[table].names[i], name) == 0) {
      *value = i;
      return TB_OK;
    }
  return TB_ENOENT;
}

/* ---- the libraries' enums carry the wire's values --------------------------------------
 * tb-station and tb-master cast between them (tb_st_state to tb_StationState, tb_scn_cmd_kind
 * to tb_RunCommand, ...); a value added or moved on one side only must not build. Each
 * library's headers are seen here without linking it (common/svc/CMakeLists.txt). */
#ifdef TB_SVC_CHECK_STATION
#include "tb/station.h"
#include "tb/station_core.h"
_Static_assert(EQ(TB_ST_IDLE, tb_STATE_IDLE) && EQ(TB_ST_CONFIGURED, tb_STATE_CONFIGURED) &&
                   EQ(TB_ST_READY, tb_STATE_READY) && EQ(TB_ST_RUNNING, tb_STATE_RUNNING) &&
                   EQ(TB_ST_STOPPING, tb_STATE_STOPPING) && EQ(TB_ST_FAULT, tb_STATE_FAULT) &&
                   EQ(TB_ST_ESTOP, tb_STATE_ESTOP) && EQ(TB_ST_COUNT, N(state_names)),
               "enum tb_st_state == tb::StationState");
_Static_assert(EQ(TB_STC_OFF, tb_MODE_OFF) && EQ(TB_STC_ROAD_LOAD, tb_MODE_ROAD_LOAD) &&
                   EQ(TB_STC_TORQUE, tb_MODE_TORQUE) && EQ(TB_STC_INERTIA, tb_MODE_INERTIA),
               "enum tb_stc_mode == tb::StationMode");
#endif

#ifdef TB_SVC_CHECK_SAFETY
#include "tb/safety.h"
_Static_assert(EQ(TB_ALARM_NONE, tb_ALARM_NONE) &&
                   EQ(TB_ALARM_PARAM_REJECTED, tb_ALARM_PARAM_REJECTED) &&
                   EQ(TB_ALARM_OVERSPEED, tb_ALARM_OVERSPEED) &&
                   EQ(TB_ALARM_OVERTORQUE, tb_ALARM_OVERTORQUE) &&
                   EQ(TB_ALARM_TRACKING_ERROR, tb_ALARM_TRACKING_ERROR) &&
                   EQ(TB_ALARM_SENSOR_IMPLAUSIBLE, tb_ALARM_SENSOR_IMPLAUSIBLE) &&
                   EQ(TB_ALARM_DRIVE_FAULT, tb_ALARM_DRIVE_FAULT) &&
                   EQ(TB_ALARM_HEARTBEAT_LOST, tb_ALARM_HEARTBEAT_LOST) &&
                   EQ(TB_ALARM_BUS_OFF, tb_ALARM_BUS_OFF) &&
                   EQ(TB_ALARM_CYCLE_OVERRUN, tb_ALARM_CYCLE_OVERRUN) &&
                   EQ(TB_ALARM_MASTER_LOST, tb_ALARM_MASTER_LOST) &&
                   EQ(TB_ALARM_RING_OVERFLOW, tb_ALARM_RING_OVERFLOW) &&
                   EQ(TB_ALARM_STOP_TIMEOUT, tb_ALARM_STOP_TIMEOUT) &&
                   EQ(TB_ALARM_RECORD_LOST, tb_ALARM_RECORD_LOST) &&
                   EQ(TB_ALARM_COUNT, N(alarm_names)),
               "enum tb_safety_alarm == tb::AlarmCode");
_Static_assert(EQ(TB_SAFETY_NONE, tb_SEV_INFO) && EQ(TB_SAFETY_WARN, tb_SEV_WARN) &&
                   EQ(TB_SAFETY_CONTROLLED_STOP, tb_SEV_CONTROLLED_STOP) &&
                   EQ(TB_SAFETY_ESTOP, tb_SEV_ESTOP),
               "enum tb_safety_action == tb::Severity");
#endif

#ifdef TB_SVC_CHECK_SCENARIO
#include "tb/scenario.h"
_Static_assert(EQ(TB_SCN_ST_IDLE, tb_STATE_IDLE) && EQ(TB_SCN_ST_CONFIGURED, tb_STATE_CONFIGURED) &&
                   EQ(TB_SCN_ST_READY, tb_STATE_READY) && EQ(TB_SCN_ST_RUNNING, tb_STATE_RUNNING) &&
                   EQ(TB_SCN_ST_STOPPING, tb_STATE_STOPPING) &&
                   EQ(TB_SCN_ST_FAULT, tb_STATE_FAULT) && EQ(TB_SCN_ST_ESTOP, tb_STATE_ESTOP) &&
                   EQ(TB_SCN_ST_COUNT, N(state_names)),
               "enum tb_scn_state == tb::StationState");
_Static_assert(EQ(TB_SCN_MODE_OFF, tb_MODE_OFF) && EQ(TB_SCN_MODE_ROAD_LOAD, tb_MODE_ROAD_LOAD) &&
                   EQ(TB_SCN_MODE_TORQUE, tb_MODE_TORQUE) &&
                   EQ(TB_SCN_MODE_INERTIA, tb_MODE_INERTIA),
               "enum tb_scn_mode == tb::StationMode");
_Static_assert(EQ(TB_SCN_SEV_INFO, tb_SEV_INFO) && EQ(TB_SCN_SEV_WARN, tb_SEV_WARN) &&
                   EQ(TB_SCN_SEV_CONTROLLED_STOP, tb_SEV_CONTROLLED_STOP) &&
                   EQ(TB_SCN_SEV_ESTOP, tb_SEV_ESTOP),
               "enum tb_scn_sev == tb::Severity");
/* TB_SCN_CMD_NONE (nothing to publish) shares 0 with CMD_IDLE. */
_Static_assert(EQ(TB_SCN_CMD_NONE, tb_CMD_IDLE) && EQ(TB_SCN_CMD_CONFIGURE, tb_CMD_CONFIGURE) &&
                   EQ(TB_SCN_CMD_START, tb_CMD_START) && EQ(TB_SCN_CMD_STOP, tb_CMD_STOP) &&
                   EQ(TB_SCN_CMD_ESTOP, tb_CMD_ESTOP) && EQ(TB_SCN_CMD_RESET, tb_CMD_RESET),
               "enum tb_scn_cmd_kind == tb::RunCommand");
#endif
