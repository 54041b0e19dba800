/* SPDX-License-Identifier: Apache-2.0 */
/* The station cycle (tb_stc_cycle) against the bench simulator's core (tb_bsim) on an
 * in-memory bus, in lock-step on simulated time: CANopen start-up, the torque mode against
 * the flywheel rig's physics, and every fault the cycle maps from the bus or takes as input
 * (docs/station.md), each ending in the state and drive action the table there gives. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/bsim.h"
#include "tb/plant_bench.h"
#include "tb/station_cycle.h"
#include "tb/station_file.h"

#define MS        1000000LL
#define PERIOD_NS (1 * MS)
#define RATE_HZ   1000.0
/* flywheel.yaml: bench 507 kg·m² + 400 kg·m² of plates through 1:2.36 */
#define J_FLYWHEEL_EQ (507.0 + 400.0 * 2.36 * 2.36)

/* One station (the flywheel rig has one side: left) and the simulated bench. */
struct fixture {
  tb_bsim *sim;
  struct tb_stc core;
  struct tb_co_master co;
  struct tb_stc_cycle cyc;
  struct tb_stc_vehicle veh;
  struct tb_stc_cycle_in in;
  struct tb_stc_cycle_out out;
  int64_t t_co;  /* station time */
  uint32_t seq;  /* command numbers */
  uint64_t tpdo; /* TPDO1s of the drive and the sensor received */
};

/* A test's change to the station file's measured-torque limit (0: the default). */
static double g_torque_limit_nm;

static const char *source_dir(void)
{
  const char *d = getenv("TB_SOURCE_DIR");
  return d ? d : ".";
}

static void open_fixture(struct fixture *f, const char *faults)
{
  memset(f, 0, sizeof *f);
  char path[512], err[512] = "";
  snprintf(path, sizeof path, "%s/deploy/benches/flywheel.yaml", source_dir());
  struct tb_bsim_cfg bc;
  memset(&bc, 0, sizeof bc);
  if (tb_plant_bench_load(path, &bc.plant, &bc.faults, err, sizeof err))
    fail_msg("%s", err);
  if (faults && tb_plant_faults_parse_list(&bc.faults, faults, err, sizeof err))
    fail_msg("faults: %s", err);
  bc.bus[0] = true;
  bc.drive_node = 5;
  bc.sensor_node = 6;
  bc.period_ns = PERIOD_NS;
  bc.clock = TB_PLANT_CLOCK_LOCKSTEP;
  bc.seed = 3;
  bc.rated_torque_nm = 1000;
  bc.quick_stop_ramp_ns = 20 * MS;
  bc.epoch_ns = 1000 * MS;
  if (tb_bsim_create(&f->sim, &bc, err, sizeof err))
    fail_msg("tb_bsim_create: %s", err);

  /* The station file's defaults, as tb-station without a file. */
  struct tb_stc_settings set;
  tb_stc_settings_default(&set);
  if (g_torque_limit_nm > 0)
    set.torque_limit_nm = g_torque_limit_nm;
  g_torque_limit_nm = 0.0; /* for this fixture only */
  struct tb_stc_cfg sc;
  tb_stc_settings_apply(&set, 1.0 / RATE_HZ, &sc);
  assert_int_equal(tb_stc_init(&f->core, &sc, err, sizeof err), TB_OK);
  struct tb_co_master_cfg mc = {.master_node_id = 1,
                                .drive_node_id = 5,
                                .sensor_node_id = 6,
                                .sync_period_ns = PERIOD_NS,
                                .master_hb_ms = 50,
                                .drive_hb_ms = 50,
                                .sensor_hb_ms = 50,
                                .drive_hb_timeout_ms = 200,
                                .sensor_hb_timeout_ms = 200,
                                .drive_master_timeout_ms = 200,
                                .sdo_timeout_ns = 100 * MS,
                                .sdo_retries = 3,
                                .boot_timeout_ns = 5000 * MS,
                                .rated_torque_nm = 5000,
                                .gear_ratio = 1.0,
                                .mode = TB_CO402_MODE_CST,
                                .bitrate_bps = 1e6};
  assert_int_equal(tb_co_master_init(&f->co, &mc, err, sizeof err), TB_OK);
  assert_int_equal(tb_stc_cycle_init(&f->cyc, &f->core, &f->co, 1.0 / RATE_HZ), TB_OK);
  assert_int_equal(tb_stc_cycle_init(NULL, &f->core, &f->co, 1e-3), TB_EINVAL);
  assert_int_equal(tb_stc_cycle_init(&f->cyc, &f->core, &f->co, 0.0), TB_EINVAL);
  assert_int_equal(tb_stc_cycle_init(&f->cyc, &f->core, &f->co, 1.0 / RATE_HZ), TB_OK);

  /* A flat road for the configure step (the torque mode does not use the model). */
  assert_int_equal(tb_stc_vehicle_prepare_flat(&f->veh, &sc, err, sizeof err), TB_OK);
  f->in = (struct tb_stc_cycle_in){.master_alive = true};
}

static void close_fixture(struct fixture *f)
{
  tb_stc_vehicle_release(&f->veh);
  tb_bsim_destroy(&f->sim);
}

/* One period: the cycle, its frames to the bench, the step, the answers back. */
static void period(struct fixture *f, const struct tb_stc_command *cmds, size_t n)
{
  f->t_co += PERIOD_NS;
  assert_int_equal(tb_stc_cycle_step(&f->cyc, f->t_co, f->t_co, &f->in, cmds, n, &f->out), TB_OK);
  for (size_t i = 0; i < f->out.n_frames; i++)
    assert_true(tb_bsim_rx(f->sim, 0, &f->out.frames[i], f->t_co) >= 0);
  while (tb_bsim_step_due(f->sim))
    assert_int_equal(tb_bsim_step(f->sim, f->t_co), TB_OK);
  struct can_frame rx[64];
  size_t k = 0;
  assert_int_equal(tb_bsim_poll_tx(f->sim, 0, f->t_co, rx, 64, &k), TB_OK);
  for (size_t i = 0; i < k; i++) {
    uint32_t id = rx[i].can_id & CAN_SFF_MASK;
    if (id == TB_CO_COB_TPDO1 + 5 || id == TB_CO_COB_TPDO1 + 6)
      f->tpdo++;
    tb_stc_cycle_rx(&f->cyc, &rx[i], f->t_co + PERIOD_NS);
  }
}

static void run(struct fixture *f, int periods)
{
  for (int i = 0; i < periods; i++)
    period(f, NULL, 0);
}

static void command(struct fixture *f, struct tb_stc_command c)
{
  c.command_seq = ++f->seq;
  period(f, &c, 1);
  assert_int_equal(f->cyc.command_taken, f->seq);
}

/* Boot (SDO configuration, NMT start), configure, READY within 1 s of station time. */
static void to_ready(struct fixture *f)
{
  int k = 0;
  while (f->out.co.phase != TB_CO_MASTER_RUNNING && k++ < 1000)
    period(f, NULL, 0);
  assert_int_equal(f->out.co.phase, TB_CO_MASTER_RUNNING);
  assert_true(f->out.sync_sent);
  command(f, (struct tb_stc_command){.kind = TB_STC_CMD_CONFIGURE, .vehicle = &f->veh});
  for (k = 0; k < 1000 && f->out.core.state != TB_ST_READY; k++)
    period(f, NULL, 0);
  assert_int_equal(f->out.core.state, TB_ST_READY);
  assert_true(tb_bsim_inputs(f->sim)->drive_enabled[0]);
}

static void start_torque(struct fixture *f, double torque_nm)
{
  struct tb_stc_command c = {
      .kind = TB_STC_CMD_START, .mode = TB_STC_TORQUE, .torque_nm = torque_nm};
  snprintf(c.run_id, sizeof c.run_id, "cycle-test");
  command(f, c);
  assert_int_equal(f->out.core.state, TB_ST_RUNNING);
  assert_string_equal(f->cyc.run_id, "cycle-test");
}

static bool alarm_latched(const struct fixture *f, enum tb_safety_alarm a)
{
  return tb_safety_alarm_action(&f->core.safety, a) > TB_SAFETY_NONE;
}

/* After a fault: the drive is not left enabled once the wind-down has gone out. */
static void wind_down_leaves_drive_disabled(struct fixture *f)
{
  for (int k = 0; k < 4; k++) {
    f->t_co += PERIOD_NS;
    tb_stc_cycle_wind_down(&f->cyc, f->t_co, k == 3, &f->out);
    for (size_t i = 0; i < f->out.n_frames; i++)
      assert_true(tb_bsim_rx(f->sim, 0, &f->out.frames[i], f->t_co) >= 0);
    while (tb_bsim_step_due(f->sim))
      assert_int_equal(tb_bsim_step(f->sim, f->t_co), TB_OK);
  }
  assert_false(tb_bsim_inputs(f->sim)->drive_enabled[0]);
}

/* Torque mode on the flywheel rig: the true shaft accelerates as J_eq α = T − 24.5 ω − 20
 * (eq. 40 bench friction and the flywheel bearing, referred to the shaft; docs/benchsim.md).
 * 0.5 %: the eq. 39 motor ringing after the start, with the slope taken over 0.5..2 s. */
static void test_torque_mode_physics(void **state)
{
  (void)state;
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  start_torque(&f, 10000.0);
  double st = 0, sw = 0, stt = 0, stw = 0;
  int n = 0;
  for (int k = 1; k <= 2000; k++) {
    period(&f, NULL, 0);
    assert_true(f.out.core.record);
    assert_int_equal(f.out.core.sample.seq, (uint64_t)k);
    if (k >= 500) {
      double t = k * 1e-3, w = tb_bsim_outputs(f.sim)->truth[0].load_speed_rad_s;
      st += t, sw += w, stt += t * t, stw += t * w;
      n++;
    }
  }
  double alpha = (n * stw - st * sw) / (n * stt - st * st), w_mean = sw / n;
  double expect = (10000.0 - 24.5 * w_mean - 20.0) / J_FLYWHEEL_EQ;
  assert_true(fabs(alpha / expect - 1.0) < 0.005);
  assert_int_equal(f.cyc.call_errors, 0);
  assert_true(f.tpdo >= 2 * 2000);
  /* A controlled stop comes to CONFIGURED by itself within its budget. */
  command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_STOP});
  for (int k = 0; k < 20000 && f.out.core.state == TB_ST_STOPPING; k++)
    period(&f, NULL, 0);
  assert_int_equal(f.out.core.state, TB_ST_CONFIGURED);
  assert_false(alarm_latched(&f, TB_ALARM_STOP_TIMEOUT));
  wind_down_leaves_drive_disabled(&f);
  close_fixture(&f);
}

/* A fault on the bench (simulator fault schedule) during a torque run: the cycle's fault
 * policy maps it to the alarm and the state of docs/station.md. */
static void fault_run(const char *faults, enum tb_safety_alarm alarm, enum tb_st_state want,
                      int periods)
{
  static struct fixture f;
  open_fixture(&f, faults);
  to_ready(&f);
  start_torque(&f, 2000.0);
  for (int k = 0; k < periods && !alarm_latched(&f, alarm); k++)
    period(&f, NULL, 0);
  assert_true(alarm_latched(&f, alarm));
  assert_true(f.cyc.alarm_stamp_ns[alarm] > 0); /* stamped with the caller's clock */
  for (int k = 0; k < 3000 && f.out.core.state == TB_ST_STOPPING; k++)
    period(&f, NULL, 0);
  assert_int_equal(f.out.core.state, want);
  run(&f, 200); /* the quick stop's 20 ms ramp and the disable reach the drive */
  wind_down_leaves_drive_disabled(&f);
  close_fixture(&f);
}

/* The drive's EMCY and CiA 402 fault (TB_CO_FAULT_DRIVE_EMCY, _STATE): e-stop. */
static void test_drive_fault_estops(void **state)
{
  (void)state;
  fault_run("t=1.5:drive-fault:code=0x2310:side=left", TB_ALARM_DRIVE_FAULT, TB_ST_ESTOP, 3000);
}

/* A silent drive: its heartbeat times out (200 ms) and the cycle e-stops. */
static void test_silent_node_loses_heartbeat(void **state)
{
  (void)state;
  fault_run("t=1.5:silent-node:node=drive:dur=1", TB_ALARM_HEARTBEAT_LOST, TB_ST_ESTOP, 3000);
}

/* A torque meter stuck at one reading while running: implausible sensor, controlled stop. */
static void test_stuck_sensor_stops(void **state)
{
  (void)state;
  fault_run("t=1.5:stuck-sensor:node=torque", TB_ALARM_SENSOR_IMPLAUSIBLE, TB_ST_FAULT, 3000);
}

/* With the measured-torque limit at 10 kN·m, an 80 kN·m torque spike on the flywheel side
 * of the shaft (2 kN·m run): the meter carries the bench's share, 507 / 2735 of it, about
 * 15 kN·m, above 1.25 × the limit: e-stop. (At the default 45 kN·m a spike that gets there
 * jumps by more than the implausible-jump limit, half the 40 kN·m command limit per ms.) */
static void test_overtorque_estops(void **state)
{
  (void)state;
  g_torque_limit_nm = 10000.0;
  fault_run("t=1.5:torque-spike:torque=80000:side=left:dur=0.05", TB_ALARM_OVERTORQUE, TB_ST_ESTOP,
            3000);
}

/* 40 kN·m accelerate the flywheel past 1.1 × the rated 60 rad/s: a controlled stop. */
static void test_overspeed_stops(void **state)
{
  (void)state;
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  start_torque(&f, 40000.0);
  for (int k = 0; k < 20000 && f.out.core.state == TB_ST_RUNNING; k++)
    period(&f, NULL, 0);
  assert_true(alarm_latched(&f, TB_ALARM_OVERSPEED));
  assert_true(tb_bsim_outputs(f.sim)->truth[0].load_speed_rad_s > 1.1 * 60.0);
  for (int k = 0; k < 60000 && f.out.core.state == TB_ST_STOPPING; k++)
    period(&f, NULL, 0);
  assert_true(f.out.core.state == TB_ST_FAULT || f.out.core.state == TB_ST_ESTOP);
  close_fixture(&f);
}

/* Inputs the cycle takes from the service: each raises its alarm with its action. */
static void input_fault(void (*set)(struct tb_stc_cycle_in *), enum tb_safety_alarm alarm,
                        enum tb_st_state want)
{
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  start_torque(&f, 2000.0);
  run(&f, 200);
  set(&f.in);
  for (int k = 0; k < 3000 && f.out.core.state == TB_ST_RUNNING; k++) {
    period(&f, NULL, 0);
    f.in.new_overruns = 0;
    f.in.new_ring_overflows = 0;
    set(&f.in); /* a level stays, a count comes once per call */
  }
  assert_true(alarm_latched(&f, alarm));
  f.in = (struct tb_stc_cycle_in){.master_alive = true};
  for (int k = 0; k < 20000 && f.out.core.state == TB_ST_STOPPING; k++)
    period(&f, NULL, 0);
  assert_int_equal(f.out.core.state, want);
  close_fixture(&f);
}

static void set_bus_off(struct tb_stc_cycle_in *in)
{
  in->bus_off = true;
}
static void set_master_lost(struct tb_stc_cycle_in *in)
{
  in->master_alive = false;
}
static void set_overruns(struct tb_stc_cycle_in *in)
{
  in->new_overruns = 2; /* 10 within 1 s: controlled stop */
}

static void test_bus_off_estops(void **state)
{
  (void)state;
  input_fault(set_bus_off, TB_ALARM_BUS_OFF, TB_ST_ESTOP);
}

static void test_master_lost_stops(void **state)
{
  (void)state;
  input_fault(set_master_lost, TB_ALARM_MASTER_LOST, TB_ST_FAULT);
}

static void test_overruns_stop(void **state)
{
  (void)state;
  input_fault(set_overruns, TB_ALARM_CYCLE_OVERRUN, TB_ST_FAULT);
}

/* A ring overflow only warns: the run goes on. */
static void test_ring_overflow_warns(void **state)
{
  (void)state;
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  start_torque(&f, 2000.0);
  f.in.new_ring_overflows = 3;
  period(&f, NULL, 0);
  f.in.new_ring_overflows = 0;
  run(&f, 100);
  assert_true(alarm_latched(&f, TB_ALARM_RING_OVERFLOW));
  assert_int_equal(f.out.core.state, TB_ST_RUNNING);
  close_fixture(&f);
}

/* Commands in order within one cycle, a refused one named in the message, a reset that
 * clears an e-stop only once its cause is gone. */
static void test_commands(void **state)
{
  (void)state;
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  struct tb_stc_command two[2] = {
      {.kind = TB_STC_CMD_START, .command_seq = 41, .mode = TB_STC_TORQUE, .torque_nm = 100},
      {.kind = TB_STC_CMD_ESTOP, .command_seq = 42}};
  snprintf(two[0].run_id, sizeof two[0].run_id, "r");
  period(&f, two, 2);
  assert_int_equal(f.cyc.command_taken, 42);
  assert_int_equal(f.out.core.state, TB_ST_ESTOP);
  f.seq = 42;
  command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_START, .mode = TB_STC_TORQUE});
  assert_non_null(strstr(f.core.msg, "command refused in state"));
  run(&f, 50);
  command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_RESET});
  run(&f, 50);
  assert_int_equal(f.out.core.state, TB_ST_IDLE);
  command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_CONFIGURE, .vehicle = NULL});
  assert_non_null(strstr(f.core.msg, "command refused"));
  command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_REJECT, .text = "mass_kg: -3 is below 0"});
  assert_string_equal(f.core.msg, "mass_kg: -3 is below 0");
  assert_int_equal(tb_stc_cycle_step(&f.cyc, 0, 0, NULL, NULL, 0, &f.out), TB_EINVAL);
  close_fixture(&f);
}

/* Set points beyond the station's limits are refused at the start, named with their range,
 * and the station stays READY (a 1e12 N·m start once drove both motors to their limit). */
static void test_setpoints_out_of_range_refused(void **state)
{
  (void)state;
  static struct fixture f;
  open_fixture(&f, NULL);
  to_ready(&f);
  const struct {
    enum tb_stc_mode mode;
    double torque_nm, inertia_kgm2;
    const char *field;
  } bad[] = {{TB_STC_TORQUE, 1e12, 0, "torque_setpoint_nm: 1e+12 is outside -40000..40000"},
             {TB_STC_TORQUE, -40001, 0, "torque_setpoint_nm: -40001 is outside"},
             {TB_STC_INERTIA, 0, 1e-300, "inertia_setpoint_kgm2: 1e-300 is outside 500..40000"},
             {TB_STC_INERTIA, 0, 1e300, "inertia_setpoint_kgm2: 1e+300 is outside 500..40000"},
             {TB_STC_INERTIA, 0, 499, "inertia_setpoint_kgm2: 499 is outside"}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    command(&f, (struct tb_stc_command){.kind = TB_STC_CMD_START,
                                        .mode = bad[i].mode,
                                        .torque_nm = bad[i].torque_nm,
                                        .inertia_kgm2 = bad[i].inertia_kgm2});
    assert_int_equal(f.out.core.state, TB_ST_READY);
    assert_true(f.core.setpoint_rejected);
    assert_non_null(strstr(f.core.msg, bad[i].field));
    run(&f, 20);
    assert_true(fabs(tb_bsim_outputs(f.sim)->truth[0].motor_torque_nm) < 100.0);
  }
  /* The limits themselves are taken. */
  command(&f, (struct tb_stc_command){
                  .kind = TB_STC_CMD_START, .mode = TB_STC_INERTIA, .inertia_kgm2 = 40000});
  assert_int_equal(f.out.core.state, TB_ST_RUNNING);
  assert_false(f.core.setpoint_rejected);
  close_fixture(&f);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_torque_mode_physics),
      cmocka_unit_test(test_drive_fault_estops),
      cmocka_unit_test(test_silent_node_loses_heartbeat),
      cmocka_unit_test(test_stuck_sensor_stops),
      cmocka_unit_test(test_overtorque_estops),
      cmocka_unit_test(test_overspeed_stops),
      cmocka_unit_test(test_bus_off_estops),
      cmocka_unit_test(test_master_lost_stops),
      cmocka_unit_test(test_overruns_stop),
      cmocka_unit_test(test_ring_overflow_warns),
      cmocka_unit_test(test_commands),
      cmocka_unit_test(test_setpoints_out_of_range_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
