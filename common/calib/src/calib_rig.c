/* SPDX-License-Identifier: Apache-2.0 */
/* The calibration rig in one process: tb_plant + tb_stc per side, lock-step at the control
 * rate. */
#include "tb/calib_rig.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/plant_bench.h"

static int rec_alloc(struct tb_cal_rig_rec *rc, size_t cap)
{
  memset(rc, 0, sizeof *rc);
  rc->cap = cap;
  double **arr[] = {&rc->t_s, &rc->speed_rad_s, &rc->torque_meas_nm, &rc->target_accel_rad_s2,
                    &rc->torque_cmd_nm};
  for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) {
    *arr[i] = calloc(cap ? cap : 1, sizeof(double));
    if (!*arr[i])
      return TB_ENOMEM;
  }
  return TB_OK;
}

static void rec_free(struct tb_cal_rig_rec *rc)
{
  free(rc->t_s);
  free(rc->speed_rad_s);
  free(rc->torque_meas_nm);
  free(rc->target_accel_rad_s2);
  free(rc->torque_cmd_nm);
  memset(rc, 0, sizeof *rc);
}

int tb_cal_rig_open(struct tb_cal_rig *r, const char *bench_path, double rate_hz,
                    const struct tb_stc_settings *station, const struct tb_cal_rig_overrides *ov,
                    size_t cap, char *err, size_t err_len)
{
  if (!r || !bench_path || !station || !(rate_hz > 0.0)) {
    snprintf(err, err_len, "calibration rig: no bench file, no station settings or a rate <= 0");
    return TB_EINVAL;
  }
  memset(r, 0, sizeof *r);
  r->dt_s = 1.0 / rate_hz;
  struct tb_plant_faults faults = {0};
  int ret = tb_plant_bench_load(bench_path, &r->pcfg, &faults, err, err_len);
  if (ret != TB_OK)
    return ret;
  if (r->pcfg.rig == TB_PLANT_RIG_VEHICLE) {
    snprintf(err, err_len,
             "%s: rig: vehicle is not a calibration rig (allowed flywheel, "
             "back-to-back)",
             bench_path);
    return TB_EINVAL;
  }
  if (ov && !isnan(ov->plate_kgm2))
    r->pcfg.flywheel.plate_inertia_kgm2 = ov->plate_kgm2;
  if (ov && !isnan(ov->gear_ratio))
    r->pcfg.flywheel.gear_ratio = ov->gear_ratio;
  ret = tb_plant_create(&r->plant, &r->pcfg, &faults, err, err_len);
  if (ret != TB_OK)
    goto fail_plant;
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    ret = rec_alloc(&r->rec[s], cap);
    if (ret != TB_OK) {
      snprintf(err, err_len, "out of memory for %zu samples", cap);
      goto fail_rec;
    }
  }
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    r->active[s] = r->pcfg.station[s].present && r->pcfg.station[s].powered;
    if (!r->active[s])
      continue;
    struct tb_stc_cfg sc;
    tb_stc_settings_apply(station, r->dt_s, &sc);
    char why[200] = "";
    ret = tb_stc_init(&r->core[s], &sc, why, sizeof why);
    if (ret == TB_OK)
      /* a flat road for the configure step; the calibration modes do not use the model */
      ret = tb_stc_vehicle_prepare_flat(&r->veh[s], &sc, why, sizeof why);
    if (ret == TB_OK)
      ret = tb_stc_cmd_configure(&r->core[s], &r->veh[s]);
    if (ret != TB_OK) {
      snprintf(err, err_len, "station %s: %s", s ? "right" : "left",
               why[0] ? why : tb_strerror(ret));
      goto fail_rec;
    }
    r->sin[s] = (struct tb_stc_in){.dt_s = r->dt_s, .master_alive = true};
  }
  /* Two periods: the drives enable, the stations become READY. */
  for (int k = 0; k < 3; k++) {
    ret = tb_cal_rig_step(r, err, err_len);
    if (ret != TB_OK)
      goto fail_rec;
  }
  for (int s = 0; s < TB_PLANT_SIDES; s++)
    r->rec[s].n = 0;
  return TB_OK;
fail_rec:
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    if (r->veh[s].ready)
      tb_stc_vehicle_release(&r->veh[s]);
    rec_free(&r->rec[s]);
  }
fail_plant:
  tb_plant_destroy(&r->plant);
  return ret;
}

void tb_cal_rig_close(struct tb_cal_rig *r)
{
  for (int s = TB_PLANT_SIDES - 1; s >= 0; s--) {
    if (r->active[s])
      tb_stc_vehicle_release(&r->veh[s]);
    rec_free(&r->rec[s]);
  }
  tb_plant_destroy(&r->plant);
}

int tb_cal_rig_start(struct tb_cal_rig *r, int side, enum tb_stc_mode mode, double torque_nm,
                     double inertia_kgm2, char *err, size_t err_len)
{
  if (!r->active[side]) {
    snprintf(err, err_len, "the %s side has no powered station on this rig",
             side ? "right" : "left");
    return TB_EINVAL;
  }
  int ret =
      tb_stc_cmd_start(&r->core[side], mode, torque_nm, inertia_kgm2, tb_cal_rig_speed(r, side));
  if (ret != TB_OK)
    snprintf(err, err_len, "station %s: start refused in state %s: %s", side ? "right" : "left",
             tb_st_state_name(r->core[side].sm.state), r->core[side].msg);
  return ret;
}

void tb_cal_rig_set_torque(struct tb_cal_rig *r, int side, double torque_nm)
{
  r->core[side].torque_setpoint_nm = torque_nm;
}

double tb_cal_rig_speed(const struct tb_cal_rig *r, int side)
{
  return r->out.reading[side].speed_rad_s;
}

int tb_cal_rig_step(struct tb_cal_rig *r, char *err, size_t err_len)
{
  double t = tb_plant_time(r->plant);
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    r->in.drive_enabled[s] = false;
    r->in.motor_cmd_nm[s] = 0.0;
    if (!r->active[s])
      continue;
    /* The command of the last cycle reaches the drive now (one period of transport). */
    r->in.drive_enabled[s] = r->sin[s].drive_enabled;
    r->in.motor_cmd_nm[s] = r->cmd_nm[s] / r->pcfg.station[s].reducer_ratio;
    struct tb_stc_in *si = &r->sin[s];
    si->speed_rad_s = r->out.reading[s].speed_rad_s;
    si->torque_nm = r->out.reading[s].torque_nm;
    struct tb_stc_out so;
    int ret = tb_stc_step(&r->core[s], si, &so);
    if (ret != TB_OK) {
      snprintf(err, err_len, "station %s: step: %s", s ? "right" : "left", tb_strerror(ret));
      return ret;
    }
    if (so.state == TB_ST_FAULT || so.state == TB_ST_ESTOP ||
        (so.state == TB_ST_STOPPING && r->core[s].mode != TB_STC_OFF && so.raised_alarms)) {
      snprintf(err, err_len, "station %s: %s at t = %.3f s (alarms 0x%x): %s", s ? "right" : "left",
               tb_st_state_name(so.state), t, so.raised_alarms, r->core[s].msg);
      return TB_EFAULT;
    }
    si->drive_enabled = so.drive == TB_STC_DRIVE_ENABLE;
    r->cmd_nm[s] = si->drive_enabled ? so.torque_cmd_nm : 0.0;
    struct tb_cal_rig_rec *rc = &r->rec[s];
    if (so.record && rc->n < rc->cap) {
      rc->t_s[rc->n] = t;
      rc->speed_rad_s[rc->n] = so.sample.speed_meas_rad_s;
      rc->torque_meas_nm[rc->n] = so.sample.torque_meas_nm;
      rc->target_accel_rad_s2[rc->n] = so.sample.target_accel_rad_s2;
      rc->torque_cmd_nm[rc->n] = so.sample.torque_cmd_nm;
      rc->n++;
    }
  }
  /* Unpowered sides are recorded from the plant's readings (no station runs there). */
  for (int s = 0; s < TB_PLANT_SIDES; s++) {
    struct tb_cal_rig_rec *rc = &r->rec[s];
    if (r->active[s] || !r->pcfg.station[s].present || rc->n >= rc->cap)
      continue;
    rc->t_s[rc->n] = t;
    rc->speed_rad_s[rc->n] = r->out.reading[s].speed_rad_s;
    rc->torque_meas_nm[rc->n] = r->out.reading[s].torque_nm;
    rc->target_accel_rad_s2[rc->n] = NAN;
    rc->torque_cmd_nm[rc->n] = 0.0;
    rc->n++;
  }
  int ret = tb_plant_step(r->plant, r->dt_s, &r->in, &r->out);
  if (ret != TB_OK)
    snprintf(err, err_len, "plant step at t = %.3f s: %s", t, tb_strerror(ret));
  return ret;
}
