/* SPDX-License-Identifier: Apache-2.0 */
/* Tests for the station core in closed loop with a simulated bench (motor torque lag of
 * paper eq. 39 with unity gain, bench mechanics of eq. 40, one cycle of transport delay,
 * sensor noise): the paper's load test (§5.2), the calibration modes, the controlled stop
 * and the fault reactions. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "tb/station_core.h"

#define DT      1e-3
#define RATED_W 40.0
#define RATED_T 20000.0

/* ---- a bench: J dω/dt = T_e + T_m − B ω, 0.000743 T_m'' + 0.00726 T_m' + T_m = u ------ */
struct bench {
  double w, tm, dtm; /* speed, motor torque and its rate */
  double j, b, gain;
  double u_applied; /* command in force (applied one cycle late) */
  uint64_t rng;
};

static double gauss(struct bench *b)
{
  /* xorshift + Box-Muller: reproducible noise for the test. */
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

static void bench_deriv(const struct bench *b, double te, const double x[3], double dx[3])
{
  dx[0] = (te + x[1] - b->b * x[0]) / b->j;
  dx[1] = x[2];
  dx[2] = (b->gain * b->u_applied - x[1] - 0.00726 * x[2]) / 0.000743;
}

static void bench_advance(struct bench *b, double te, double dt)
{
  const int n = 20; /* RK4 substeps: the lag's poles are at 37 rad/s, well resolved */
  double h = dt / n, x[3] = {b->w, b->tm, b->dtm}, k1[3], k2[3], k3[3], k4[3], t[3];
  for (int i = 0; i < n; i++) {
    bench_deriv(b, te, x, k1);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + 0.5 * h * k1[j];
    bench_deriv(b, te, t, k2);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + 0.5 * h * k2[j];
    bench_deriv(b, te, t, k3);
    for (int j = 0; j < 3; j++)
      t[j] = x[j] + h * k3[j];
    bench_deriv(b, te, t, k4);
    for (int j = 0; j < 3; j++)
      x[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  b->w = x[0];
  b->tm = x[1];
  b->dtm = x[2];
}

static struct tb_stc core;
static struct tb_stc_vehicle veh;
static struct bench bench;
static struct tb_stc_in in;
static struct tb_stc_out out;

/* The paper's 30 t vehicle on a flat road with f = 0.05 (§5.2), one side's share. */
static void paper_vehicle(struct tb_veh_params *p, struct tb_veh_profile *prof)
{
  tb_veh_params_default(p);
  p->mass_kg = 30000.0;
  p->sprocket_radius_m = 4204.0 / (30000.0 * 9.81 * 0.05); /* the radius 4204 Nm implies */
  p->equivalent_inertia_kgm2 = 2723.6;
  p->rolling_resistance_coeff = 0.05;
  p->contact_length_m = 4.0;
  p->centroid_height_m = 1.0;
  struct tb_veh_segment flat = {.length_m = 100000.0, .grade_rad = 0.0};
  assert_int_equal(tb_veh_profile_init(prof, &flat, 1, NULL, 0), TB_OK);
}

static int setup(void **state)
{
  (void)state;
  struct tb_stc_cfg cfg;
  tb_stc_cfg_default(&cfg, DT, RATED_W, RATED_T);
  char msg[200] = "";
  if (tb_stc_init(&core, &cfg, msg, sizeof msg) != TB_OK) {
    print_error("init: %s\n", msg);
    return -1;
  }
  static struct tb_veh_params p;
  static struct tb_veh_profile prof;
  paper_vehicle(&p, &prof);
  if (tb_stc_vehicle_prepare(&veh, &cfg, &p, &prof, 0.5, msg, sizeof msg) != TB_OK) {
    print_error("prepare: %s\n", msg);
    return -1;
  }
  bench = (struct bench){.j = 507.0, .b = 24.0, .gain = 1.0, .rng = 0x9E3779B97F4A7C15ULL};
  in = (struct tb_stc_in){.dt_s = DT, .master_alive = true};
  return 0;
}

static int teardown(void **state)
{
  (void)state;
  tb_stc_vehicle_release(&veh);
  return 0;
}

/* One cycle: sensors (with noise) → core → drive (enabled when asked) → bench. */
static void cycle(double te, double speed_noise, double torque_noise)
{
  in.speed_rad_s = bench.w + speed_noise * gauss(&bench);
  in.torque_nm = te + torque_noise * gauss(&bench);
  assert_int_equal(tb_stc_step(&core, &in, &out), TB_OK);
  in.drive_enabled = out.drive == TB_STC_DRIVE_ENABLE;
  bench.u_applied = in.drive_enabled ? out.torque_cmd_nm : 0.0;
  bench_advance(&bench, te, DT);
}

static void bring_to_ready(void)
{
  assert_int_equal(tb_stc_cmd_configure(&core, &veh), TB_OK);
  assert_int_equal(core.sm.state, TB_ST_CONFIGURED);
  cycle(0.0, 0.0, 0.0);
  cycle(0.0, 0.0, 0.0);
  assert_int_equal(core.sm.state, TB_ST_READY);
}

/* Paper §5.2: T_e = 5928.03 N·m on the whole vehicle (half per side) against the road
 * moment 4204 N·m and J_e = 2723.6 kg·m²: the bench must make the vehicle accelerate at
 * (5928.03 − 4204)/2723.6 = 0.633 rad/s², and the load-simulation error — measured torque
 * against J_e·α_measured + road moment — must stay below the project's 0.2 %. */
static void test_load_test_accuracy(void **state)
{
  (void)state;
  bring_to_ready();
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_ROAD_LOAD, 0, 0, bench.w), TB_OK);
  const double te_side = 5928.03 / 2.0;
  const int n = 8000;
  static double t[8000], w[8000], tq[8000], road[8000], err[8000];
  for (int k = 0; k < n; k++) {
    cycle(te_side, 2e-3, 3.0); /* encoder 2 mrad/s, torque meter 3 N·m rms noise */
    if (!out.record)
      print_error("k %d state %s alarms 0x%x w %.4f target %.4f u %.1f\n", k,
                  tb_st_state_name(core.sm.state), out.raised_alarms, bench.w,
                  out.sample.target_speed_rad_s, out.torque_cmd_nm);
    assert_true(out.record);
    assert_int_equal(out.sample.seq, (uint64_t)k);
    t[k] = k * DT;
    w[k] = out.sample.speed_meas_rad_s;
    tq[k] = out.sample.torque_meas_nm;
    road[k] = out.sample.road_torque_nm;
    err[k] = out.sample.target_speed_rad_s - bench.w;
  }
  /* Evaluate 2..8 s (after the start transient), as the paper takes a steady stretch. */
  double st = 0, sw = 0, stt = 0, stw = 0, sq = 0, sr = 0, e2 = 0, emax = 0;
  int m = 0;
  for (int k = 2000; k < n; k++, m++) {
    st += t[k];
    sw += w[k];
    stt += t[k] * t[k];
    stw += t[k] * w[k];
    sq += tq[k];
    sr += road[k];
    e2 += err[k] * err[k];
    emax = fmax(emax, fabs(err[k]));
  }
  double alpha = (m * stw - st * sw) / (m * stt - st * st);
  double t_meas = sq / m, t_road = sr / m;
  double t_theory = 0.5 * 2723.6 * alpha + t_road;
  double dev = fabs(t_meas - t_theory) / t_theory;
  double mean_w = sw / m, rms = sqrt(e2 / m);
  print_message("load test: alpha %.5f rad/s² (model 0.63300), road %.2f N·m/side, theory %.2f,"
                " measured %.2f, deviation %.4f %%, tracking rms %.2e max %.2e rad/s\n",
                alpha, t_road, t_theory, t_meas, 100 * dev, rms, emax);
  assert_true(fabs(t_road - 2102.0) < 0.5); /* half of the paper's 4204 N·m */
  assert_true(fabs(alpha - (5928.03 - 4204.0) / 2723.6) < 0.003);
  assert_true(dev < 0.002);         /* the project's goal, 0.2 % (paper 0.49 %) */
  assert_true(rms < 0.01 * mean_w); /* the paper's 1 % tracking requirement */

  /* Controlled stop: target ramps down at 2 rad/s², the bench follows, torque ramps out. */
  double w_at_stop = bench.w;
  assert_int_equal(tb_stc_cmd_stop(&core), TB_OK);
  int k = 0;
  while (core.sm.state == TB_ST_STOPPING && k < 20000) {
    cycle(te_side, 2e-3, 3.0);
    k++;
  }
  assert_int_equal(core.sm.state, TB_ST_CONFIGURED);
  assert_true(k * DT < w_at_stop / 2.0 + 2.0); /* ramp time plus settling and torque ramp */
  assert_true(fabs(bench.w) < 0.2);            /* the vehicle still pushes; torque ramps out */
  assert_int_equal(out.drive, TB_STC_DRIVE_DISABLE);
  assert_true(out.torque_cmd_nm == 0.0);
}

/* Inertia simulation (paper §4): with a constant driving torque the bench must accelerate
 * as J_sim α = T; J_sim = 2227.84 kg·m² (400 kg·m² at 1:2.36), T = 3140.09 N·m. */
static void test_inertia_mode(void **state)
{
  (void)state;
  bring_to_ready();
  const double j_sim = 2227.84, te = 3140.09;
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_INERTIA, 0, j_sim, bench.w), TB_OK);
  double st = 0, sw = 0, stt = 0, stw = 0;
  int m = 0;
  for (int k = 0; k < 6000; k++) {
    cycle(te, 1e-3, 2.0);
    if (k >= 1000) {
      double tk = k * DT;
      st += tk;
      sw += out.sample.speed_meas_rad_s;
      stt += tk * tk;
      stw += tk * out.sample.speed_meas_rad_s;
      m++;
    }
  }
  double alpha = (m * stw - st * sw) / (m * stt - st * st);
  double j_meas = te / alpha;
  print_message("inertia mode: J measured %.2f kg·m² for %.2f (%.3f %%)\n", j_meas, j_sim,
                100 * (j_meas / j_sim - 1));
  assert_true(fabs(j_meas / j_sim - 1.0) < 0.003); /* the project's 0.3 % */
}

/* Torque mode: the command follows the setpoint through the slew limit. */
static void test_torque_mode(void **state)
{
  (void)state;
  bring_to_ready();
  /* no sensor reading yet: the start is refused with a reason */
  in.sensor_missing = true;
  cycle(0.0, 0.0, 0.0);
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_TORQUE, 1500.0, 0, bench.w), TB_ESTATE);
  assert_non_null(strstr(core.msg, "no sensor reading"));
  in.sensor_missing = false;
  cycle(0.0, 0.0, 0.0);
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_TORQUE, 1500.0, 0, bench.w), TB_OK);
  for (int k = 0; k < 100; k++)
    cycle(0.0, 0.0, 0.0);
  /* through the drive-lag compensation (3 ms): settled to 1e-6 after 0.1 s */
  assert_true(fabs(out.torque_cmd_nm - 1500.0) < 1e-6);
  assert_int_equal(tb_stc_cmd_stop(&core), TB_OK);
  for (int k = 0; k < 200 && core.sm.state == TB_ST_STOPPING; k++)
    cycle(0.0, 0.0, 0.0);
  assert_int_equal(core.sm.state, TB_ST_CONFIGURED);
}

static void test_faults_end_in_safe_states(void **state)
{
  (void)state;
  /* Drive fault while running: e-stop, quick stop of the drive, zero torque. */
  bring_to_ready();
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_ROAD_LOAD, 0, 0, bench.w), TB_OK);
  for (int k = 0; k < 500; k++)
    cycle(2964.0, 1e-3, 1.0);
  in.drive_fault = true;
  cycle(2964.0, 1e-3, 1.0);
  assert_int_equal(core.sm.state, TB_ST_ESTOP);
  assert_int_equal(out.drive, TB_STC_DRIVE_QUICK_STOP);
  assert_true(out.torque_cmd_nm == 0.0);
  assert_true(out.raised_alarms & (1u << TB_ALARM_DRIVE_FAULT));
  /* Reset is refused while the fault is present, accepted once it has gone. */
  assert_int_equal(tb_stc_cmd_reset(&core, &in), TB_ESTATE);
  in.drive_fault = false;
  assert_int_equal(tb_stc_cmd_reset(&core, &in), TB_OK);
  assert_int_equal(core.sm.state, TB_ST_IDLE);

  /* Master lost while running: controlled stop that ends in FAULT. */
  bring_to_ready();
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_ROAD_LOAD, 0, 0, bench.w), TB_OK);
  for (int k = 0; k < 300; k++)
    cycle(2964.0, 1e-3, 1.0);
  in.master_alive = false;
  cycle(2964.0, 1e-3, 1.0);
  assert_int_equal(core.sm.state, TB_ST_STOPPING);
  int k = 0;
  while (core.sm.state == TB_ST_STOPPING && k++ < 20000)
    cycle(2964.0, 1e-3, 1.0);
  assert_int_equal(core.sm.state, TB_ST_FAULT);
  assert_int_equal(out.drive, TB_STC_DRIVE_DISABLE);
  in.master_alive = true;
  assert_int_equal(tb_stc_cmd_reset(&core, &in), TB_OK);

  /* A controlled stop that cannot finish (the motor gives no torque any more, the vehicle
   * keeps driving): after its budget (speed / 2 rad/s² + command / torque rate + 2 s) the
   * stop is overdue, ALARM_STOP_TIMEOUT, e-stop and quick stop; not a cycle before. */
  bring_to_ready();
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_ROAD_LOAD, 0, 0, bench.w), TB_OK);
  for (int i = 0; i < 300; i++)
    cycle(2964.0, 1e-3, 1.0);
  assert_int_equal(core.sm.state, TB_ST_RUNNING);
  bench.gain = 0.0;
  assert_int_equal(tb_stc_cmd_stop(&core), TB_OK);
  cycle(2964.0, 1e-3, 1.0);
  assert_int_equal(core.sm.state, TB_ST_STOPPING);
  const double budget = core.stop_budget_s;
  assert_true(budget > 2.0 && budget < 4.0);
  int n = 1;
  while (core.sm.state == TB_ST_STOPPING && n < 10000) {
    cycle(2964.0, 1e-3, 1.0);
    n++;
  }
  print_message("stop overdue: e-stop after %.3f s of a %.3f s budget\n", n * DT, budget);
  assert_int_equal(core.sm.state, TB_ST_ESTOP);
  assert_true(fabs(n * DT - budget) <= 2.5 * DT);
  assert_true(out.raised_alarms & (1u << TB_ALARM_STOP_TIMEOUT));
  assert_int_equal(out.drive, TB_STC_DRIVE_QUICK_STOP);
  assert_true(out.torque_cmd_nm == 0.0);
  bench.gain = 1.0;
  assert_int_equal(tb_stc_cmd_reset(&core, &in), TB_OK);

  /* Rejected parameters: idle, the reason kept, no start possible. */
  assert_int_equal(tb_stc_cmd_reject(&core, "vehicle_params.mass_kg: -3 is below 100"), TB_OK);
  assert_int_equal(core.sm.state, TB_ST_IDLE);
  assert_string_equal(core.msg, "vehicle_params.mass_kg: -3 is below 100");
  assert_int_equal(tb_stc_cmd_start(&core, TB_STC_ROAD_LOAD, 0, 0, 0.0), TB_ESTATE);

  /* A NaN from the encoder: e-stop at once. */
  bring_to_ready();
  in.speed_rad_s = NAN;
  assert_int_equal(tb_stc_step(&core, &in, &out), TB_OK);
  assert_int_equal(core.sm.state, TB_ST_ESTOP);
}

static void test_config_errors(void **state)
{
  (void)state;
  struct tb_stc_cfg cfg;
  struct tb_stc c2;
  char msg[200];
  tb_stc_cfg_default(&cfg, DT, RATED_W, RATED_T);
  cfg.stop_decel_rad_s2 = 0.0;
  assert_int_equal(tb_stc_init(&c2, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_string_equal(msg, "stop_decel_rad_s2: must be > 0");
  tb_stc_cfg_default(&cfg, DT, RATED_W, RATED_T);
  cfg.limits.trip_torque_nm = 1.0;
  assert_int_equal(tb_stc_init(&c2, &cfg, msg, sizeof msg), TB_EINVAL);
  assert_non_null(strstr(msg, "limits.trip_torque_nm"));
  /* The physical inertia on the shaft cannot exceed this side's share of J_e. */
  tb_stc_cfg_default(&cfg, DT, RATED_W, RATED_T);
  cfg.physical_inertia_kgm2 = 2000.0;
  static struct tb_veh_params p;
  static struct tb_veh_profile prof;
  static struct tb_stc_vehicle v2;
  paper_vehicle(&p, &prof);
  assert_int_equal(tb_stc_vehicle_prepare(&v2, &cfg, &p, &prof, 0.5, msg, sizeof msg), TB_ERANGE);
  assert_non_null(strstr(msg, "physical inertia"));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_load_test_accuracy, setup, teardown),
      cmocka_unit_test_setup_teardown(test_inertia_mode, setup, teardown),
      cmocka_unit_test_setup_teardown(test_torque_mode, setup, teardown),
      cmocka_unit_test_setup_teardown(test_faults_end_in_safe_states, setup, teardown),
      cmocka_unit_test(test_config_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
