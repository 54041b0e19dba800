/* SPDX-License-Identifier: Apache-2.0 */
/* tb_bsim in one process: a tb_co_master per side on an in-memory bus, simulated time. */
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

#define MS        1000000LL
#define PERIOD_NS (1 * MS)
#define DRIVE_ID  5
#define SENSOR_ID 6

/* One station per side: master, and a trace of every TPDO1 it received. */
struct station {
  struct tb_co_master m;
  int64_t t_ns;
  uint64_t k; /* SYNCs sent */
  uint8_t trace[20000][16];
  size_t n_trace;
  unsigned emcy;
  uint16_t last_emcy_code;
  unsigned drive_hbs; /* heartbeats (not boot-up) of the drive */
  bool got_drive_pdo, got_sensor_pdo;
  double shaft_torque_nm, shaft_speed_rad_s;
};

struct rig {
  tb_bsim *sim;
  struct tb_bsim_cfg cfg;
  struct station st[TB_PLANT_SIDES];
  bool cut_master_hb; /* the stations' heartbeats do not reach the bench */
};

static struct tb_co_master_cfg master_cfg(void)
{
  return (struct tb_co_master_cfg){
      .master_node_id = 1,
      .drive_node_id = DRIVE_ID,
      .sensor_node_id = SENSOR_ID,
      .sync_period_ns = PERIOD_NS,
      .master_hb_ms = 20,
      .drive_hb_ms = 20,
      .sensor_hb_ms = 20,
      .drive_hb_timeout_ms = 60,
      .sensor_hb_timeout_ms = 60,
      .drive_master_timeout_ms = 60,
      .sdo_timeout_ns = 10 * MS,
      .sdo_retries = 2,
      .boot_timeout_ns = 100 * MS,
      .rated_torque_nm = 1000.0,
      .gear_ratio = 1.0,
      .mode = TB_CO402_MODE_CST,
      .bitrate_bps = 1e6,
  };
}

static const char *source_dir(void)
{
  const char *d = getenv("TB_SOURCE_DIR");
  return d ? d : ".";
}

static void load_bench(struct tb_bsim_cfg *cfg, const char *file)
{
  char path[512], err[512];
  snprintf(path, sizeof path, "%s/deploy/benches/%s", source_dir(), file);
  memset(cfg, 0, sizeof *cfg);
  int ret = tb_plant_bench_load(path, &cfg->plant, &cfg->faults, err, sizeof err);
  if (ret)
    fail_msg("%s", err);
  cfg->drive_node = DRIVE_ID;
  cfg->sensor_node = SENSOR_ID;
  cfg->period_ns = PERIOD_NS;
  cfg->clock = TB_PLANT_CLOCK_LOCKSTEP;
  cfg->seed = 7;
  cfg->rated_torque_nm = 1000;
  cfg->quick_stop_ramp_ns = 20 * MS;
  cfg->epoch_ns = 1000 * MS;
}

static void rig_init(struct rig *r, const struct tb_bsim_cfg *cfg)
{
  memset(r, 0, sizeof *r);
  r->cfg = *cfg;
  char err[512] = "";
  int ret = tb_bsim_create(&r->sim, cfg, err, sizeof err);
  if (ret)
    fail_msg("tb_bsim_create: %s", err);
  struct tb_co_master_cfg mc = master_cfg();
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    assert_int_equal(tb_co_master_init(&r->st[i].m, &mc, err, sizeof err), 0);
    r->st[i].t_ns = 5000 * MS; /* the station's own time base, another epoch */
  }
}

static void rig_fini(struct rig *r)
{
  tb_bsim_destroy(&r->sim);
}

static void station_rx(struct station *s, const struct can_frame *f)
{
  assert_int_equal(tb_co_master_process_rx(&s->m, f, s->t_ns), 0);
  uint32_t id = f->can_id & CAN_SFF_MASK;
  if (id == TB_CO_COB_TPDO1 + DRIVE_ID || id == TB_CO_COB_TPDO1 + SENSOR_ID) {
    if (s->n_trace < sizeof s->trace / sizeof s->trace[0]) {
      uint8_t *t = s->trace[s->n_trace++];
      memcpy(t, &s->k, 4);
      memcpy(t + 4, &id, 4);
      memcpy(t + 8, f->data, 8);
    }
    if (id == TB_CO_COB_TPDO1 + DRIVE_ID) {
      s->got_drive_pdo = true;
    } else {
      struct tb_co_sensor_tpdo p;
      assert_int_equal(tb_co_sensor_tpdo_decode(f, SENSOR_ID, &p), 0);
      s->shaft_torque_nm = tb_co_shaft_torque_to_nm(p.shaft_torque);
      s->shaft_speed_rad_s = tb_co_velocity_to_rad_s(p.shaft_speed);
      s->got_sensor_pdo = true;
    }
  }
  if (id == TB_CO_COB_HB + DRIVE_ID && f->can_dlc == 1 && f->data[0] != 0)
    s->drive_hbs++;
  if (id == TB_CO_COB_EMCY + DRIVE_ID && f->can_dlc == 8) {
    s->emcy++;
    s->last_emcy_code = (uint16_t)(f->data[0] | (f->data[1] << 8));
  }
}

/* Everything the simulator has for the stations now. */
static void deliver_down(struct rig *r)
{
  struct can_frame f[64];
  size_t n;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    if (!r->cfg.bus[i])
      continue;
    do {
      assert_int_equal(tb_bsim_poll_tx(r->sim, i, 0, f, 64, &n), 0);
      for (size_t k = 0; k < n; k++)
        station_rx(&r->st[i], &f[k]);
    } while (n == 64);
  }
}

/* One control period of one station: its tick (RPDO + SYNC while running), frames up to
 * the simulator, which steps when every side's SYNC is in. */
static void station_cycle(struct rig *r, int side)
{
  struct station *s = &r->st[side];
  struct can_frame out[32];
  size_t n;
  assert_int_equal(tb_co_master_tick(&s->m, s->t_ns, out, 32, &n), 0);
  for (size_t k = 0; k < n; k++) {
    if (tb_co_sync_decode(&out[k]) == 0)
      s->k++;
    if (r->cut_master_hb && (out[k].can_id & CAN_SFF_MASK) == TB_CO_COB_HB + 1)
      continue;
    assert_true(tb_bsim_rx(r->sim, side, &out[k], 0) >= 0);
    while (tb_bsim_step_due(r->sim))
      assert_int_equal(tb_bsim_step(r->sim, 0), 0);
  }
  s->t_ns += PERIOD_NS;
}

static void cycle(struct rig *r)
{
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (r->cfg.bus[i])
      station_cycle(r, i);
  deliver_down(r);
}

static struct tb_co_master_status mstatus(const struct rig *r, int side)
{
  struct tb_co_master_status st;
  tb_co_master_status(&r->st[side].m, &st);
  return st;
}

/* Start-up and enable on every side with a bus; returns the cycles it took. */
static int start_and_enable(struct rig *r, double torque_nm)
{
  for (int i = 0; i < TB_PLANT_SIDES; i++)
    if (r->cfg.bus[i]) {
      assert_int_equal(tb_co_master_request(&r->st[i].m, TB_CO_REQ_ENABLE), 0);
      assert_int_equal(tb_co_master_set_command(&r->st[i].m, torque_nm, 0.0), 0);
    }
  for (int c = 1; c <= 200; c++) {
    cycle(r);
    bool all = true;
    for (int i = 0; i < TB_PLANT_SIDES; i++)
      if (r->cfg.bus[i] && mstatus(r, i).drive_state != TB_CO402_OPERATION_ENABLED)
        all = false;
    if (all)
      return c;
  }
  fail_msg("drives not enabled: left %s", tb_co402_state_name(mstatus(r, 0).drive_state));
  return -1;
}

static void run(struct rig *r, int cycles)
{
  for (int c = 0; c < cycles; c++)
    cycle(r);
}

/* Flywheel rig (paper Fig. 14), constant torque from rest: the encoder speed rises at
 * alpha = T / J_eq, J_eq = 507 + 400 * 2.36^2 = 2734.84 kg m^2. */
static void test_flywheel_startup_alpha(void **state)
{
  (void)state;
  static struct rig r;
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "flywheel.yaml");
  cfg.bus[TB_PLANT_LEFT] = true;
  rig_init(&r, &cfg);
  const double torque = 10000.0; /* N*m at the sprocket; gear 1 */
  int c = start_and_enable(&r, torque);
  assert_in_range(c, 5, 40);
  struct tb_co_master_status st = mstatus(&r, 0);
  assert_int_equal(st.phase, TB_CO_MASTER_RUNNING);
  assert_int_equal(st.faults, 0);
  /* Let the motor torque settle (eq. 39 decays with sigma = 4.9 /s: e^-4.9 < 1 % after 1 s),
   * then take the mean encoder speed over two 50-period windows 1 s apart. One speed
   * sample is quantised to one count per period (2 pi / 65536 / 1 ms = 0.096 rad/s); the
   * mean over a window is the count difference over 50 ms, good to 0.002 rad/s. */
  run(&r, 1000);
  double w0 = 0, w1 = 0, tq = 0;
  for (int i = 0; i < 50; i++) {
    cycle(&r);
    w0 += r.st[0].shaft_speed_rad_s / 50.0;
  }
  run(&r, 950);
  for (int i = 0; i < 50; i++) {
    cycle(&r);
    w1 += r.st[0].shaft_speed_rad_s / 50.0;
    tq += r.st[0].shaft_torque_nm / 50.0;
  }
  double alpha = (w1 - w0) / 1.0;
  const double j_fw = 400.0 * 2.36 * 2.36, j_eq = 507.0 + j_fw;
  /* Analytic, J alpha = T - (B_bench + B_fw) w - Tc_fw at the mean speed of the second:
   * bench B = 24 (eq. 40), flywheel bearing 0.5 N*m s/rad and 20 N*m (flywheel.yaml). */
  double w_mid = 0.5 * (w0 + w1);
  double alpha_exp = (torque - 24.5 * w_mid - 20.0) / j_eq;
  /* 0.5 %: the window means (0.1 %) and what is left of the eq. 39 ringing. */
  assert_true(fabs(alpha - alpha_exp) < 0.005 * alpha_exp);
  /* Without friction it would be T / J_eq: the friction is 1-2 % of the torque here. */
  assert_true(fabs(alpha - torque / j_eq) < 0.03 * torque / j_eq);
  /* The meter reads the torque the flywheel side applies to the bench: minus (J_fw alpha +
   * its friction), near the end of the second. 1 %: meter noise sd 5 N*m and its 0.5 N*m
   * LSB averaged over 50 frames, and the window mean of alpha. */
  double w_end = w1;
  double t_fw = -(j_fw * alpha_exp + 0.5 * w_end + 20.0);
  assert_true(fabs(tq - t_fw) < 0.01 * fabs(t_fw));
  st = mstatus(&r, 0);
  assert_int_equal(st.faults, 0);
  assert_int_equal(st.drive_pdo_missed, 0);
  assert_int_equal(st.sensor_pdo_missed, 0);
  /* The TPDOs of a SYNC carry the values after that period's step (the contract), not
   * those from before it: the last sensor TPDO is the plant's reading now, to its
   * object resolution (1e-4 rad/s, 1e-3 N*m). */
  const struct tb_plant_reading *rd = &tb_bsim_outputs(r.sim)->reading[0];
  assert_true(fabs(r.st[0].shaft_speed_rad_s - rd->speed_rad_s) <= 0.5e-4 + 1e-12);
  assert_true(fabs(r.st[0].shaft_torque_nm - rd->torque_nm) <= 0.5e-3 + 1e-12);
  assert_true(rd->torque_new && rd->encoder_new);
  /* The drive's heartbeat (20 ms, written by the master) runs on simulated time: 1000
   * periods give 50 of them, however fast the loop ran. */
  unsigned hb0 = r.st[0].drive_hbs;
  run(&r, 1000);
  assert_in_range(r.st[0].drive_hbs - hb0, 49, 51);
  /* One step per SYNC. */
  struct tb_bsim_stats bs;
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, bs.side[0].syncs);
  assert_int_equal(bs.steps, r.st[0].k);
  /* The drive reports the motor torque (here gear 1): the command, within one per mille. */
  assert_true(fabs(st.drive_torque_nm - torque) <= 0.5 * 1000.0 / 1000.0 + 1.0);
  rig_fini(&r);
}

/* Lock-step with two buses: the plant steps only once both SYNCs of the period came. */
static void test_two_sides_lockstep(void **state)
{
  (void)state;
  static struct rig r;
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "vehicle.yaml");
  cfg.bus[0] = cfg.bus[1] = true;
  rig_init(&r, &cfg);
  start_and_enable(&r, 100.0);
  struct tb_bsim_stats bs;
  tb_bsim_stats(r.sim, &bs);
  uint64_t steps = bs.steps;
  /* The left station alone: its SYNC is held, no step, no TPDO. */
  r.st[0].got_drive_pdo = false;
  station_cycle(&r, 0);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, steps);
  assert_false(tb_bsim_step_due(r.sim));
  deliver_down(&r);
  assert_false(r.st[0].got_drive_pdo);
  station_cycle(&r, 1);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, steps + 1);
  deliver_down(&r);
  assert_true(r.st[0].got_drive_pdo);
  run(&r, 100);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, bs.side[0].syncs);
  assert_int_equal(bs.steps, bs.side[1].syncs);

  /* The left station runs ahead (as after timeouts of its own) for four periods while the
   * right one is silent: its first SYNC waits for the step, the next three are held and
   * answered one by one as the right station catches up. */
  steps = bs.steps;
  for (int i = 0; i < 4; i++)
    station_cycle(&r, 0);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, steps);
  for (int i = 1; i <= 4; i++) {
    station_cycle(&r, 1);
    tb_bsim_stats(r.sim, &bs);
    assert_int_equal(bs.steps, steps + (uint64_t)i);
  }
  assert_false(tb_bsim_step_due(r.sim));
  assert_int_equal(bs.side[0].syncs_ignored, 0);
  deliver_down(&r);
  run(&r, 100);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, bs.side[0].syncs);
  assert_int_equal(bs.steps, bs.side[1].syncs);

  /* 70 periods ahead: 1 waiting + TB_BSIM_AHEAD_MAX (64) held, the last 5 SYNCs ignored;
   * the RPDO1s that follow no held SYNC replace one another (4 of them). */
  steps = bs.steps;
  for (int i = 0; i < 70; i++)
    station_cycle(&r, 0);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, steps);
  assert_int_equal(bs.side[0].syncs_ignored, 5);
  assert_int_equal(bs.side[0].rpdo_replaced, 4);
  assert_int_equal(bs.side[0].backlog_full, 0);
  for (int i = 0; i < 65; i++)
    station_cycle(&r, 1);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, steps + 65);
  assert_false(tb_bsim_step_due(r.sim));
  deliver_down(&r);
  run(&r, 100);
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.side[0].syncs, bs.side[1].syncs);
  rig_fini(&r);
}

static void trace_run(struct station *out, uint64_t seed)
{
  static struct rig r;
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "vehicle.yaml");
  cfg.bus[0] = true;
  cfg.bus[1] = true;
  cfg.plant.seed = seed;
  cfg.seed = seed;
  assert_int_equal(
      tb_plant_faults_parse_list(&cfg.faults, "t=0.1:frame-drop:rate=0.1:dur=0.1", NULL, 0), 0);
  rig_init(&r, &cfg);
  start_and_enable(&r, 2000.0);
  run(&r, 400);
  *out = r.st[0];
  rig_fini(&r);
}

/* Same seed: the same TPDO trace byte for byte (noisy meter and random frame drops); another
 * seed differs. */
static void test_determinism(void **state)
{
  (void)state;
  static struct station a, b, c;
  trace_run(&a, 11);
  trace_run(&b, 11);
  trace_run(&c, 12);
  assert_true(a.n_trace > 700);
  assert_int_equal(a.n_trace, b.n_trace);
  assert_memory_equal(a.trace, b.trace, a.n_trace * sizeof a.trace[0]);
  assert_true(a.n_trace != c.n_trace ||
              memcmp(a.trace, c.trace, a.n_trace * sizeof a.trace[0]) != 0);
}

/* ---- faults, each as the station's master sees it ---------------------------------- */

static void fault_rig(struct rig *r, const char *faults)
{
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "flywheel.yaml");
  cfg.faults.n = 0;
  cfg.bus[TB_PLANT_LEFT] = true;
  char err[256] = "";
  if (tb_plant_faults_parse_list(&cfg.faults, faults, err, sizeof err))
    fail_msg("%s", err);
  rig_init(r, &cfg);
}

static void test_fault_silent_node(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.2:silent-node:node=drive:dur=0.2");
  start_and_enable(&r, 1000.0);
  run(&r, 150); /* to ~0.16 s */
  struct tb_co_master_status st = mstatus(&r, 0);
  assert_int_equal(st.faults, 0);
  uint64_t missed0 = st.drive_pdo_missed;
  run(&r, 150); /* into the silence */
  st = mstatus(&r, 0);
  /* Heartbeat timeout 60 ms: the drive is reported lost; no drive TPDO in ~100 periods. */
  assert_true(st.faults & TB_CO_FAULT_DRIVE_HB);
  assert_false(st.faults & TB_CO_FAULT_SENSOR_HB);
  assert_true(st.drive_pdo_missed - missed0 >= 100);
  assert_int_equal(st.sensor_pdo_missed, 0);
  rig_fini(&r);
}

static void test_fault_frame_drop(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.1:frame-drop:rate=0.3:node=torque");
  start_and_enable(&r, 1000.0);
  uint64_t m0 = mstatus(&r, 0).sensor_pdo_missed;
  run(&r, 2000);
  struct tb_co_master_status st = mstatus(&r, 0);
  double frac = (double)(st.sensor_pdo_missed - m0) / 2000.0;
  /* 30 % of the sensor's frames over ~2000 TPDOs: sd 1 %, so 5 sd. */
  assert_true(fabs(frac - 0.3) < 0.05);
  assert_int_equal(st.drive_pdo_missed, 0);
  rig_fini(&r);
}

static void test_fault_frame_delay(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.1:frame-delay:delay=0.0025:node=drive:dur=0.1");
  start_and_enable(&r, 1000.0);
  run(&r, 50);
  uint64_t m0 = mstatus(&r, 0).drive_pdo_missed;
  /* A 2.5 ms delay at 1 kHz: in lock-step a delayed frame goes out with the first step at
   * or after its time, so 3 periods late. When the delay starts the drive's TPDOs stop for
   * three periods (the master counts them missed); then one comes per period, three
   * periods old; when it ends, two come in each of three periods (a held one and a new
   * one). No frame is lost, the
   * heartbeat stays. */
  unsigned gaps = 0, bursts = 0, n_pdo = 0;
  uint64_t k0 = r.st[0].k;
  for (int i = 0; i < 300; i++) {
    size_t before = r.st[0].n_trace;
    cycle(&r);
    unsigned drive_pdos = 0;
    for (size_t j = before; j < r.st[0].n_trace; j++) {
      uint32_t id;
      memcpy(&id, r.st[0].trace[j] + 4, 4);
      drive_pdos += id == TB_CO_COB_TPDO1 + DRIVE_ID;
    }
    n_pdo += drive_pdos;
    gaps += drive_pdos == 0;
    bursts += drive_pdos >= 2;
  }
  struct tb_co_master_status st = mstatus(&r, 0);
  assert_int_equal(gaps, 3);
  assert_int_equal(bursts, 3);
  assert_int_equal(n_pdo, r.st[0].k - k0);
  assert_int_equal(st.drive_pdo_missed - m0, 3);
  assert_false(st.faults & TB_CO_FAULT_DRIVE_HB);
  assert_int_equal(st.sensor_pdo_missed, 0);
  struct tb_bsim_stats bs;
  tb_bsim_stats(r.sim, &bs);
  assert_true(bs.side[0].delayed >= 100);
  rig_fini(&r);
}

static void test_fault_stuck_sensor(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.5:stuck-sensor:node=torque");
  start_and_enable(&r, 5000.0);
  run(&r, 520);
  double v = r.st[0].shaft_torque_nm;
  int changes = 0;
  double w0 = r.st[0].shaft_speed_rad_s;
  for (int i = 0; i < 200; i++) {
    cycle(&r);
    if (r.st[0].shaft_torque_nm != v)
      changes++;
  }
  /* Noise sd 5 N*m: a live meter changes nearly every frame; a stuck one never. */
  assert_int_equal(changes, 0);
  assert_true(r.st[0].shaft_speed_rad_s > w0 + 0.1); /* the encoder still moves */
  rig_fini(&r);
}

static void test_fault_torque_spike(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=1:torque-spike:torque=20000:side=left:dur=0.05");
  start_and_enable(&r, 0.0);
  run(&r, 950);
  double before = r.st[0].shaft_torque_nm;
  double peak = 0;
  for (int i = 0; i < 60; i++) {
    cycle(&r);
    peak = fmax(peak, fabs(r.st[0].shaft_torque_nm - before));
  }
  /* The spike acts on the sprocket side; the meter sees the bench's share J_b / J_total of
   * it: 20000 * 507 / 2734.84 = 3708 N*m (less the meter noise, sd 5). */
  double share = 20000.0 * 507.0 / (507.0 + 400.0 * 2.36 * 2.36);
  assert_true(fabs(peak - share) < 0.03 * share);
  rig_fini(&r);
}

static void test_fault_drive_fault(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.3:drive-fault:code=0x2310:side=left");
  start_and_enable(&r, 3000.0);
  run(&r, 400);
  struct tb_co_master_status st = mstatus(&r, 0);
  assert_true(st.faults & TB_CO_FAULT_DRIVE_EMCY);
  assert_true(st.faults & TB_CO_FAULT_DRIVE_STATE);
  assert_int_equal(st.drive_emcy_code, 0x2310);
  assert_int_equal(r.st[0].last_emcy_code, 0x2310);
  assert_int_equal(st.drive_state, TB_CO402_FAULT);
  /* The drive's fault reaction took the torque command away (the motor's own torque then
   * decays by eq. 39, sigma = 4.9 /s). */
  assert_false(tb_bsim_inputs(r.sim)->drive_enabled[0]);
  assert_true(tb_bsim_inputs(r.sim)->motor_cmd_nm[0] == 0.0);
  rig_fini(&r);
}

static void test_fault_bus_off(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=0.3:bus-off:dur=0.3");
  start_and_enable(&r, 3000.0);
  run(&r, 290);
  assert_int_equal(mstatus(&r, 0).faults, 0);
  run(&r, 200);
  struct tb_co_master_status st = mstatus(&r, 0);
  /* Both devices fall silent, and the drive, no longer hearing the master, stops. */
  assert_true(st.faults & TB_CO_FAULT_DRIVE_HB);
  assert_true(st.faults & TB_CO_FAULT_SENSOR_HB);
  assert_true(tb_bsim_bus_off(r.sim, 0));
  assert_false(tb_bsim_inputs(r.sim)->drive_enabled[0]); /* no torque command */
  const struct tb_co_drive *d = tb_bsim_drive(r.sim, 0);
  assert_int_equal(tb_co_drive_state(d), TB_CO402_SWITCH_ON_DISABLED);
  run(&r, 200); /* bus back: heartbeats again */
  assert_false(tb_bsim_bus_off(r.sim, 0));
  struct tb_bsim_stats bs;
  tb_bsim_stats(r.sim, &bs);
  assert_true(bs.side[0].rx_bus_off > 0);
  rig_fini(&r);
}

/* The station's heartbeat stops (SYNC and RPDOs go on): the drive goes to its safe state by
 * itself (tb_co_drive: EMCY 0x8130, quick stop, switch on disabled) and the master never
 * re-enables it. */
static void test_master_heartbeat_lost(void **state)
{
  (void)state;
  static struct rig r;
  fault_rig(&r, "t=100:torque-spike:torque=1"); /* no fault in the run */
  start_and_enable(&r, 3000.0);
  run(&r, 100);
  assert_true(tb_bsim_inputs(r.sim)->drive_enabled[0]);
  r.cut_master_hb = true;
  run(&r, 200); /* consumer time 60 ms, quick stop ramp 20 ms */
  assert_int_equal(r.st[0].last_emcy_code, TB_CO_EMCY_HEARTBEAT);
  /* Quick stop, then switch on disabled; the master, told to disable by the dropout, then
   * sends shutdown: ready to switch on, never operation enabled. */
  enum tb_co402_state ds = tb_co_drive_state(tb_bsim_drive(r.sim, 0));
  assert_true(ds == TB_CO402_SWITCH_ON_DISABLED || ds == TB_CO402_READY_TO_SWITCH_ON);
  assert_false(tb_bsim_inputs(r.sim)->drive_enabled[0]);
  struct tb_co_master_status st = mstatus(&r, 0);
  assert_true(st.drive_dropouts >= 1);
  assert_int_not_equal(st.drive_state, TB_CO402_OPERATION_ENABLED);
  rig_fini(&r);
}

/* Real time on made-up clock times: steps come from the clock; a side that stops sending
 * SYNC does not stall the other, and its missing SYNCs are counted. */
static void test_realtime_missing_side(void **state)
{
  (void)state;
  static struct rig r;
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "vehicle.yaml");
  cfg.bus[0] = cfg.bus[1] = true;
  cfg.clock = TB_PLANT_CLOCK_REALTIME;
  cfg.phase_ns = 100000;
  rig_init(&r, &cfg);
  struct can_frame sync;
  assert_int_equal(tb_co_sync_encode(&sync), 0);
  int64_t t = 10000 * MS;
  int64_t next;
  assert_int_equal(tb_bsim_next_tick_ns(r.sim, &next), TB_EAGAIN);
  for (int k = 0; k < 300; k++, t += PERIOD_NS) {
    assert_int_equal(tb_bsim_rx(r.sim, 0, &sync, t), 1);
    if (k < 100)
      assert_int_equal(tb_bsim_rx(r.sim, 1, &sync, t + 3000), 1);
    assert_int_equal(tb_bsim_next_tick_ns(r.sim, &next), 0);
    assert_int_equal(tb_bsim_step(r.sim, next), 0);
  }
  struct tb_bsim_stats bs;
  tb_bsim_stats(r.sim, &bs);
  assert_int_equal(bs.steps, 300);
  assert_int_equal(bs.side[0].steps_no_sync, 0);
  assert_int_equal(bs.side[1].steps_no_sync, 200);
  assert_true(bs.locked);
  /* Made-up times without jitter: the loop holds the phase to the nanosecond range. */
  assert_true(llabs(bs.phase_error_ns) < 1000);
  rig_fini(&r);
}

static void test_config_errors(void **state)
{
  (void)state;
  struct tb_bsim_cfg cfg;
  load_bench(&cfg, "flywheel.yaml");
  char err[256];
  tb_bsim *s = NULL;
  assert_int_equal(tb_bsim_create(&s, &cfg, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "bus: none given"));
  cfg.bus[1] = true;
  assert_int_equal(tb_bsim_create(&s, &cfg, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "no right station"));
  cfg.bus[1] = false;
  cfg.bus[0] = true;
  cfg.sensor_node = DRIVE_ID;
  assert_int_equal(tb_bsim_create(&s, &cfg, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "sensor_node: 5"));
  cfg.sensor_node = SENSOR_ID;
  cfg.period_ns = 5000;
  assert_int_equal(tb_bsim_create(&s, &cfg, err, sizeof err), TB_EINVAL);
  assert_non_null(strstr(err, "period_ns: 5000"));
  assert_null(s);
  struct can_frame f = {0};
  assert_int_equal(tb_bsim_rx(NULL, 0, &f, 0), TB_EINVAL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_flywheel_startup_alpha),
      cmocka_unit_test(test_two_sides_lockstep),
      cmocka_unit_test(test_determinism),
      cmocka_unit_test(test_fault_silent_node),
      cmocka_unit_test(test_fault_frame_drop),
      cmocka_unit_test(test_fault_frame_delay),
      cmocka_unit_test(test_fault_stuck_sensor),
      cmocka_unit_test(test_fault_torque_spike),
      cmocka_unit_test(test_fault_drive_fault),
      cmocka_unit_test(test_fault_bus_off),
      cmocka_unit_test(test_master_heartbeat_lost),
      cmocka_unit_test(test_realtime_missing_side),
      cmocka_unit_test(test_config_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
