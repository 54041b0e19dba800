/* SPDX-License-Identifier: Apache-2.0 */
/* Two station cores on one coupled hull in lock-step, each on a simulated bench: the sides
 * agree on the slope, a turn is simulated, a missing peer torque ends in a controlled stop. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/station_core.h"
#include "tb/station_peer.h"
#include "tb/vehicle_file.h"

#define DT      1e-3
#define RATED_W 40.0
#define RATED_T 30000.0

/* One bench side as in test_station_core: J dω/dt = T_e + T_m − B ω, the motor's torque
 * lag of paper eq. (39), the command applied one cycle late, seeded sensor noise. */
struct bench {
  double w, tm, dtm, j, b, u_applied;
  uint64_t rng;
};

static double gauss(struct bench *b)
{
  double u1, u2;
  do {
    b->rng ^= b->rng << 13;
    b->rng ^= b->rng >> 7;
    b->rng ^= b->rng << 17;
    u1 = (double)(b->rng >> 11) * 0x1.0p-53;
    b->rng ^= b->rng << 13;
    b->rng ^= b->rng >> 7;
    b->rng ^= b->rng << 17;
    u2 = (double)(b->rng >> 11) * 0x1.0p-53;
  } while (u1 <= 0.0);
  return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

static void deriv(const struct bench *b, double te, const double x[3], double dx[3])
{
  dx[0] = (te + x[1] - b->b * x[0]) / b->j;
  dx[1] = x[2];
  dx[2] = (b->u_applied - x[1] - 0.00726 * x[2]) / 0.000743;
}

static void advance(struct bench *b, double te)
{
  const int n = 20;
  double h = DT / n, x[3] = {b->w, b->tm, b->dtm}, k[4][3], t[3];
  for (int i = 0; i < n; i++) {
    deriv(b, te, x, k[0]);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + 0.5 * h * k[0][j];
    deriv(b, te, t, k[1]);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + 0.5 * h * k[1][j];
    deriv(b, te, t, k[2]);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + h * k[2][j];
    deriv(b, te, t, k[3]);
    for (int j = 0; j < 3; j++)
      x[j] += h / 6.0 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
  }
  b->w = x[0];
  b->tm = x[1];
  b->dtm = x[2];
}

/* One station: core, vehicle, bench, and what its sensors read last cycle. */
struct side {
  struct tb_stc core;
  struct tb_stc_vehicle veh;
  struct bench bench;
  struct tb_stc_in in;
  struct tb_stc_out out;
  double meas_torque_nm, meas_speed_rad_s;
};

static struct side sides[2];
static struct tb_veh_file vf;
static struct tb_veh_profile slope;
static struct tb_veh_torque_profile torque;

static const char *deploy(const char *rel)
{
  static char path[4096];
  const char *src = getenv("TB_SOURCE_DIR");
  snprintf(path, sizeof path, "%s/deploy/%s", src ? src : ".", rel);
  return path;
}

static int setup(void **state)
{
  (void)state;
  char err[512] = "";
  if (tb_veh_file_load_vehicle(deploy("vehicles/tracked-30t-hull.yaml"), &vf, err, sizeof err) ||
      tb_veh_file_load_profile(deploy("profiles/paper-5.3-slope.yaml"), &slope, NULL, 0, err,
                               sizeof err) ||
      tb_veh_file_load_torque(deploy("profiles/torque-paper-5.3.yaml"), &torque, err, sizeof err)) {
    print_error("%s\n", err);
    return -1;
  }
  return 0;
}

/* Both sides configured with the same hull (or the per-side model) on profile. */
static void prepare(const struct tb_veh_profile *profile, enum tb_veh_kind kind)
{
  for (int k = 0; k < 2; k++) {
    struct side *s = &sides[k];
    struct tb_stc_cfg cfg;
    tb_stc_cfg_default(&cfg, DT, RATED_W, RATED_T);
    char msg[200] = "";
    assert_int_equal(tb_stc_init(&s->core, &cfg, msg, sizeof msg), TB_OK);
    int ret =
        kind == TB_VEH_HULL
            ? tb_stc_vehicle_prepare_hull(&s->veh, &cfg, &vf.hull, profile, k, msg, sizeof msg)
            : tb_stc_vehicle_prepare(&s->veh, &cfg, &vf.params, profile, 0.5, msg, sizeof msg);
    if (ret != TB_OK)
      print_error("prepare: %s\n", msg);
    assert_int_equal(ret, TB_OK);
    s->bench = (struct bench){
        .j = 507.0, .b = 24.0, .rng = k ? 0x2545F4914F6CDD1DULL : 0x9E3779B97F4A7C15ULL};
    s->in = (struct tb_stc_in){.dt_s = DT, .master_alive = true};
    assert_int_equal(tb_stc_cmd_configure(&s->core, &s->veh), TB_OK);
  }
}

static void release(void)
{
  for (int k = 0; k < 2; k++)
    tb_stc_vehicle_release(&sides[k].veh);
}

/* One lock-step cycle of both stations: each reads its sensors, gets the other's readings
 * of the previous cycle (unless peer_lost names a side that gets none), steps its core;
 * then both benches advance with the vehicle's torques te[]. meter_gain[] plants a torque
 * meter error per side. */
static void cycle(const double te[2], const double meter_gain[2], int peer_lost)
{
  double prev_t[2], prev_w[2];
  for (int k = 0; k < 2; k++) {
    prev_t[k] = sides[k].meas_torque_nm;
    prev_w[k] = sides[k].meas_speed_rad_s;
  }
  for (int k = 0; k < 2; k++) {
    struct side *s = &sides[k];
    s->meas_speed_rad_s = s->bench.w + 2e-3 * gauss(&s->bench);
    s->meas_torque_nm = meter_gain[k] * te[k] + 3.0 * gauss(&s->bench);
    s->in.speed_rad_s = s->meas_speed_rad_s;
    s->in.torque_nm = s->meas_torque_nm;
    s->in.peer_valid = peer_lost != k;
    s->in.peer_torque_nm = prev_t[1 - k];
    s->in.peer_speed_rad_s = prev_w[1 - k];
    assert_int_equal(tb_stc_step(&s->core, &s->in, &s->out), TB_OK);
    s->in.drive_enabled = s->out.drive == TB_STC_DRIVE_ENABLE;
  }
  for (int k = 0; k < 2; k++) {
    struct side *s = &sides[k];
    s->bench.u_applied = s->in.drive_enabled ? s->out.torque_cmd_nm : 0.0;
    advance(&s->bench, te[k]);
  }
}

static void start_both(void)
{
  const double zero[2] = {0, 0}, one[2] = {1, 1};
  for (int i = 0; i < 3; i++)
    cycle(zero, one, -1);
  for (int k = 0; k < 2; k++) {
    assert_int_equal(sides[k].core.sm.state, TB_ST_READY);
    assert_int_equal(tb_stc_cmd_start(&sides[k].core, TB_STC_ROAD_LOAD, 0, 0, sides[k].bench.w),
                     TB_OK);
  }
}

struct run_figures {
  double worst_distance_m, worst_target_rad_s, track_rms_rad_s, end_distance_m[2];
};

/* The §5.3 slope with the torque profile (half per side) for duration_s. */
static struct run_figures slope_run(const double meter_gain[2], double duration_s)
{
  struct run_figures f = {0};
  start_both();
  size_t hint = 0;
  double e2 = 0.0;
  int n = (int)(duration_s / DT);
  for (int i = 0; i < n; i++) {
    double t = 0.5 * tb_veh_torque_at(&torque, i * DT, &hint);
    const double te[2] = {t, t};
    cycle(te, meter_gain, -1);
    const struct tb_stc_sample *l = &sides[0].out.sample, *r = &sides[1].out.sample;
    assert_true(sides[0].out.record && sides[1].out.record);
    f.worst_distance_m = fmax(f.worst_distance_m, fabs(l->distance_m - r->distance_m));
    f.worst_target_rad_s =
        fmax(f.worst_target_rad_s, fabs(l->target_speed_rad_s - r->target_speed_rad_s));
    for (int k = 0; k < 2; k++) {
      double e = sides[k].out.sample.target_speed_rad_s - sides[k].bench.w;
      e2 += e * e;
    }
  }
  f.track_rms_rad_s = sqrt(e2 / (2.0 * n));
  f.end_distance_m[0] = sides[0].out.sample.distance_m;
  f.end_distance_m[1] = sides[1].out.sample.distance_m;
  return f;
}

/*
 * The §5.3 slope, whole (90 s), with a 1 % torque-meter gain error on the left side (a bench
 * whose two meters disagree by 1 %, within the paper's calibration). Per side, each station's
 * half-vehicle goes its own way: the positions drift apart by metres. On the hull both
 * stations step one hull: their positions agree within 1 cm throughout (issue 16), in fact
 * bit for bit, and the vehicle passes the profile.
 */
static void test_slope_sides_agree(void **state)
{
  (void)state;
  const double gain[2] = {1.01, 1.0};
  prepare(&slope, TB_VEH_PER_SIDE);
  struct run_figures ps = slope_run(gain, 90.0);
  release();
  prepare(&slope, TB_VEH_HULL);
  struct run_figures hu = slope_run(gain, 90.0);
  print_message("  per side: positions apart by up to %.3f m (end %.2f / %.2f m), targets by "
                "%.3f rad/s\n",
                ps.worst_distance_m, ps.end_distance_m[0], ps.end_distance_m[1],
                ps.worst_target_rad_s);
  print_message("  hull:     positions apart by up to %.3g m (end %.2f / %.2f m), targets by "
                "%.3f rad/s, tracking rms %.4f rad/s\n",
                hu.worst_distance_m, hu.end_distance_m[0], hu.end_distance_m[1],
                hu.worst_target_rad_s, hu.track_rms_rad_s);
  assert_true(ps.worst_distance_m > 0.5); /* the per-side model does drift apart */
  assert_true(hu.worst_distance_m <= 0.01);
  assert_true(hu.worst_distance_m == 0.0);   /* one hull: the same state on both sides */
  assert_true(hu.end_distance_m[0] > 320.0); /* past the last grade break (310 m) */
  assert_true(hu.track_rms_rad_s < 0.05);
  release();
}

/*
 * A steady turn on the flat: the right sprocket driven 9 kN·m harder than the left. The two
 * stations' targets differ as the hull's yaw makes them; each bench follows its own target,
 * so the vehicle under test turns; both cores' hulls have the same state, and the radius is
 * the hull's steady turn (test_veh_hull checks that one against the analytic solution).
 */
static void test_turn(void **state)
{
  (void)state;
  static struct tb_veh_profile flat;
  struct tb_veh_segment seg = {1e5, 0.0};
  assert_int_equal(tb_veh_profile_init(&flat, &seg, 1, NULL, 0), TB_OK);
  prepare(&flat, TB_VEH_HULL);
  start_both();
  const double one[2] = {1, 1};
  double mean = 0.5 * 0.2857 * 30000 * 9.81 * 0.05 + 600.0, d = 9000.0;
  for (int i = 0; i < 40000; i++) {
    const double te[2] = {mean - 0.5 * d, mean + 0.5 * d};
    cycle(te, one, -1);
  }
  struct tb_hull_out hl, hr;
  tb_hull_peek(&sides[0].veh.hull, &hl);
  tb_hull_peek(&sides[1].veh.hull, &hr);
  assert_memory_equal(&hl.omega_rad_s, &hr.omega_rad_s, sizeof hl.omega_rad_s);
  assert_true(hl.yaw_rate_rad_s == hr.yaw_rate_rad_s);
  double wl = sides[0].out.sample.target_speed_rad_s, wr = sides[1].out.sample.target_speed_rad_s;
  double radius = hl.speed_m_s / hl.yaw_rate_rad_s;
  print_message("  turn: targets %.3f / %.3f rad/s, benches %.3f / %.3f rad/s, v %.2f m/s, "
                "yaw %.4f rad/s, radius %.1f m, heading %.0f deg\n",
                wl, wr, sides[0].bench.w, sides[1].bench.w, hl.speed_m_s, hl.yaw_rate_rad_s, radius,
                hl.heading_rad * 180 / M_PI);
  assert_true(wr > wl * 1.05);
  assert_true(radius > 5.0 && radius < 200.0);
  for (int k = 0; k < 2; k++)
    assert_true(fabs(sides[k].bench.w - sides[k].out.sample.target_speed_rad_s) < 0.05);
  release();
}

/* The other station's torque stops coming: that station stops the run in a controlled way,
 * with the reason (the drive stays enabled through the stop's ramps), and ends in FAULT with
 * the drive disabled and no torque, as after any fault stop. */
static void test_peer_lost_stops(void **state)
{
  (void)state;
  prepare(&slope, TB_VEH_HULL);
  start_both();
  const double one[2] = {1, 1}, te[2] = {5000, 5000};
  for (int i = 0; i < 2000; i++)
    cycle(te, one, -1);
  assert_int_equal(sides[1].core.sm.state, TB_ST_RUNNING);
  cycle(te, one, 1);
  assert_int_equal(sides[1].core.sm.state, TB_ST_STOPPING);
  assert_non_null(strstr(sides[1].core.msg, "hull: the other station's torque"));
  assert_int_equal(sides[1].out.drive, TB_STC_DRIVE_ENABLE);
  int n = 0;
  while (sides[1].core.sm.state == TB_ST_STOPPING && n++ < 20000)
    cycle(te, one, 1);
  assert_int_equal(sides[1].core.sm.state, TB_ST_FAULT); /* stopped; needs a reset */
  assert_int_equal(sides[1].out.drive, TB_STC_DRIVE_DISABLE);
  assert_true(sides[1].out.torque_cmd_nm == 0.0);
  print_message("  peer lost: controlled stop in %d cycles, then FAULT\n", n);
  release();
}

/*
 * Lock-step through tb_stc_peer: each side's readings reach the other late and in bursts (a
 * seeded random delivery of 0..3 queued values per cycle); a cycle whose peer value is not in
 * yet waits (WAIT: the test delivers more, as the control thread would hold). The samples of
 * both sides are bit-identical to those of the direct exchange: arrival times do not enter
 * the hull, so the run stays deterministic.
 */
#define LS_CYCLES 6000
static struct tb_stc_sample direct[LS_CYCLES][2];

struct msg {
  uint64_t cycle;
  double torque_nm, speed_rad_s;
};

static void test_lockstep_through_peer_link(void **state)
{
  (void)state;
  const double one[2] = {1, 1};
  const double te[2] = {7000.0, 9000.0};
  prepare(&slope, TB_VEH_HULL);
  start_both();
  for (int i = 0; i < LS_CYCLES; i++) {
    cycle(te, one, -1);
    for (int k = 0; k < 2; k++)
      direct[i][k] = sides[k].out.sample;
  }
  release();

  prepare(&slope, TB_VEH_HULL);
  static struct tb_stc_peer link[2]; /* link[k]: what side k holds of the other */
  struct tb_stc_peer_cfg cfg = {.lockstep = true, .max_late_cycles = 0};
  static struct msg queue[2][LS_CYCLES + 16]; /* queue[k]: side k's values on their way */
  size_t head[2] = {0, 0}, tail[2] = {0, 0};
  uint64_t rng = 0x5DEECE66DULL, cyc = 0;
  long waits = 0;
  for (int k = 0; k < 2; k++)
    assert_int_equal(tb_stc_peer_init(&link[k], &cfg), TB_OK);
  /* The cycles before the start, then the run: every cycle both sides send their readings. */
  for (int i = -3; i < LS_CYCLES; i++, cyc++) {
    if (i == 0)
      for (int k = 0; k < 2; k++)
        assert_int_equal(tb_stc_cmd_start(&sides[k].core, TB_STC_ROAD_LOAD, 0, 0, 0.0), TB_OK);
    const double *tq = i < 0 ? (const double[2]){0, 0} : te;
    double prev_t[2], prev_w[2];
    bool valid = cyc > 0;
    for (int k = 0; k < 2 && valid; k++) {
      /* Random delivery of what is on its way to side k, then wait for cycle cyc - 1. */
      rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
      unsigned burst = (unsigned)(rng >> 62);
      struct msg m;
      while (burst-- && head[1 - k] < tail[1 - k]) {
        m = queue[1 - k][head[1 - k]++];
        assert_int_equal(tb_stc_peer_put(&link[k], m.cycle, m.torque_nm, m.speed_rad_s), TB_OK);
      }
      uint32_t age;
      while (tb_stc_peer_get(&link[k], cyc - 1, &prev_t[1 - k], &prev_w[1 - k], &age) ==
             TB_STC_PEER_WAIT) {
        assert_true(head[1 - k] < tail[1 - k]); /* it was sent: it must come */
        m = queue[1 - k][head[1 - k]++];
        assert_int_equal(tb_stc_peer_put(&link[k], m.cycle, m.torque_nm, m.speed_rad_s), TB_OK);
        waits++;
      }
    }
    for (int k = 0; k < 2; k++) {
      struct side *s = &sides[k];
      s->meas_speed_rad_s = s->bench.w + 2e-3 * gauss(&s->bench);
      s->meas_torque_nm = one[k] * tq[k] + 3.0 * gauss(&s->bench);
      s->in.speed_rad_s = s->meas_speed_rad_s;
      s->in.torque_nm = s->meas_torque_nm;
      s->in.peer_valid = valid;
      s->in.peer_torque_nm = valid ? prev_t[1 - k] : 0.0;
      s->in.peer_speed_rad_s = valid ? prev_w[1 - k] : 0.0;
      assert_int_equal(tb_stc_step(&s->core, &s->in, &s->out), TB_OK);
      s->in.drive_enabled = s->out.drive == TB_STC_DRIVE_ENABLE;
      queue[k][tail[k]++] = (struct msg){cyc, s->meas_torque_nm, s->meas_speed_rad_s};
    }
    for (int k = 0; k < 2; k++) {
      struct side *s = &sides[k];
      s->bench.u_applied = s->in.drive_enabled ? s->out.torque_cmd_nm : 0.0;
      advance(&s->bench, tq[k]);
      if (i >= 0)
        assert_memory_equal(&s->out.sample, &direct[i][k], sizeof(struct tb_stc_sample));
    }
  }
  print_message("  lock-step through the peer link: %d cycles bit-identical to the direct "
                "exchange, %ld waits for a late value\n",
                LS_CYCLES, waits);
  assert_true(waits > 100); /* the delivery was late often enough to matter */
  release();
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_slope_sides_agree),
      cmocka_unit_test(test_turn),
      cmocka_unit_test(test_peer_lost_stops),
      cmocka_unit_test(test_lockstep_through_peer_link),
  };
  return cmocka_run_group_tests(tests, setup, NULL);
}
