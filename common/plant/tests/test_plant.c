/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the bench physics against the paper's numbers and analytic solutions. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tb/plant.h"

#define DT 0.001

static struct tb_plant_inputs idle_inputs(void)
{
  struct tb_plant_inputs in = {0};
  in.drive_enabled[0] = in.drive_enabled[1] = true;
  in.gear = 1;
  return in;
}

static tb_plant *make(const struct tb_plant_cfg *cfg, const struct tb_plant_faults *faults)
{
  tb_plant *p = NULL;
  char err[200] = "";
  int ret = tb_plant_create(&p, cfg, faults, err, sizeof err);
  if (ret != TB_OK)
    fail_msg("tb_plant_create: %s: %s", tb_strerror(ret), err);
  return p;
}

static void run(tb_plant *p, const struct tb_plant_inputs *in, double until_s,
                struct tb_plant_outputs *out)
{
  while (tb_plant_time(p) < until_s - 0.5 * DT)
    assert_int_equal(tb_plant_step(p, DT, in, out), 0);
}

static void no_friction(struct tb_plant_friction *f)
{
  f->viscous_nms_rad = 0.0;
  f->coulomb_nm = 0.0;
  f->curve.n = 0;
}

/* ------------------------------------------------------------------------------------- */

static void test_defaults_create(void **state)
{
  (void)state;
  const enum tb_plant_rig rigs[] = {TB_PLANT_RIG_VEHICLE, TB_PLANT_RIG_FLYWHEEL,
                                    TB_PLANT_RIG_BACK_TO_BACK};
  for (size_t i = 0; i < 3; i++) {
    struct tb_plant_cfg cfg;
    assert_int_equal(tb_plant_cfg_default(&cfg, rigs[i]), 0);
    char err[200] = "";
    assert_int_equal(tb_plant_cfg_check(&cfg, err, sizeof err), 0);
    tb_plant *p = make(&cfg, NULL);
    struct tb_plant_inputs in = idle_inputs();
    struct tb_plant_outputs out;
    run(p, &in, 0.1, &out);
    assert_true(fabs(out.t_s - 0.1) < 1e-12);
    assert_string_equal(tb_plant_rig_name(tb_plant_config(p)->rig), tb_plant_rig_name(rigs[i]));
    tb_plant_destroy(&p);
    assert_null(p);
  }
  tb_plant_destroy(NULL);
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, (enum tb_plant_rig)9), TB_EINVAL);
}

static void expect_cfg_error(const struct tb_plant_cfg *cfg, const char *needle)
{
  char err[200] = "";
  tb_plant *p = NULL;
  assert_int_equal(tb_plant_create(&p, cfg, NULL, err, sizeof err), TB_EINVAL);
  assert_null(p);
  if (strstr(err, needle) == NULL)
    fail_msg("message '%s' lacks '%s'", err, needle);
}

static void test_cfg_errors(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  cfg.station[0].bench_inertia_kgm2 = -3.0;
  expect_cfg_error(&cfg, "station.left.bench_inertia_kgm2: -3: allowed");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  cfg.flywheel.plate_inertia_kgm2 = 2000.0;
  expect_cfg_error(&cfg, "flywheel.plate_inertia_kgm2: 2000: allowed 50..1000");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  cfg.station[1].present = true;
  expect_cfg_error(&cfg, "station.right.present");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_BACK_TO_BACK), 0);
  cfg.station[1].encoder.phase_s = 0.002;
  expect_cfg_error(&cfg, "station.right.encoder.phase_s: 0.002");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.vehicle.full_load_nm.x[3] = cfg.vehicle.full_load_nm.x[2];
  expect_cfg_error(&cfg, "vehicle.full_load_nm[3].x");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.vehicle.downshift_rad_s = 300.0;
  expect_cfg_error(&cfg, "vehicle.downshift_rad_s: 300");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.station[1].bench_friction.coulomb_nm = NAN;
  expect_cfg_error(&cfg, "station.right.bench_friction.coulomb_nm: nan");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.vehicle.drive = TB_PLANT_DRIVE_TORQUE;
  cfg.vehicle.source[1].kind = TB_PLANT_SOURCE_BANDRAND;
  cfg.vehicle.source[1].bandrand.rms = 100.0; /* bandwidth 0: rejected by tb_signal */
  cfg.vehicle.source[1].bandrand.n_sines = 8;
  expect_cfg_error(&cfg, "vehicle.source[1].bandrand.");
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.solver = (enum tb_plant_solver)5;
  expect_cfg_error(&cfg, "solver: 5: allowed dirk, bdf");
  assert_string_equal(tb_plant_solver_name(cfg.solver), "unknown");

  /* A schedule built by hand with a field out of range is refused at create. */
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  struct tb_plant_faults bad_faults = {.n = 1};
  bad_faults.item[0] = (struct tb_plant_fault){.t_s = 1.0, .side = 5};
  char err[200] = "";
  tb_plant *q = NULL;
  assert_int_equal(tb_plant_create(&q, &cfg, &bad_faults, err, sizeof err), TB_EINVAL);
  assert_null(q);
  assert_non_null(strstr(err, "faults[0]"));
  assert_int_equal(tb_plant_create(NULL, &cfg, NULL, err, sizeof err), TB_EINVAL);

  /* Step arguments. */
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  struct tb_plant_outputs out;
  assert_int_equal(tb_plant_step(p, 0.0, &in, &out), TB_EINVAL);
  in.throttle = 1.5;
  assert_int_equal(tb_plant_step(p, DT, &in, &out), TB_EINVAL);
  in = idle_inputs();
  in.gear = 7;
  assert_int_equal(tb_plant_step(p, DT, &in, &out), TB_EINVAL);
  in = idle_inputs();
  in.motor_cmd_nm[0] = INFINITY;
  assert_int_equal(tb_plant_step(p, DT, &in, &out), TB_EINVAL);
  assert_int_equal(tb_plant_step(NULL, DT, &in, &out), TB_EINVAL);
  /* Sensor frames far shorter than the step are refused, not silently dropped. */
  assert_int_equal(tb_plant_step(p, 0.5, &(struct tb_plant_inputs){.gear = 1}, &out), TB_EINVAL);
  assert_true(tb_plant_time(p) == 0.0);
  tb_plant_destroy(&p);
}

/* Paper §4.1: the flywheel box's equivalent inertia is J_plates * ratio^2. */
static void test_paper_equivalent_inertia(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  const struct {
    double plates, ratio, paper;
  } cases[] = {{400.0, 2.36, 2227.84}, {750.0, 2.36, 4177.2}, {250.0, 6.48, 10497.6}};
  for (size_t i = 0; i < 3; i++) {
    cfg.flywheel.plate_inertia_kgm2 = cases[i].plates;
    cfg.flywheel.gear_ratio = cases[i].ratio;
    /* The paper prints these to 0.01 kg*m^2. */
    assert_true(fabs(tb_plant_load_inertia_kgm2(&cfg) - cases[i].paper) < 0.01);
  }
  /* 1000 at 1:6.48 is 41990.4; the paper prints 42006.60 (0.04 % apart). */
  cfg.flywheel.plate_inertia_kgm2 = 1000.0;
  cfg.flywheel.gear_ratio = 6.48;
  assert_true(fabs(tb_plant_load_inertia_kgm2(&cfg) - 42006.60) / 42006.60 < 5e-4);
}

/* Eq. 39 step response: y(t) = 1 - exp(-s t) (cos wd t + s / wd sin wd t). */
static double eq39_step(double t)
{
  const double a2 = 0.000743, a1 = 0.00726;
  double s = a1 / (2.0 * a2), wd = sqrt(1.0 / a2 - s * s);
  return 1.0 - exp(-s * t) * (cos(wd * t) + s / wd * sin(wd * t));
}

static void test_motor_step_eq39(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.motor_cmd_nm[0] = 1000.0;
  struct tb_plant_outputs out;
  double worst = 0.0, peak = 0.0;
  for (int k = 1; k <= 1000; k++) {
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    double want = 1000.0 * eq39_step(out.t_s);
    worst = fmax(worst, fabs(out.truth[0].motor_torque_nm - want));
    peak = fmax(peak, out.truth[0].motor_torque_nm);
  }
  /* The default rtol 1e-8 on a 1000 N*m state: 1e-3 N*m leaves a factor 100 for error
   * accumulation (the earlier default 1e-7 left 10). */
  assert_true(worst < 1e-3);
  /* zeta = 0.133: the analytic overshoot is exp(-pi zeta / sqrt(1 - zeta^2)) = 65.6 %. */
  assert_true(fabs(peak / 1000.0 - 1.656) < 0.01);
  tb_plant_destroy(&p);

  /* a2 = 0 leaves a first-order lag: Tm = u (1 - exp(-t / a1)). */
  cfg.station[0].motor_a2_s2 = 0.0;
  cfg.station[0].motor_a1_s = 0.01;
  p = make(&cfg, NULL);
  worst = 0.0;
  for (int k = 1; k <= 100; k++) {
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    worst = fmax(worst, fabs(out.truth[0].motor_torque_nm - 1000.0 * (1.0 - exp(-out.t_s / 0.01))));
  }
  assert_true(worst < 1e-3);
  tb_plant_destroy(&p);
}

/* Constant torque on the frictionless flywheel rig: w(t) = r T / J (t - a1) once the motor
 * has settled (the integral of the eq. 39 step response is t - a1 plus a term that decays
 * as exp(-4.886 t), 1e-10 at t = 5 s). The torque meter sees J_fw / J alpha. */
static void test_flywheel_constant_torque(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  no_friction(&cfg.station[0].bench_friction);
  no_friction(&cfg.flywheel.friction);
  cfg.station[0].reducer_ratio = 4.0;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.motor_cmd_nm[0] = 500.0;
  struct tb_plant_outputs out;
  run(p, &in, 5.0, &out);
  const double jfw = 2227.84, j = 507.0 + jfw, alpha = 4.0 * 500.0 / j;
  double want = alpha * (5.0 - 0.00726);
  /* The solver at its default rtol 1e-8 (earlier 1e-7): 1e-6 relative. */
  assert_true(fabs(out.truth[0].load_speed_rad_s - want) / want < 1e-6);
  assert_true(fabs(out.truth[0].bench_speed_rad_s - want) / want < 1e-6);
  /* Angle: alpha ((t - a1)^2 / 2 + a1^2 / 2 - a2) from the double integral of the step
   * response (its Laplace transform is 1 / s^3 (a2 s^2 + a1 s + 1)). */
  double angle =
      alpha * (0.5 * (5.0 - 0.00726) * (5.0 - 0.00726) + 0.5 * 0.00726 * 0.00726 - 0.000743);
  assert_true(fabs(out.truth[0].bench_position_rad - angle) / angle < 1e-6);
  assert_true(out.truth[0].load_position_rad == out.truth[0].bench_position_rad);
  /* The shaft torque is what the flywheel's reaction gives the bench: -J_fw alpha. */
  assert_true(fabs(out.truth[0].shaft_torque_nm + jfw * alpha) < 1e-3 * jfw * alpha);
  tb_plant_destroy(&p);
}

/* Viscous friction decay on the back-to-back rig, both drives off:
 * w(t) = w0 exp(-(B_L + B_R) t / (J_L + J_R)). */
static void test_friction_decay(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_BACK_TO_BACK), 0);
  cfg.initial_speed_rad_s = 20.0;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = {0}; /* drives disabled */
  in.motor_cmd_nm[0] = in.motor_cmd_nm[1] = 5000.0;
  struct tb_plant_outputs out;
  run(p, &in, 10.0, &out);
  double want = 20.0 * exp(-48.0 * 10.0 / (507.0 + 523.96));
  /* Global error at the default rtol 1e-8 (earlier 1e-7, with 10000 restarts) over 10 s:
   * 1e-5 relative. */
  assert_true(fabs(out.truth[0].bench_speed_rad_s - want) / want < 1e-5);
  assert_true(out.truth[0].motor_torque_nm == 0.0);
  /* The shaft gives the right bench what its motion needs: T = J_R alpha + B_R w, and the
   * left station's meter sees the same torque from the other end. */
  double alpha = -48.0 / (507.0 + 523.96) * want;
  assert_true(fabs(out.truth[1].shaft_torque_nm - (523.96 * alpha + 24.0 * want)) < 1e-3);
  assert_true(out.truth[0].shaft_torque_nm == -out.truth[1].shaft_torque_nm);
  tb_plant_destroy(&p);
}

/*
 * The paper's calibration method (§4.1, eq. 45-47; §4.2) run on simulated sensor data:
 * two torque levels, the acceleration in the same speed band from the encoder and the mean
 * torque-meter reading there, J = (T1 - T2) / (a1 - a2). The meter has noise, offset and a
 * quantisation step; the flywheel has Coulomb and viscous friction.
 */
static double calibrate(const struct tb_plant_cfg *cfg, int drive_side, int meter_side, double cmd1,
                        double cmd2, double band_lo, double band_hi)
{
  double t_meter[2] = {0}, alpha[2] = {0};
  const double cmds[2] = {cmd1, cmd2};
  for (int phase = 0; phase < 2; phase++) {
    tb_plant *p = make(cfg, NULL);
    struct tb_plant_inputs in = idle_inputs();
    in.motor_cmd_nm[drive_side] = cmds[phase];
    struct tb_plant_outputs out;
    double st = 0, sw = 0, stt = 0, stw = 0, sum_t = 0;
    unsigned n = 0;
    for (int k = 0; k < 200000; k++) {
      assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
      const struct tb_plant_reading *r = &out.reading[meter_side];
      if (r->speed_rad_s > band_hi)
        break;
      if (r->speed_rad_s < band_lo)
        continue;
      st += out.t_s;
      sw += r->speed_rad_s;
      stt += out.t_s * out.t_s;
      stw += out.t_s * r->speed_rad_s;
      sum_t += r->torque_nm;
      n++;
    }
    assert_true(n > 1000);
    alpha[phase] = (n * stw - st * sw) / (n * stt - st * st);
    t_meter[phase] = sum_t / n;
    tb_plant_destroy(&p);
  }
  return (t_meter[0] - t_meter[1]) / (alpha[0] - alpha[1]);
}

static void test_calibration_standard_inertia(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  struct tb_plant_sensor *tm = &cfg.station[0].torque_meter;
  tm->noise_sd = 5.0;
  tm->offset = 3.0;
  tm->lsb = 0.5;
  cfg.seed = 7;
  /* The paper's three cases (Fig. 16-18) with its meter torques. For 250 @ 1:6.48 the paper
   * prints T_t2 = 4919.48 N*m with a larger acceleration than at T_t1 = 7206.53, which
   * cannot both hold (a copy of Fig. 17's value); 7906.53 stands in for it here. The meter
   * measures torque into the flywheel side, so its reading is the negative of the bench's;
   * the motor command is scaled up by J / J_fw to give that meter torque. */
  const struct {
    double plates, ratio, j_paper, t1, t2;
  } cases[] = {{400.0, 2.36, 2227.84, 3140.09, 3674.7},
               {750.0, 2.36, 4177.2, 4220.38, 4919.48},
               {250.0, 6.48, 10497.6, 7206.53, 7906.53}};
  for (size_t i = 0; i < 3; i++) {
    cfg.flywheel.plate_inertia_kgm2 = cases[i].plates;
    cfg.flywheel.gear_ratio = cases[i].ratio;
    double scale = (507.0 + cases[i].j_paper) / cases[i].j_paper;
    double j = -calibrate(&cfg, 0, 0, cases[i].t1 * scale, cases[i].t2 * scale, 10.0, 20.0);
    /* Paper Fig. 19: standard-inertia calibration is within 0.5 % for large inertias. */
    if (!(fabs(j - cases[i].j_paper) / cases[i].j_paper < 0.005))
      fail_msg("%g @ 1:%g: calibrated %g, want %g", cases[i].plates, cases[i].ratio, j,
               cases[i].j_paper);
  }
}

static void test_calibration_basic_inertia(void **state)
{
  (void)state;
  /* Fig. 20: the left end drives in torque control, the right end is powered off; its true
   * basic inertia is 523.96 kg*m^2 (paper §4.2, against 512 by design). */
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_BACK_TO_BACK), 0);
  cfg.station[1].powered = false;
  cfg.station[1].torque_meter.noise_sd = 2.0;
  /* 150..200 r/min as in the paper. */
  double j = calibrate(&cfg, 0, 1, 2700.0, 2950.0, 150.0 * M_PI / 30.0, 200.0 * M_PI / 30.0);
  assert_true(fabs(j - 523.96) / 523.96 < 0.005);
}

/* Energy: work in = stored change + dissipated, with everything switched on. */
static void test_energy_balance(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.initial_speed_rad_s = 5.0;
  cfg.vehicle.initial_engine_speed_rad_s = 5.0 * 3.5 * 8.0;
  for (int s = 0; s < 2; s++) {
    struct tb_plant_station *st = &cfg.station[s];
    st->reducer_ratio = 5.0;
    st->reducer_efficiency = 0.95;
    st->shaft_stiffness_nm_rad = 2e5;
    st->shaft_damping_nms_rad = 300.0;
    st->shaft_backlash_rad = s == 0 ? 0.002 : 0.0;
    st->bench_friction.coulomb_nm = 40.0;
    st->bench_friction.curve.n = 2;
    st->bench_friction.curve.x[0] = 0.0;
    st->bench_friction.curve.y[0] = 0.0;
    st->bench_friction.curve.x[1] = 50.0;
    st->bench_friction.curve.y[1] = 200.0;
    st->thermal.capacity_j_k = 2e4;
    st->thermal.conductance_w_k = 5.0;
  }
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.throttle = 0.6;
  struct tb_plant_outputs out;
  double worst = 0.0;
  for (int k = 0; k < 3000; k++) {
    in.gear = k < 1000 ? 1 : 2;
    in.motor_cmd_nm[0] = -1500.0 + 800.0 * sin(0.01 * k);
    in.motor_cmd_nm[1] = -1200.0 + 500.0 * cos(0.013 * k);
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    double residual = out.energy_in_j - out.energy_dissipated_j - out.energy_stored_j;
    worst = fmax(worst, fabs(residual));
  }
  assert_true(out.energy_in_j > 1e5);
  assert_true(out.energy_dissipated_j > 1e4);
  assert_true(out.truth[0].temperature_c > 20.0);
  /* The three are integrated to rtol 1e-8 (earlier 1e-7) over 3000 steps with input jumps at
   * each: a residual of 1e-5 of the work in leaves a factor ~100 over what is expected at
   * 1e-7. */
  assert_true(worst < 1e-5 * out.energy_in_j);
  tb_plant_destroy(&p);
}

/*
 * Paper §5.2: an upshift first releases the clutch (torque interruption at the sprockets),
 * then the engine, faster than the new gear's input shaft, drives a torque spike through
 * the engaging clutch.
 */
static void test_gear_shift_spike(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  const double w0 = 8.0, ratio2 = 2.2 * 8.0;
  cfg.initial_speed_rad_s = w0;
  cfg.vehicle.initial_engine_speed_rad_s = w0 * ratio2;
  cfg.vehicle.initial_gear = 2;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.gear = 2;
  in.throttle = 0.5;
  struct tb_plant_outputs out;
  /* The bench holds the speed roughly: motor torque against the drive. */
  for (int k = 0; k < 1000; k++) {
    in.motor_cmd_nm[0] = in.motor_cmd_nm[1] =
        -1000.0 * (out.truth[0].load_speed_rad_s - w0) - 0.5 * 0.95 * ratio2 * 0.5 * 2400.0;
    if (k == 0)
      in.motor_cmd_nm[0] = in.motor_cmd_nm[1] = -0.5 * 0.95 * ratio2 * 0.5 * 2400.0;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
  }
  double before = out.truth[0].shaft_torque_nm;
  assert_true(before > 5000.0);
  assert_int_equal(out.gear, 2);
  in.gear = 3;
  double min_gap = INFINITY, peak = 0.0;
  bool saw_neutral = false;
  for (int k = 0; k < 1500; k++) {
    in.motor_cmd_nm[0] = in.motor_cmd_nm[1] =
        -1000.0 * (out.truth[0].load_speed_rad_s - w0) - 0.5 * 0.95 * ratio2 * 0.5 * 2400.0;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    double t = out.t_s - 1.0;
    if (out.gear == 0)
      saw_neutral = true;
    if (t > 0.15 && t < 0.35) /* clutch open */
      min_gap = fmin(min_gap, fabs(out.truth[0].shaft_torque_nm));
    if (t > 0.35)
      peak = fmax(peak, out.truth[0].shaft_torque_nm);
  }
  assert_true(saw_neutral);
  assert_int_equal(out.gear, 3);
  assert_false(out.shifting);
  /* Interruption: under 15 % of the torque before the shift (what remains is the reaction
   * of the sprocket inertia to the bench decelerating). Spike: above the torque before. */
  assert_true(min_gap < 0.15 * before);
  assert_true(peak > 1.2 * before);
  tb_plant_destroy(&p);
}

/* Thermal drift: friction heats the station; friction and motor gain scale with it. */
static void test_thermal_drift(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  struct tb_plant_thermal *th = &cfg.station[0].thermal;
  th->capacity_j_k = 1e4;
  th->conductance_w_k = 0.0;
  th->friction_per_k = -0.02;
  th->motor_gain_per_k = 0.01;
  cfg.initial_speed_rad_s = 20.0;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.motor_cmd_nm[0] = 1000.0;
  struct tb_plant_outputs out;
  run(p, &in, 10.0, &out);
  const struct tb_plant_truth *tr = &out.truth[0];
  double dtemp = tr->temperature_c - 20.0;
  assert_true(dtemp > 1.0);
  /* Scales follow the stated linear law (to rounding). */
  assert_true(fabs(tr->friction_scale - (1.0 - 0.02 * dtemp)) < 1e-12 || tr->friction_scale == 0.4);
  assert_true(fabs(tr->motor_gain_scale - fmin(1.3, 1.0 + 0.01 * dtemp)) < 1e-12);
  /* Settled motor torque is K g(T) times the command (eq. 39 has unity DC gain): the drift
   * of T over the motor's 0.8 s settling is a few mK, so 1e-3 relative. */
  assert_true(fabs(tr->motor_torque_nm - 1000.0 * tr->motor_gain_scale) < 1.0);
  tb_plant_destroy(&p);
}

static void test_sensors(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  struct tb_plant_sensor *tm = &cfg.station[0].torque_meter, *en = &cfg.station[0].encoder;
  tm->gain_error = 0.01;
  tm->offset = 7.0;
  tm->lsb = 2.0;
  en->counts_per_rev = 4096;
  en->offset = 0.01;
  en->gain_error = -0.002;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.motor_cmd_nm[0] = 3000.0;
  struct tb_plant_outputs out;
  for (int k = 0; k < 2000; k++) {
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    const struct tb_plant_reading *r = &out.reading[0];
    const struct tb_plant_truth *tr = &out.truth[0];
    assert_true(r->torque_new && r->encoder_new);
    double want = 2.0 * nearbyint((1.01 * tr->shaft_torque_nm + 7.0) / 2.0);
    assert_true(fabs(r->torque_nm - want) < 1e-9);
    double meas = 0.998 * tr->load_position_rad + 0.01;
    assert_int_equal(r->encoder_count, (int64_t)floor(meas * 4096.0 / (2.0 * M_PI)));
    assert_true(fabs(r->position_rad - (double)r->encoder_count * 2.0 * M_PI / 4096.0) < 1e-12);
  }
  tb_plant_destroy(&p);

  /* Noise: the standard deviation of 5000 samples of N(0, 10) is 10 +- 0.1 (1 sigma). */
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  cfg.station[0].torque_meter.noise_sd = 10.0;
  p = make(&cfg, NULL);
  in = idle_inputs();
  double s1 = 0, s2 = 0;
  for (int k = 0; k < 5000; k++) {
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    double e = out.reading[0].torque_nm - out.truth[0].shaft_torque_nm;
    s1 += e;
    s2 += e * e;
  }
  double mean = s1 / 5000, sd = sqrt(s2 / 5000 - mean * mean);
  assert_true(fabs(sd - 10.0) < 0.5);
  assert_true(fabs(mean) < 0.6); /* 4 sigma of the mean, 10 / sqrt(5000) = 0.14 */
  tb_plant_destroy(&p);

  /* Frame timing: torque meter every 2 ms at 0.5 ms phase, sample-and-hold between. */
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  cfg.station[0].torque_meter.frame_period_s = 0.002;
  cfg.station[0].torque_meter.phase_s = 0.0005;
  cfg.station[0].encoder.frame_period_s = 0.0005;
  p = make(&cfg, NULL);
  in = idle_inputs();
  in.motor_cmd_nm[0] = 1000.0;
  double held = NAN;
  for (int k = 1; k <= 100; k++) {
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    const struct tb_plant_reading *r = &out.reading[0];
    assert_true(r->encoder_new);
    assert_true(fabs(r->encoder_time_s - out.t_s) < 1e-12);
    if (k % 2 == 1) {
      assert_true(r->torque_new);
      assert_true(fabs(r->torque_time_s - (0.002 * (k / 2) + 0.0005)) < 1e-12);
      held = r->torque_nm;
    } else {
      assert_false(r->torque_new);
      assert_true(r->torque_nm == held);
    }
  }
  tb_plant_destroy(&p);
}

static void test_faults_physical(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL), 0);
  struct tb_plant_faults f = {0};
  char err[200] = "";
  assert_int_equal(tb_plant_faults_parse_list(&f,
                                              "t=0.5:stuck-sensor:node=torque:dur=0.5;"
                                              "t=0.5:stuck-sensor:node=encoder:dur=0.25;"
                                              "t=1.5:torque-spike:torque=10000:dur=0.1;"
                                              "t=2:drive-fault:code=0x2310:dur=1;"
                                              "t=2:frame-drop:rate=0.3:node=drive:dur=0.5;"
                                              "t=2:frame-delay:delay=0.003:node=torque;"
                                              "t=2.2:silent-node:node=encoder:dur=0.1;"
                                              "t=2.3:bus-off:dur=0.1",
                                              err, sizeof err),
                   0);
  tb_plant *p = make(&cfg, &f);
  struct tb_plant_inputs in = idle_inputs();
  in.motor_cmd_nm[0] = 3000.0;
  struct tb_plant_outputs out;
  run(p, &in, 0.5, &out);
  double t_stuck = out.reading[0].torque_nm;
  int64_t c_stuck = out.reading[0].encoder_count;
  run(p, &in, 0.75, &out);
  assert_true(out.faults.side[0].stuck[TB_PLANT_NODE_TORQUE]);
  assert_true(out.reading[0].torque_nm == t_stuck);
  assert_true(out.reading[0].torque_new); /* the stuck meter keeps sending */
  assert_int_equal(out.reading[0].encoder_count, c_stuck);
  run(p, &in, 0.9, &out);
  assert_true(out.reading[0].encoder_count > c_stuck); /* encoder back after 0.25 s */
  assert_true(out.reading[0].torque_nm == t_stuck);
  run(p, &in, 1.1, &out);
  assert_true(out.reading[0].torque_nm != t_stuck);
  assert_int_equal(out.faults.n_active, 0);

  /* Spike on the flywheel side: the rigid shaft passes J_b / J of it to the bench. */
  run(p, &in, 1.5, &out);
  double before = out.truth[0].shaft_torque_nm;
  run(p, &in, 1.55, &out);
  assert_true(out.faults.side[0].spike_nm == 10000.0);
  double jump = out.truth[0].shaft_torque_nm - before;
  double want = 10000.0 * 507.0 / (507.0 + 2227.84);
  assert_true(fabs(jump - want) < 0.02 * want); /* plus 50 ms of motor settling */
  run(p, &in, 2.0, &out);
  assert_true(out.faults.side[0].spike_nm == 0.0);

  /* Drive fault: the motor torque decays (eq. 39 with zero input) and the EMCY code shows. */
  run(p, &in, 2.001, &out);
  assert_true(out.faults.side[0].drive_fault);
  assert_int_equal(out.faults.side[0].emcy_code, 0x2310);
  assert_true(out.faults.side[0].drop_rate[TB_PLANT_NODE_DRIVE] == 0.3);
  assert_true(out.faults.side[0].delay_s[TB_PLANT_NODE_TORQUE] == 0.003);
  run(p, &in, 2.25, &out);
  assert_true(out.faults.side[0].silent[TB_PLANT_NODE_ENCODER]);
  assert_false(out.faults.side[0].silent[TB_PLANT_NODE_DRIVE]);
  run(p, &in, 2.35, &out);
  assert_true(out.faults.side[0].bus_off);
  run(p, &in, 2.99, &out);
  assert_true(fabs(out.truth[0].motor_torque_nm) < 0.01 * 3000.0);
  run(p, &in, 3.9, &out);
  assert_false(out.faults.side[0].drive_fault);
  assert_true(fabs(out.truth[0].motor_torque_nm - 3000.0) < 0.05 * 3000.0);
  tb_plant_destroy(&p);

  /* With the drive model outside (tb_co_drive), the plant reports the fault only. */
  cfg.drive_fault_torque_off = false;
  p = make(&cfg, &f);
  run(p, &in, 2.5, &out);
  assert_true(out.faults.side[0].drive_fault);
  assert_true(fabs(out.truth[0].motor_torque_nm - 3000.0) < 0.05 * 3000.0);
  tb_plant_destroy(&p);
}

/* A drive disabled (or unpowered) switches its torque off: 0 N·m within the period in which
 * it is disabled, not the ringing decay of eq. 39 (which once gave -2.4 kN·m 90 ms after a
 * disable, 1.7 s to ring down). Enabled again, the torque builds up by eq. 39 from 0. */
static void test_drive_torque_off(void **state)
{
  (void)state;
  for (int solver = 0; solver < 2; solver++) {
    struct tb_plant_cfg cfg;
    assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
    cfg.solver = solver ? TB_PLANT_SOLVER_BDF : TB_PLANT_SOLVER_DIRK;
    tb_plant *p = make(&cfg, NULL);
    struct tb_plant_inputs in = idle_inputs();
    struct tb_plant_outputs out;
    in.motor_cmd_nm[0] = in.motor_cmd_nm[1] = -8000.0;
    run(p, &in, 0.2, &out);
    assert_true(out.truth[0].motor_torque_nm < -4000.0); /* on its way (overshoots) */
    in.drive_enabled[0] = false;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    assert_true(out.truth[0].motor_torque_nm == 0.0);
    assert_true(out.truth[1].motor_torque_nm < -4000.0); /* the other side runs on */
    for (int k = 0; k < 1700; k++) {
      assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
      assert_true(out.truth[0].motor_torque_nm == 0.0);
    }
    in.drive_enabled[0] = true;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    /* eq. 39 from rest: T(t) = K u (1 - e^{-σt}(cos + σ/ω_d sin)) ≈ K u t² / (2 a2) early */
    double want = -8000.0 * DT * DT / (2.0 * 0.000743);
    assert_true(fabs(out.truth[0].motor_torque_nm - want) < 0.05 * fabs(want));
    tb_plant_destroy(&p);
  }
}

/* Plain torque sources from tb_signal drive the sprockets (paper Fig. 12 is the bandrand). */
static void test_torque_sources(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.vehicle.drive = TB_PLANT_DRIVE_TORQUE;
  cfg.vehicle.sprocket_inertia_kgm2 = 15.0;
  for (int s = 0; s < 2; s++) {
    no_friction(&cfg.station[s].bench_friction);
    no_friction(&cfg.vehicle.sprocket_friction);
  }
  cfg.vehicle.source[0].kind = TB_PLANT_SOURCE_STEP;
  cfg.vehicle.source[0].step = (struct tb_sig_step_cfg){.t0_s = 0.5, .before = 0, .after = 1044};
  cfg.vehicle.source[1].kind = TB_PLANT_SOURCE_BANDRAND;
  cfg.vehicle.source[1].bandrand = (struct tb_sig_bandrand_cfg){
      .mean = 2000, .rms = 500, .f_min_hz = 0.1, .bandwidth_hz = 5, .n_sines = 32, .seed = 3};
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  struct tb_plant_outputs out;
  run(p, &in, 2.5, &out);
  /* Left: 1044 N*m on 507 + 15 kg*m^2 for 2 s is exactly 4 rad/s. Step at a step boundary. */
  assert_true(fabs(out.truth[0].load_speed_rad_s - 4.0) < 1e-5);
  /* The truth's driving torque is the source's (no sprocket friction here). */
  assert_true(fabs(out.truth[0].drive_torque_nm - 1044.0) < 1e-9);
  /* Right: the speed is the integral of the source over J. */
  struct tb_sig_bandrand sig;
  assert_int_equal(tb_sig_bandrand_init(&sig, &cfg.vehicle.source[1].bandrand), 0);
  double integral = 0.0;
  const int n = 25000;
  for (int i = 0; i < n; i++) /* midpoint rule, error ~1e-7 at this smoothness */
    integral += tb_sig_bandrand_value(&sig, (i + 0.5) * 2.5 / n) * 2.5 / n;
  assert_true(fabs(out.truth[1].load_speed_rad_s - integral / 522.0) < 1e-4);
  tb_plant_destroy(&p);
}

/* The speed driver reaches its target through the gearbox, shifting up on the way. */
static void test_speed_driver(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.vehicle.driver = TB_PLANT_DRIVER_SPEED;
  cfg.vehicle.initial_engine_speed_rad_s = 80.0;
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.target_speed_rad_s = 100.0; /* ignored: the trace below drives */
  cfg.vehicle.speed_trace =
      (struct tb_plant_script){.n = 3, .t_s = {0.0, 10.0, 30.0}, .value = {0.0, 12.0, 12.0}};
  tb_plant_destroy(&p);
  p = make(&cfg, NULL);
  struct tb_plant_outputs out = {0};
  int max_gear = 0;
  for (int k = 0; k < 30000; k++) {
    /* A road load on the bench: 3000 N*m plus viscous. */
    double w = out.truth[0].load_speed_rad_s;
    in.motor_cmd_nm[0] = in.motor_cmd_nm[1] = -(w > 0.1 ? 3000.0 : 30000.0 * w) - 50.0 * w;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    max_gear = out.gear > max_gear ? out.gear : max_gear;
  }
  assert_true(max_gear >= 2);
  /* Within 2 % of the target (paper §5.2 holds the bench within 2 km/h). */
  assert_true(fabs(out.truth[0].load_speed_rad_s - 12.0) < 0.24);
  tb_plant_destroy(&p);
}

/* A throttle and a gear script replace the inputs. */
static void test_scripts(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  cfg.initial_speed_rad_s = 5.0;
  cfg.vehicle.initial_engine_speed_rad_s = 5.0 * 3.5 * 8.0; /* matched: no governor, no slip */
  cfg.vehicle.throttle_script =
      (struct tb_plant_script){.n = 2, .t_s = {0.0, 1.0}, .value = {0.2, 0.8}};
  cfg.vehicle.gear_script = (struct tb_plant_script){.n = 2, .t_s = {0.0, 0.5}, .value = {1, 2}};
  tb_plant *p = make(&cfg, NULL);
  struct tb_plant_inputs in = idle_inputs();
  in.throttle = 7.0; /* out of range but unused: the scripts drive */
  in.gear = 99;
  struct tb_plant_outputs out;
  for (int k = 0; k < 2000; k++) {
    in.motor_cmd_nm[0] = in.motor_cmd_nm[1] = -6000.0;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), 0);
    if (k == 299) {
      /* Throttle read at the step start, 0.299 s: 0.2 + 0.6 * 0.299 (rounding only). */
      assert_true(fabs(out.throttle - (0.2 + 0.6 * 0.299)) < 1e-12);
      assert_int_equal(out.gear, 1);
    }
    if (k == 700) /* the shift began at 0.5 s: released by 0.65 s, in neutral until 0.85 s */
      assert_true(out.shifting && out.gear == 0);
  }
  assert_int_equal(out.gear, 2);
  assert_false(out.shifting);
  tb_plant_destroy(&p);

  cfg.vehicle.gear_script.value[1] = 2.5;
  expect_cfg_error(&cfg, "vehicle.gear_script[1]: 2.5: a gear is a whole number");
  cfg.vehicle.gear_script.value[1] = 2.0;
  cfg.vehicle.throttle_script.t_s[1] = 0.0;
  expect_cfg_error(&cfg, "vehicle.throttle_script[1].t_s: 0");
}

/* Lock-step determinism: same seed and inputs give bit-identical outputs. */
static void test_determinism(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  assert_int_equal(tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE), 0);
  for (int s = 0; s < 2; s++) {
    cfg.station[s].torque_meter.noise_sd = 20.0;
    cfg.station[s].encoder.noise_sd = 1e-4;
    cfg.station[s].shaft_stiffness_nm_rad = 5e5;
    cfg.station[s].shaft_damping_nms_rad = 100.0;
  }
  cfg.seed = 42;
  struct tb_plant_faults f = {0};
  char err[160];
  assert_int_equal(
      tb_plant_faults_parse_list(&f, "t=0.3:torque-spike:torque=500:dur=0.05", err, sizeof err), 0);
  tb_plant *a = make(&cfg, &f), *b = make(&cfg, &f);
  cfg.seed = 43;
  tb_plant *c = make(&cfg, &f);
  struct tb_plant_inputs in = idle_inputs();
  struct tb_plant_outputs oa, ob, oc;
  bool differs = false;
  for (int k = 0; k < 1500; k++) {
    in.throttle = 0.3 + 0.2 * sin(0.003 * k);
    in.gear = k < 700 ? 1 : 2;
    in.motor_cmd_nm[0] = -2000.0 * sin(0.002 * k);
    in.motor_cmd_nm[1] = -1000.0;
    assert_int_equal(tb_plant_step(a, DT, &in, &oa), 0);
    assert_int_equal(tb_plant_step(b, DT, &in, &ob), 0);
    assert_int_equal(tb_plant_step(c, DT, &in, &oc), 0);
    assert_memory_equal(&oa, &ob, sizeof oa);
    differs |= oa.reading[0].torque_nm != oc.reading[0].torque_nm;
  }
  assert_true(differs); /* another seed, other noise */
  tb_plant_destroy(&a);
  tb_plant_destroy(&b);
  tb_plant_destroy(&c);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_create),
      cmocka_unit_test(test_cfg_errors),
      cmocka_unit_test(test_paper_equivalent_inertia),
      cmocka_unit_test(test_motor_step_eq39),
      cmocka_unit_test(test_flywheel_constant_torque),
      cmocka_unit_test(test_friction_decay),
      cmocka_unit_test(test_calibration_standard_inertia),
      cmocka_unit_test(test_calibration_basic_inertia),
      cmocka_unit_test(test_energy_balance),
      cmocka_unit_test(test_gear_shift_spike),
      cmocka_unit_test(test_thermal_drift),
      cmocka_unit_test(test_sensors),
      cmocka_unit_test(test_faults_physical),
      cmocka_unit_test(test_drive_torque_off),
      cmocka_unit_test(test_torque_sources),
      cmocka_unit_test(test_speed_driver),
      cmocka_unit_test(test_scripts),
      cmocka_unit_test(test_determinism),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
