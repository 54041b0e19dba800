/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for tb_wire: the deploy vehicle and profile survive a round trip through the DDS
 * types field for field; bad samples are rejected with the field named; a station's sample
 * survives its round trip field for field, batches keep one run and one start each, and
 * every field of a station's status reaches the DDS sample. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>

#include "tb/vehicle_file.h"
#include "tb/wire.h"

static const char *src_dir;

static void test_vehicle_round_trip(void **state)
{
  (void)state;
  char path[512], err[256];
  snprintf(path, sizeof path, "%s/deploy/vehicles/tracked-30t.yaml", src_dir);
  static struct tb_veh_file vf;
  assert_int_equal(tb_veh_file_load_vehicle(path, &vf, err, sizeof err), TB_OK);
  tb_VehicleParams dds;
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "tracked-30t", "cal-1", &dds);
  assert_string_equal(dds.vehicle_id, "tracked-30t");
  assert_string_equal(dds.calibration_id, "cal-1");
  struct tb_veh_params back;
  memset(&back, 0, sizeof back); /* padding too: the comparison below is byte for byte */
  double share = 0.0;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_OK);
  /* Every field is copied exactly: the structs compare equal byte for byte. */
  assert_memory_equal(&back, &vf.params, sizeof back);
  assert_true(share == 0.5);
  /* The paper's vehicle: J_e within 0.5 % of 2723.6. */
  assert_true(dds.equivalent_inertia_kgm2 > 2723.6 * 0.995 &&
              dds.equivalent_inertia_kgm2 < 2723.6 * 1.005);
}

static void test_vehicle_rejections_name_the_field(void **state)
{
  (void)state;
  char path[512], err[256];
  snprintf(path, sizeof path, "%s/deploy/vehicles/tracked-30t.yaml", src_dir);
  static struct tb_veh_file vf;
  assert_int_equal(tb_veh_file_load_vehicle(path, &vf, err, sizeof err), TB_OK);
  tb_VehicleParams dds;
  struct tb_veh_params back;
  double share;
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "v", "", &dds);
  dds.mass_kg = -5.0;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "vehicle_params.mass_kg"));
  tb_wire_vehicle_to_dds(&vf.params, 1.5, "v", "", &dds);
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "vehicle_params.left_share: 1.5"));
  tb_wire_vehicle_to_dds(&vf.params, 0.5, "v", "", &dds);
  dds.road_load_model = (tb_RoadLoadModel)7;
  assert_int_equal(tb_wire_vehicle_from_dds(&dds, &back, &share, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "road_load_model"));
}

static void test_profile_round_trip_and_checks(void **state)
{
  (void)state;
  char path[512], err[256], name[64];
  snprintf(path, sizeof path, "%s/deploy/profiles/paper-5.3-slope.yaml", src_dir);
  static struct tb_veh_profile p, back;
  assert_int_equal(tb_veh_file_load_profile(path, &p, name, sizeof name, err, sizeof err), TB_OK);
  static tb_SlopeSegment buf[TB_VEH_MAX_SEGMENTS];
  tb_SlopeProfile dds;
  tb_wire_profile_to_dds(&p, "paper-5.3", buf, &dds);
  assert_int_equal(dds.segments._length, p.n);
  assert_int_equal(tb_wire_profile_from_dds(&dds, 4.0, &back, err, sizeof err), TB_OK);
  assert_int_equal(back.n, p.n);
  for (size_t i = 0; i < p.n; i++) {
    assert_true(back.seg[i].length_m == p.seg[i].length_m);
    assert_true(back.seg[i].grade_rad == p.seg[i].grade_rad);
    assert_true(back.start_m[i] == p.start_m[i]);
  }
  /* A 2 m inner segment is shorter than a 4 m track contact. */
  tb_SlopeSegment shortseg[3] = {{10.0, 0.0}, {2.0, 0.05}, {10.0, 0.1}};
  tb_SlopeProfile s = {.segments = {._buffer = shortseg, ._length = 3, ._maximum = 3}};
  assert_int_equal(tb_wire_profile_from_dds(&s, 4.0, &back, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "slope_profile.segments[1]"));
  s.segments._length = 0;
  assert_int_equal(tb_wire_profile_from_dds(&s, 4.0, &back, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "0 segments"));
}

static void test_id_check(void **state)
{
  (void)state;
  char err[128];
  assert_int_equal(tb_wire_id_check("tracked-30t", err, sizeof err), TB_OK);
  assert_int_equal(tb_wire_id_check("", err, sizeof err), TB_ERANGE);
  assert_int_equal(tb_wire_id_check("with space", err, sizeof err), TB_ERANGE);
  assert_int_equal(tb_wire_id_check("0123456789012345678901234567890123", err, sizeof err),
                   TB_ERANGE);
  assert_non_null(strstr(err, "longer than 32"));
}

/* A record and timing with a value of its own in every field (none 0, none equal). */
static void distinct_sample(struct tb_stc_sample *s, struct tb_wire_cycle_timing *tm, uint64_t seq)
{
  *s = (struct tb_stc_sample){.seq = seq,
                              .torque_meas_nm = 5957.2,
                              .speed_meas_rad_s = 10.5,
                              .target_speed_rad_s = 10.25,
                              .target_accel_rad_s2 = 0.63,
                              .torque_cmd_nm = 5900.125,
                              .dob_estimate_nm = -31.5,
                              .distance_m = 1234.5,
                              .grade_rad = 0.0875,
                              .inclination_rad = 0.0625,
                              .road_torque_nm = 4204.0};
  *tm = (struct tb_wire_cycle_timing){.t_mono_ns = 123456789012LL,
                                      .t_real_ns = 1700000000123456789LL,
                                      .cycle_time_ns = 45678,
                                      .wakeup_latency_ns = -1234};
}

static void test_sample_round_trip(void **state)
{
  (void)state;
  struct tb_stc_sample s, back;
  struct tb_wire_cycle_timing tm, tm_back;
  distinct_sample(&s, &tm, 0x123456789abULL);
  tb_StationSample d;
  memset(&d, 0xa5, sizeof d);
  tb_wire_sample_to_dds(&s, &tm, &d);
  /* Every IDL field by name (a field the conversion forgot would keep the 0xa5 pattern). */
  assert_true(d.seq == s.seq);
  assert_true(d.t_mono_ns == tm.t_mono_ns && d.t_real_ns == tm.t_real_ns);
  assert_true(d.torque_meas_nm == s.torque_meas_nm && d.speed_meas_rad_s == s.speed_meas_rad_s);
  assert_true(d.target_speed_rad_s == s.target_speed_rad_s);
  assert_true(d.target_accel_rad_s2 == s.target_accel_rad_s2);
  assert_true(d.torque_cmd_nm == s.torque_cmd_nm && d.dob_estimate_nm == s.dob_estimate_nm);
  assert_true(d.distance_m == s.distance_m && d.grade_rad == s.grade_rad);
  assert_true(d.inclination_rad == s.inclination_rad && d.road_torque_nm == s.road_torque_nm);
  assert_true(d.cycle_time_ns == tm.cycle_time_ns);
  assert_true(d.wakeup_latency_ns == tm.wakeup_latency_ns);
  /* And back: the structs compare equal byte for byte. */
  memset(&back, 0x5a, sizeof back);
  memset(&tm_back, 0x5a, sizeof tm_back);
  tb_wire_sample_from_dds(&d, &back, &tm_back);
  assert_memory_equal(&back, &s, sizeof s);
  assert_memory_equal(&tm_back, &tm, sizeof tm);
  tb_wire_sample_from_dds(&d, &back, NULL); /* the timing is optional */
  assert_memory_equal(&back, &s, sizeof s);
}

static void test_batch_rules(void **state)
{
  (void)state;
  static tb_StationSample buf[200];
  tb_StationSampleBatch b;
  struct tb_stc_sample s;
  struct tb_wire_cycle_timing tm;
  tb_wire_batch_init(&b, tb_SIDE_RIGHT, buf, 3);
  assert_int_equal(b.side, tb_SIDE_RIGHT);
  assert_int_equal(b.samples._maximum, 3);
  assert_int_equal(b.samples._length, 0);
  assert_false(tb_wire_batch_full(&b));
  distinct_sample(&s, &tm, 0);
  assert_true(tb_wire_batch_continues(&b, "run-1", 0)); /* empty: anything */
  assert_int_equal(tb_wire_batch_add(&b, "run-1", &s, &tm), TB_OK);
  assert_string_equal(b.run_id, "run-1");
  s.seq = 1;
  assert_int_equal(tb_wire_batch_add(&b, "run-1", &s, &tm), TB_OK);
  /* Another run, or the same run started again, does not join. */
  assert_false(tb_wire_batch_continues(&b, "run-2", 2));
  assert_false(tb_wire_batch_continues(&b, "run-1", 0));
  s.seq = 0;
  assert_int_equal(tb_wire_batch_add(&b, "run-1", &s, &tm), TB_ESTATE);
  assert_int_equal(tb_wire_batch_add(&b, "run-2", &s, &tm), TB_ESTATE);
  s.seq = 2;
  assert_int_equal(tb_wire_batch_add(&b, "run-1", &s, &tm), TB_OK);
  assert_true(tb_wire_batch_full(&b));
  s.seq = 3;
  assert_int_equal(tb_wire_batch_add(&b, "run-1", &s, &tm), TB_ENOSPC);
  assert_int_equal(b.samples._length, 3);
  for (uint32_t i = 0; i < 3; i++)
    assert_true(buf[i].seq == i && buf[i].t_mono_ns == tm.t_mono_ns);
  /* Sent: empty again, the next run may start. */
  b.samples._length = 0;
  assert_true(tb_wire_batch_continues(&b, "run-2", 0));
  /* The buffer is bounded by the IDL's 128. */
  tb_wire_batch_init(&b, tb_SIDE_LEFT, buf, 200);
  assert_int_equal(b.samples._maximum, 128);
}

static void test_status_every_field(void **state)
{
  (void)state;
  struct tb_wire_status in;
  memset(&in, 0, sizeof in);
  in.side = tb_SIDE_RIGHT;
  in.state = TB_ST_RUNNING;
  in.mode = TB_STC_INERTIA;
  in.command_seq = 77;
  snprintf(in.run_id, sizeof in.run_id, "run-42");
  snprintf(in.message, sizeof in.message, "all well");
  in.alarm_action[TB_ALARM_OVERSPEED] = TB_SAFETY_WARN;
  in.alarm_t_real_ns[TB_ALARM_OVERSPEED] = 1111;
  in.alarm_action[TB_ALARM_STOP_TIMEOUT] = TB_SAFETY_ESTOP;
  in.alarm_t_real_ns[TB_ALARM_STOP_TIMEOUT] = 2222;
  in.control_rate_hz = 5000.0;
  in.cycles = 123456789;
  in.overruns = 3;
  in.latency_p99_ns = 4567;
  in.latency_max_ns = 5000000000LL; /* above an IDL long: clamped, not wrapped */
  in.cycle_time_max_ns = 8910;
  in.samples_published = 98765;
  in.ring_overflows = 2;
  in.can = (struct tb_can_stats){.rx_frames = 1001,
                                 .tx_frames = 1002,
                                 .error_frames = 7,
                                 .tx_dropped = 1,
                                 .rx_overflow_drops = 2,
                                 .rx_lost = 4,
                                 .bus_load = 0.375,
                                 .bus_off = true};
  in.lockstep_paced = true;
  in.lockstep_held = true;
  in.lockstep_cycle = 555;
  in.run_samples = 444;
  tb_Alarm alarms[TB_WIRE_STATUS_ALARMS_MAX];
  tb_StationStatus d;
  memset(&d, 0xa5, sizeof d);
  assert_int_equal(tb_wire_status_to_dds(&in, alarms, TB_WIRE_STATUS_ALARMS_MAX, &d), TB_OK);
  assert_int_equal(d.side, tb_SIDE_RIGHT);
  assert_int_equal(d.state, tb_STATE_RUNNING);
  assert_int_equal(d.mode, tb_MODE_INERTIA);
  assert_int_equal(d.command_seq, 77);
  assert_string_equal(d.run_id, "run-42");
  assert_string_equal(d.message, "all well");
  assert_true(d.control_rate_hz == 5000.0);
  assert_true(d.cycles == 123456789 && d.overruns == 3);
  assert_int_equal(d.wakeup_latency_p99_ns, 4567);
  assert_int_equal(d.wakeup_latency_max_ns, INT32_MAX);
  assert_int_equal(d.cycle_time_max_ns, 8910);
  assert_true(d.samples_published == 98765 && d.ring_overflows == 2);
  assert_true(d.can_rx_frames == 1001 && d.can_tx_frames == 1002 && d.can_errors == 7);
  assert_true(d.can_drops == 7); /* 1 + 2 + 4: every frame lost */
  assert_true(d.can_bus_load == 0.375 && d.can_bus_off);
  assert_true(d.lockstep_paced && d.lockstep_held);
  assert_true(d.lockstep_cycle == 555 && d.run_samples == 444);
  /* The latch in code order, severity = action, text = name. */
  assert_int_equal(d.alarms._length, 2);
  assert_true(d.alarms._buffer == alarms && !d.alarms._release);
  assert_int_equal(alarms[0].code, tb_ALARM_OVERSPEED);
  assert_int_equal(alarms[0].severity, tb_SEV_WARN);
  assert_true(alarms[0].t_real_ns == 1111);
  assert_string_equal(alarms[0].text, tb_safety_alarm_name(TB_ALARM_OVERSPEED));
  assert_int_equal(alarms[1].code, tb_ALARM_STOP_TIMEOUT);
  assert_int_equal(alarms[1].severity, tb_SEV_ESTOP);
  assert_true(alarms[1].t_real_ns == 2222);

  /* Refused parameters: an IDLE station shows them first, with its message. */
  in.state = TB_ST_IDLE;
  in.reject_t_real_ns = 3333;
  snprintf(in.message, sizeof in.message, "vehicle_params.mass_kg: -5 is below 0");
  assert_int_equal(tb_wire_status_to_dds(&in, alarms, TB_WIRE_STATUS_ALARMS_MAX, &d), TB_OK);
  assert_int_equal(d.alarms._length, 3);
  assert_int_equal(alarms[0].code, tb_ALARM_PARAM_REJECTED);
  assert_int_equal(alarms[0].severity, tb_SEV_WARN);
  assert_true(alarms[0].t_real_ns == 3333);
  assert_string_equal(alarms[0].text, "vehicle_params.mass_kg: -5 is below 0");
  /* ... not once it has left IDLE; a refused set point shows at the status's time. */
  in.state = TB_ST_READY;
  assert_int_equal(tb_wire_status_to_dds(&in, alarms, TB_WIRE_STATUS_ALARMS_MAX, &d), TB_OK);
  assert_int_equal(d.alarms._length, 2);
  in.setpoint_rejected = true;
  in.now_real_ns = 4444;
  assert_int_equal(tb_wire_status_to_dds(&in, alarms, TB_WIRE_STATUS_ALARMS_MAX, &d), TB_OK);
  assert_int_equal(d.alarms._length, 3);
  assert_true(alarms[0].code == tb_ALARM_PARAM_REJECTED && alarms[0].t_real_ns == 4444);
  /* A short buffer: the first alarms go, the call says so. */
  assert_int_equal(tb_wire_status_to_dds(&in, alarms, 2, &d), TB_ENOSPC);
  assert_int_equal(d.alarms._length, 2);
  assert_int_equal(tb_wire_status_to_dds(NULL, alarms, 2, &d), TB_EINVAL);
  assert_int_equal(tb_wire_status_to_dds(&in, NULL, 2, &d), TB_EINVAL);
}

int main(int argc, char **argv)
{
  src_dir = argc > 1 ? argv[1] : ".";
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_vehicle_round_trip),
      cmocka_unit_test(test_vehicle_rejections_name_the_field),
      cmocka_unit_test(test_profile_round_trip_and_checks),
      cmocka_unit_test(test_id_check),
      cmocka_unit_test(test_sample_round_trip),
      cmocka_unit_test(test_batch_rules),
      cmocka_unit_test(test_status_every_field),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
