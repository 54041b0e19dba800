/* SPDX-License-Identifier: Apache-2.0 */
/* CiA 402 power state machine: controlword commands, statusword patterns, transitions. */
#include "tb/canopen.h"

/* Statusword bits 0-3, 5, 6: ready to switch on, switched on, operation enabled, fault,
 * quick stop (active low), switch on disabled. */
enum tb_co402_state tb_co402_state_decode(uint16_t sw)
{
  /* Patterns of CiA 402 (x = don't care), masks over bits 0-3, 5, 6. */
  if ((sw & 0x4Fu) == 0x00u)
    return TB_CO402_NOT_READY; /* x0xx 0000 */
  if ((sw & 0x4Fu) == 0x40u)
    return TB_CO402_SWITCH_ON_DISABLED; /* x1xx 0000 */
  if ((sw & 0x6Fu) == 0x21u)
    return TB_CO402_READY_TO_SWITCH_ON; /* x01x 0001 */
  if ((sw & 0x6Fu) == 0x23u)
    return TB_CO402_SWITCHED_ON; /* x01x 0011 */
  if ((sw & 0x6Fu) == 0x27u)
    return TB_CO402_OPERATION_ENABLED; /* x01x 0111 */
  if ((sw & 0x6Fu) == 0x07u)
    return TB_CO402_QUICK_STOP_ACTIVE; /* x00x 0111 */
  if ((sw & 0x4Fu) == 0x0Fu)
    return TB_CO402_FAULT_REACTION_ACTIVE; /* x0xx 1111 */
  if ((sw & 0x4Fu) == 0x08u)
    return TB_CO402_FAULT; /* x0xx 1000 */
  return TB_CO402_UNKNOWN;
}

uint16_t tb_co402_state_bits(enum tb_co402_state state)
{
  switch (state) {
  case TB_CO402_NOT_READY: return 0x00;
  case TB_CO402_SWITCH_ON_DISABLED: return 0x40;
  case TB_CO402_READY_TO_SWITCH_ON: return 0x21;
  case TB_CO402_SWITCHED_ON: return 0x23;
  case TB_CO402_OPERATION_ENABLED: return 0x27;
  case TB_CO402_QUICK_STOP_ACTIVE: return 0x07;
  case TB_CO402_FAULT_REACTION_ACTIVE: return 0x0F;
  case TB_CO402_FAULT: return 0x08;
  default: return 0;
  }
}

const char *tb_co402_state_name(enum tb_co402_state state)
{
  switch (state) {
  case TB_CO402_NOT_READY: return "not ready to switch on";
  case TB_CO402_SWITCH_ON_DISABLED: return "switch on disabled";
  case TB_CO402_READY_TO_SWITCH_ON: return "ready to switch on";
  case TB_CO402_SWITCHED_ON: return "switched on";
  case TB_CO402_OPERATION_ENABLED: return "operation enabled";
  case TB_CO402_QUICK_STOP_ACTIVE: return "quick stop active";
  case TB_CO402_FAULT_REACTION_ACTIVE: return "fault reaction active";
  case TB_CO402_FAULT: return "fault";
  default: return "unknown";
  }
}

/* Controlword bits: 0 switch on, 1 enable voltage, 2 quick stop (active low),
 * 3 enable operation, 7 fault reset. */
enum tb_co402_cmd tb_co402_cmd_decode(uint16_t cw)
{
  if (cw & 0x80u)
    return TB_CO402_CMD_FAULT_RESET; /* 1xxx xxxx */
  if ((cw & 0x02u) == 0)
    return TB_CO402_CMD_DISABLE_VOLTAGE; /* 0xxx xx0x */
  if ((cw & 0x06u) == 0x02u)
    return TB_CO402_CMD_QUICK_STOP; /* 0xxx x01x */
  if ((cw & 0x07u) == 0x06u)
    return TB_CO402_CMD_SHUTDOWN; /* 0xxx x110 */
  if ((cw & 0x0Fu) == 0x07u)
    return TB_CO402_CMD_SWITCH_ON; /* 0xxx 0111 */
  if ((cw & 0x0Fu) == 0x0Fu)
    return TB_CO402_CMD_ENABLE_OPERATION; /* 0xxx 1111 */
  return TB_CO402_CMD_NONE; /* unreachable: bits 1, 2 set and 0 set leaves 0111 / 1111 */
}

enum tb_co402_state tb_co402_next(enum tb_co402_state state, uint16_t cw, uint16_t prev_cw,
                                  int *transition)
{
  enum tb_co402_cmd cmd = tb_co402_cmd_decode(cw);
  int tr = 0;
  enum tb_co402_state next = state;
  switch (state) {
  case TB_CO402_SWITCH_ON_DISABLED:
    if (cmd == TB_CO402_CMD_SHUTDOWN) {
      tr = 2;
      next = TB_CO402_READY_TO_SWITCH_ON;
    }
    break;
  case TB_CO402_READY_TO_SWITCH_ON:
    if (cmd == TB_CO402_CMD_SWITCH_ON) {
      tr = 3;
      next = TB_CO402_SWITCHED_ON;
    } else if (cmd == TB_CO402_CMD_ENABLE_OPERATION) {
      tr = 34; /* switch on + enable operation: 3 then 4 */
      next = TB_CO402_OPERATION_ENABLED;
    } else if (cmd == TB_CO402_CMD_DISABLE_VOLTAGE || cmd == TB_CO402_CMD_QUICK_STOP) {
      tr = 7;
      next = TB_CO402_SWITCH_ON_DISABLED;
    }
    break;
  case TB_CO402_SWITCHED_ON:
    if (cmd == TB_CO402_CMD_ENABLE_OPERATION) {
      tr = 4;
      next = TB_CO402_OPERATION_ENABLED;
    } else if (cmd == TB_CO402_CMD_SHUTDOWN) {
      tr = 6;
      next = TB_CO402_READY_TO_SWITCH_ON;
    } else if (cmd == TB_CO402_CMD_DISABLE_VOLTAGE || cmd == TB_CO402_CMD_QUICK_STOP) {
      tr = 10;
      next = TB_CO402_SWITCH_ON_DISABLED;
    }
    break;
  case TB_CO402_OPERATION_ENABLED:
    if (cmd == TB_CO402_CMD_SWITCH_ON) { /* = disable operation */
      tr = 5;
      next = TB_CO402_SWITCHED_ON;
    } else if (cmd == TB_CO402_CMD_SHUTDOWN) {
      tr = 8;
      next = TB_CO402_READY_TO_SWITCH_ON;
    } else if (cmd == TB_CO402_CMD_DISABLE_VOLTAGE) {
      tr = 9;
      next = TB_CO402_SWITCH_ON_DISABLED;
    } else if (cmd == TB_CO402_CMD_QUICK_STOP) {
      tr = 11;
      next = TB_CO402_QUICK_STOP_ACTIVE;
    }
    break;
  case TB_CO402_QUICK_STOP_ACTIVE:
    /* Quick stop option code 2: transition 16 (back to operation enabled) is not
     * allowed; disable voltage ends the ramp at once (12). */
    if (cmd == TB_CO402_CMD_DISABLE_VOLTAGE) {
      tr = 12;
      next = TB_CO402_SWITCH_ON_DISABLED;
    }
    break;
  case TB_CO402_FAULT:
    if (cmd == TB_CO402_CMD_FAULT_RESET && (prev_cw & 0x80u) == 0) {
      tr = 15;
      next = TB_CO402_SWITCH_ON_DISABLED;
    }
    break;
  case TB_CO402_NOT_READY:
  case TB_CO402_FAULT_REACTION_ACTIVE:
  default: break; /* no controlword leaves these states */
  }
  if (transition)
    *transition = tr;
  return next;
}
