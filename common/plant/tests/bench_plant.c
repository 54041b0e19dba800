/* SPDX-License-Identifier: Apache-2.0 */
/* Benchmark: how fast the plant runs a 60 s bench test in lock-step (printed, not asserted). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "tb/plant.h"

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A crude road-load "controller" on the bench so that the vehicle does something: motor
 * torque against speed, changing every period as a real controller's would. */
static int run(const char *label, struct tb_plant_cfg *cfg, double sim_s)
{
  tb_plant *p = NULL;
  char err[256] = "";
  int ret = tb_plant_create(&p, cfg, NULL, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, "%s: %s\n", label, err);
    return 1;
  }
  struct tb_plant_inputs in = {.drive_enabled = {true, true}, .gear = 1, .throttle = 0.6};
  struct tb_plant_outputs out = {0};
  const double dt = 0.001;
  const long n = lround(sim_s / dt);
  double t0 = now_s();
  for (long k = 0; k < n; k++) {
    double t = (double)k * dt;
    in.gear = t < 20.0 ? 1 : (t < 40.0 ? 2 : 3);
    for (int s = 0; s < 2; s++)
      in.motor_cmd_nm[s] = -2000.0 - 400.0 * out.truth[s].load_speed_rad_s;
    if ((ret = tb_plant_step(p, dt, &in, &out)) != TB_OK) {
      fprintf(stderr, "%s: step %ld: %s\n", label, k, tb_strerror(ret));
      tb_plant_destroy(&p);
      return 1;
    }
  }
  double wall = now_s() - t0;
  printf("%-28s %6.1f s simulated in %6.3f s wall: %7.0fx real time, %8.0f steps/s, "
         "%ld CVODE steps, sprocket %.2f rad/s\n",
         label, sim_s, wall, sim_s / wall, (double)n / wall, tb_plant_solver_steps(p),
         out.truth[0].load_speed_rad_s);
  tb_plant_destroy(&p);
  return 0;
}

int main(void)
{
  struct tb_plant_cfg cfg;
  int bad = 0;
  if (tb_plant_cfg_default(&cfg, TB_PLANT_RIG_VEHICLE) != TB_OK)
    return 1;
  bad |= run("vehicle, rigid shafts", &cfg, 60.0);
  for (int s = 0; s < 2; s++) {
    cfg.station[s].shaft_stiffness_nm_rad = 2e6;
    cfg.station[s].shaft_damping_nms_rad = 500.0;
    cfg.station[s].shaft_backlash_rad = 0.002;
    cfg.station[s].torque_meter.noise_sd = 10.0;
    cfg.station[s].thermal.capacity_j_k = 2e5;
  }
  bad |= run("vehicle, compliant shafts", &cfg, 60.0);
  if (tb_plant_cfg_default(&cfg, TB_PLANT_RIG_FLYWHEEL) != TB_OK)
    return 1;
  bad |= run("flywheel", &cfg, 60.0);
  return bad;
}
