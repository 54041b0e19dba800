/* SPDX-License-Identifier: Apache-2.0 */
/* Stability margins of the road-load loop that the station core builds from a station file
 * (deploy/stations/station.yaml and robust.yaml), over the corners of the robustness matrix
 * (tests/robustness/matrix.yaml) and the sprocket-side inertia of each gear: the table of
 * docs/control.md "Robustness", printed; what is asserted is said at each check. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/station_file.h"

/* The sprocket side of the shaft per gear (deploy/benches/vehicle.yaml: sprocket 15 kg·m²,
 * engine 3 kg·m² through gear × final drive 8, half per side) and out of gear. */
static const double J2[] = {15.0 + 2.0, 69.0, 216.0, 1191.0};
#define N_J2 (sizeof J2 / sizeof J2[0])

struct corner {
  const char *name;
  double gain, lag_k, j1, b1, k, c;
};

/* The matrix's cases that change the loop's linear plant (noise, quantisation, the meter's
 * gain error and backlash do not); the scenario benches are warm (motor gain 1.04, friction
 * 0.8). */
static const struct corner corners[] = {
    {"nominal", 1.04, 1.0, 507, 19.2, 0, 0},
    {"motor-gain-0.7", 0.7 * 1.04, 1.0, 507, 19.2, 0, 0},
    {"motor-gain-1.3", 1.3 * 1.04, 1.0, 507, 19.2, 0, 0},
    {"drive-lag-0.7", 1.04, 0.7, 507, 19.2, 0, 0},
    {"drive-lag-1.3", 1.04, 1.3, 507, 19.2, 0, 0},
    {"inertia-0.7", 1.04, 1.0, 354.9, 19.2, 0, 0},
    {"inertia-1.3", 1.04, 1.0, 659.1, 19.2, 0, 0},
    {"friction-0.4", 1.04, 1.0, 507, 9.6, 0, 0},
    {"friction-2", 1.04, 1.0, 507, 48, 0, 0},
    {"thermal-hot", 1.16, 1.0, 507, 9.6, 0, 0},
    {"shaft", 1.04, 1.0, 507, 19.2, 2.0e6, 500},
    {"shaft-soft", 1.04, 1.0, 507, 19.2, 1.4e6, 350},
    {"shaft-stiff", 1.04, 1.0, 507, 19.2, 2.6e6, 650},
    {"all-worst", 1.3 * 1.04, 1.3, 354.9, 9.6, 1.4e6, 350},
};
#define N_CORNERS (sizeof corners / sizeof corners[0])

static const char *source_dir(void)
{
  const char *d = getenv("TB_SOURCE_DIR");
  return d ? d : ".";
}

/* The road-load loop the core runs for a station file. */
static void road_loop(const char *file, struct tb_ctl_road_loop *l)
{
  char path[512], err[512] = "";
  snprintf(path, sizeof path, "%s/deploy/stations/%s", source_dir(), file);
  struct tb_stc_settings set;
  tb_stc_settings_default(&set);
  double rate = 0.0;
  if (tb_stc_settings_load(path, &set, &rate, err, sizeof err) != TB_OK)
    fail_msg("%s", err);
  struct tb_stc_cfg sc;
  tb_stc_settings_apply(&set, 1.0 / rate, &sc);
  static struct tb_stc core;
  assert_int_equal(tb_stc_init(&core, &sc, err, sizeof err), TB_OK);
  /* The paper's J_e (eq. 34) on each side, as tb_stc_vehicle_prepare simulates it. */
  *l = (struct tb_ctl_road_loop){
      .ctl = core.loop.cfg, .comp = core.cfg.drive_comp, .vehicle_inertia_kgm2 = 2723.6 / 2};
}

/* The worst margins of a loop over every corner and gear; prints the table. */
static void table(const char *file, double *pm_min, double *gm_min, double *pm_in_gear,
                  double *gm_in_gear)
{
  struct tb_ctl_road_loop l;
  road_loop(file, &l);
  print_message("%s: corner, then phase margin (deg) / gain margin (dB) with the sprocket side "
                "at %g, %g, %g, %g kg·m²\n",
                file, J2[0], J2[1], J2[2], J2[3]);
  *pm_min = *gm_min = *pm_in_gear = *gm_in_gear = INFINITY;
  for (size_t i = 0; i < N_CORNERS; i++) {
    const struct corner *c = &corners[i];
    char line[256];
    int used = snprintf(line, sizeof line, "  %-15s", c->name);
    for (size_t j = 0; j < N_J2; j++) {
      const struct tb_ctl_bench_plant p = {.gain = c->gain,
                                           .a2_s2 = 0.000743 * c->lag_k * c->lag_k,
                                           .a1_s = 0.00726 * c->lag_k,
                                           .bench_inertia_kgm2 = c->j1,
                                           .bench_damping_nms = c->b1,
                                           .shaft_stiffness_nm_rad = c->k,
                                           .shaft_damping_nms_rad = c->c,
                                           .load_inertia_kgm2 = J2[j],
                                           .load_damping_nms = 2.0};
      struct tb_ctl_margins m;
      assert_int_equal(tb_ctl_road_loop_margins(&l, &p, &m), TB_OK);
      used += snprintf(line + used, sizeof line - (size_t)used, "  %6.1f / %5.1f",
                       m.phase_margin_deg, m.gain_margin_db);
      *pm_min = fmin(*pm_min, m.phase_margin_deg);
      *gm_min = fmin(*gm_min, m.gain_margin_db);
      if (j > 0 && c->k == 0.0) {
        *pm_in_gear = fmin(*pm_in_gear, m.phase_margin_deg);
        *gm_in_gear = fmin(*gm_in_gear, m.gain_margin_db);
      }
    }
    print_message("%s\n", line);
  }
  print_message("%s: worst %.1f deg / %.1f dB; rigid shaft, in gear %.1f deg / %.1f dB\n", file,
                *pm_min, *gm_min, *pm_in_gear, *gm_in_gear);
}

/* station.yaml (drive-lag inversion, fast DOB): the matrix measured it limit-cycling with
 * the drive's lag 30 % faster (99.8 % of cycles at the limit); the margins must say so:
 * below 1 dB there. A computation that missed it would pass the test below. */
static void test_station_yaml_margins_show_its_fragility(void **state)
{
  (void)state;
  double pm, gm, pmg, gmg;
  table("station.yaml", &pm, &gm, &pmg, &gmg);
  struct tb_ctl_road_loop l;
  road_loop("station.yaml", &l);
  const struct tb_ctl_bench_plant lag07 = {.gain = 1.04,
                                           .a2_s2 = 0.000743 * 0.49,
                                           .a1_s = 0.00726 * 0.7,
                                           .bench_inertia_kgm2 = 507,
                                           .bench_damping_nms = 19.2,
                                           .load_inertia_kgm2 = 216,
                                           .load_damping_nms = 2};
  struct tb_ctl_margins m;
  assert_int_equal(tb_ctl_road_loop_margins(&l, &lag07, &m), TB_OK);
  assert_true(m.gain_margin_db < 1.0);
}

/* robust.yaml: the margins the loop has on every rigid-shaft corner in gear (the state it
 * spends all but the shifts in); the goals of issue 14 (6 dB, 40°) are NOT met: the floor
 * asserted is what it has (docs/control.md), so that a change that loses margin fails here. */
static void test_robust_yaml_margins(void **state)
{
  (void)state;
  double pm, gm, pmg, gmg;
  table("robust.yaml", &pm, &gm, &pmg, &gmg);
  assert_true(gmg >= 1.5);
  assert_true(pmg >= 9.0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_station_yaml_margins_show_its_fragility),
      cmocka_unit_test(test_robust_yaml_margins),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
