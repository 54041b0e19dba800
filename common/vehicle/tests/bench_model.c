/* SPDX-License-Identifier: Apache-2.0 */
/* Benchmark: cost of one tb_veh_model_step at 1 and 5 kHz over a slope profile (figures). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "tb/ode.h"
#include "tb/vehicle.h"

static double now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static struct tb_veh_profile profile;

static int bench(double rate_hz)
{
  struct tb_veh_params p;
  tb_veh_params_default(&p);
  p.mass_kg = 30000;
  p.sprocket_radius_m = 0.2857;
  p.equivalent_inertia_kgm2 = 2723.6;
  p.rolling_resistance_coeff = 0.05;
  p.drag_coefficient = 1.0;
  p.frontal_area_m2 = 6.5;
  p.contact_length_m = 4.0;
  p.centroid_height_m = 1.1;
  struct tb_veh_model m;
  char msg[256];
  if (tb_veh_model_init(&m, &p, &profile, 0.5, 0.0, 10.0, msg, sizeof(msg)) < 0) {
    fprintf(stderr, "bench: %s\n", msg);
    return 1;
  }
  double dt = 1.0 / rate_hz;
  long n = (long)(60.0 * rate_hz);
  double worst = 0, total = 0;
  long worst_i = 0, max_internal = 0;
  double worst_s = 0;
  struct tb_veh_out out;
  for (long i = 0; i < n; i++) {
    /* Half of a torque that climbs the 12° segment, then accelerates on the long flat. */
    double torque = 0.5 * (12000.0 + 4000.0 * sin(0.2 * (double)i * dt));
    long k0 = tb_ode_steps(m.ode);
    double t0 = now_ns();
    if (tb_veh_model_step(&m, dt, torque, &out) < 0) {
      fprintf(stderr, "bench: step %ld failed\n", i);
      tb_veh_model_fini(&m);
      return 1;
    }
    double d = now_ns() - t0;
    long k = tb_ode_steps(m.ode) - k0;
    max_internal = k > max_internal ? k : max_internal;
    total += d;
    if (d > worst) {
      worst = d;
      worst_i = i;
      worst_s = out.distance_m;
    }
  }
  printf("tb_veh_model_step at %5.0f Hz: %ld steps over 60 s simulated, mean %.0f ns, "
         "worst %.0f ns (step %ld at %.2f m), %.2f %% of the period on average; end at %.1f m, "
         "%.1f km/h; CVODE steps %ld in all, at most %ld in one\n",
         rate_hz, n, total / (double)n, worst, worst_i, worst_s,
         100.0 * total / (double)n / (dt * 1e9), out.distance_m, out.speed_m_s * 3.6,
         tb_ode_steps(m.ode), max_internal);
  tb_veh_model_fini(&m);
  return 0;
}

int main(void)
{
  struct tb_veh_segment seg[] = {{30, 0}, {25, 0.0698},  {25, 0.1396},  {25, 0.2094},
                                 {30, 0}, {25, -0.2094}, {25, -0.0349}, {1000, 0}};
  char msg[256];
  if (tb_veh_profile_init(&profile, seg, sizeof(seg) / sizeof(seg[0]), msg, sizeof(msg)) < 0) {
    fprintf(stderr, "bench: %s\n", msg);
    return 1;
  }
  return bench(1000.0) || bench(5000.0);
}
