/* SPDX-License-Identifier: Apache-2.0 */
/* tb-report: PNG plots through gnuplot (data and script files in the output folder). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "report.h"
#include "tb/svc.h"

extern char **environ;

#define MAX_ROWS 20000 /* rows per plot; longer runs are decimated evenly */

/* Runs gnuplot with args; quiet sends its output to /dev/null. Returns its exit status,
 * or -1 when it could not be started. */
static int gnuplot(char *const args[], bool quiet)
{
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (quiet) {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid;
  int rc = posix_spawnp(&pid, "gnuplot", &fa, NULL, args, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    return -1;
  int st;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR)
      return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The range of up to four series (b..d may be NULL) times scale, or of a − b with diff. */
struct range {
  double lo, hi;
};

static struct range range_of(const double *a, const double *b, const double *c, const double *d,
                             size_t n, double scale, bool diff)
{
  struct range r = {INFINITY, -INFINITY};
  for (size_t i = 0; i < n; i++) {
    double x[4] = {diff ? a[i] - b[i] : a[i], b && !diff ? b[i] : NAN, c ? c[i] : NAN,
                   d ? d[i] : NAN};
    for (int k = 0; k < 4; k++)
      if (!isnan(x[k])) {
        r.lo = fmin(r.lo, x[k] * scale);
        r.hi = fmax(r.hi, x[k] * scale);
      }
  }
  return r;
}

/* Autoscale, or a fixed range around the value when the data is flat (gnuplot would warn
 * about an empty range and draw the line on the border). */
static void yrange(FILE *f, struct range r)
{
  if (r.hi > r.lo + 1e-9 * fmax(fabs(r.lo), fabs(r.hi)))
    fprintf(f, "set autoscale y\n");
  else {
    double pad = fmax(1.0, 0.1 * fabs(r.lo));
    fprintf(f, "set yrange [%.10g:%.10g]\n", r.lo - pad, r.hi + pad);
  }
}

int rep_plot(const char *dir, const struct rep_run *r, const struct rep_results *res, char *err,
             size_t len)
{
  if (strchr(dir, '\'') || strchr(dir, '\n'))
    return tb_svc_fail(err, len, -1,
                       "--out %s: quotes and newlines are not allowed in the folder name", dir);
  if (mkdir(dir, 0777) < 0 && errno != EEXIST)
    return tb_svc_fail(err, len, -1, "--out %s: %s", dir, strerror(errno));
  char data[4096], hist[4096], script[4096];
  snprintf(data, sizeof data, "%s/report-data.tsv", dir);
  snprintf(hist, sizeof hist, "%s/report-hist.tsv", dir);
  snprintf(script, sizeof script, "%s/report.gp", dir);

  /* the run id goes into quoted gnuplot strings */
  char id[sizeof r->run_id];
  snprintf(id, sizeof id, "%s", r->run_id);
  for (char *p = id; *p; p++)
    if (*p == '\'' || *p == '\\' || (unsigned char)*p < 0x20)
      *p = '_';
  const struct tb_store_series *v = &r->veh;
  const bool kmh = isfinite(res->kmh_per_rad_s);
  const double k = kmh ? res->kmh_per_rad_s : 1.0;
  const char *unit = kmh ? "km/h" : "rad/s";
  FILE *f = fopen(data, "w");
  if (!f)
    return tb_svc_fail(err, len, -1, "%s: %s", data, strerror(errno));
  fprintf(f,
          "# t_s\ttarget_%s\tmeasured_%s\terror_%s\ttorque_sum_nm\troad_sum_nm\ttorque_left_nm"
          "\ttorque_right_nm\tdistance_m\tgrade_deg\tinclination_deg\n",
          unit, unit, unit);
  size_t stride = v->n / MAX_ROWS + 1;
  const double deg = 180.0 / M_PI;
  for (size_t i = 0; i < v->n; i += stride)
    fprintf(f, "%.6f\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\n", v->t_s[i],
            v->target_speed_rad_s[i] * k, v->speed_meas_rad_s[i] * k,
            (v->target_speed_rad_s[i] - v->speed_meas_rad_s[i]) * k, v->torque_meas_nm[i],
            v->road_torque_nm[i], r->veh_torque_side[0][i], r->veh_torque_side[1][i],
            v->distance_m[i], v->grade_rad[i] * deg, v->inclination_rad[i] * deg);
  if (fclose(f) != 0)
    return tb_svc_fail(err, len, -1, "%s: write failed", data);

  bool have_hist =
      res->cont.events > res->cont.unresolved + res->cont.superseded + res->cont.truncated;
  if (have_hist) {
    if (!(f = fopen(hist, "w")))
      return tb_svc_fail(err, len, -1, "%s: %s", hist, strerror(errno));
    fprintf(f, "# bin_start_ms\tcount\n");
    for (int b = 0; b < REP_HIST_BINS; b++)
      fprintf(f, "%g\t%u\n", (b + 0.5) * res->hist_bin_s * 1e3, res->hist[b]);
    if (fclose(f) != 0)
      return tb_svc_fail(err, len, -1, "%s: write failed", hist);
  }

  /* over distance, or over time when the run covers none (a flat x range is no plot) */
  const bool moved = v->distance_m[v->n - 1] > v->distance_m[0];
  /* pngcairo where this gnuplot has it (gnuplot-nox may not), else the libgd png */
  char *probe[] = {"gnuplot", "-e", "set terminal pngcairo", NULL};
  const char *term = gnuplot(probe, true) == 0 ? "pngcairo size 1200,700" : "png size 1200,700";
  if (!(f = fopen(script, "w")))
    return tb_svc_fail(err, len, -1, "%s: %s", script, strerror(errno));
  fprintf(f,
          "# tb-report plots of run %s (generated; run: gnuplot report.gp)\n"
          "set terminal %s\n"
          "set grid\n"
          "set key outside right top\n"
          "set offsets graph 0, graph 0, graph 0.05, graph 0.05\n"
          "data = '%s'\n",
          id, term, data);
  /* each plot: a y range of its own, fixed around the value where the data is flat */
  struct range r_speed =
      range_of(v->target_speed_rad_s, v->speed_meas_rad_s, NULL, NULL, v->n, k, false);
  fprintf(f, "set output '%s/speed.png'\nset title 'Run %s: target and measured speed'\n", dir, id);
  fprintf(f, "set xlabel 'time (s)'\nset ylabel 'speed (%s)'\n", unit);
  yrange(f, r_speed);
  fprintf(f, "plot data using 1:2 with lines title 'target', data using 1:3 with lines title "
             "'measured'\n");
  struct range r_tq = range_of(v->torque_meas_nm, v->road_torque_nm, r->veh_torque_side[0],
                               r->veh_torque_side[1], v->n, 1.0, false);
  fprintf(f, "set output '%s/torque.png'\nset title 'Run %s: torques at the sprockets'\n", dir, id);
  fprintf(f, "set ylabel 'torque (N m)'\n");
  yrange(f, r_tq);
  fprintf(f, "plot data using 1:5 with lines title 'measured (sum)', data using 1:6 with lines "
             "title 'road resistance (sum)', data using 1:7 with lines title 'measured left', "
             "data using 1:8 with lines title 'measured right'\n");
  struct range r_err =
      range_of(v->target_speed_rad_s, v->speed_meas_rad_s, NULL, NULL, v->n, k, true);
  fprintf(f,
          "set output '%s/tracking_error.png'\n"
          "set title 'Run %s: speed tracking error (target - measured)'\n",
          dir, id);
  fprintf(f, "set ylabel 'error (%s)'\n", unit);
  yrange(f, r_err);
  fprintf(f, "plot data using 1:4 with lines title 'error'\n");
  struct range r_ang = range_of(v->grade_rad, v->inclination_rad, NULL, NULL, v->n, deg, false);
  fprintf(f,
          "set output '%s/grade.png'\n"
          "set title 'Run %s: grade and body inclination over %s'\n"
          "set xlabel '%s'\nset ylabel 'angle (deg)'\n",
          dir, id, moved ? "distance" : "time (the run covers no distance)",
          moved ? "distance (m)" : "time (s)");
  yrange(f, r_ang);
  fprintf(f,
          "plot data using %d:10 with lines title 'grade', data using %d:11 with lines title "
          "'inclination'\n",
          moved ? 9 : 1, moved ? 9 : 1);
  fprintf(f, "set autoscale y\nset xlabel 'response time (ms), last bin: and above'\n");
  if (have_hist)
    fprintf(f,
            "set output '%s/response_hist.png'\n"
            "set title 'Run %s: continuous response time (%zu events)'\n"
            "set ylabel 'events'\n"
            "set style fill solid 0.5\nset boxwidth %g\n"
            "plot '%s' using 1:2 with boxes title 'events'\n",
            dir, id,
            res->cont.events - res->cont.unresolved - res->cont.superseded - res->cont.truncated,
            res->hist_bin_s * 1e3, hist);
  if (fclose(f) != 0)
    return tb_svc_fail(err, len, -1, "%s: write failed", script);
  char *run_args[] = {"gnuplot", script, NULL};
  int st = gnuplot(run_args, false);
  if (st < 0)
    return tb_svc_fail(err, len, -1, "cannot run gnuplot (install gnuplot-nox)");
  if (st != 0)
    return tb_svc_fail(err, len, -1, "gnuplot %s: exit status %d", script, st);
  return 0;
}
