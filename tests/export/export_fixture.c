/* SPDX-License-Identifier: Apache-2.0 */
/* Writes a recorder database of one known run through tb_store, for the export tests: two
 * sides of N samples at 1 kHz (values that are functions of seq), status at 10 Hz, one
 * alarm, the START and STOP commands, the vehicle and the profile, the simulator's truth
 * at 100 Hz (and one row before the run). Wall-clock stamps run at
 * a quarter of station time, as a lock-step bench slower than real time would stamp them.
 * Usage: export_fixture DB RUN_ID SAMPLES_PER_SIDE [no-truth] */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/store.h"

#define RATE_HZ 1000.0
#define T0_NS   1700000000000000000LL /* the run's start on the wall clock */

/* The wall-clock stamp of station cycle seq: 4 ms of wall time per 1 ms cycle. */
static long long wall_ns(unsigned long long seq)
{
  return T0_NS + (long long)seq * 4000000LL;
}

int main(int argc, char **argv)
{
  if (argc != 4 && !(argc == 5 && strcmp(argv[4], "no-truth") == 0)) {
    fprintf(stderr, "usage: export_fixture DB RUN_ID SAMPLES_PER_SIDE [no-truth]\n");
    return 2;
  }
  const char *path = argv[1], *run = argv[2];
  unsigned long n = strtoul(argv[3], NULL, 10);
  bool truth = argc == 4; /* a real bench has no simulator_truth table */
  char err[256] = "";
  tb_store *s = NULL;
  if (tb_store_open(&s, path, err, sizeof err) != TB_OK) {
    fprintf(stderr, "export_fixture: %s\n", err);
    return 1;
  }
  int bad = tb_store_begin(s) != TB_OK;
  tb_VehicleParams vp = {.mass_kg = 30000.0, .equivalent_inertia_kgm2 = 2723.6};
  snprintf(vp.vehicle_id, sizeof vp.vehicle_id, "tracked-30t");
  bad |= tb_store_add_vehicle(s, &vp, T0_NS - 2000000) != TB_OK;
  tb_SlopeSegment seg = {.length_m = 100.0, .grade_rad = 0.05};
  tb_SlopeProfile sp = {.segments = {._buffer = &seg, ._length = 1, ._maximum = 1}};
  snprintf(sp.profile_id, sizeof sp.profile_id, "ramp");
  bad |= tb_store_add_profile(s, &sp, T0_NS - 2000000) != TB_OK;
  tb_RunControl rc = {.command_seq = 1, .command = tb_CMD_START, .issued_realtime_ns = T0_NS};
  snprintf(rc.run_id, sizeof rc.run_id, "%s", run);
  snprintf(rc.scenario, sizeof rc.scenario, "export-fixture");
  snprintf(rc.vehicle_id, sizeof rc.vehicle_id, "tracked-30t");
  snprintf(rc.profile_id, sizeof rc.profile_id, "ramp");
  rc.side[0].mode = rc.side[1].mode = tb_MODE_ROAD_LOAD;
  bad |= tb_store_add_run_control(s, &rc, T0_NS + 1000) != TB_OK;
  tb_BenchTruth before = {.sim_time_s = -1.0};
  snprintf(before.bench_id, sizeof before.bench_id, "fixture-bench");
  if (truth)
    bad |= tb_store_add_truth(s, &before, T0_NS - 5000000) != TB_OK; /* before the run */

  static tb_StationSample buf[10];
  for (unsigned long first = 0; first < n && !bad; first += 10) {
    for (int side = 0; side < 2; side++) {
      tb_StationSampleBatch b = {.side = (tb_Side)side};
      snprintf(b.run_id, sizeof b.run_id, "%s", run);
      uint32_t k = 0;
      for (unsigned long seq = first; seq < first + 10 && seq < n; seq++, k++) {
        double t = (double)seq / RATE_HZ;
        buf[k] = (tb_StationSample){.seq = seq,
                                    .t_mono_ns = (long long)seq * 4000000LL,
                                    .t_real_ns = wall_ns(seq),
                                    .torque_meas_nm = 5000.0 + 100.0 * side + sin(t),
                                    .speed_meas_rad_s = 0.1 * t + 0.01 * side,
                                    .target_speed_rad_s = 0.1 * t,
                                    .distance_m = 0.5 * t * t,
                                    .cycle_time_ns = 250000 + (uint32_t)seq % 7,
                                    .wakeup_latency_ns = -(int32_t)(seq % 5)};
      }
      b.samples._buffer = buf;
      b.samples._length = b.samples._maximum = k;
      bad |= tb_store_add_samples(s, &b, NULL) != TB_OK;
      /* The simulator's truth at 100 Hz, received 2 ms (wall) after the batch's first cycle. */
      if (side == 0 && truth) {
        tb_BenchTruth tr = {.sim_time_s = (double)first / RATE_HZ, .steps = first, .gear = 3};
        snprintf(tr.bench_id, sizeof tr.bench_id, "fixture-bench");
        tr.side[0].speed_rad_s = 0.1 * tr.sim_time_s;
        tr.side[1].shaft_torque_nm = 5100.0 + (double)first;
        bad |= tb_store_add_truth(s, &tr, wall_ns(first) + 2000000) != TB_OK;
      }
      /* Status at 10 Hz, received 1 ms (wall) after the cycle it reports. */
      if (first % 100 == 0) {
        tb_Alarm a = {
            .code = tb_ALARM_OVERSPEED, .severity = tb_SEV_WARN, .t_real_ns = wall_ns(first)};
        snprintf(a.text, sizeof a.text, "speed above the limit");
        bool alarm = side == 1 && first == 200;
        tb_StationStatus st = {.side = (tb_Side)side,
                               .state = tb_STATE_RUNNING,
                               .mode = tb_MODE_ROAD_LOAD,
                               .command_seq = 1,
                               .control_rate_hz = RATE_HZ,
                               .cycles = first,
                               .alarms = {._buffer = &a, ._length = alarm ? 1 : 0, ._maximum = 1}};
        snprintf(st.run_id, sizeof st.run_id, "%s", run);
        bad |= tb_store_add_status(s, &st, wall_ns(first) + 1000000) != TB_OK;
      }
    }
  }
  rc.command_seq = 2;
  rc.command = tb_CMD_STOP;
  rc.issued_realtime_ns = wall_ns(n);
  bad |= tb_store_add_run_control(s, &rc, wall_ns(n) + 1000) != TB_OK;
  bad |= tb_store_commit(s) != TB_OK;
  tb_store_close(&s);
  if (bad) {
    fprintf(stderr, "export_fixture: writing %s failed\n", path);
    return 1;
  }
  return 0;
}
