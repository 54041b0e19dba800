/* SPDX-License-Identifier: Apache-2.0 */
/* Benchmark: CPU time per 1 kHz cycle of the master and of the simulated drive + sensor. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tb/canopen.h"

#define MS 1000000LL

static int64_t now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int main(void)
{
  static struct tb_co_master m;
  static struct tb_co_drive d;
  static struct tb_co_sensor s;
  struct tb_co_master_cfg mc = {.master_node_id = 1,
                                .drive_node_id = 2,
                                .sensor_node_id = 3,
                                .sync_period_ns = MS,
                                .master_hb_ms = 100,
                                .drive_hb_ms = 100,
                                .sensor_hb_ms = 100,
                                .drive_hb_timeout_ms = 250,
                                .sensor_hb_timeout_ms = 250,
                                .drive_master_timeout_ms = 250,
                                .sdo_timeout_ns = 10 * MS,
                                .sdo_retries = 1,
                                .boot_timeout_ns = 100 * MS,
                                .rated_torque_nm = 1000.0,
                                .gear_ratio = 10.0,
                                .mode = TB_CO402_MODE_CST,
                                .bitrate_bps = 1e6};
  struct tb_co_drive_cfg dc = {.node_id = 2, .rated_torque_nm = 1.0, .quick_stop_ramp_ns = MS};
  struct tb_co_sensor_cfg sc = {.node_id = 3};
  if (tb_co_master_init(&m, &mc, NULL, 0) || tb_co_drive_init(&d, &dc) ||
      tb_co_sensor_init(&s, &sc) || tb_co_master_request(&m, TB_CO_REQ_ENABLE))
    return 1;
  const int cycles = 200000;
  int64_t t = 0, master_ns = 0, dev_ns = 0;
  struct can_frame out[TB_CO_TXQ_LEN], back[TB_CO_TXQ_LEN * 2];
  for (int i = 0; i < cycles; i++, t += MS) {
    size_t n, nb = 0, k;
    int64_t a = now_ns();
    if (tb_co_master_set_command(&m, (double)(i % 1000), 0.0) ||
        tb_co_master_tick(&m, t, out, TB_CO_TXQ_LEN, &n))
      return 1;
    int64_t b = now_ns();
    for (size_t j = 0; j < n; j++)
      if (tb_co_drive_process_rx(&d, &out[j], t) || tb_co_sensor_process_rx(&s, &out[j], t))
        return 1;
    if (tb_co_drive_tick(&d, t, back, TB_CO_TXQ_LEN, &k))
      return 1;
    nb += k;
    if (tb_co_sensor_tick(&s, t, back + nb, TB_CO_TXQ_LEN, &k))
      return 1;
    nb += k;
    int64_t c = now_ns();
    for (size_t j = 0; j < nb; j++)
      if (tb_co_master_process_rx(&m, &back[j], t))
        return 1;
    int64_t e = now_ns();
    master_ns += (b - a) + (e - c);
    dev_ns += c - b;
  }
  struct tb_co_master_status st;
  tb_co_master_status(&m, &st);
  double load;
  if (tb_co_bus_load(1000.0, 1e6, 0.1, &load))
    return 1;
  printf("canopen bench: %d cycles, master %.0f ns/cycle, drive+sensor %.0f ns/cycle, "
         "syncs %llu, drive %s\n",
         cycles, (double)master_ns / cycles, (double)dev_ns / cycles, (unsigned long long)st.syncs,
         tb_co402_state_name(st.drive_state));
  for (double hz = 1000.0; hz <= 5000.0; hz += 1000.0) {
    if (tb_co_bus_load(hz, 1e6, 0.1, &load))
      return 1;
    printf("bus load at %4.0f Hz on 1 Mbit/s (worst-case stuffing): %5.1f %%%s\n", hz, 100.0 * load,
           load > TB_CO_BUS_LOAD_MAX ? " (refused)" : "");
  }
  return st.drive_state == TB_CO402_OPERATION_ENABLED ? 0 : 1;
}
