/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the CANopen codecs: round trips, byte layouts, rejected frames, scaling, bus load. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/canopen.h"

static struct can_frame frame(uint32_t id, uint8_t dlc, const uint8_t *data)
{
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.can_dlc = dlc;
  if (data)
    memcpy(f.data, data, dlc > 8 ? 8 : dlc);
  return f;
}

static void test_nmt(void **state)
{
  (void)state;
  static const enum tb_co_nmt_cmd cmds[] = {TB_CO_NMT_START, TB_CO_NMT_STOP, TB_CO_NMT_ENTER_PREOP,
                                            TB_CO_NMT_RESET_NODE, TB_CO_NMT_RESET_COMM};
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    for (unsigned node = 0; node <= 127; node++) {
      struct can_frame f;
      assert_int_equal(tb_co_nmt_encode(&f, cmds[i], (uint8_t)node), 0);
      assert_int_equal(f.can_id, 0x000);
      assert_int_equal(f.can_dlc, 2);
      assert_int_equal(f.data[0], cmds[i]);
      assert_int_equal(f.data[1], node);
      enum tb_co_nmt_cmd c;
      uint8_t n;
      assert_int_equal(tb_co_nmt_decode(&f, &c, &n), 0);
      assert_int_equal(c, cmds[i]);
      assert_int_equal(n, node);
    }
  }
  struct can_frame f;
  assert_int_equal(tb_co_nmt_encode(&f, TB_CO_NMT_START, 128), TB_EINVAL);
  assert_int_equal(tb_co_nmt_encode(&f, (enum tb_co_nmt_cmd)0x03, 1), TB_EINVAL);
  enum tb_co_nmt_cmd c;
  uint8_t n;
  f = frame(0x000, 1, (const uint8_t[]){0x01});
  assert_int_equal(tb_co_nmt_decode(&f, &c, &n), TB_EPARSE); /* wrong DLC */
  f = frame(0x000, 2, (const uint8_t[]){0x03, 0x01});
  assert_int_equal(tb_co_nmt_decode(&f, &c, &n), TB_EPARSE); /* no such command */
  f = frame(0x000, 2, (const uint8_t[]){0x01, 0x80});
  assert_int_equal(tb_co_nmt_decode(&f, &c, &n), TB_EPARSE); /* node 128 */
  f = frame(0x001, 2, (const uint8_t[]){0x01, 0x01});
  assert_int_equal(tb_co_nmt_decode(&f, &c, &n), TB_ENOENT);
  f = frame(0x000 | CAN_RTR_FLAG, 2, (const uint8_t[]){0x01, 0x01});
  assert_int_equal(tb_co_nmt_decode(&f, &c, &n), TB_ENOENT);
}

static void test_sync(void **state)
{
  (void)state;
  struct can_frame f;
  assert_int_equal(tb_co_sync_encode(&f), 0);
  assert_int_equal(f.can_id, 0x080);
  assert_int_equal(f.can_dlc, 0);
  assert_int_equal(tb_co_sync_decode(&f), 0);
  f = frame(0x080, 1, (const uint8_t[]){1});
  assert_int_equal(tb_co_sync_decode(&f), 0); /* counter form */
  f = frame(0x080, 1, (const uint8_t[]){0});
  assert_int_equal(tb_co_sync_decode(&f), TB_EPARSE); /* counter 0 is not allowed */
  f = frame(0x080, 1, (const uint8_t[]){241});
  assert_int_equal(tb_co_sync_decode(&f), TB_EPARSE);
  f = frame(0x080, 2, NULL);
  assert_int_equal(tb_co_sync_decode(&f), TB_EPARSE);
  f = frame(0x081, 0, NULL);
  assert_int_equal(tb_co_sync_decode(&f), TB_ENOENT);
  f = frame(0x080 | CAN_EFF_FLAG, 0, NULL);
  assert_int_equal(tb_co_sync_decode(&f), TB_ENOENT);
}

static void test_heartbeat(void **state)
{
  (void)state;
  static const enum tb_co_nmt_state sts[] = {TB_CO_NMT_BOOTUP, TB_CO_NMT_STOPPED,
                                             TB_CO_NMT_OPERATIONAL, TB_CO_NMT_PREOP};
  for (size_t i = 0; i < 4; i++) {
    for (unsigned node = 1; node <= 127; node++) {
      struct can_frame f;
      assert_int_equal(tb_co_hb_encode(&f, (uint8_t)node, sts[i]), 0);
      assert_int_equal(f.can_id, 0x700 + node);
      assert_int_equal(f.can_dlc, 1);
      assert_int_equal(f.data[0], sts[i]);
      uint8_t n;
      enum tb_co_nmt_state s;
      assert_int_equal(tb_co_hb_decode(&f, &n, &s), 0);
      assert_int_equal(n, node);
      assert_int_equal(s, sts[i]);
    }
  }
  struct can_frame f;
  assert_int_equal(tb_co_hb_encode(&f, 0, TB_CO_NMT_PREOP), TB_EINVAL);
  assert_int_equal(tb_co_hb_encode(&f, 128, TB_CO_NMT_PREOP), TB_EINVAL);
  uint8_t n;
  enum tb_co_nmt_state s;
  f = frame(0x705, 2, (const uint8_t[]){0x05, 0});
  assert_int_equal(tb_co_hb_decode(&f, &n, &s), TB_EPARSE);
  f = frame(0x705, 1, (const uint8_t[]){0x06});
  assert_int_equal(tb_co_hb_decode(&f, &n, &s), TB_EPARSE); /* no such state */
  f = frame(0x705, 1, (const uint8_t[]){0x85});
  assert_int_equal(tb_co_hb_decode(&f, &n, &s), TB_EPARSE); /* toggle bit set */
  f = frame(0x700, 1, (const uint8_t[]){0x05});
  assert_int_equal(tb_co_hb_decode(&f, &n, &s), TB_ENOENT); /* node 0 */
}

static void test_emcy(void **state)
{
  (void)state;
  struct tb_co_emcy e = {.code = 0x8130, .reg = 0x11, .mfr = {1, 2, 3, 4, 5}}, d;
  struct can_frame f;
  assert_int_equal(tb_co_emcy_encode(&f, 3, &e), 0);
  assert_int_equal(f.can_id, 0x083);
  assert_int_equal(f.can_dlc, 8);
  const uint8_t want[8] = {0x30, 0x81, 0x11, 1, 2, 3, 4, 5}; /* code little-endian */
  assert_memory_equal(f.data, want, 8);
  uint8_t n;
  assert_int_equal(tb_co_emcy_decode(&f, &n, &d), 0);
  assert_int_equal(n, 3);
  assert_int_equal(d.code, e.code);
  assert_int_equal(d.reg, e.reg);
  assert_memory_equal(d.mfr, e.mfr, 5);
  f.can_dlc = 7;
  assert_int_equal(tb_co_emcy_decode(&f, &n, &d), TB_EPARSE);
  f = frame(0x080, 8, NULL);
  assert_int_equal(tb_co_emcy_decode(&f, &n, &d), TB_ENOENT); /* that is SYNC */
}

static void sdo_round_trip(enum tb_co_sdo_kind kind, bool from_server, uint8_t size, uint32_t value,
                           uint8_t want_cs)
{
  struct tb_co_sdo s = {.kind = kind, .index = 0x6076, .sub = 0, .size = size, .value = value};
  if (kind == TB_CO_SDO_ABORT)
    s.abort_code = value;
  struct can_frame f;
  assert_int_equal(tb_co_sdo_encode(&f, 5, from_server, &s), 0);
  assert_int_equal(f.can_id, (from_server ? 0x580u : 0x600u) + 5u);
  assert_int_equal(f.can_dlc, 8);
  assert_int_equal(f.data[0], want_cs);
  assert_int_equal(f.data[1], 0x76);
  assert_int_equal(f.data[2], 0x60);
  struct tb_co_sdo d;
  uint8_t n;
  bool srv;
  assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), 0);
  assert_int_equal(n, 5);
  assert_true(srv == from_server);
  assert_int_equal(d.kind, kind);
  assert_int_equal(d.index, 0x6076);
  if (kind == TB_CO_SDO_DOWNLOAD_REQ || kind == TB_CO_SDO_UPLOAD_RSP) {
    assert_int_equal(d.size, size);
    assert_int_equal(d.value, value);
  }
  if (kind == TB_CO_SDO_ABORT)
    assert_int_equal(d.abort_code, value);
}

static void test_sdo(void **state)
{
  (void)state;
  /* Command specifiers from CiA 301: expedited with size, n = 4 - size in bits 2-3. */
  sdo_round_trip(TB_CO_SDO_DOWNLOAD_REQ, false, 1, 0xAB, 0x2F);
  sdo_round_trip(TB_CO_SDO_DOWNLOAD_REQ, false, 2, 0xABCD, 0x2B);
  sdo_round_trip(TB_CO_SDO_DOWNLOAD_REQ, false, 3, 0xABCDEF, 0x27);
  sdo_round_trip(TB_CO_SDO_DOWNLOAD_REQ, false, 4, 0xDEADBEEF, 0x23);
  sdo_round_trip(TB_CO_SDO_DOWNLOAD_RSP, true, 0, 0, 0x60);
  sdo_round_trip(TB_CO_SDO_UPLOAD_REQ, false, 0, 0, 0x40);
  sdo_round_trip(TB_CO_SDO_UPLOAD_RSP, true, 1, 0x0A, 0x4F);
  sdo_round_trip(TB_CO_SDO_UPLOAD_RSP, true, 2, 0x1234, 0x4B);
  sdo_round_trip(TB_CO_SDO_UPLOAD_RSP, true, 3, 0x123456, 0x47);
  sdo_round_trip(TB_CO_SDO_UPLOAD_RSP, true, 4, 0x12345678, 0x43);
  sdo_round_trip(TB_CO_SDO_ABORT, true, 0, TB_CO_SDO_ABORT_NO_OBJECT, 0x80);
  sdo_round_trip(TB_CO_SDO_ABORT, false, 0, TB_CO_SDO_ABORT_TIMEOUT, 0x80);

  /* Byte layout of a download of 0x6076 = 1000000 mN*m to node 5. */
  struct tb_co_sdo s = {
      .kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x6076, .sub = 0, .size = 4, .value = 1000000};
  struct can_frame f;
  assert_int_equal(tb_co_sdo_encode(&f, 5, false, &s), 0);
  const uint8_t want[8] = {0x23, 0x76, 0x60, 0x00, 0x40, 0x42, 0x0F, 0x00};
  assert_memory_equal(f.data, want, 8);

  /* Bad input to the encoder. */
  s.size = 2; /* value does not fit in 2 bytes */
  assert_int_equal(tb_co_sdo_encode(&f, 5, false, &s), TB_EINVAL);
  s.size = 5;
  assert_int_equal(tb_co_sdo_encode(&f, 5, false, &s), TB_EINVAL);
  s.size = 4;
  assert_int_equal(tb_co_sdo_encode(&f, 0, false, &s), TB_EINVAL);

  /* Frames the decoder refuses. */
  struct tb_co_sdo d;
  uint8_t n;
  bool srv;
  static const uint8_t bad_client[][8] = {
      {0x21, 0x76, 0x60, 0x00, 0x10, 0, 0, 0}, /* segmented download initiate */
      {0x00, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* download segment, toggle 0 */
      {0x10, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* download segment, toggle 1 */
      {0x60, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* upload segment request, toggle 0 */
      {0x70, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* upload segment request, toggle 1 */
      {0xC0, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* block download */
      {0xA0, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* block upload */
      {0x81, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* abort with stray bits */
      {0x41, 0x76, 0x60, 0x00, 0, 0, 0, 0},    /* upload request with stray bits */
  };
  for (size_t i = 0; i < sizeof bad_client / sizeof bad_client[0]; i++) {
    f = frame(0x605, 8, bad_client[i]);
    assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), TB_EPARSE);
    assert_int_equal(d.index, 0x6076); /* index kept for the abort */
  }
  static const uint8_t bad_server[][8] = {
      {0x41, 0x76, 0x60, 0x00, 4, 0, 0, 0}, /* segmented upload response */
      {0x00, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* upload segment, toggle 0 */
      {0x10, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* upload segment, toggle 1 */
      {0x20, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* download segment response toggle 0 */
      {0x30, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* download segment response toggle 1 */
      {0x61, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* download response with stray bits */
      {0x23, 0x76, 0x60, 0x00, 0, 0, 0, 0}, /* a request on the response COB-ID */
  };
  for (size_t i = 0; i < sizeof bad_server / sizeof bad_server[0]; i++) {
    f = frame(0x585, 8, bad_server[i]);
    assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), TB_EPARSE);
  }
  f = frame(0x605, 4, (const uint8_t[]){0x40, 0x76, 0x60, 0});
  assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), TB_EPARSE); /* DLC 4 */
  f = frame(0x580, 8, NULL);
  assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), TB_ENOENT); /* node 0 */
  f = frame(0x680, 8, NULL);
  assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), TB_ENOENT);
  /* Expedited without size indication: 4 bytes. */
  f = frame(0x605, 8, (const uint8_t[]){0x22, 0x17, 0x10, 0, 0x64, 0, 0, 0});
  assert_int_equal(tb_co_sdo_decode(&f, &n, &srv, &d), 0);
  assert_int_equal(d.size, 4);
  assert_int_equal(d.value, 100);
}

static void test_pdos(void **state)
{
  (void)state;
  struct can_frame f;
  struct tb_co_drive_rpdo r = {.controlword = 0x000F,
                               .target_torque_pm = -1234,
                               .target_velocity = -3141593},
                          r2;
  assert_int_equal(tb_co_drive_rpdo_encode(&f, 2, &r), 0);
  assert_int_equal(f.can_id, 0x202);
  assert_int_equal(f.can_dlc, 8);
  /* -1234 = 0xFB2E, -3141593 = 0xFFD01027 (two's complement, little-endian). */
  const uint8_t want_r[8] = {0x0F, 0x00, 0x2E, 0xFB, 0x27, 0x10, 0xD0, 0xFF};
  assert_memory_equal(f.data, want_r, 8);
  assert_int_equal(tb_co_drive_rpdo_decode(&f, 2, &r2), 0);
  assert_int_equal(r2.controlword, r.controlword);
  assert_int_equal(r2.target_torque_pm, r.target_torque_pm);
  assert_int_equal(r2.target_velocity, r.target_velocity);
  assert_int_equal(tb_co_drive_rpdo_decode(&f, 3, &r2), TB_ENOENT);
  f.can_dlc = 4;
  assert_int_equal(tb_co_drive_rpdo_decode(&f, 2, &r2), TB_EPARSE);

  struct tb_co_drive_tpdo t = {.statusword = 0x1237,
                               .torque_actual_pm = 32767,
                               .velocity_actual = INT32_MIN},
                          t2;
  assert_int_equal(tb_co_drive_tpdo_encode(&f, 2, &t), 0);
  assert_int_equal(f.can_id, 0x182);
  assert_int_equal(tb_co_drive_tpdo_decode(&f, 2, &t2), 0);
  assert_int_equal(t2.statusword, t.statusword);
  assert_int_equal(t2.torque_actual_pm, t.torque_actual_pm);
  assert_int_equal(t2.velocity_actual, t.velocity_actual);
  f.can_dlc = 9;
  assert_int_equal(tb_co_drive_tpdo_decode(&f, 2, &t2), TB_EPARSE);

  struct tb_co_sensor_tpdo s = {.shaft_torque = -5928030, .shaft_speed = 123456}, s2;
  assert_int_equal(tb_co_sensor_tpdo_encode(&f, 3, &s), 0);
  assert_int_equal(f.can_id, 0x183);
  assert_int_equal(tb_co_sensor_tpdo_decode(&f, 3, &s2), 0);
  assert_int_equal(s2.shaft_torque, s.shaft_torque);
  assert_int_equal(s2.shaft_speed, s.shaft_speed);
  f.can_id |= CAN_RTR_FLAG;
  assert_int_equal(tb_co_sensor_tpdo_decode(&f, 3, &s2), TB_ENOENT);
}

static void test_scaling(void **state)
{
  (void)state;
  int16_t pm;
  /* Gear 10, rated 1000 N*m: 5928.03 N*m at the sprocket (paper, load test) is 592.803 N*m
   * at the motor = 592.803 per mille, rounded to 593. */
  assert_int_equal(tb_co_torque_nm_to_pm(5928.03, 10.0, 1000.0, &pm), 0);
  assert_int_equal(pm, 593);
  /* Back: 593 per mille = 5930 N*m; the error is within half a step (5 N*m). */
  assert_true(fabs(tb_co_torque_pm_to_nm(pm, 10.0, 1000.0) - 5930.0) < 1e-9);
  assert_int_equal(tb_co_torque_nm_to_pm(-1e9, 10.0, 1000.0, &pm), TB_ERANGE);
  assert_int_equal(pm, -32767);
  assert_int_equal(tb_co_torque_nm_to_pm(1e9, 10.0, 1000.0, &pm), TB_ERANGE);
  assert_int_equal(pm, 32767);
  assert_int_equal(tb_co_torque_nm_to_pm(NAN, 10.0, 1000.0, &pm), TB_EINVAL);
  assert_int_equal(tb_co_torque_nm_to_pm(1.0, 0.0, 1000.0, &pm), TB_EINVAL);
  assert_int_equal(tb_co_torque_nm_to_pm(1.0, 1.0, -1.0, &pm), TB_EINVAL);

  int32_t c;
  /* 3000 rpm = 314.159 rad/s = 3141593 counts of 1e-4 rad/s. */
  assert_int_equal(tb_co_velocity_from_rad_s(3000.0 * 2.0 * M_PI / 60.0, &c), 0);
  assert_int_equal(c, 3141593);
  /* Round trip within half a count (5e-5 rad/s). */
  assert_true(fabs(tb_co_velocity_to_rad_s(c) - 100.0 * M_PI) < 5e-5);
  assert_int_equal(tb_co_velocity_from_rad_s(1e6, &c), TB_ERANGE);
  assert_int_equal(c, INT32_MAX);
  assert_int_equal(tb_co_velocity_from_rad_s(NAN, &c), TB_EINVAL);
  assert_int_equal(tb_co_shaft_torque_from_nm(-5928.03, &c), 0);
  assert_int_equal(c, -5928030);
  assert_true(fabs(tb_co_shaft_torque_to_nm(c) + 5928.03) < 5e-4); /* half a count */
  assert_int_equal(tb_co_shaft_torque_from_nm(-1e7, &c), TB_ERANGE);
}

static void test_bus_load(void **state)
{
  (void)state;
  /* Hand count (Davis et al. 2007, standard id): 8 data bytes: 34 + 64 stuffable bits
   * -> floor(97 / 4) = 24 stuff bits; 34 + 64 + 13 + 24 = 135. No data: 34 + 13 + 8 = 55.
   * One byte: 34 + 8 + 13 + floor(41 / 4) = 65. */
  assert_int_equal(tb_co_frame_bits_worst(8), 135);
  assert_int_equal(tb_co_frame_bits_worst(0), 55);
  assert_int_equal(tb_co_frame_bits_worst(1), 65);
  assert_int_equal(tb_co_frame_bits_worst(9), 135);
  double load;
  /* 1 kHz: (55 + 3 * 135) bit = 460 bit per SYNC -> 460 kbit/s, plus 3 heartbeats of 65 bit
   * every 0.1 s = 1950 bit/s: 461950 / 1e6. Exact in binary to 1e-12. */
  assert_int_equal(tb_co_bus_load(1000.0, 1e6, 0.1, &load), 0);
  assert_true(fabs(load - 0.46195) < 1e-12);
  assert_true(load < TB_CO_BUS_LOAD_MAX);
  assert_int_equal(tb_co_bus_load(5000.0, 1e6, 0.0, &load), 0);
  assert_true(fabs(load - 2.3) < 1e-12); /* 5 kHz does not fit on 1 Mbit/s */
  assert_int_equal(tb_co_bus_load(0.0, 1e6, 0.1, &load), TB_EINVAL);
  assert_int_equal(tb_co_bus_load(1000.0, 0.0, 0.1, &load), TB_EINVAL);
  assert_int_equal(tb_co_bus_load(1000.0, 1e6, -1.0, &load), TB_EINVAL);
  assert_int_equal(tb_co_bus_load(1000.0, 1e6, 0.1, NULL), TB_EINVAL);
}

static void test_null_args(void **state)
{
  (void)state;
  struct can_frame f = frame(0x080, 0, NULL);
  assert_int_equal(tb_co_sync_encode(NULL), TB_EINVAL);
  assert_int_equal(tb_co_sync_decode(NULL), TB_EINVAL);
  assert_int_equal(tb_co_hb_decode(&f, NULL, NULL), TB_EINVAL);
  assert_int_equal(tb_co_emcy_encode(&f, 1, NULL), TB_EINVAL);
  assert_int_equal(tb_co_sdo_decode(&f, NULL, NULL, NULL), TB_EINVAL);
  assert_int_equal(tb_co_drive_rpdo_encode(&f, 1, NULL), TB_EINVAL);
  assert_int_equal(tb_co_drive_tpdo_decode(&f, 0, NULL), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_nmt),       cmocka_unit_test(test_sync),
      cmocka_unit_test(test_heartbeat), cmocka_unit_test(test_emcy),
      cmocka_unit_test(test_sdo),       cmocka_unit_test(test_pdos),
      cmocka_unit_test(test_scaling),   cmocka_unit_test(test_bus_load),
      cmocka_unit_test(test_null_args),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
