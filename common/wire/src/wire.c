/* SPDX-License-Identifier: Apache-2.0 */
/* Field-by-field conversion of vehicle parameters, slope profiles, station samples and
 * status to and from DDS. */
#include "tb/wire.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static void copy_id(char *dst, size_t cap, const char *src)
{
  snprintf(dst, cap, "%s", src ? src : "");
}

void tb_wire_vehicle_to_dds(const struct tb_veh_params *p, double left_share,
                            const char *vehicle_id, const char *calibration_id,
                            tb_VehicleParams *out)
{
  memset(out, 0, sizeof *out);
  copy_id(out->vehicle_id, sizeof out->vehicle_id, vehicle_id);
  copy_id(out->calibration_id, sizeof out->calibration_id, calibration_id);
  out->mass_kg = p->mass_kg;
  out->sprocket_radius_m = p->sprocket_radius_m;
  out->equivalent_inertia_kgm2 = p->equivalent_inertia_kgm2;
  out->slip_ratio = p->slip_ratio;
  out->left_share = left_share;
  out->road_load_model =
      p->road_load_model == TB_VEH_ROAD_COASTDOWN ? tb_ROAD_LOAD_COASTDOWN : tb_ROAD_LOAD_PHYSICAL;
  out->rolling_resistance_coeff = p->rolling_resistance_coeff;
  out->drag_coefficient = p->drag_coefficient;
  out->frontal_area_m2 = p->frontal_area_m2;
  out->air_density_kg_m3 = p->air_density_kg_m3;
  out->coastdown_a_n = p->coastdown_a_n;
  out->coastdown_b_n_per_m_s = p->coastdown_b_n_per_m_s;
  out->coastdown_c_n_per_m2_s2 = p->coastdown_c_n_per_m2_s2;
  out->gravity_m_s2 = p->gravity_m_s2;
  out->contact_length_m = p->contact_length_m;
  out->centroid_height_m = p->centroid_height_m;
  out->centroid_offset_m = p->centroid_offset_m;
}

int tb_wire_vehicle_from_dds(const tb_VehicleParams *in, struct tb_veh_params *p,
                             double *left_share, char *msg, size_t len)
{
  if (!in || !p || !left_share)
    return TB_EINVAL;
  if (!(in->left_share >= 0.001 && in->left_share <= 0.999)) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.left_share: %g is outside 0.001..0.999", in->left_share);
    return TB_ERANGE;
  }
  if (in->road_load_model != tb_ROAD_LOAD_PHYSICAL &&
      in->road_load_model != tb_ROAD_LOAD_COASTDOWN) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.road_load_model: %d is not 0 (physical) or 1 (coastdown)",
               (int)in->road_load_model);
    return TB_ERANGE;
  }
  /* Field by field on a zeroed struct: the padding is zero too, so that copies compare
   * equal byte for byte (test_wire). */
  struct tb_veh_params q;
  memset(&q, 0, sizeof q);
  q.mass_kg = in->mass_kg;
  q.sprocket_radius_m = in->sprocket_radius_m;
  q.equivalent_inertia_kgm2 = in->equivalent_inertia_kgm2;
  q.slip_ratio = in->slip_ratio;
  q.road_load_model =
      in->road_load_model == tb_ROAD_LOAD_COASTDOWN ? TB_VEH_ROAD_COASTDOWN : TB_VEH_ROAD_PHYSICAL;
  q.rolling_resistance_coeff = in->rolling_resistance_coeff;
  q.drag_coefficient = in->drag_coefficient;
  q.frontal_area_m2 = in->frontal_area_m2;
  q.air_density_kg_m3 = in->air_density_kg_m3;
  q.coastdown_a_n = in->coastdown_a_n;
  q.coastdown_b_n_per_m_s = in->coastdown_b_n_per_m_s;
  q.coastdown_c_n_per_m2_s2 = in->coastdown_c_n_per_m2_s2;
  q.gravity_m_s2 = in->gravity_m_s2;
  q.contact_length_m = in->contact_length_m;
  q.centroid_height_m = in->centroid_height_m;
  q.centroid_offset_m = in->centroid_offset_m;

  char why[200] = "";
  int ret = tb_veh_params_validate(&q, why, sizeof why);
  if (ret != TB_OK) {
    if (msg && len)
      snprintf(msg, len, "vehicle_params.%s", why);
    return ret;
  }
  memcpy(p, &q, sizeof q); /* padding included */
  *left_share = in->left_share;
  return TB_OK;
}

void tb_wire_profile_to_dds(const struct tb_veh_profile *p, const char *profile_id,
                            tb_SlopeSegment *buf, tb_SlopeProfile *out)
{
  memset(out, 0, sizeof *out);
  copy_id(out->profile_id, sizeof out->profile_id, profile_id);
  for (size_t i = 0; i < p->n; i++)
    buf[i] = (tb_SlopeSegment){.length_m = p->seg[i].length_m, .grade_rad = p->seg[i].grade_rad};
  out->segments._buffer = buf;
  out->segments._length = out->segments._maximum = (uint32_t)p->n;
  out->segments._release = false;
}

int tb_wire_profile_from_dds(const tb_SlopeProfile *in, double contact_length_m,
                             struct tb_veh_profile *p, char *msg, size_t len)
{
  if (!in || !p)
    return TB_EINVAL;
  size_t n = in->segments._length;
  if (n < 1 || n > TB_VEH_MAX_SEGMENTS || !in->segments._buffer) {
    if (msg && len)
      snprintf(msg, len, "slope_profile.segments: %zu segments (allowed 1..%d)", n,
               TB_VEH_MAX_SEGMENTS);
    return TB_ERANGE;
  }
  /* Copy through the library's own segment type; the layouts need not match. */
  static _Thread_local struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS];
  for (size_t i = 0; i < n; i++)
    seg[i] = (struct tb_veh_segment){.length_m = in->segments._buffer[i].length_m,
                                     .grade_rad = in->segments._buffer[i].grade_rad};
  char why[200] = "";
  int ret = tb_veh_profile_init(p, seg, n, why, sizeof why);
  if (ret == TB_OK && contact_length_m > 0.0)
    ret = tb_veh_profile_check(p, contact_length_m, why, sizeof why);
  if (ret != TB_OK && msg && len)
    snprintf(msg, len, "slope_profile.%s", why);
  return ret;
}

int tb_wire_id_check(const char *id, char *msg, size_t len)
{
  size_t n = id ? strlen(id) : 0;
  const char *bad = NULL;
  if (n == 0)
    bad = "is empty";
  else if (n > 32)
    bad = "is longer than 32 characters";
  for (size_t i = 0; !bad && i < n; i++)
    if (id[i] <= ' ' || id[i] > '~')
      bad = "has a space or a non-printable character";
  if (bad && msg && len)
    snprintf(msg, len, "id '%s' %s", id ? id : "", bad);
  return bad ? TB_ERANGE : TB_OK;
}

void tb_wire_sample_to_dds(const struct tb_stc_sample *s, const struct tb_wire_cycle_timing *tm,
                           tb_StationSample *out)
{
  *out = (tb_StationSample){.seq = s->seq,
                            .t_mono_ns = tm->t_mono_ns,
                            .t_real_ns = tm->t_real_ns,
                            .torque_meas_nm = s->torque_meas_nm,
                            .speed_meas_rad_s = s->speed_meas_rad_s,
                            .target_speed_rad_s = s->target_speed_rad_s,
                            .target_accel_rad_s2 = s->target_accel_rad_s2,
                            .torque_cmd_nm = s->torque_cmd_nm,
                            .dob_estimate_nm = s->dob_estimate_nm,
                            .distance_m = s->distance_m,
                            .grade_rad = s->grade_rad,
                            .inclination_rad = s->inclination_rad,
                            .road_torque_nm = s->road_torque_nm,
                            .cycle_time_ns = tm->cycle_time_ns,
                            .wakeup_latency_ns = tm->wakeup_latency_ns};
}

void tb_wire_sample_from_dds(const tb_StationSample *in, struct tb_stc_sample *s,
                             struct tb_wire_cycle_timing *tm)
{
  *s = (struct tb_stc_sample){.seq = in->seq,
                              .torque_meas_nm = in->torque_meas_nm,
                              .speed_meas_rad_s = in->speed_meas_rad_s,
                              .target_speed_rad_s = in->target_speed_rad_s,
                              .target_accel_rad_s2 = in->target_accel_rad_s2,
                              .torque_cmd_nm = in->torque_cmd_nm,
                              .dob_estimate_nm = in->dob_estimate_nm,
                              .distance_m = in->distance_m,
                              .grade_rad = in->grade_rad,
                              .inclination_rad = in->inclination_rad,
                              .road_torque_nm = in->road_torque_nm};
  if (tm)
    *tm = (struct tb_wire_cycle_timing){.t_mono_ns = in->t_mono_ns,
                                        .t_real_ns = in->t_real_ns,
                                        .cycle_time_ns = in->cycle_time_ns,
                                        .wakeup_latency_ns = in->wakeup_latency_ns};
}

/* The IDL bound of StationSampleBatch.samples. */
#define BATCH_MAX 128u

void tb_wire_batch_init(tb_StationSampleBatch *b, tb_Side side, tb_StationSample *buf, uint32_t cap)
{
  memset(b, 0, sizeof *b);
  b->side = side;
  b->samples._buffer = buf;
  b->samples._maximum = cap < BATCH_MAX ? cap : BATCH_MAX;
  b->samples._length = 0;
  b->samples._release = false;
}

bool tb_wire_batch_continues(const tb_StationSampleBatch *b, const char *run_id, uint64_t seq)
{
  return b->samples._length == 0 || (strcmp(b->run_id, run_id) == 0 && seq != 0);
}

bool tb_wire_batch_full(const tb_StationSampleBatch *b)
{
  return b->samples._length >= b->samples._maximum;
}

int tb_wire_batch_add(tb_StationSampleBatch *b, const char *run_id, const struct tb_stc_sample *s,
                      const struct tb_wire_cycle_timing *tm)
{
  if (tb_wire_batch_full(b))
    return TB_ENOSPC;
  if (!tb_wire_batch_continues(b, run_id, s->seq))
    return TB_ESTATE;
  if (b->samples._length == 0)
    copy_id(b->run_id, sizeof b->run_id, run_id);
  tb_wire_sample_to_dds(s, tm, &b->samples._buffer[b->samples._length++]);
  return TB_OK;
}

/* Text cut to cap - 1 bytes (the IDL bound), always terminated. */
static void copy_cut(char *dst, size_t cap, const char *src)
{
  size_t n = strnlen(src, cap - 1);
  memcpy(dst, src, n);
  dst[n] = '\0';
}

static int32_t clamp_i32(int64_t v)
{
  return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}

int tb_wire_status_to_dds(const struct tb_wire_status *in, tb_Alarm *alarms, uint32_t cap,
                          tb_StationStatus *out)
{
  if (!in || !out || (cap > 0 && !alarms))
    return TB_EINVAL;
  const struct tb_can_stats *can = &in->can;
  *out = (tb_StationStatus){.side = in->side,
                            .state = (tb_StationState)in->state,
                            .mode = (tb_StationMode)in->mode,
                            .command_seq = in->command_seq,
                            .control_rate_hz = in->control_rate_hz,
                            .cycles = in->cycles,
                            .overruns = in->overruns,
                            .wakeup_latency_p99_ns = clamp_i32(in->latency_p99_ns),
                            .wakeup_latency_max_ns = clamp_i32(in->latency_max_ns),
                            .cycle_time_max_ns = in->cycle_time_max_ns,
                            .samples_published = in->samples_published,
                            .ring_overflows = in->ring_overflows,
                            .can_rx_frames = can->rx_frames,
                            .can_tx_frames = can->tx_frames,
                            .can_errors = can->error_frames,
                            .can_drops = can->tx_dropped + can->rx_overflow_drops + can->rx_lost,
                            .can_bus_load = can->bus_load,
                            .can_bus_off = can->bus_off,
                            .lockstep_paced = in->lockstep_paced,
                            .lockstep_held = in->lockstep_held,
                            .lockstep_cycle = in->lockstep_cycle,
                            .run_samples = in->run_samples};
  copy_id(out->run_id, sizeof out->run_id, in->run_id);
  copy_cut(out->message, sizeof out->message, in->message);
  if (cap > TB_WIRE_STATUS_ALARMS_MAX)
    cap = TB_WIRE_STATUS_ALARMS_MAX;
  uint32_t n = 0;
  bool lost = false;
  /* A refused set point (the station stays READY), or refused parameters (it stays IDLE). */
  int64_t reject_ns = !in->message[0]           ? 0
                      : in->setpoint_rejected   ? in->now_real_ns
                      : in->state == TB_ST_IDLE ? in->reject_t_real_ns
                                                : 0;
  if (reject_ns) {
    if (n < cap) {
      alarms[n] = (tb_Alarm){
          .code = tb_ALARM_PARAM_REJECTED, .severity = tb_SEV_WARN, .t_real_ns = reject_ns};
      copy_cut(alarms[n].text, sizeof alarms[n].text, in->message);
      n++;
    } else {
      lost = true;
    }
  }
  for (int a = 1; a < TB_ALARM_COUNT; a++) {
    if (in->alarm_action[a] <= TB_SAFETY_NONE)
      continue;
    if (n == cap) {
      lost = true;
      break;
    }
    alarms[n] = (tb_Alarm){.code = (tb_AlarmCode)a,
                           .severity = (tb_Severity)in->alarm_action[a],
                           .t_real_ns = in->alarm_t_real_ns[a]};
    snprintf(alarms[n].text, sizeof alarms[n].text, "%s",
             tb_safety_alarm_name((enum tb_safety_alarm)a));
    n++;
  }
  out->alarms._buffer = alarms;
  out->alarms._length = out->alarms._maximum = n;
  out->alarms._release = false;
  return lost ? TB_ENOSPC : TB_OK;
}
