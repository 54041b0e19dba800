/* SPDX-License-Identifier: Apache-2.0 */
/* Benchmark: the plant alone in lock-step, as simulated time over wall and CPU time, for the
 * vehicle bench with rigid and compliant shafts, beside the earlier solver and an empty loop
 * measured in the same run (figures, not pass/fail; docs/plant.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tb/cli.h"
#include "tb/plant.h"
#include "tb/plant_bench.h"

#define PROG     "bench_plant_speed"
#define DT_S     0.001
#define TARGET   100.0 /* issue 12: the compliant vehicle bench at 100x real time or more */
#define BDF_RTOL 1e-7  /* the earlier solver's settings: CVODE BDF at rtol 1e-7, restarted */

/* The cardan shaft the comment in deploy/benches/vehicle.yaml gives. */
#define SHAFT_K_NM_RAD   2e6
#define SHAFT_C_NMS_RAD  500.0
#define SHAFT_BACKLASH_R 0.002

struct result {
  double wall_s, cpu_s;
  long periods;
  struct tb_plant_solver_stats st;
  struct tb_plant_truth truth[TB_PLANT_SIDES];
  double engine_speed_rad_s;
};

static double clock_s(clockid_t id)
{
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The loop of a lock-step test: a road-load controller on both stations whose command
 * changes every period (motor torque against sprocket speed), throttle 0.6, gears 1-2-3 at
 * 20 s and 40 s. plant NULL: the same loop with the physics step replaced by nothing. */
static int run(tb_plant *plant, double sim_s, struct result *res)
{
  struct tb_plant_inputs in = {.drive_enabled = {true, true}, .gear = 1, .throttle = 0.6};
  struct tb_plant_outputs out = {0};
  const long n = lround(sim_s / DT_S);
  const double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
  for (long k = 0; k < n; k++) {
    const double t = (double)k * DT_S;
    in.gear = t < 20.0 ? 1 : (t < 40.0 ? 2 : 3);
    for (int s = 0; s < TB_PLANT_SIDES; s++)
      in.motor_cmd_nm[s] = -2000.0 - 400.0 * out.truth[s].load_speed_rad_s;
    if (plant == NULL) {
      out.t_s = t + DT_S; /* nothing: the loop's own cost */
      __asm__ volatile("" : : "g"(&out), "g"(&in) : "memory");
      continue;
    }
    int ret = tb_plant_step(plant, DT_S, &in, &out);
    if (ret != TB_OK) {
      fprintf(stderr, PROG ": step %ld (t = %.3f s): %s\n", k, t, tb_strerror(ret));
      return 1;
    }
  }
  res->wall_s = clock_s(CLOCK_MONOTONIC) - w0;
  res->cpu_s = clock_s(CLOCK_THREAD_CPUTIME_ID) - c0;
  res->periods = n;
  memcpy(res->truth, out.truth, sizeof res->truth);
  res->engine_speed_rad_s = out.engine_speed_rad_s;
  if (plant != NULL && tb_plant_solver_stats(plant, &res->st) != TB_OK)
    return 1;
  return 0;
}

static int run_case(const struct tb_plant_cfg *base, bool compliant, enum tb_plant_solver solver,
                    double sim_s, struct result *res)
{
  struct tb_plant_cfg cfg = *base;
  cfg.solver = solver;
  if (solver == TB_PLANT_SOLVER_BDF)
    cfg.rtol = BDF_RTOL;
  for (int s = 0; s < TB_PLANT_SIDES && compliant; s++) {
    cfg.station[s].shaft_stiffness_nm_rad = SHAFT_K_NM_RAD;
    cfg.station[s].shaft_damping_nms_rad = SHAFT_C_NMS_RAD;
    cfg.station[s].shaft_backlash_rad = SHAFT_BACKLASH_R;
  }
  tb_plant *p = NULL;
  char err[256] = "";
  if (tb_plant_create(&p, &cfg, NULL, err, sizeof err) != TB_OK) {
    fprintf(stderr, PROG ": %s\n", err);
    return 1;
  }
  int ret = run(p, sim_s, res);
  tb_plant_destroy(&p);
  return ret;
}

static void print_result(const char *label, double sim_s, const struct result *r)
{
  const double per = (double)r->periods;
  printf("%-34s %5.1f s simulated in %7.3f s wall, %7.3f s CPU: %6.0fx real time "
         "(CPU %6.0fx); per period %.2f steps, %.1f rhs, %.3f jac, %.2f LU\n",
         label, sim_s, r->wall_s, r->cpu_s, sim_s / r->wall_s, sim_s / r->cpu_s,
         (double)r->st.steps / per, (double)r->st.rhs_evals / per, (double)r->st.jac_evals / per,
         (double)r->st.lin_setups / per);
}

static int usage(FILE *f, int code)
{
  fprintf(f, "usage: " PROG " --bench FILE [--seconds S] [--case CASE]\n"
             "  --bench FILE   the vehicle bench (deploy/benches/vehicle.yaml)\n"
             "  --seconds S    simulated time of each run (default 60)\n"
             "  --case CASE    all (default), or one run for an instruction count:\n"
             "                 rigid, compliant, rigid-bdf, compliant-bdf, empty\n");
  return code;
}

int main(int argc, char **argv)
{
  const char *bench = NULL, *only = "all";
  double sim_s = 60.0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--bench") == 0 && i + 1 < argc) {
      bench = argv[++i];
    } else if (strcmp(a, "--seconds") == 0 && i + 1 < argc) {
      if (tb_cli_double(PROG, a, argv[++i], 0.0, 3600.0, &sim_s))
        return 2;
    } else if (strcmp(a, "--case") == 0 && i + 1 < argc) {
      only = argv[++i];
    } else if (strcmp(a, "--help") == 0) {
      return usage(stdout, 0);
    } else {
      fprintf(stderr, PROG ": unknown option or missing value: %s\n", a);
      return usage(stderr, 2);
    }
  }
  if (bench == NULL)
    return usage(stderr, 2);
  struct tb_plant_cfg cfg;
  char err[512] = "";
  if (tb_plant_bench_load(bench, &cfg, NULL, err, sizeof err) != TB_OK) {
    fprintf(stderr, PROG ": %s\n", err);
    return 1;
  }
  if (cfg.rig != TB_PLANT_RIG_VEHICLE) {
    fprintf(stderr, PROG ": %s: rig %s, expected vehicle\n", bench, tb_plant_rig_name(cfg.rig));
    return 1;
  }

  static const struct {
    const char *name, *label;
    bool compliant;
    enum tb_plant_solver solver;
  } cases[] = {
      {"rigid", "vehicle, rigid shafts", false, TB_PLANT_SOLVER_DIRK},
      {"compliant", "vehicle, compliant shafts", true, TB_PLANT_SOLVER_DIRK},
      {"rigid-bdf", "  baseline: rigid, earlier solver", false, TB_PLANT_SOLVER_BDF},
      {"compliant-bdf", "  baseline: compliant, earlier", true, TB_PLANT_SOLVER_BDF},
  };
  enum { N_CASES = sizeof cases / sizeof cases[0] };
  struct result r[N_CASES] = {0}, empty = {0};
  bool all = strcmp(only, "all") == 0, known = all;
  for (size_t c = 0; c < N_CASES; c++) {
    if (!all && strcmp(only, cases[c].name) != 0)
      continue;
    known = true;
    if (run_case(&cfg, cases[c].compliant, cases[c].solver, sim_s, &r[c]) != 0)
      return 1;
    print_result(cases[c].label, sim_s, &r[c]);
  }
  if (all || strcmp(only, "empty") == 0) {
    known = true;
    if (run(NULL, sim_s, &empty) != 0)
      return 1;
    printf("%-34s %5.1f s simulated in %7.3f s wall: %.3g periods/s (the loop alone)\n",
           "  baseline: loop without the plant", sim_s, empty.wall_s,
           (double)empty.periods / fmax(empty.wall_s, 1e-9));
  }
  if (!known) {
    fprintf(stderr, PROG ": --case %s: unknown\n", only);
    return usage(stderr, 2);
  }
  if (!all || sim_s <= 0.0)
    return 0;

  /* The figures as ratios to the same run's baseline, and the two solvers' results side by
   * side (the unit test test_plant_solver_accuracy judges the accuracy). */
  for (size_t c = 0; c < 2; c++) {
    const struct result *a = &r[c], *b = &r[c + 2];
    printf("%s: %.1fx faster than the earlier solver (wall; CPU %.1fx); at %.0f s the sprocket "
           "turns at %.6f rad/s (earlier %.6f), shaft torque %.3f N*m (earlier %.3f)\n",
           cases[c].name, b->wall_s / a->wall_s, b->cpu_s / a->cpu_s, sim_s,
           a->truth[0].load_speed_rad_s, b->truth[0].load_speed_rad_s, a->truth[0].shaft_torque_nm,
           b->truth[0].shaft_torque_nm);
  }
  const double x = sim_s / r[1].wall_s;
  printf("target: compliant vehicle bench >= %.0fx real time: %.0fx (%s on this run)\n", TARGET, x,
         x >= TARGET ? "met" : "NOT met");
  return 0;
}
