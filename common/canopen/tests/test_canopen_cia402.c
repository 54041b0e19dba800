/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the CiA 402 power state machine: every state x command, legal and illegal. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "tb/canopen.h"

enum { SHUTDOWN, SWITCH_ON, ENABLE, DISABLE_V, QUICK_STOP, RESET_EDGE, RESET_HELD, N_CMDS };

/* Controlword and previous controlword for each command. */
static const uint16_t cw_of[N_CMDS][2] = {
    [SHUTDOWN] = {0x0006, 0},        [SWITCH_ON] = {0x0007, 0},  [ENABLE] = {0x000F, 0},
    [DISABLE_V] = {0x0000, 0},       [QUICK_STOP] = {0x0002, 0}, [RESET_EDGE] = {0x0080, 0x0000},
    [RESET_HELD] = {0x0080, 0x0080},
};

#define S(x) TB_CO402_##x
struct expect {
  enum tb_co402_state next;
  int transition;
};

/* The table of CiA 402 (device control, quick stop option code 2): 0 = refused/ignored. */
static const struct expect table[TB_CO402_UNKNOWN][N_CMDS] = {
    [TB_CO402_NOT_READY] = {{S(NOT_READY), 0},
                            {S(NOT_READY), 0},
                            {S(NOT_READY), 0},
                            {S(NOT_READY), 0},
                            {S(NOT_READY), 0},
                            {S(NOT_READY), 0},
                            {S(NOT_READY), 0}},
    [TB_CO402_SWITCH_ON_DISABLED] = {{S(READY_TO_SWITCH_ON), 2},
                                     {S(SWITCH_ON_DISABLED), 0},
                                     {S(SWITCH_ON_DISABLED), 0},
                                     {S(SWITCH_ON_DISABLED), 0},
                                     {S(SWITCH_ON_DISABLED), 0},
                                     {S(SWITCH_ON_DISABLED), 0},
                                     {S(SWITCH_ON_DISABLED), 0}},
    [TB_CO402_READY_TO_SWITCH_ON] = {{S(READY_TO_SWITCH_ON), 0},
                                     {S(SWITCHED_ON), 3},
                                     {S(OPERATION_ENABLED), 34},
                                     {S(SWITCH_ON_DISABLED), 7},
                                     {S(SWITCH_ON_DISABLED), 7},
                                     {S(READY_TO_SWITCH_ON), 0},
                                     {S(READY_TO_SWITCH_ON), 0}},
    [TB_CO402_SWITCHED_ON] = {{S(READY_TO_SWITCH_ON), 6},
                              {S(SWITCHED_ON), 0},
                              {S(OPERATION_ENABLED), 4},
                              {S(SWITCH_ON_DISABLED), 10},
                              {S(SWITCH_ON_DISABLED), 10},
                              {S(SWITCHED_ON), 0},
                              {S(SWITCHED_ON), 0}},
    [TB_CO402_OPERATION_ENABLED] = {{S(READY_TO_SWITCH_ON), 8},
                                    {S(SWITCHED_ON), 5},
                                    {S(OPERATION_ENABLED), 0},
                                    {S(SWITCH_ON_DISABLED), 9},
                                    {S(QUICK_STOP_ACTIVE), 11},
                                    {S(OPERATION_ENABLED), 0},
                                    {S(OPERATION_ENABLED), 0}},
    /* Option code 2: enable operation (16) is refused; disable voltage ends it (12). */
    [TB_CO402_QUICK_STOP_ACTIVE] = {{S(QUICK_STOP_ACTIVE), 0},
                                    {S(QUICK_STOP_ACTIVE), 0},
                                    {S(QUICK_STOP_ACTIVE), 0},
                                    {S(SWITCH_ON_DISABLED), 12},
                                    {S(QUICK_STOP_ACTIVE), 0},
                                    {S(QUICK_STOP_ACTIVE), 0},
                                    {S(QUICK_STOP_ACTIVE), 0}},
    [TB_CO402_FAULT_REACTION_ACTIVE] = {{S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0},
                                        {S(FAULT_REACTION_ACTIVE), 0}},
    /* Only a rising edge of bit 7 leaves fault (15); a held bit 7 does nothing. */
    [TB_CO402_FAULT] = {{S(FAULT), 0},
                        {S(FAULT), 0},
                        {S(FAULT), 0},
                        {S(FAULT), 0},
                        {S(FAULT), 0},
                        {S(SWITCH_ON_DISABLED), 15},
                        {S(FAULT), 0}},
};

static void test_every_transition(void **state)
{
  (void)state;
  unsigned legal = 0, refused = 0;
  for (int s = 0; s < TB_CO402_UNKNOWN; s++) {
    for (int c = 0; c < N_CMDS; c++) {
      int tr = -1;
      enum tb_co402_state next =
          tb_co402_next((enum tb_co402_state)s, cw_of[c][0], cw_of[c][1], &tr);
      assert_int_equal(next, table[s][c].next);
      assert_int_equal(tr, table[s][c].transition);
      if (tr)
        legal++;
      else
        refused++;
    }
  }
  /* Transitions 2-12, 15 and 3+4: 13 numbers, 7 and 10 reached by two commands each. */
  assert_int_equal(legal, 15);
  assert_int_equal(refused, TB_CO402_UNKNOWN * N_CMDS - 15);
}

static void test_dont_care_bits(void **state)
{
  (void)state;
  /* Bits 4-6 (mode specific) and 8-15 (halt, manufacturer) never change the command. */
  for (unsigned cw = 0; cw <= 0xFFFF; cw++) {
    enum tb_co402_cmd c = tb_co402_cmd_decode((uint16_t)cw);
    enum tb_co402_cmd base = tb_co402_cmd_decode((uint16_t)(cw & 0x008F));
    assert_int_equal(c, base);
    assert_int_not_equal(c, TB_CO402_CMD_NONE);
  }
  assert_int_equal(tb_co402_cmd_decode(0x0006), TB_CO402_CMD_SHUTDOWN);
  assert_int_equal(tb_co402_cmd_decode(0x000E), TB_CO402_CMD_SHUTDOWN); /* 0xxx x110 */
  assert_int_equal(tb_co402_cmd_decode(0x0007), TB_CO402_CMD_SWITCH_ON);
  assert_int_equal(tb_co402_cmd_decode(0x000F), TB_CO402_CMD_ENABLE_OPERATION);
  assert_int_equal(tb_co402_cmd_decode(0x0001), TB_CO402_CMD_DISABLE_VOLTAGE); /* xx0x */
  assert_int_equal(tb_co402_cmd_decode(0x000D), TB_CO402_CMD_DISABLE_VOLTAGE);
  assert_int_equal(tb_co402_cmd_decode(0x000B), TB_CO402_CMD_QUICK_STOP); /* x01x */
  assert_int_equal(tb_co402_cmd_decode(0x008F), TB_CO402_CMD_FAULT_RESET);
}

static void test_statusword(void **state)
{
  (void)state;
  for (int s = 0; s < TB_CO402_UNKNOWN; s++) {
    uint16_t bits = tb_co402_state_bits((enum tb_co402_state)s);
    assert_int_equal(tb_co402_state_decode(bits), s);
    /* Warning, remote, target reached, bits 8-15 do not change the state. */
    assert_int_equal(tb_co402_state_decode((uint16_t)(bits | 0xFF80u)), s);
    /* Voltage enabled (bit 4) is not part of any pattern. */
    assert_int_equal(tb_co402_state_decode((uint16_t)(bits | 0x10u)), s);
  }
  /* Bit 5 is don't care in not ready / switch on disabled / fault (x0xx, x1xx). */
  assert_int_equal(tb_co402_state_decode(0x0060), TB_CO402_SWITCH_ON_DISABLED);
  assert_int_equal(tb_co402_state_decode(0x0028), TB_CO402_FAULT);
  /* Patterns that are no state. */
  assert_int_equal(tb_co402_state_decode(0x0001), TB_CO402_UNKNOWN); /* rtso without bit 5 */
  assert_int_equal(tb_co402_state_decode(0x0003), TB_CO402_UNKNOWN);
  assert_int_equal(tb_co402_state_decode(0x0041), TB_CO402_UNKNOWN);
  assert_int_equal(tb_co402_state_decode(0x0067), TB_CO402_UNKNOWN);
  assert_int_equal(tb_co402_state_decode(0x0004), TB_CO402_UNKNOWN);
  assert_string_equal(tb_co402_state_name(TB_CO402_UNKNOWN), "unknown");
  assert_int_equal(tb_co402_state_bits(TB_CO402_UNKNOWN), 0);
}

static void test_null_transition_pointer(void **state)
{
  (void)state;
  assert_int_equal(tb_co402_next(TB_CO402_SWITCH_ON_DISABLED, 0x06, 0, NULL),
                   TB_CO402_READY_TO_SWITCH_ON);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_every_transition),
      cmocka_unit_test(test_dont_care_bits),
      cmocka_unit_test(test_statusword),
      cmocka_unit_test(test_null_transition_pointer),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
