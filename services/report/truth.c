/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: the truthful figures from the simulator's truth (simulator_truth) of a run. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"
#include "tb/svc.h"
#include "tb/vehicle.h"

/* Truth rows received this long before the run's first and after its last sample are read;
 * the alignment below picks the run's rows among them (wall time only bounds the search). */
#define TRUTH_MARGIN_NS 3000000000LL

int rep_truth_load(tb_store *st, struct rep_run *r, char *err, size_t len)
{
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (int k = 0; k < 2; k++) {
    const struct tb_store_series *s = &r->side[k];
    if (s->n == 0)
      continue;
    lo = s->t_real_ns[0] < lo ? s->t_real_ns[0] : lo;
    hi = s->t_real_ns[s->n - 1] > hi ? s->t_real_ns[s->n - 1] : hi;
  }
  if (lo > hi)
    return 0;
  char why[256] = "";
  if (tb_store_read_truth(st, lo - TRUTH_MARGIN_NS, hi + TRUTH_MARGIN_NS, &r->truth, why,
                          sizeof why) != TB_OK)
    return tb_svc_fail(err, len, -1, "%s", why[0] ? why : "reading the simulator's truth");
  if (r->truth.n > 0 && tb_store_run_json(st, r->run_id, &r->params_json, &r->profile_json,
                                          &r->ended_realtime_ns) != TB_OK)
    return tb_svc_fail(err, len, -1, "reading the run's parameters for the truth");
  return 0;
}

void rep_truth_free(struct rep_run *r)
{
  tb_store_truth_free(&r->truth);
  free(r->params_json);
  free(r->profile_json);
  r->params_json = r->profile_json = NULL;
}

/* ---- the run's truth rows: which simulator step was the run's cycle 0 ------------------- */

/* Index of seq in a series ordered by seq, or -1. */
static long find_seq(const struct tb_store_series *s, uint64_t seq)
{
  if (s->n == 0 || seq < s->seq[0] || seq > s->seq[s->n - 1])
    return -1;
  size_t guess = (size_t)(seq - s->seq[0]);
  if (guess < s->n && s->seq[guess] == seq)
    return (long)guess;
  size_t a = 0, b = s->n;
  while (a < b) {
    size_t m = a + (b - a) / 2;
    if (s->seq[m] < seq)
      a = m + 1;
    else
      b = m;
  }
  return a < s->n && s->seq[a] == seq ? (long)a : -1;
}

/* Mean square of true minus measured sprocket speed over the rows (every stride-th) that
 * fall in the run if the run's seq 0 was simulator step c0; *m: rows compared. */
static double align_cost(const struct rep_run *r, int64_t c0, size_t stride, size_t *m)
{
  const struct tb_store_truth *t = &r->truth;
  double e2 = 0.0;
  *m = 0;
  for (size_t i = 0; i < t->n; i += stride) {
    int64_t seq = (int64_t)t->steps[i] - c0;
    if (seq < 0)
      continue;
    for (int k = 0; k < 2; k++) {
      long j = find_seq(&r->side[k], (uint64_t)seq);
      if (j < 0)
        continue;
      double d = t->speed_rad_s[k][i] - r->side[k].speed_meas_rad_s[j];
      e2 += d * d;
      (*m)++;
    }
  }
  return *m ? e2 / (double)*m : INFINITY;
}

/* The simulator counts the periods it steps, a station the cycles of its run from 0; both
 * step once per SYNC. The offset between the two is where the true speed matches the
 * encoder's best: first on a grid of the truth's spacing over every tenth row, then step by
 * step around it. The measured speed only places the run in time; the figures below use the
 * truth alone. Needs most of the run's cycles covered (so a partial overlap cannot win). */
static bool align(const struct rep_run *r, struct rep_truth *x)
{
  const struct tb_store_truth *t = &r->truth;
  if (t->n < 10)
    return false;
  int64_t spacing = (int64_t)(t->steps[t->n - 1] - t->steps[0]) / (int64_t)(t->n - 1);
  if (spacing < 1)
    spacing = 1;
  uint64_t n_seq = 0;
  for (int k = 0; k < 2; k++)
    if (r->side[k].n)
      n_seq += r->side[k].seq[r->side[k].n - 1] + 1;
  const double need = 0.8 * (double)n_seq / (double)spacing; /* rows × sides, about */
  int64_t lo = (int64_t)t->steps[0] - (int64_t)r->veh.seq[r->veh.n - 1];
  int64_t hi = (int64_t)t->steps[t->n - 1];
  double best = INFINITY;
  int64_t best_c0 = 0;
  size_t m;
  for (int64_t c0 = lo < 0 ? 0 : lo; c0 <= hi; c0 += spacing) {
    double c = align_cost(r, c0, 10, &m);
    if ((double)m * 10.0 >= need && c < best) {
      best = c;
      best_c0 = c0;
    }
  }
  if (!isfinite(best))
    return false;
  int64_t c_lo = best_c0 - 2 * spacing;
  for (int64_t c0 = c_lo < 0 ? 0 : c_lo; c0 <= best_c0 + 2 * spacing; c0++) {
    double c = align_cost(r, c0, 1, &m);
    if ((double)m >= need && c < best) {
      best = c;
      best_c0 = c0;
    }
  }
  x->c0_steps = best_c0;
  x->align_rms_rad_s = sqrt(best);
  return true;
}

/* ---- parameters and profile of the run ------------------------------------------------- */

static double jget(json_t *o, const char *key, double dflt)
{
  json_t *v = json_object_get(o, key);
  return json_is_number(v) ? json_number_value(v) : dflt;
}

static int parse_params(const char *params, const char *profile, struct tb_veh_params *p,
                        struct tb_veh_profile *prof, char *why, size_t len)
{
  json_error_t je;
  json_t *o = params ? json_loads(params, 0, &je) : NULL;
  if (!json_is_object(o)) {
    json_decref(o);
    snprintf(why, len, "the run has no vehicle parameters");
    return -1;
  }
  tb_veh_params_default(p);
  p->mass_kg = jget(o, "mass_kg", p->mass_kg);
  p->sprocket_radius_m = jget(o, "sprocket_radius_m", p->sprocket_radius_m);
  p->equivalent_inertia_kgm2 = jget(o, "equivalent_inertia_kgm2", p->equivalent_inertia_kgm2);
  p->slip_ratio = jget(o, "slip_ratio", p->slip_ratio);
  p->road_load_model = (enum tb_veh_road_model)(int)jget(o, "road_load_model", 0);
  p->rolling_resistance_coeff = jget(o, "rolling_resistance_coeff", 0);
  p->drag_coefficient = jget(o, "drag_coefficient", 0);
  p->frontal_area_m2 = jget(o, "frontal_area_m2", 0);
  p->air_density_kg_m3 = jget(o, "air_density_kg_m3", p->air_density_kg_m3);
  p->coastdown_a_n = jget(o, "coastdown_a_n", 0);
  p->coastdown_b_n_per_m_s = jget(o, "coastdown_b_n_per_m_s", 0);
  p->coastdown_c_n_per_m2_s2 = jget(o, "coastdown_c_n_per_m2_s2", 0);
  p->gravity_m_s2 = jget(o, "gravity_m_s2", p->gravity_m_s2);
  p->contact_length_m = jget(o, "contact_length_m", 0);
  p->centroid_height_m = jget(o, "centroid_height_m", 0);
  p->centroid_offset_m = jget(o, "centroid_offset_m", 0);
  json_decref(o);
  if (tb_veh_params_validate(p, why, len) != TB_OK)
    return -1;
  static struct tb_veh_segment seg[TB_VEH_MAX_SEGMENTS];
  size_t n = 0;
  json_t *a = profile ? json_loads(profile, 0, &je) : NULL;
  size_t i;
  json_t *e;
  json_array_foreach(a, i, e)
  {
    if (n < TB_VEH_MAX_SEGMENTS && json_array_size(e) == 2) {
      seg[n].length_m = json_number_value(json_array_get(e, 0));
      seg[n].grade_rad = json_number_value(json_array_get(e, 1));
      n++;
    }
  }
  json_decref(a);
  if (n == 0) { /* no profile recorded: a flat road */
    seg[0] = (struct tb_veh_segment){.length_m = 1e6, .grade_rad = 0.0};
    n = 1;
  }
  return tb_veh_profile_init(prof, seg, n, why, len) == TB_OK ? 0 : -1;
}

/* ---- the figures ------------------------------------------------------------------------ */

/* The true state of the run at its truth rows: station time, mean sprocket speed, summed
 * driving and shaft torques (means over the interval ending at the row), distance. */
struct row {
  double t_s, w_rad_s, drive_nm, shaft_nm, s_m, road_nm;
};

static double interp_w(const struct row *rw, size_t n, double t)
{
  if (t <= rw[0].t_s)
    return rw[0].w_rad_s;
  for (size_t i = 1; i < n; i++)
    if (rw[i].t_s >= t)
      return rw[i - 1].w_rad_s + (rw[i].w_rad_s - rw[i - 1].w_rad_s) * (t - rw[i - 1].t_s) /
                                     (rw[i].t_s - rw[i - 1].t_s);
  return rw[n - 1].w_rad_s;
}

void rep_truth_analyze(const struct rep_opts *o, const struct rep_run *r, struct rep_results *res)
{
  struct rep_truth *x = &res->truth;
  memset(x, 0, sizeof *x);
  x->rows = r->truth.n;
  if (r->truth.n == 0) {
    snprintf(x->reason, sizeof x->reason,
             "no simulator truth recorded (a real bench, or a recording without tb-benchsim)");
    return;
  }
  double rate = r->side[0].n ? r->side[0].rate_hz : r->side[1].rate_hz;
  if (!(rate > 0)) {
    snprintf(x->reason, sizeof x->reason, "no control rate for the run's time axis");
    return;
  }
  if (!align(r, x)) {
    snprintf(x->reason, sizeof x->reason, "the truth rows do not cover the run");
    return;
  }
  static struct tb_veh_params p;
  static struct tb_veh_profile prof;
  if (parse_params(r->params_json, r->profile_json, &p, &prof, x->reason, sizeof x->reason) < 0)
    return;
  if (!isnan(o->inertia_kgm2))
    p.equivalent_inertia_kgm2 = o->inertia_kgm2;

  /* The run's rows, from its cycle 0 to its end: the first cycle the stations ran after the
   * STOP was issued (in lock-step exactly the first cycle of the stop's grant), or the last
   * recorded one. After it the stations ramp the bench down whatever the vehicle does. */
  const struct tb_store_truth *t = &r->truth;
  double t_end = (double)r->veh.seq[r->veh.n - 1] / rate;
  const struct tb_store_series *s0 = r->side[0].n ? &r->side[0] : &r->side[1];
  for (size_t i = 0; r->ended_realtime_ns > 0 && i < s0->n; i++)
    if (s0->t_real_ns[i] > r->ended_realtime_ns) {
      t_end = s0->t_s[i];
      break;
    }
  x->t_end_s = t_end;
  struct row *rw = calloc(t->n, sizeof *rw);
  if (!rw) {
    snprintf(x->reason, sizeof x->reason, "out of memory");
    return;
  }
  size_t n = 0;
  const double v_per_w = p.sprocket_radius_m * (1.0 - p.slip_ratio);
  const struct tb_veh_contact contact = {p.contact_length_m, p.centroid_height_m,
                                         p.centroid_offset_m};
  size_t hint = 0;
  for (size_t i = 0; i < t->n; i++) {
    double ts = ((double)t->steps[i] - (double)x->c0_steps) / rate;
    if (ts < 0.0 || ts > t_end + 1e-9)
      continue;
    struct row *q = &rw[n];
    q->t_s = ts;
    int ns = r->n_sides == 2 ? 2 : 1;
    int k0 = r->n_sides == 2 || r->side[0].n ? 0 : 1;
    for (int k = k0; k < k0 + ns; k++) {
      q->w_rad_s += t->speed_rad_s[k][i] / ns;
      q->drive_nm += t->vehicle_torque_nm[k][i];
      q->shaft_nm += t->shaft_torque_nm[k][i];
    }
    /* The true distance, integrated from the run's start (the stations' roads start at 0). */
    q->s_m = n ? rw[n - 1].s_m +
                     0.5 * (rw[n - 1].w_rad_s + q->w_rad_s) * v_per_w * (q->t_s - rw[n - 1].t_s)
               : 0.0;
    struct tb_veh_pose pose;
    tb_veh_profile_pose(&prof, &contact, q->s_m, &hint, &pose);
    struct tb_veh_road_load rl;
    tb_veh_road_load(&p, pose.gamma_rad, q->w_rad_s * v_per_w, &rl);
    q->road_nm = rl.total_nm;
    n++;
  }
  if (n < 10) {
    snprintf(x->reason, sizeof x->reason, "only %zu truth rows in the run", n);
    goto out;
  }

  /* Load error over the paper's window: the true driving torque at the sprockets against
   * J_e·α_true + T_road(true state), α_true = Δω/Δt of the true speed. Each row's torque is
   * the mean over the interval that ends at it, so the rows whose interval lies in the
   * window give the window's mean; the road torque is taken at both ends of that interval. */
  struct tb_an_window w = {1.0, t_end};
  snprintf(x->window_name, sizeof x->window_name, "the run after its first second");
  if (res->state[REP_LOAD_TEST] == REP_DONE) {
    w = res->load_w;
    snprintf(x->window_name, sizeof x->window_name, "the load test's window");
  }
  double sum_drive = 0, sum_shaft = 0, sum_road = 0, w_drive = 0, w_road = 0;
  size_t m = 0;
  for (size_t i = 1; i < n; i++) {
    if (rw[i - 1].t_s < w.t0_s - 1e-9 || rw[i].t_s > w.t1_s + 1e-9)
      continue;
    double dt = rw[i].t_s - rw[i - 1].t_s, wm = 0.5 * (rw[i].w_rad_s + rw[i - 1].w_rad_s);
    double road = 0.5 * (rw[i].road_nm + rw[i - 1].road_nm);
    sum_drive += rw[i].drive_nm;
    sum_shaft += rw[i].shaft_nm;
    sum_road += road;
    w_drive += rw[i].drive_nm * wm * dt;
    w_road += road * wm * dt;
    m++;
  }
  if (m < 2) {
    snprintf(x->reason, sizeof x->reason, "fewer than 2 truth rows in %.3f .. %.3f s", w.t0_s,
             w.t1_s);
    goto out;
  }
  x->window = w;
  x->alpha_rad_s2 = (interp_w(rw, n, w.t1_s) - interp_w(rw, n, w.t0_s)) / (w.t1_s - w.t0_s);
  x->inertia_kgm2 = p.equivalent_inertia_kgm2;
  x->drive_nm = sum_drive / (double)m;
  x->shaft_nm = sum_shaft / (double)m;
  x->road_nm = sum_road / (double)m;
  x->theoretical_nm = x->inertia_kgm2 * x->alpha_rad_s2 + x->road_nm;
  x->load_deviation = (x->drive_nm - x->theoretical_nm) / fabs(x->theoretical_nm);
  /* The same balance as work: what the vehicle put in against the kinetic energy of J_e and
   * the road's work over the window (the energy test of the sprocket's inertia). */
  double w0 = interp_w(rw, n, w.t0_s), w1 = interp_w(rw, n, w.t1_s);
  x->work_drive_j = w_drive;
  x->work_road_j = 0.5 * x->inertia_kgm2 * (w1 * w1 - w0 * w0) + w_road;
  x->energy_deviation = w_drive != 0.0 ? (w_drive - x->work_road_j) / fabs(w_drive) : NAN;

  /* The reference vehicle: eq. 6 with the run's parameters, driven by the true driving
   * torque from the true speed at the run's start, never told the bench's state. */
  struct tb_veh_model vm;
  char why[160] = "";
  if (tb_veh_model_init(&vm, &p, &prof, 1.0, 0.0, rw[0].w_rad_s, why, sizeof why) != TB_OK) {
    snprintf(x->reason, sizeof x->reason, "reference vehicle: %.120s", why);
    goto out;
  }
  double e2 = 0, sw = 0, emax = 0, t_restart = 0.0;
  size_t ne = 0;
  for (size_t i = 1; i < n; i++) {
    double dt = rw[i].t_s - rw[i - 1].t_s;
    /* Every horizon the reference starts again from the true speed and distance: driven
     * open-loop (the driver's torque as a function of time, not of the reference's speed), a
     * vehicle holding its speed on a grade drifts without bound from any tiny difference. */
    if (rw[i - 1].t_s - t_restart >= o->truth_horizon_s - 1e-9) {
      t_restart = rw[i - 1].t_s;
      if (tb_veh_model_reset(&vm, rw[i - 1].s_m, rw[i - 1].w_rad_s) != TB_OK)
        break;
    }
    struct tb_veh_out vo;
    if (dt <= 0.0 || tb_veh_model_step(&vm, dt, rw[i].drive_nm, &vo) != TB_OK)
      break;
    if (rw[i].t_s < o->truth_skip_s)
      continue; /* the run's start: the stations take the bench over */
    double e = rw[i].w_rad_s - vo.omega_rad_s;
    e2 += e * e;
    sw += fabs(rw[i].w_rad_s);
    emax = fmax(emax, fabs(e));
    ne++;
  }
  tb_veh_model_fini(&vm);
  if (ne == 0 || sw == 0.0) {
    snprintf(x->reason, sizeof x->reason, "the vehicle did not move in the run");
    goto out;
  }
  x->speed_rms_rad_s = sqrt(e2 / (double)ne);
  x->speed_mean_rad_s = sw / (double)ne;
  x->speed_max_rad_s = emax;
  x->speed_error_rms = x->speed_rms_rad_s / x->speed_mean_rad_s;
  x->evaluated = true;
  x->pass = fabs(x->load_deviation) <= o->max_truth_load_dev &&
            x->speed_error_rms <= o->max_truth_speed_dev;
out:
  free(rw);
}
