/* SPDX-License-Identifier: Apache-2.0 */
/* Master <-> drive <-> sensor in one process on simulated time through an in-memory bus. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tb/canopen.h"

#define MASTER_ID 1
#define DRIVE_ID  2
#define SENSOR_ID 3
#define MS        1000000LL
#define STEP_NS   (1 * MS) /* 1 kHz control cycle, one SYNC per step */

enum { N_MASTER, N_DRIVE, N_SENSOR, N_NODES };

/* The bus: every frame a node sends reaches every other node in the same step (as on
 * vcan), unless a link is cut. Frames are also logged for the checks. */
struct bench {
  struct tb_co_master m;
  struct tb_co_drive d;
  struct tb_co_sensor s;
  int64_t t_ns;
  bool cut[N_NODES][N_NODES]; /* cut[from][to] */
  bool drop_sdo_rsp;          /* lose every SDO response */
  struct can_frame log[4096];
  int log_from[4096];
  size_t n_log;
  unsigned emcy_from_drive, sdo_aborts_from_drive;
};

static struct tb_co_master_cfg master_cfg(void)
{
  return (struct tb_co_master_cfg){
      .master_node_id = MASTER_ID,
      .drive_node_id = DRIVE_ID,
      .sensor_node_id = SENSOR_ID,
      .sync_period_ns = STEP_NS,
      .master_hb_ms = 20,
      .drive_hb_ms = 20,
      .sensor_hb_ms = 20,
      .drive_hb_timeout_ms = 50,
      .sensor_hb_timeout_ms = 50,
      .drive_master_timeout_ms = 50,
      .sdo_timeout_ns = 10 * MS,
      .sdo_retries = 2,
      .boot_timeout_ns = 100 * MS,
      .rated_torque_nm = 1000.0,
      .gear_ratio = 10.0,
      .mode = TB_CO402_MODE_CST,
      .bitrate_bps = 1e6,
  };
}

static void deliver(struct bench *b, int from, const struct can_frame *f)
{
  if (b->n_log < sizeof b->log / sizeof b->log[0]) {
    b->log[b->n_log] = *f;
    b->log_from[b->n_log++] = from;
  }
  if (from == N_DRIVE && (f->can_id & 0x780u) == 0x080u)
    b->emcy_from_drive++;
  if (from == N_DRIVE && f->can_id == 0x580u + DRIVE_ID && f->data[0] == 0x80)
    b->sdo_aborts_from_drive++;
  if (b->drop_sdo_rsp && (f->can_id & 0x780u) == 0x580u)
    return;
  if (from != N_MASTER && !b->cut[from][N_MASTER])
    assert_int_equal(tb_co_master_process_rx(&b->m, f, b->t_ns), 0);
  if (from != N_DRIVE && !b->cut[from][N_DRIVE])
    assert_int_equal(tb_co_drive_process_rx(&b->d, f, b->t_ns), 0);
  if (from != N_SENSOR && !b->cut[from][N_SENSOR])
    assert_int_equal(tb_co_sensor_process_rx(&b->s, f, b->t_ns), 0);
}

/* One cycle: master tick, then the devices answer (TPDOs on SYNC) in the same cycle. */
static void step(struct bench *b)
{
  struct can_frame out[32];
  size_t n;
  assert_int_equal(tb_co_master_tick(&b->m, b->t_ns, out, 32, &n), 0);
  for (size_t i = 0; i < n; i++)
    deliver(b, N_MASTER, &out[i]);
  assert_int_equal(tb_co_drive_tick(&b->d, b->t_ns, out, 32, &n), 0);
  for (size_t i = 0; i < n; i++)
    deliver(b, N_DRIVE, &out[i]);
  assert_int_equal(tb_co_sensor_tick(&b->s, b->t_ns, out, 32, &n), 0);
  for (size_t i = 0; i < n; i++)
    deliver(b, N_SENSOR, &out[i]);
  b->t_ns += STEP_NS;
}

static void run_ms(struct bench *b, int ms)
{
  for (int i = 0; i < ms; i++)
    step(b);
}

static struct tb_co_master_status status(const struct bench *b)
{
  struct tb_co_master_status st;
  tb_co_master_status(&b->m, &st);
  return st;
}

static void bench_init(struct bench *b, const struct tb_co_master_cfg *mc)
{
  memset(b, 0, sizeof *b);
  b->t_ns = 1000 * MS; /* any epoch */
  char err[128];
  assert_int_equal(tb_co_master_init(&b->m, mc, err, sizeof err), 0);
  /* Devices come up with heartbeats off and no consumer: the master configures them. */
  struct tb_co_drive_cfg dc = {
      .node_id = DRIVE_ID, .rated_torque_nm = 1.0, .quick_stop_ramp_ns = 20 * MS};
  assert_int_equal(tb_co_drive_init(&b->d, &dc), 0);
  struct tb_co_sensor_cfg sc = {.node_id = SENSOR_ID};
  assert_int_equal(tb_co_sensor_init(&b->s, &sc), 0);
}

/* Start-up until running; returns the number of steps it took. */
static int start(struct bench *b)
{
  for (int i = 1; i <= 200; i++) {
    step(b);
    if (status(b).phase == TB_CO_MASTER_RUNNING)
      return i;
  }
  fail_msg("master did not reach running, phase %d", status(b).phase);
  return -1;
}

static int enable(struct bench *b)
{
  assert_int_equal(tb_co_master_request(&b->m, TB_CO_REQ_ENABLE), 0);
  for (int i = 1; i <= 20; i++) {
    step(b);
    if (tb_co_drive_state(&b->d) == TB_CO402_OPERATION_ENABLED &&
        status(b).drive_state == TB_CO402_OPERATION_ENABLED)
      return i;
  }
  fail_msg("drive not enabled: %s", tb_co402_state_name(tb_co_drive_state(&b->d)));
  return -1;
}

static void test_startup_and_enable(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  int steps = start(&b);
  /* Reset, boot-ups, 6 SDO exchanges of one step each, NMT start: a handful of steps. */
  assert_in_range(steps, 7, 12);
  assert_int_equal(b.d.s.nmt, TB_CO_NMT_OPERATIONAL);
  assert_int_equal(b.s.s.nmt, TB_CO_NMT_OPERATIONAL);
  /* The SDO configuration arrived in the object dictionaries. */
  assert_int_equal(b.d.mode, TB_CO402_MODE_CST);
  assert_int_equal(b.d.mode_display, TB_CO402_MODE_CST);
  assert_int_equal(b.d.rated_torque_mnm, 1000000u);
  assert_int_equal(b.d.s.hb_producer_ms, 20);
  assert_int_equal(b.d.s.hb_consumer, (MASTER_ID << 16) | 50u);
  assert_int_equal(b.s.s.hb_producer_ms, 20);
  assert_int_equal(b.sdo_aborts_from_drive, 0);

  /* Enable: 2 (shutdown), 3 (switch on), 4 (enable operation), one SYNC each, plus one
   * cycle for the master to see each new statusword. */
  int en = enable(&b);
  assert_in_range(en, 3, 8);
  assert_int_equal(b.d.last_transition, 4);

  /* Command 5928.03 N*m at the sprocket (paper, load test): gear 10, rated 1000 N*m ->
   * 593 per mille -> the drive is asked for 593 N*m at the motor. */
  assert_int_equal(tb_co_master_set_command(&b.m, 5928.03, 0.0), 0);
  run_ms(&b, 2);
  struct tb_co_drive_output o;
  tb_co_drive_output(&b.d, b.t_ns, &o);
  assert_true(o.torque_on);
  assert_int_equal(o.mode, TB_CO402_MODE_CST);
  assert_true(fabs(o.torque_nm - 593.0) < 1e-9); /* exact: 593 * 1e-3 * 1000 */

  /* Actual values go back: motor 593 N*m, 104.72 rad/s; shaft 5900 N*m, 10.472 rad/s. */
  assert_int_equal(tb_co_drive_set_actual(&b.d, 593.0, 104.72), 0);
  assert_int_equal(tb_co_sensor_set_actual(&b.s, 5900.0, 10.472), 0);
  int64_t t_before = b.t_ns;
  run_ms(&b, 1);
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.drive_pdo_t_ns, t_before);              /* TPDO answered in the same cycle */
  assert_true(fabs(st.drive_torque_nm - 5930.0) < 1e-9);      /* 593 pm at the sprocket */
  assert_true(fabs(st.drive_velocity_rad_s - 104.72) < 5e-5); /* half a 1e-4 step */
  assert_true(fabs(st.shaft_torque_nm - 5900.0) < 5e-4);      /* half a 1e-3 step */
  assert_true(fabs(st.shaft_speed_rad_s - 10.472) < 5e-5);
  assert_int_equal(st.faults, 0);
  assert_int_equal(st.drive_pdo_missed, 0);
  assert_int_equal(st.sensor_pdo_missed, 0);

  /* One second of running: one SYNC per ms, PDOs after every one, nothing malformed. */
  uint64_t syncs0 = st.syncs;
  run_ms(&b, 1000);
  st = status(&b);
  assert_int_equal(st.syncs - syncs0, 1000);
  assert_int_equal(st.drive_pdo_missed, 0);
  assert_int_equal(st.sensor_pdo_missed, 0);
  assert_int_equal(st.faults, 0);
  assert_int_equal(st.rx.malformed, 0);
  assert_int_equal(b.d.s.rx.malformed, 0);
  assert_int_equal(b.s.s.rx.malformed, 0);
  assert_int_equal(st.txq_dropped, 0);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_OPERATION_ENABLED);
  /* Every frame the master got was either handled or a frame for someone else. */
  assert_int_equal(st.rx.frames, st.rx.handled + st.rx.unknown);
}

static void test_wire_order_and_counts(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  b.n_log = 0;
  run_ms(&b, 100);
  /* Per cycle: RPDO1 to the drive, SYNC, drive TPDO1, sensor TPDO1; heartbeats every 20 ms
   * from 3 producers: 100 * 4 + 3 * 5 frames. */
  size_t pdo = 0, sync = 0, hb = 0, other = 0;
  for (size_t i = 0; i < b.n_log; i++) {
    uint32_t id = b.log[i].can_id;
    if (id == 0x080)
      sync++;
    else if (id == 0x200 + DRIVE_ID || id == 0x180 + DRIVE_ID || id == 0x180 + SENSOR_ID)
      pdo++;
    else if ((id & 0x780u) == 0x700u)
      hb++;
    else
      other++;
    /* RPDO precedes its SYNC so the drive applies it at that SYNC. */
    if (id == 0x080)
      assert_int_equal(b.log[i - 1].can_id, 0x200 + DRIVE_ID);
  }
  assert_int_equal(sync, 100);
  assert_int_equal(pdo, 300);
  assert_int_equal(hb, 15);
  assert_int_equal(other, 0);
}

static void test_one_sync_per_jittery_tick(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  int64_t grid = b.t_ns;
  uint64_t syncs0 = status(&b).syncs;
  uint32_t x = 12345;
  for (int i = 0; i < 1000; i++) {
    x = x * 1103515245u + 12345u;
    /* Wake-up at the period boundary with jitter in [-0.4, +0.4] ms. */
    b.t_ns = grid + (int64_t)i * STEP_NS + ((int64_t)(x >> 8) % 800001) - 400000;
    step(&b);
  }
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.syncs - syncs0, 1000);
  assert_int_equal(st.sync_late, 0);
  assert_int_equal(st.drive_pdo_missed, 0);
  /* A caller that sleeps 5 periods gets one SYNC, no burst of the missed ones. */
  b.t_ns += 5 * STEP_NS;
  step(&b);
  st = status(&b);
  assert_int_equal(st.syncs - syncs0, 1001);
  assert_int_equal(st.sync_late, 1);
}

static void test_master_detects_silent_drive(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  run_ms(&b, 100);
  assert_int_equal(status(&b).faults, 0);
  /* The drive falls silent for the master (cable cut on its receive side). */
  b.cut[N_DRIVE][N_MASTER] = true;
  int64_t last_hb = b.m.drive_hb_last_ns;
  int detected_ms = -1;
  for (int i = 0; i < 200; i++) {
    step(&b);
    if (status(&b).faults & TB_CO_FAULT_DRIVE_HB) {
      detected_ms = (int)((b.t_ns - STEP_NS - last_hb) / MS);
      break;
    }
  }
  /* Detected within the 50 ms consumer time plus one 1 ms tick of granularity. */
  assert_in_range(detected_ms, 50, 51);
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.hb_timeouts, 1);
  assert_true(st.drive_pdo_missed > 0);
  assert_false(st.faults & TB_CO_FAULT_SENSOR_HB);
  /* Link back: heartbeats resume, a fault reset clears the flag. */
  b.cut[N_DRIVE][N_MASTER] = false;
  run_ms(&b, 30);
  assert_int_equal(tb_co_master_fault_reset(&b.m), 0);
  run_ms(&b, 2);
  assert_false(status(&b).faults & TB_CO_FAULT_DRIVE_HB);
}

static void test_master_detects_silent_sensor(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  run_ms(&b, 30);
  b.cut[N_SENSOR][N_MASTER] = true;
  int64_t last_hb = b.m.sensor_hb_last_ns;
  int detected_ms = -1;
  for (int i = 0; i < 200 && detected_ms < 0; i++) {
    step(&b);
    if (status(&b).faults & TB_CO_FAULT_SENSOR_HB)
      detected_ms = (int)((b.t_ns - STEP_NS - last_hb) / MS);
  }
  assert_in_range(detected_ms, 50, 51); /* 50 ms timeout, 1 ms ticks */
  assert_false(status(&b).faults & TB_CO_FAULT_DRIVE_HB);
}

static void test_drive_safe_state_without_master(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  assert_int_equal(tb_co_master_set_command(&b.m, 5000.0, 0.0), 0);
  run_ms(&b, 30);
  struct tb_co_drive_output o;
  tb_co_drive_output(&b.d, b.t_ns, &o);
  assert_true(fabs(o.torque_nm - 500.0) < 1e-9);
  /* The master dies: nothing from it reaches the drive any more. */
  b.cut[N_MASTER][N_DRIVE] = true;
  int64_t last_hb = b.d.s.hb_cons_last_ns;
  unsigned emcy0 = b.emcy_from_drive;
  int64_t t_qs = -1, t_sod = -1;
  double torque_mid = -1.0;
  for (int i = 0; i < 200 && t_sod < 0; i++) {
    step(&b);
    int64_t t = b.t_ns - STEP_NS;
    enum tb_co402_state s = tb_co_drive_state(&b.d);
    if (s == TB_CO402_QUICK_STOP_ACTIVE && t_qs < 0) {
      t_qs = t;
      assert_int_equal(b.d.last_transition, 11);
    }
    if (t_qs >= 0 && t - t_qs == 10 * MS) {
      tb_co_drive_output(&b.d, t, &o);
      torque_mid = o.torque_nm;
    }
    if (s == TB_CO402_SWITCH_ON_DISABLED)
      t_sod = t;
  }
  /* Quick stop within the 50 ms consumer time (+1 ms tick), then the 20 ms ramp, then
   * switch on disabled (12) by itself. */
  assert_true(t_qs >= 0);
  assert_in_range((t_qs - last_hb) / MS, 50, 51);
  assert_int_equal((t_sod - t_qs) / MS, 20);
  assert_int_equal(b.d.last_transition, 12);
  /* Half way down the linear ramp: half the torque (exact in this arithmetic to 1e-9). */
  assert_true(fabs(torque_mid - 250.0) < 1e-9);
  tb_co_drive_output(&b.d, b.t_ns, &o);
  assert_false(o.torque_on);
  assert_true(o.torque_nm == 0.0);
  /* It said why: EMCY 0x8130 (heartbeat error) went out. */
  assert_int_equal(b.emcy_from_drive, emcy0 + 1);
  assert_true(tb_co_drive_statusword(&b.d) & TB_CO402_SW_WARNING);
  /* And the master saw the drive's EMCY, reported as a fault. */
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.drive_emcy_code, TB_CO_EMCY_HEARTBEAT);
  assert_true(st.faults & TB_CO_FAULT_DRIVE_EMCY);
  /* Master back: the drive clears the error (EMCY 0000) and can be enabled again. */
  b.cut[N_MASTER][N_DRIVE] = false;
  run_ms(&b, 25);
  st = status(&b);
  assert_int_equal(st.drive_emcy_code, TB_CO_EMCY_NO_ERROR);
  /* The master did not re-enable the drive by itself: the request fell to DISABLE. */
  assert_int_equal(st.drive_dropouts, 1);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_READY_TO_SWITCH_ON);
  assert_int_equal(tb_co_master_fault_reset(&b.m), 0);
  (void)enable(&b);
}

static void test_emcy_fault_and_reset(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  run_ms(&b, 5);
  /* The simulated drive trips on over-current. */
  assert_int_equal(tb_co_drive_raise_fault(&b.d, TB_CO_EMCY_CURRENT, TB_CO_ERR_REG_CURRENT, b.t_ns),
                   0);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_FAULT_REACTION_ACTIVE);
  assert_int_equal(b.d.last_transition, 13);
  run_ms(&b, 2);
  struct tb_co_master_status st = status(&b);
  assert_true(st.faults & TB_CO_FAULT_DRIVE_EMCY);
  assert_int_equal(st.drive_emcy_code, TB_CO_EMCY_CURRENT);
  run_ms(&b, 25); /* fault reaction ramp of 20 ms, then fault (14) */
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_FAULT);
  assert_int_equal(b.d.last_transition, 14);
  st = status(&b);
  assert_int_equal(st.drive_state, TB_CO402_FAULT);
  assert_true(st.faults & TB_CO_FAULT_DRIVE_STATE);
  /* Enabling does nothing while in fault: the master keeps sending 0x0000. */
  assert_int_equal(tb_co_master_request(&b.m, TB_CO_REQ_ENABLE), 0);
  run_ms(&b, 10);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_FAULT);
  assert_int_equal(b.d.controlword, 0x0000);
  /* The error register says current; 0x603F holds the code. */
  assert_int_equal(b.d.s.err_reg, TB_CO_ERR_REG_GENERIC | TB_CO_ERR_REG_CURRENT);
  assert_int_equal(b.d.fault_code, TB_CO_EMCY_CURRENT);
  /* Fault reset: bit 7 edge (15), EMCY 0000, flags cleared, then enable again. */
  assert_int_equal(tb_co_master_fault_reset(&b.m), 0);
  int k = 0;
  while (tb_co_drive_state(&b.d) == TB_CO402_FAULT && k++ < 10)
    step(&b);
  assert_in_range(k, 1, 2); /* the edge goes out with the next RPDO */
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_SWITCH_ON_DISABLED);
  assert_int_equal(b.d.last_transition, 15);
  run_ms(&b, 3); /* the request is now DISABLE: shutdown (2) to ready to switch on */
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_READY_TO_SWITCH_ON);
  st = status(&b);
  assert_int_equal(st.drive_emcy_code, TB_CO_EMCY_NO_ERROR);
  assert_int_equal(st.faults, 0);
  assert_int_equal(b.d.s.err_reg, 0);
  (void)enable(&b);
}

static void test_sensor_emcy(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  assert_int_equal(tb_co_sensor_report(&b.s, TB_CO_EMCY_SENSOR), 0);
  run_ms(&b, 1);
  struct tb_co_master_status st = status(&b);
  assert_true(st.faults & TB_CO_FAULT_SENSOR_EMCY);
  assert_int_equal(st.sensor_emcy_code, TB_CO_EMCY_SENSOR);
  assert_int_equal(tb_co_sensor_report(&b.s, 0), 0);
  run_ms(&b, 1);
  assert_int_equal(status(&b).sensor_emcy_code, 0);
}

static void test_quick_stop_and_disable(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  assert_int_equal(tb_co_master_request(&b.m, TB_CO_REQ_DISABLE), 0);
  run_ms(&b, 3);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_READY_TO_SWITCH_ON);
  assert_int_equal(b.d.last_transition, 8);
  (void)enable(&b);
  assert_int_equal(tb_co_master_request(&b.m, TB_CO_REQ_QUICK_STOP), 0);
  run_ms(&b, 2);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_QUICK_STOP_ACTIVE);
  run_ms(&b, 25);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_SWITCH_ON_DISABLED);
  /* Quick stop is held: the drive stays disabled. */
  run_ms(&b, 10);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_SWITCH_ON_DISABLED);
  assert_int_equal(status(&b).faults, 0);
}

static void test_csv_mode(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  mc.mode = TB_CO402_MODE_CSV;
  bench_init(&b, &mc);
  (void)start(&b);
  assert_int_equal(b.d.mode_display, TB_CO402_MODE_CSV);
  (void)enable(&b);
  assert_int_equal(tb_co_master_set_command(&b.m, 1000.0, 314.159265), 0);
  run_ms(&b, 2);
  struct tb_co_drive_output o;
  tb_co_drive_output(&b.d, b.t_ns, &o);
  assert_int_equal(o.mode, TB_CO402_MODE_CSV);
  assert_true(fabs(o.velocity_rad_s - 314.159265) < 5e-5); /* half a 1e-4 rad/s step */
  assert_true(o.torque_nm == 0.0);                         /* no torque command in CSV */
}

static void test_nmt_stop_while_enabled(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  struct can_frame f;
  assert_int_equal(tb_co_nmt_encode(&f, TB_CO_NMT_STOP, DRIVE_ID), 0);
  deliver(&b, N_MASTER, &f);
  assert_int_equal(b.d.s.nmt, TB_CO_NMT_STOPPED);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_QUICK_STOP_ACTIVE);
  run_ms(&b, 25);
  /* Stopped: no more TPDOs; its heartbeat says stopped, the master flags it. */
  struct tb_co_master_status st = status(&b);
  assert_true(st.faults & TB_CO_FAULT_NMT);
  assert_true(st.drive_pdo_missed >= 20);
  assert_int_equal(st.drive_nmt, TB_CO_NMT_STOPPED);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_SWITCH_ON_DISABLED);
}

static void test_stop_and_restart(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  b.cut[N_SENSOR][N_MASTER] = true; /* start-up fails: no boot-up from the sensor */
  run_ms(&b, 120);
  assert_int_equal(status(&b).phase, TB_CO_MASTER_FAILED);
  b.cut[N_SENSOR][N_MASTER] = false;
  assert_int_equal(tb_co_master_restart(&b.m), 0);
  (void)start(&b);
  assert_int_equal(status(&b).faults, 0);
  (void)enable(&b);
  uint64_t syncs = status(&b).syncs;
  assert_int_equal(tb_co_master_stop(&b.m), 0);
  run_ms(&b, 30);
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.phase, TB_CO_MASTER_STOPPED);
  assert_int_equal(st.syncs, syncs); /* no SYNC after the stop */
  assert_int_equal(st.faults, 0);    /* a stop we asked for is no fault */
  assert_int_equal(b.d.s.nmt, TB_CO_NMT_STOPPED);
  assert_int_equal(b.s.s.nmt, TB_CO_NMT_STOPPED);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_SWITCH_ON_DISABLED);
  assert_int_equal(tb_co_master_restart(&b.m), 0);
  (void)start(&b);
  (void)enable(&b);
}

/* A frame sent to everyone (as from a rogue node); returns nothing, checks no crash. */
static void inject(struct bench *b, uint32_t id, uint8_t dlc, const uint8_t *data)
{
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.can_dlc = dlc;
  if (data)
    memcpy(f.data, data, dlc > 8 ? 8 : dlc);
  assert_int_equal(tb_co_master_process_rx(&b->m, &f, b->t_ns), 0);
  assert_int_equal(tb_co_drive_process_rx(&b->d, &f, b->t_ns), 0);
  assert_int_equal(tb_co_sensor_process_rx(&b->s, &f, b->t_ns), 0);
}

static void test_malformed_frames(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  assert_int_equal(tb_co_master_set_command(&b.m, 3000.0, 0.0), 0);
  run_ms(&b, 5);
  struct tb_co_master_status st0 = status(&b);
  uint64_t d_mal0 = b.d.s.rx.malformed, s_mal0 = b.s.s.rx.malformed;
  uint64_t d_unk0 = b.d.s.rx.unknown;
  static const uint8_t junk[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  /* Wrong DLC on every kind of frame. */
  inject(&b, 0x000, 3, junk);            /* NMT: malformed for the devices */
  inject(&b, 0x080, 5, junk);            /* SYNC with 5 bytes */
  inject(&b, 0x700 + DRIVE_ID, 2, junk); /* heartbeat */
  inject(&b, 0x080 + DRIVE_ID, 4, junk); /* EMCY */
  inject(&b, 0x180 + DRIVE_ID, 7, junk); /* drive TPDO1 */
  inject(&b, 0x180 + SENSOR_ID, 0, junk);
  inject(&b, 0x200 + DRIVE_ID, 4, junk); /* RPDO1: also an EMCY 0x8210 from the drive */
  inject(&b, 0x600 + DRIVE_ID, 3, junk); /* SDO request */
  inject(&b, 0x580 + DRIVE_ID, 8, junk); /* SDO response, cs 0xFF */
  inject(&b, 0x080, 15, junk);           /* DLC beyond 8 */
  /* Unknown COB-IDs and other nodes. */
  inject(&b, 0x7FF, 8, junk);
  inject(&b, 0x380 + 9, 8, junk);
  inject(&b, 0x700 + 9, 1, (const uint8_t[]){0x05});
  /* RTR, extended, error frames. */
  inject(&b, (0x180 + DRIVE_ID) | CAN_RTR_FLAG, 0, NULL);
  inject(&b, 0x12345 | CAN_EFF_FLAG, 8, junk);
  inject(&b, CAN_ERR_FLAG | 0x40, 8, junk);
  struct tb_co_master_status st = status(&b);
  /* Master: heartbeat, EMCY, drive TPDO, sensor TPDO, SDO response, DLC 15 = 6 malformed;
   * its own kinds of frames from others (NMT, SYNC, RPDO, SDO request) and unknown ids = 7;
   * 3 RTR/EFF/ERR. */
  assert_int_equal(st.rx.malformed - st0.rx.malformed, 6);
  assert_int_equal(st.rx.unknown - st0.rx.unknown, 7);
  assert_int_equal(st.rx.rtr_err - st0.rx.rtr_err, 3);
  /* Drive: NMT, SYNC, RPDO, SDO request, DLC 15 = 5 malformed; a heartbeat from itself is
   * not consumed (consumer is the master's id), EMCY/TPDO/SDO responses not for it. */
  assert_int_equal(b.d.s.rx.malformed - d_mal0, 5);
  assert_true(b.d.s.rx.unknown > d_unk0);
  assert_int_equal(b.s.s.rx.malformed - s_mal0, 3); /* NMT, SYNC, DLC 15 */
  /* Nothing changed: still enabled, the command still applied, no fault besides the
   * drive's EMCY about the bad RPDO length. */
  run_ms(&b, 5);
  assert_int_equal(tb_co_drive_state(&b.d), TB_CO402_OPERATION_ENABLED);
  struct tb_co_drive_output o;
  tb_co_drive_output(&b.d, b.t_ns, &o);
  assert_true(fabs(o.torque_nm - 300.0) < 1e-9);
  st = status(&b);
  assert_int_equal(st.drive_emcy_code, TB_CO_EMCY_RPDO_LEN);
  assert_int_equal(st.faults & ~(uint32_t)TB_CO_FAULT_DRIVE_EMCY, 0);
  assert_int_equal(st.phase, TB_CO_MASTER_RUNNING);
  /* The last bad frame is described for the log: where (COB-ID, time) and what. */
  char msg[160], want[160];
  b.t_ns = 12345678901LL;
  inject(&b, 0x180 + DRIVE_ID, 7, junk);
  st = status(&b);
  assert_true(tb_co_rx_describe(&st.rx, msg, sizeof msg) > 0);
  assert_string_equal(msg, "COB-ID 0x182 DLC 7 at t=12.345678901 s: drive TPDO1: DLC is not 8");
  assert_true(tb_co_rx_describe(&b.d.s.rx, msg, sizeof msg) > 0);
  snprintf(want, sizeof want, "COB-ID 0x%03x DLC 15", 0x080);
  assert_non_null(strstr(msg, want)); /* the drive's last one was the DLC-15 SYNC */
  struct tb_co_rx_stats none = {0};
  assert_int_equal(tb_co_rx_describe(&none, msg, sizeof msg), 0);
  assert_string_equal(msg, "");
}

static void test_sdo_server_aborts(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  struct {
    struct tb_co_sdo req;
    uint32_t abort;
  } cases[] = {
      {{.kind = TB_CO_SDO_UPLOAD_REQ, .index = 0x1234}, TB_CO_SDO_ABORT_NO_OBJECT},
      {{.kind = TB_CO_SDO_UPLOAD_REQ, .index = 0x6041, .sub = 1}, TB_CO_SDO_ABORT_NO_SUB},
      {{.kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x6041, .size = 2, .value = 1},
       TB_CO_SDO_ABORT_READ_ONLY},
      {{.kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x6060, .size = 1, .value = 3},
       TB_CO_SDO_ABORT_RANGE},
      {{.kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x6060, .size = 2, .value = 10},
       TB_CO_SDO_ABORT_LENGTH},
      {{.kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x1016, .sub = 1, .size = 4, .value = 0x00800000},
       TB_CO_SDO_ABORT_RANGE},
      {{.kind = TB_CO_SDO_DOWNLOAD_REQ, .index = 0x1001, .size = 1, .value = 0},
       TB_CO_SDO_ABORT_READ_ONLY},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    struct can_frame f, out[4];
    size_t n;
    assert_int_equal(tb_co_sdo_encode(&f, DRIVE_ID, false, &cases[i].req), 0);
    assert_int_equal(tb_co_drive_process_rx(&b.d, &f, b.t_ns), 0);
    assert_int_equal(tb_co_drive_tick(&b.d, b.t_ns, out, 4, &n), 0);
    assert_int_equal(n, 1);
    struct tb_co_sdo rsp;
    uint8_t node;
    bool srv;
    assert_int_equal(tb_co_sdo_decode(&out[0], &node, &srv, &rsp), 0);
    assert_int_equal(rsp.kind, TB_CO_SDO_ABORT);
    assert_int_equal(rsp.abort_code, cases[i].abort);
    assert_int_equal(rsp.index, cases[i].req.index);
  }
  /* A segment with a toggle bit (no transfer in progress): abort "command specifier". */
  struct can_frame f, out[4];
  size_t n;
  memset(&f, 0, sizeof f);
  f.can_id = 0x600 + DRIVE_ID;
  f.can_dlc = 8;
  f.data[0] = 0x10; /* download segment, toggle 1 */
  assert_int_equal(tb_co_drive_process_rx(&b.d, &f, b.t_ns), 0);
  assert_int_equal(tb_co_drive_tick(&b.d, b.t_ns, out, 4, &n), 0);
  assert_int_equal(n, 1);
  assert_int_equal(out[0].data[0], 0x80);
  assert_int_equal(out[0].data[4] | (out[0].data[5] << 8) | (out[0].data[6] << 16) |
                       (out[0].data[7] << 24),
                   (int)TB_CO_SDO_ABORT_CS);
  /* Reads that work: device type, statusword, mode display. */
  struct tb_co_sdo up = {.kind = TB_CO_SDO_UPLOAD_REQ, .index = 0x1000};
  assert_int_equal(tb_co_sdo_encode(&f, DRIVE_ID, false, &up), 0);
  assert_int_equal(tb_co_drive_process_rx(&b.d, &f, b.t_ns), 0);
  assert_int_equal(tb_co_drive_tick(&b.d, b.t_ns, out, 4, &n), 0);
  assert_int_equal(n, 1);
  struct tb_co_sdo rsp;
  uint8_t node;
  bool srv;
  assert_int_equal(tb_co_sdo_decode(&out[0], &node, &srv, &rsp), 0);
  assert_int_equal(rsp.kind, TB_CO_SDO_UPLOAD_RSP);
  assert_int_equal(rsp.value & 0xFFFF, 402);
}

static void test_sdo_abort_fails_startup(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  /* The drive is enabled (by someone) so that 0x6076 cannot be written: the master's
   * third start-up SDO is aborted with 0x08000022 and start-up fails with that code. */
  b.d.state = TB_CO402_OPERATION_ENABLED;
  b.d.mode = TB_CO402_MODE_CST;
  for (int i = 0; i < 50; i++)
    step(&b);
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.phase, TB_CO_MASTER_FAILED);
  assert_true(st.faults & TB_CO_FAULT_STARTUP);
  assert_int_equal(st.startup_error, TB_EPROTO);
  assert_int_equal(st.startup_abort_code, TB_CO_SDO_ABORT_STATE);
  assert_int_equal(st.startup_index, 0x6076);
  assert_int_equal(st.sdo_aborts, 1);
  assert_int_equal(st.syncs, 0); /* never started */
}

static void test_sdo_timeout_retries(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  b.drop_sdo_rsp = true;
  for (int i = 0; i < 100; i++)
    step(&b);
  struct tb_co_master_status st = status(&b);
  /* 1 try + 2 retries, 10 ms each (+1 ms tick) -> failed after ~33 ms. */
  assert_int_equal(st.phase, TB_CO_MASTER_FAILED);
  assert_int_equal(st.sdo_timeouts, 3);
  assert_int_equal(st.startup_error, TB_ETIMEDOUT);
  assert_int_equal(st.startup_index, 0x6060);
}

static void test_unexpected_sdo_responses_ignored(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  step(&b); /* NMT reset comm; boot-ups */
  step(&b); /* config starts: first SDO request in flight */
  assert_int_equal(status(&b).phase, TB_CO_MASTER_CONFIG);
  /* Garbage on the SDO response id: a segment with toggle, a response to another
   * object, an abort for another object. All counted, none ends the start-up. */
  static const uint8_t seg_toggle[8] = {0x10, 0x60, 0x60, 0, 0, 0, 0, 0};
  static const uint8_t other_obj[8] = {0x60, 0x34, 0x12, 0, 0, 0, 0, 0};
  static const uint8_t other_abort[8] = {0x80, 0x34, 0x12, 0, 0x00, 0x00, 0x02, 0x06};
  struct tb_co_master_status st0 = status(&b);
  inject(&b, 0x580 + DRIVE_ID, 8, seg_toggle);
  inject(&b, 0x580 + DRIVE_ID, 8, other_obj);
  inject(&b, 0x580 + DRIVE_ID, 8, other_abort);
  inject(&b, 0x580 + 9, 8, other_obj); /* another node's server */
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.rx.malformed - st0.rx.malformed, 1);
  assert_int_equal(st.sdo_unexpected - st0.sdo_unexpected, 3);
  assert_int_equal(st.sdo_aborts, 0);
  (void)start(&b);
  assert_int_equal(status(&b).phase, TB_CO_MASTER_RUNNING);
}

static void test_boot_timeout(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  b.cut[N_SENSOR][N_MASTER] = true; /* sensor missing */
  for (int i = 0; i < 120; i++)
    step(&b);
  struct tb_co_master_status st = status(&b);
  assert_int_equal(st.phase, TB_CO_MASTER_FAILED);
  assert_int_equal(st.startup_error, TB_ETIMEDOUT);
}

static void test_master_cfg_errors(void **state)
{
  (void)state;
  static struct tb_co_master m;
  char err[160];
  struct tb_co_master_cfg c = master_cfg();
  c.sync_period_ns = 200000; /* 5 kHz on 1 Mbit/s: 230 % + heartbeats 3 * 65 bit / 20 ms */
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), TB_ERANGE);
  assert_non_null(strstr(err, "sync_period_ns: 200000"));
  assert_non_null(strstr(err, "231.0 %"));
  c = master_cfg();
  c.sync_period_ns = 200000;
  c.bitrate_bps = 0; /* no check asked */
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), 0);
  c = master_cfg();
  c.drive_node_id = 0;
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), TB_EINVAL);
  assert_string_equal(err, "drive_node_id: 0 is out of range (allowed 1..127, not the master's)");
  c = master_cfg();
  c.sensor_node_id = DRIVE_ID;
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "sensor_node_id: 2"));
  c = master_cfg();
  c.drive_hb_timeout_ms = 20;
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "drive_hb_timeout_ms: 20"));
  c = master_cfg();
  c.rated_torque_nm = -1;
  assert_int_equal(tb_co_master_init(&m, &c, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "rated_torque_nm: -1"));
  c = master_cfg();
  c.mode = (enum tb_co402_mode)8;
  assert_int_equal(tb_co_master_init(&m, &c, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_master_init(NULL, &c, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_master_set_command(&m, NAN, 0), TB_EINVAL);
  assert_int_equal(tb_co_master_request(&m, (enum tb_co_master_request)7), TB_EINVAL);
  struct tb_co_drive d;
  struct tb_co_drive_cfg dc = {.node_id = 0, .rated_torque_nm = 1};
  assert_int_equal(tb_co_drive_init(&d, &dc), TB_EINVAL);
  dc.node_id = 2;
  dc.rated_torque_nm = 0;
  assert_int_equal(tb_co_drive_init(&d, &dc), TB_EINVAL);
  struct tb_co_sensor s;
  struct tb_co_sensor_cfg sc = {.node_id = 200};
  assert_int_equal(tb_co_sensor_init(&s, &sc), TB_EINVAL);
}

static void test_txq_full(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  /* 20 SDO requests without draining: 16 answers queued, 4 dropped and counted; a
   * drain of 3 at a time gets them all out over calls. */
  struct tb_co_sdo up = {.kind = TB_CO_SDO_UPLOAD_REQ, .index = 0x6041};
  struct can_frame f, out[3];
  assert_int_equal(tb_co_sdo_encode(&f, DRIVE_ID, false, &up), 0);
  for (int i = 0; i < 20; i++)
    assert_int_equal(tb_co_drive_process_rx(&b.d, &f, b.t_ns), 0);
  assert_int_equal(b.d.s.txq.dropped, 4);
  size_t n, total = 0;
  do {
    assert_int_equal(tb_co_drive_tick(&b.d, b.t_ns, out, 3, &n), 0);
    total += n;
  } while (n > 0);
  assert_int_equal(total, TB_CO_TXQ_LEN);
}

/* Drive alone, frame by frame: what it sends, when, and what it applies when. */
static size_t drive_tick(struct tb_co_drive *d, int64_t t, struct can_frame *out)
{
  size_t n;
  assert_int_equal(tb_co_drive_tick(d, t, out, 8, &n), 0);
  return n;
}

static void drive_rx(struct tb_co_drive *d, uint32_t id, uint8_t dlc, const uint8_t *data,
                     int64_t t)
{
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.can_dlc = dlc;
  if (data)
    memcpy(f.data, data, dlc);
  assert_int_equal(tb_co_drive_process_rx(d, &f, t), 0);
}

static void test_drive_node_frame_by_frame(void **state)
{
  (void)state;
  static struct tb_co_drive d;
  struct tb_co_drive_cfg dc = {
      .node_id = DRIVE_ID, .rated_torque_nm = 50.0, .hb_producer_ms = 20, .quick_stop_ramp_ns = 0};
  assert_int_equal(tb_co_drive_init(&d, &dc), 0);
  struct can_frame out[8];
  int64_t t = 0;
  /* First tick: boot-up (0x702: 00), then pre-operational. */
  assert_int_equal(drive_tick(&d, t, out), 1);
  assert_int_equal(out[0].can_id, 0x702);
  assert_int_equal(out[0].can_dlc, 1);
  assert_int_equal(out[0].data[0], 0x00);
  assert_int_equal(d.s.nmt, TB_CO_NMT_PREOP);
  /* Heartbeats every 20 ms exactly, with the state. */
  assert_int_equal(drive_tick(&d, t + 19 * MS, out), 0);
  assert_int_equal(drive_tick(&d, t + 20 * MS, out), 1);
  assert_int_equal(out[0].can_id, 0x702);
  assert_int_equal(out[0].data[0], 0x7F);
  assert_int_equal(drive_tick(&d, t + 39 * MS, out), 0);
  assert_int_equal(drive_tick(&d, t + 40 * MS, out), 1);
  t = 41 * MS;
  /* SYNC in pre-operational: no TPDO; RPDO in pre-operational: ignored. */
  drive_rx(&d, 0x080, 0, NULL, t);
  drive_rx(&d, 0x202, 8, (const uint8_t[]){0x06, 0, 0, 0, 0, 0, 0, 0}, t);
  assert_int_equal(drive_tick(&d, t, out), 0);
  assert_int_equal(tb_co_drive_state(&d), TB_CO402_SWITCH_ON_DISABLED);
  /* Acyclic path: SDO write of the controlword acts at once (transition 2). */
  drive_rx(&d, 0x602, 8, (const uint8_t[]){0x2B, 0x40, 0x60, 0x00, 0x06, 0x00, 0, 0}, t);
  assert_int_equal(drive_tick(&d, t, out), 1);
  assert_int_equal(out[0].can_id, 0x582);
  assert_int_equal(out[0].data[0], 0x60); /* download response */
  assert_int_equal(tb_co_drive_state(&d), TB_CO402_READY_TO_SWITCH_ON);
  /* Mode CST by SDO, then NMT start (to this node only). */
  drive_rx(&d, 0x602, 8, (const uint8_t[]){0x2F, 0x60, 0x60, 0x00, 10, 0, 0, 0}, t);
  assert_int_equal(drive_tick(&d, t, out), 1);
  assert_int_equal(out[0].data[0], 0x60);
  drive_rx(&d, 0x000, 2, (const uint8_t[]){0x01, DRIVE_ID + 1}, t); /* another node */
  assert_int_equal(d.s.nmt, TB_CO_NMT_PREOP);
  drive_rx(&d, 0x000, 2, (const uint8_t[]){0x01, DRIVE_ID}, t);
  assert_int_equal(d.s.nmt, TB_CO_NMT_OPERATIONAL);
  /* RPDO (enable operation, 200 per mille) is held until the SYNC. */
  drive_rx(&d, 0x202, 8, (const uint8_t[]){0x0F, 0x00, 200, 0, 0, 0, 0, 0}, t);
  assert_int_equal(tb_co_drive_state(&d), TB_CO402_READY_TO_SWITCH_ON);
  assert_int_equal(d.target_torque_pm, 0);
  assert_int_equal(tb_co_drive_set_actual(&d, 10.0, -2.5), 0);
  drive_rx(&d, 0x080, 0, NULL, t);
  assert_int_equal(tb_co_drive_state(&d), TB_CO402_OPERATION_ENABLED);
  assert_int_equal(d.last_transition, 34);
  assert_int_equal(drive_tick(&d, t, out), 1);
  struct tb_co_drive_tpdo p;
  assert_int_equal(tb_co_drive_tpdo_decode(&out[0], DRIVE_ID, &p), 0);
  /* Statusword: operation enabled 0x27 | voltage 0x10 | remote 0x200 | following 0x1000. */
  assert_int_equal(p.statusword, 0x1237);
  assert_int_equal(p.torque_actual_pm, 200); /* 10 N*m of 50 N*m rated */
  assert_int_equal(p.velocity_actual, -25000);
  struct tb_co_drive_output o;
  tb_co_drive_output(&d, t, &o);
  assert_true(fabs(o.torque_nm - 10.0) < 1e-12); /* 200 per mille of 50 N*m */
  /* 0x6076 cannot change while torque is on. */
  drive_rx(&d, 0x602, 8, (const uint8_t[]){0x23, 0x76, 0x60, 0x00, 1, 0, 0, 0}, t);
  assert_int_equal(drive_tick(&d, t, out), 1);
  assert_int_equal(out[0].data[0], 0x80);
  /* A set_actual beyond the object range is clamped and says so. */
  assert_int_equal(tb_co_drive_set_actual(&d, 1e9, 0.0), TB_ERANGE);
  assert_int_equal(d.torque_actual_pm, 32767);
  /* Reset node: boot-up again, dictionary back to its defaults, power stage off. */
  drive_rx(&d, 0x000, 2, (const uint8_t[]){0x81, 0}, t);
  assert_int_equal(tb_co_drive_state(&d), TB_CO402_SWITCH_ON_DISABLED);
  assert_int_equal(d.mode, 0);
  assert_int_equal(d.rated_torque_mnm, 50000u);
  assert_int_equal(drive_tick(&d, t, out), 1);
  assert_int_equal(out[0].can_id, 0x702);
  assert_int_equal(out[0].data[0], 0x00);
  tb_co_drive_output(&d, t, &o);
  assert_false(o.torque_on);
  tb_co_drive_fini(&d);
}

static void test_null_arguments(void **state)
{
  (void)state;
  static struct tb_co_drive d;
  static struct tb_co_sensor s;
  static struct tb_co_master m;
  struct can_frame f = {0};
  size_t n;
  struct tb_co_drive_cfg dc = {.node_id = 2, .rated_torque_nm = 1.0};
  assert_int_equal(tb_co_drive_init(&d, &dc), 0);
  assert_int_equal(tb_co_drive_init(&d, NULL), TB_EINVAL);
  assert_int_equal(tb_co_drive_process_rx(NULL, &f, 0), TB_EINVAL);
  assert_int_equal(tb_co_drive_process_rx(&d, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_drive_tick(&d, 0, NULL, 1, &n), TB_EINVAL);
  assert_int_equal(tb_co_drive_tick(&d, 0, NULL, 0, NULL), TB_EINVAL);
  assert_int_equal(tb_co_drive_set_actual(&d, NAN, 0.0), TB_EINVAL);
  assert_int_equal(tb_co_drive_raise_fault(&d, 0, 0, 0), TB_EINVAL);
  struct tb_co_sensor_cfg sc = {.node_id = 3};
  assert_int_equal(tb_co_sensor_init(&s, &sc), 0);
  assert_int_equal(tb_co_sensor_process_rx(&s, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_sensor_tick(&s, 0, NULL, 1, &n), TB_EINVAL);
  assert_int_equal(tb_co_sensor_set_actual(&s, NAN, 0.0), TB_EINVAL);
  assert_int_equal(tb_co_sensor_report(NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_sensor_set_actual(&s, 1e12, 0.0), TB_ERANGE); /* clamped */
  assert_int_equal(s.shaft_torque, INT32_MAX);
  struct tb_co_master_cfg mc = master_cfg();
  assert_int_equal(tb_co_master_init(&m, &mc, NULL, 0), 0);
  assert_int_equal(tb_co_master_process_rx(&m, NULL, 0), TB_EINVAL);
  assert_int_equal(tb_co_master_tick(&m, 0, NULL, 1, &n), TB_EINVAL);
  assert_int_equal(tb_co_master_fault_reset(NULL), TB_EINVAL);
  assert_int_equal(tb_co_master_stop(NULL), TB_EINVAL);
  assert_int_equal(tb_co_master_restart(NULL), TB_EINVAL);
  /* A tick with no room keeps its frames queued for the next call. */
  assert_int_equal(tb_co_master_tick(&m, 0, NULL, 0, &n), 0);
  assert_int_equal(n, 0);
  struct can_frame out[4];
  assert_int_equal(tb_co_master_tick(&m, 0, out, 4, &n), 0);
  assert_int_equal(n, 2); /* NMT reset communication and the master's heartbeat */
  assert_int_equal(out[0].can_id, 0x000);
  assert_int_equal(out[1].can_id, 0x700 + MASTER_ID);
  tb_co_master_fini(&m);
  tb_co_sensor_fini(&s);
  tb_co_drive_fini(&d);
}

/* Deterministic garbage (xorshift): every frame counted exactly once, nothing crashes. */
static void test_random_garbage(void **state)
{
  (void)state;
  static struct bench b;
  struct tb_co_master_cfg mc = master_cfg();
  bench_init(&b, &mc);
  (void)start(&b);
  (void)enable(&b);
  uint64_t x = 0x9E3779B97F4A7C15ull;
  struct tb_co_master_status st0 = status(&b);
  struct tb_co_rx_stats d0 = b.d.s.rx;
  const int n = 50000;
  for (int i = 0; i < n; i++) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    struct can_frame f;
    memset(&f, 0, sizeof f);
    /* Mostly our own COB-IDs, so that the decoders behind them are reached. */
    static const uint32_t ids[] = {0x000, 0x080, 0x082, 0x083, 0x182, 0x183, 0x202,
                                   0x582, 0x583, 0x602, 0x603, 0x702, 0x703, 0x701};
    f.can_id = (x & 0x8000) ? (uint32_t)(x >> 20) & 0x7FF : ids[(x >> 24) % 14];
    if ((x & 0x3F000) == 0)
      f.can_id |= CAN_RTR_FLAG;
    f.can_dlc = (uint8_t)((x >> 40) % 10);
    for (int k = 0; k < 8; k++)
      f.data[k] = (uint8_t)(x >> (8 * k));
    assert_int_equal(tb_co_master_process_rx(&b.m, &f, b.t_ns), 0);
    assert_int_equal(tb_co_drive_process_rx(&b.d, &f, b.t_ns), 0);
    assert_int_equal(tb_co_sensor_process_rx(&b.s, &f, b.t_ns), 0);
    if (i % 100 == 0)
      step(&b); /* drains the queues, keeps time going */
  }
  struct tb_co_master_status st = status(&b);
  uint64_t got = st.rx.frames - st0.rx.frames;
  assert_true(got >= (uint64_t)n);
  assert_int_equal(st.rx.frames, st.rx.handled + st.rx.malformed + st.rx.unknown + st.rx.rtr_err);
  struct tb_co_rx_stats d = b.d.s.rx;
  assert_true(d.frames - d0.frames >= (uint64_t)n);
  assert_int_equal(d.frames, d.handled + d.malformed + d.unknown + d.rtr_err);
  assert_true(d.malformed > d0.malformed);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_startup_and_enable),
      cmocka_unit_test(test_wire_order_and_counts),
      cmocka_unit_test(test_one_sync_per_jittery_tick),
      cmocka_unit_test(test_master_detects_silent_drive),
      cmocka_unit_test(test_master_detects_silent_sensor),
      cmocka_unit_test(test_drive_safe_state_without_master),
      cmocka_unit_test(test_emcy_fault_and_reset),
      cmocka_unit_test(test_sensor_emcy),
      cmocka_unit_test(test_quick_stop_and_disable),
      cmocka_unit_test(test_csv_mode),
      cmocka_unit_test(test_nmt_stop_while_enabled),
      cmocka_unit_test(test_stop_and_restart),
      cmocka_unit_test(test_malformed_frames),
      cmocka_unit_test(test_sdo_server_aborts),
      cmocka_unit_test(test_sdo_abort_fails_startup),
      cmocka_unit_test(test_sdo_timeout_retries),
      cmocka_unit_test(test_unexpected_sdo_responses_ignored),
      cmocka_unit_test(test_boot_timeout),
      cmocka_unit_test(test_master_cfg_errors),
      cmocka_unit_test(test_txq_full),
      cmocka_unit_test(test_drive_node_frame_by_frame),
      cmocka_unit_test(test_null_arguments),
      cmocka_unit_test(test_random_garbage),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
