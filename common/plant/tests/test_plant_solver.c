/* SPDX-License-Identifier: Apache-2.0 */
/* The plant's solvers against a tight-tolerance reference: the default one-step method at its
 * default tolerance is at least as accurate as the earlier restarted BDF, and a loose
 * tolerance is caught. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tb/plant.h"

#define DT        0.001
#define N_PERIODS 3000

/* What is compared, every period. */
enum {
  Q_SHAFT_L,
  Q_SHAFT_R,
  Q_MOTOR_L,
  Q_BENCH_W_L,
  Q_LOAD_W_L,
  Q_LOAD_POS_L,
  Q_ENGINE_W,
  Q_ENERGY,
  N_Q
};
static const char *const q_name[N_Q] = {"shaft torque L [N*m]",     "shaft torque R [N*m]",
                                        "motor torque L [N*m]",     "bench speed L [rad/s]",
                                        "sprocket speed L [rad/s]", "sprocket angle L [rad]",
                                        "engine speed [rad/s]",     "work in [J]"};

/*
 * The stated tolerance. DIRK may deviate from the reference by as much as the earlier BDF
 * (rtol 1e-7, restarted every period) does in the same run, or by the floor below if that is
 * larger. The floors are far below what the bench can see: the torque meter of
 * deploy/benches/vehicle.yaml resolves 1 N*m (and has 10 N*m of noise), its encoder
 * 2 pi / 65536 = 9.6e-5 rad, which gives speed in steps of 0.096 rad/s at 1 kHz.
 */
static const double q_floor[N_Q] = {
    1.0,  /* the meter's LSB */
    1.0,  /* the meter's LSB */
    0.05, /* 1/20 LSB: the motor torque feeds every other quantity */
    1e-3, /* 1/100 of the encoder's speed step */
    1e-3, /* as above */
    1e-5, /* 1/10 encoder count */
    1e-3, /* 0.01 r/min */
    1.0,  /* 1 J of 1e5..1e6 J: 1e-5 relative, the energy-balance test's bound */
};

/* The vehicle bench (engine, six gears, drift on) with a road-load controller on both
 * stations whose command changes every period; a shift to gear 2; then the benches push (the
 * shaft torque reverses, so a compliant shaft crosses its backlash, as it does in the shift's
 * torque interruption). Scenario k moves the shift, the reversal, the controller's gain, the
 * throttle and the right side's command. */
struct scenario {
  double shift_s, reverse_s, gain_nms_rad, push_nm, throttle, right_offset_nm;
};

static const struct scenario scenarios[] = {
    {1.5, 2.2, 400.0, 3000.0, 0.6, 0.0},
    {1.911, 2.473, 850.0, 900.0, 0.6, 300.0},
};
static void vehicle_cfg(struct tb_plant_cfg *cfg, bool compliant)
{
  assert_int_equal(tb_plant_cfg_default(cfg, TB_PLANT_RIG_VEHICLE), TB_OK);
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    struct tb_plant_station *st = &cfg->station[s];
    st->thermal.capacity_j_k = 2e5;
    st->thermal.conductance_w_k = 20.0;
    if (compliant) { /* the cardan shaft of deploy/benches/vehicle.yaml's comment */
      st->shaft_stiffness_nm_rad = 2e6;
      st->shaft_damping_nms_rad = 500.0;
      st->shaft_backlash_rad = 0.002;
    }
  }
}

/* rtol 0: the configuration's default. */
static void trajectory(const struct tb_plant_cfg *base, const struct scenario *sc,
                       enum tb_plant_solver solver, double rtol, double (*q)[N_Q],
                       struct tb_plant_solver_stats *st)
{
  struct tb_plant_cfg cfg = *base;
  cfg.solver = solver;
  if (rtol > 0.0)
    cfg.rtol = rtol;
  tb_plant *p = NULL;
  char err[200] = "";
  if (tb_plant_create(&p, &cfg, NULL, err, sizeof err) != TB_OK)
    fail_msg("tb_plant_create: %s", err);
  struct tb_plant_inputs in = {.drive_enabled = {true, true}, .gear = 1, .throttle = sc->throttle};
  struct tb_plant_outputs out = {0};
  for (int k = 0; k < N_PERIODS; k++) {
    const double t = k * DT;
    in.gear = t < sc->shift_s ? 1 : 2;
    for (int s = 0; s < TB_PLANT_SIDES; s++)
      in.motor_cmd_nm[s] =
          t < sc->reverse_s
              ? -2000.0 - sc->gain_nms_rad * out.truth[s].load_speed_rad_s + s * sc->right_offset_nm
              : sc->push_nm;
    assert_int_equal(tb_plant_step(p, DT, &in, &out), TB_OK);
    q[k][Q_SHAFT_L] = out.truth[0].shaft_torque_nm;
    q[k][Q_SHAFT_R] = out.truth[1].shaft_torque_nm;
    q[k][Q_MOTOR_L] = out.truth[0].motor_torque_nm;
    q[k][Q_BENCH_W_L] = out.truth[0].bench_speed_rad_s;
    q[k][Q_LOAD_W_L] = out.truth[0].load_speed_rad_s;
    q[k][Q_LOAD_POS_L] = out.truth[0].load_position_rad;
    q[k][Q_ENGINE_W] = out.engine_speed_rad_s;
    q[k][Q_ENERGY] = out.energy_in_j;
  }
  assert_int_equal(tb_plant_solver_stats(p, st), TB_OK);
  tb_plant_destroy(&p);
}

static void max_dev(double (*a)[N_Q], double (*ref)[N_Q], double *dev)
{
  for (int i = 0; i < N_Q; i++)
    dev[i] = 0.0;
  for (int k = 0; k < N_PERIODS; k++)
    for (int i = 0; i < N_Q; i++)
      dev[i] = fmax(dev[i], fabs(a[k][i] - ref[k][i]));
}

static double ref[N_PERIODS][N_Q], run[N_PERIODS][N_Q];

/* The reference is CVODE BDF at rtol 1e-12: another family of method at a tolerance 10^4
 * times tighter than the default. DIRK at 1e-11 agrees with it to 0.007 N*m and 1e-6 rad/s
 * (compliant, scenario 0), below 1 % of the floors. */
static void check(bool compliant)
{
  for (size_t c = 0; c < sizeof scenarios / sizeof scenarios[0]; c++) {
    const struct scenario *sc = &scenarios[c];
    struct tb_plant_cfg cfg;
    vehicle_cfg(&cfg, compliant);
    struct tb_plant_solver_stats st_ref, st_old, st_new;
    double dev_old[N_Q], dev_new[N_Q];
    trajectory(&cfg, sc, TB_PLANT_SOLVER_BDF, 1e-12, ref, &st_ref);
    trajectory(&cfg, sc, TB_PLANT_SOLVER_BDF, 1e-7, run, &st_old);
    max_dev(run, ref, dev_old);
    trajectory(&cfg, sc, TB_PLANT_SOLVER_DIRK, 0.0, run, &st_new);
    max_dev(run, ref, dev_new);
    print_message("vehicle, %s shafts, scenario %zu, 3 s: largest deviation from BDF at 1e-12\n",
                  compliant ? "compliant" : "rigid", c);
    print_message("  %-26s %12s %12s %12s\n", "", "DIRK default", "BDF 1e-7", "floor");
    for (int i = 0; i < N_Q; i++)
      print_message("  %-26s %12.3g %12.3g %12.3g\n", q_name[i], dev_new[i], dev_old[i],
                    q_floor[i]);
    print_message("  solver steps per period: DIRK %.2f, BDF %.2f\n",
                  (double)st_new.steps / N_PERIODS, (double)st_old.steps / N_PERIODS);
    for (int i = 0; i < N_Q; i++)
      if (!(dev_new[i] <= fmax(dev_old[i], q_floor[i])))
        fail_msg("scenario %zu, %s: DIRK deviates by %g, the earlier BDF by %g (floor %g)", c,
                 q_name[i], dev_new[i], dev_old[i], q_floor[i]);
  }
}

static void test_rigid_shafts(void **state)
{
  (void)state;
  check(false);
}

static void test_compliant_shafts(void **state)
{
  (void)state;
  check(true);
}

/* The comparison can fail: DIRK at rtol 1e-5, 1000 times the default, leaves floors. */
static void test_loose_tolerance_is_caught(void **state)
{
  (void)state;
  struct tb_plant_cfg cfg;
  vehicle_cfg(&cfg, true);
  struct tb_plant_solver_stats st;
  double dev[N_Q];
  trajectory(&cfg, &scenarios[0], TB_PLANT_SOLVER_BDF, 1e-12, ref, &st);
  trajectory(&cfg, &scenarios[0], TB_PLANT_SOLVER_DIRK, 1e-5, run, &st);
  max_dev(run, ref, dev);
  int over = 0;
  for (int i = 0; i < N_Q; i++)
    over += dev[i] > q_floor[i];
  print_message("DIRK at rtol 1e-5: shaft torque L deviates by %.3g N*m; %d of %d floors left\n",
                dev[Q_SHAFT_L], over, N_Q);
  assert_true(over > 0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rigid_shafts),
      cmocka_unit_test(test_compliant_shafts),
      cmocka_unit_test(test_loose_tolerance_is_caught),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
