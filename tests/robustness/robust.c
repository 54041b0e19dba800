/* SPDX-License-Identifier: Apache-2.0 */
/* tb_robust: one case of the robustness matrix (tests/robustness/matrix.yaml) run on short
 * lock-step variants of the paper scenarios, in one process: both stations' cycles
 * (tb_stc_cycle: CANopen master, safety, vehicle model, loop) and the bench simulator's core
 * (tb_bsim: the plant behind its CANopen drive and sensor nodes) on an in-memory bus, in
 * lock-step. Prints each scenario's figures against the matrix's goals and judges them. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/analysis.h"
#include "tb/bsim.h"
#include "tb/config.h"
#include "tb/plant_bench.h"
#include "tb/scenario.h"
#include "tb/station_cycle.h"
#include "tb/station_file.h"

#define PROG        "tb_robust"
#define MAX_CASES   32
#define MAX_SCN     8
#define NAME_MAX_   64
#define STATION_MAX 1024

struct goals {
  double skip_s, speed_rms_pct, limit_share_pct, chatter_nm;
};

struct mcase {
  char name[NAME_MAX_];
  char station[STATION_MAX]; /* bench-file station keys, flow YAML */
  char expect_fail[256];     /* "" or why the case is known to fail (not judged) */
  bool has_known;            /* known: the figures it is known to reach short of the goals */
  struct goals known;        /* (skip_s unused): a case worse than these fails */
  char known_why[256];
};

struct mscn {
  char name[NAME_MAX_];
  char file[820]; /* resolved */
  double duration_s;
};

struct matrix {
  struct goals goals;
  size_t n_cases, n_scn;
  struct mcase cases[MAX_CASES];
  struct mscn scn[MAX_SCN];
};

/* One scenario's figures, the worse side of the two. */
struct figures {
  double speed_rms_pct, limit_share_pct, chatter_nm, cmd_rms_nm, cmd_mean_nm;
  uint32_t alarms; /* every alarm raised on either side */
  bool stayed_running;
  double mean_speed_rad_s;
};

static int load_matrix(const char *path, struct matrix *m)
{
  tb_cfg_doc *doc = NULL;
  int ret = tb_cfg_load_file(&doc, path);
  if (ret < 0)
    goto fail;
  const tb_cfg_node *root = tb_cfg_root(doc), *g = NULL, *seq = NULL;
  static const char *const keys[] = {"goals", "scenarios", "cases", NULL};
  static const char *const gkeys[] = {"skip_s", "speed_rms_pct", "limit_share_pct", "chatter_nm",
                                      NULL};
  if ((ret = tb_cfg_check_keys(doc, root, keys)) < 0 ||
      (ret = tb_cfg_get_map(doc, root, "goals", &g)) < 0 ||
      (ret = tb_cfg_check_keys(doc, g, gkeys)) < 0 ||
      (ret = tb_cfg_get_double(doc, g, "skip_s", 0, 100, &m->goals.skip_s)) < 0 ||
      (ret = tb_cfg_get_double(doc, g, "speed_rms_pct", 0, 100, &m->goals.speed_rms_pct)) < 0 ||
      (ret = tb_cfg_get_double(doc, g, "limit_share_pct", 0, 100, &m->goals.limit_share_pct)) < 0 ||
      (ret = tb_cfg_get_double(doc, g, "chatter_nm", 0, 1e6, &m->goals.chatter_nm)) < 0)
    goto fail;
  /* Scenario files are named relative to the matrix's folder. */
  char dir[400];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash)
    *slash = '\0';
  else
    snprintf(dir, sizeof dir, ".");
  if ((ret = tb_cfg_get_seq(doc, root, "scenarios", 1, MAX_SCN, &seq)) < 0)
    goto fail;
  m->n_scn = tb_cfg_len(seq);
  for (size_t i = 0; i < m->n_scn; i++) {
    const tb_cfg_node *n = tb_cfg_at(seq, i);
    static const char *const skeys[] = {"name", "file", "duration_s", NULL};
    const char *name, *file;
    if ((ret = tb_cfg_check_keys(doc, n, skeys)) < 0 ||
        (ret = tb_cfg_get_string(doc, n, "name", NAME_MAX_ - 1, &name)) < 0 ||
        (ret = tb_cfg_get_string(doc, n, "file", 400, &file)) < 0 ||
        (ret = tb_cfg_get_double(doc, n, "duration_s", 1, 600, &m->scn[i].duration_s)) < 0)
      goto fail;
    snprintf(m->scn[i].name, sizeof m->scn[i].name, "%s", name);
    snprintf(m->scn[i].file, sizeof m->scn[i].file, "%s/%s", dir, file);
  }
  if ((ret = tb_cfg_get_seq(doc, root, "cases", 1, MAX_CASES, &seq)) < 0)
    goto fail;
  m->n_cases = tb_cfg_len(seq);
  for (size_t i = 0; i < m->n_cases; i++) {
    const tb_cfg_node *n = tb_cfg_at(seq, i);
    static const char *const ckeys[] = {"name", "station", "expect_fail", "known", NULL};
    const char *name, *st, *xf;
    if ((ret = tb_cfg_check_keys(doc, n, ckeys)) < 0 ||
        (ret = tb_cfg_get_string(doc, n, "name", NAME_MAX_ - 1, &name)) < 0 ||
        (ret = tb_cfg_get_string(doc, n, "station", STATION_MAX - 1, &st)) < 0 ||
        (ret = tb_cfg_opt_string(doc, n, "expect_fail", 255, "", &xf)) < 0)
      goto fail;
    const tb_cfg_node *kn = NULL;
    if ((ret = tb_cfg_opt_map(doc, n, "known", &kn)) < 0)
      goto fail;
    m->cases[i].has_known = kn != NULL;
    if (kn) {
      static const char *const kkeys[] = {"speed_rms_pct", "limit_share_pct", "chatter_nm", "why",
                                          NULL};
      const char *why;
      struct goals *k = &m->cases[i].known;
      if ((ret = tb_cfg_check_keys(doc, kn, kkeys)) < 0 ||
          (ret = tb_cfg_opt_double(doc, kn, "speed_rms_pct", 0, 100, m->goals.speed_rms_pct,
                                   &k->speed_rms_pct)) < 0 ||
          (ret = tb_cfg_opt_double(doc, kn, "limit_share_pct", 0, 100, m->goals.limit_share_pct,
                                   &k->limit_share_pct)) < 0 ||
          (ret = tb_cfg_opt_double(doc, kn, "chatter_nm", 0, 1e6, m->goals.chatter_nm,
                                   &k->chatter_nm)) < 0 ||
          (ret = tb_cfg_get_string(doc, kn, "why", 255, &why)) < 0)
        goto fail;
      snprintf(m->cases[i].known_why, sizeof m->cases[i].known_why, "%s", why);
    }
    snprintf(m->cases[i].name, sizeof m->cases[i].name, "%s", name);
    snprintf(m->cases[i].station, sizeof m->cases[i].station, "%s", st);
    snprintf(m->cases[i].expect_fail, sizeof m->cases[i].expect_fail, "%s", xf);
  }
  tb_cfg_free(&doc);
  return TB_OK;
fail:
  fprintf(stderr, PROG ": %s\n", doc ? tb_cfg_error(doc) : tb_strerror(ret));
  tb_cfg_free(&doc);
  return ret;
}

static char *read_text(const char *path, size_t *len)
{
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
    return NULL;
  }
  char *buf = NULL;
  size_t cap = 0, n = 0;
  for (;;) {
    if (n + 4096 + 1 > cap) {
      cap = cap ? 2 * cap : 8192;
      char *b = realloc(buf, cap);
      if (!b) {
        free(buf);
        fclose(f);
        return NULL;
      }
      buf = b;
    }
    size_t k = fread(buf + n, 1, 4096, f);
    n += k;
    if (k < 4096)
      break;
  }
  fclose(f);
  buf[n] = '\0';
  *len = n;
  return buf;
}

/*
 * The variant of a scenario bench file: its text with `left:` and `right:` overrides put
 * right under its top-level `stations:` line (the loader applies `both:` first, then each
 * side's keys). Allocates the result; NULL when the file has no `stations:` line.
 */
static char *variant_text(const char *base, size_t len, const char *station, const char *case_name,
                          size_t *out_len)
{
  const char *p = base;
  while (p && !(strncmp(p, "stations:", 9) == 0 && (p == base || p[-1] == '\n'))) {
    p = strstr(p + 1, "stations:");
  }
  if (!p)
    return NULL;
  const char *eol = strchr(p, '\n');
  if (!eol)
    return NULL;
  size_t head = (size_t)(eol + 1 - base);
  char extra[2 * STATION_MAX + 256];
  int k =
      snprintf(extra, sizeof extra,
               "  # robustness case %s (tests/robustness/matrix.yaml)\n  left: %s\n  right: %s\n",
               case_name, station, station);
  /* Flow YAML written over several lines in the matrix: one line here. */
  for (char *c = extra; *c; c++)
    if (*c == '\n' && c[1] != '\0' && c[1] != ' ')
      *c = ' ';
  size_t n = head + (size_t)k + (len - head);
  char *out = malloc(n + 1);
  if (!out)
    return NULL;
  memcpy(out, base, head);
  memcpy(out + head, extra, (size_t)k);
  memcpy(out + head + (size_t)k, base + head, len - head);
  out[n] = '\0';
  *out_len = n;
  return out;
}

/* ---- the in-process bench: two station cycles and the simulator on an in-memory bus ---- */

struct side {
  struct tb_stc core;
  struct tb_co_master co;
  struct tb_stc_cycle cyc;
  struct tb_stc_vehicle veh;
  struct tb_stc_cycle_out out;
};

struct rig {
  tb_bsim *sim;
  struct side s[2];
  struct tb_stc_cycle_in in;
  int64_t t_co, period_ns;
  uint32_t seq;
  uint32_t alarms;
};

/* One period: both cycles (cmds[i]: side i's commands, n each, or NULL), their frames to the
 * simulator, its step, the answers back. */
static int period(struct rig *r, const struct tb_stc_command *const cmds[2], size_t n)
{
  r->t_co += r->period_ns;
  for (int i = 0; i < 2; i++) {
    struct side *s = &r->s[i];
    int ret = tb_stc_cycle_step(&s->cyc, r->t_co, r->t_co, &r->in, cmds ? cmds[i] : NULL,
                                cmds ? n : 0, &s->out);
    if (ret != TB_OK)
      return ret;
    r->alarms |= s->out.core.raised_alarms;
    for (size_t k = 0; k < s->out.n_frames; k++)
      if (tb_bsim_rx(r->sim, i, &s->out.frames[k], r->t_co) < 0)
        return TB_EINVAL;
  }
  while (tb_bsim_step_due(r->sim)) {
    int ret = tb_bsim_step(r->sim, r->t_co);
    if (ret != TB_OK)
      return ret;
  }
  for (int i = 0; i < 2; i++) {
    struct can_frame rx[TB_BSIM_OUTBOX];
    size_t k = 0;
    int ret = tb_bsim_poll_tx(r->sim, i, r->t_co, rx, TB_BSIM_OUTBOX, &k);
    if (ret != TB_OK)
      return ret;
    for (size_t j = 0; j < k; j++)
      tb_stc_cycle_rx(&r->s[i].cyc, &rx[j], r->t_co + r->period_ns);
  }
  return TB_OK;
}

/* The same command to both sides; CONFIGURE gives each side its own vehicle. */
static int command(struct rig *r, struct tb_stc_command c)
{
  c.command_seq = ++r->seq;
  struct tb_stc_command c2 = c;
  if (c.kind == TB_STC_CMD_CONFIGURE) {
    c.vehicle = &r->s[0].veh;
    c2.vehicle = &r->s[1].veh;
  }
  const struct tb_stc_command *const cmds[2] = {&c, &c2};
  return period(r, cmds, 1);
}

static int run_scenario(const struct matrix *m, const struct mscn *ms, const struct mcase *mc,
                        const struct tb_stc_settings *set, double rate_hz, const char *bench_dir,
                        struct figures *fig)
{
  static struct tb_scn scn;
  static struct tb_bsim_cfg bc;
  static struct rig rig;
  char err[1024] = "";
  int ret = tb_scn_load(&scn, ms->file, err, sizeof err);
  if (ret != TB_OK) {
    fprintf(stderr, PROG ": %s\n", err[0] ? err : tb_strerror(ret));
    return ret;
  }
  size_t blen = 0, vlen = 0;
  char *base = read_text(scn.bench_path, &blen);
  if (!base)
    return TB_EIO;
  char *text = variant_text(base, blen, mc->station, mc->name, &vlen);
  free(base);
  if (!text) {
    fprintf(stderr, PROG ": %s: no top-level stations: line to put the case under\n",
            scn.bench_path);
    return TB_EPARSE;
  }
  char vname[TB_SCN_PATH_MAX + NAME_MAX_ + 2];
  snprintf(vname, sizeof vname, "%s+%s", scn.bench_path, mc->name);
  if (bench_dir) {
    char path[1200];
    snprintf(path, sizeof path, "%s/%s-%s.yaml", bench_dir, ms->name, mc->name);
    FILE *f = fopen(path, "w");
    if (!f || fwrite(text, 1, vlen, f) != vlen || fclose(f) != 0) {
      fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
      free(text);
      return TB_EIO;
    }
  }
  memset(&bc, 0, sizeof bc);
  ret = tb_plant_bench_parse(vname, text, vlen, &bc.plant, &bc.faults, err, sizeof err);
  free(text);
  if (ret != TB_OK) {
    fprintf(stderr, PROG ": %s\n", err);
    return ret;
  }
  /* As tb-benchsim in lock-step with a station on each bus (services/benchsim). */
  bc.bus[0] = bc.bus[1] = true;
  bc.drive_node = 5;
  bc.sensor_node = 6;
  bc.period_ns = (int64_t)llround(1e9 / rate_hz);
  bc.clock = TB_PLANT_CLOCK_LOCKSTEP;
  bc.seed = bc.plant.seed;
  bc.rated_torque_nm = 1000;
  bc.quick_stop_ramp_ns = 20000000;
  bc.epoch_ns = 1000000000LL;
  bc.driver_with_run = true;
  memset(&rig, 0, sizeof rig);
  rig.period_ns = bc.period_ns;
  rig.in = (struct tb_stc_cycle_in){.master_alive = true};
  if ((ret = tb_bsim_create(&rig.sim, &bc, err, sizeof err)) != TB_OK) {
    fprintf(stderr, PROG ": %s: %s\n", vname, err);
    return ret;
  }
  const double dt = 1.0 / rate_hz;
  struct tb_stc_cfg sc;
  tb_stc_settings_apply(set, dt, &sc);
  const struct tb_veh_profile *profile = NULL;
  for (size_t i = 0; i < scn.n_steps && !profile; i++)
    if (scn.steps[i].kind == TB_SCN_CONFIGURE)
      profile = &scn.profiles[scn.steps[i].profile].profile;
  if (!profile) {
    fprintf(stderr, PROG ": %s: no configure step\n", ms->file);
    ret = TB_EPARSE;
    goto out;
  }
  for (int i = 0; i < 2; i++) {
    struct side *s = &rig.s[i];
    double share = i == 0 ? scn.vehicle.left_share : 1.0 - scn.vehicle.left_share;
    struct tb_co_master_cfg mcfg = {.master_node_id = 1,
                                    .drive_node_id = 5,
                                    .sensor_node_id = 6,
                                    .sync_period_ns = rig.period_ns,
                                    .master_hb_ms = 50,
                                    .drive_hb_ms = 50,
                                    .sensor_hb_ms = 50,
                                    .drive_hb_timeout_ms = 200,
                                    .sensor_hb_timeout_ms = 200,
                                    .drive_master_timeout_ms = 200,
                                    .sdo_timeout_ns = 100000000,
                                    .sdo_retries = 3,
                                    .boot_timeout_ns = 5000000000LL,
                                    .rated_torque_nm = 5000,
                                    .gear_ratio = 1.0,
                                    .mode = TB_CO402_MODE_CST,
                                    .bitrate_bps = 1e6};
    if ((ret = tb_stc_init(&s->core, &sc, err, sizeof err)) != TB_OK ||
        (ret = tb_co_master_init(&s->co, &mcfg, err, sizeof err)) != TB_OK ||
        (ret = tb_stc_cycle_init(&s->cyc, &s->core, &s->co, dt)) != TB_OK ||
        (ret = tb_stc_vehicle_prepare(&s->veh, &sc, &scn.vehicle.params, profile, share, err,
                                      sizeof err)) != TB_OK) {
      fprintf(stderr, PROG ": station: %s\n", err[0] ? err : tb_strerror(ret));
      goto out;
    }
  }
  /* CANopen start-up, configure, READY. */
  for (int k = 0; k < 5000 && rig.s[1].out.co.phase != TB_CO_MASTER_RUNNING; k++)
    if ((ret = period(&rig, NULL, 0)) != TB_OK)
      goto out;
  if ((ret = command(&rig, (struct tb_stc_command){.kind = TB_STC_CMD_CONFIGURE})) != TB_OK)
    goto out;
  for (int k = 0; k < 3000 && (rig.s[0].out.core.state != TB_ST_READY ||
                               rig.s[1].out.core.state != TB_ST_READY);
       k++)
    if ((ret = period(&rig, NULL, 0)) != TB_OK)
      goto out;
  if (rig.s[0].out.core.state != TB_ST_READY || rig.s[1].out.core.state != TB_ST_READY) {
    fprintf(stderr, PROG ": %s/%s: stations not READY (%d, %d): %s | %s\n", ms->name, mc->name,
            rig.s[0].out.core.state, rig.s[1].out.core.state, rig.s[0].core.msg, rig.s[1].core.msg);
    ret = TB_ESTATE;
    goto out;
  }
  /* A second in READY before the start, as between tb-master's wait_ready and its start:
   * the drives enabled at zero torque, the vehicle's engine idling against the free bench. */
  for (int k = 0; k < (int)lround(rate_hz); k++)
    if ((ret = period(&rig, NULL, 0)) != TB_OK)
      goto out;
  rig.alarms = 0;
  struct tb_stc_command start = {.kind = TB_STC_CMD_START, .mode = TB_STC_ROAD_LOAD};
  snprintf(start.run_id, sizeof start.run_id, "robust-%.25s", ms->name); /* run id: 32 */
  tb_bsim_driver_run(rig.sim, true);
  if ((ret = command(&rig, start)) != TB_OK)
    goto out;

  const size_t n = (size_t)llround(ms->duration_s * rate_hz);
  double *cmd[2], *lp;
  cmd[0] = calloc(n, sizeof(double));
  cmd[1] = calloc(n, sizeof(double));
  lp = calloc(n, sizeof(double));
  if (!cmd[0] || !cmd[1] || !lp) {
    ret = TB_ENOMEM;
    goto free_series;
  }
  const size_t skip = (size_t)llround(m->goals.skip_s * rate_hz);
  const char *tr = getenv("TB_ROBUST_TRACE"); /* print every N cycles (diagnosis) */
  const size_t trace = tr ? (size_t)strtoul(tr, NULL, 10) : 0;
  double se2[2] = {0, 0}, sw[2] = {0, 0};
  size_t n_judged = 0, at_limit[2] = {0, 0};
  struct tb_plant_truth prev[2];
  for (int i = 0; i < 2; i++)
    prev[i] = tb_bsim_outputs(rig.sim)->truth[i];
  fig->stayed_running = true;
  const double u_max = sc.ctl.u_max;
  for (size_t k = 0; k < n; k++) {
    if ((ret = period(&rig, NULL, 0)) != TB_OK)
      goto free_series;
    for (int i = 0; i < 2; i++) {
      const struct tb_stc_out *o = &rig.s[i].out.core;
      if (o->state != TB_ST_RUNNING)
        fig->stayed_running = false;
      cmd[i][k] = o->sample.torque_cmd_nm;
      if (k >= skip) {
        /* The target of this cycle against the true sprocket speed when the encoder
         * sample it was computed from was taken (the end of the previous step). */
        double e = o->sample.target_speed_rad_s - prev[i].load_speed_rad_s;
        se2[i] += e * e;
        sw[i] += fabs(prev[i].load_speed_rad_s);
        if (fabs(o->sample.torque_cmd_nm) >= u_max * (1.0 - 1e-9))
          at_limit[i]++;
      }
    }
    if (k >= skip)
      n_judged++;
    if (trace && k % trace == 0) {
      const struct tb_plant_outputs *po = tb_bsim_outputs(rig.sim);
      printf(
          "    t %6.2f  left: target %8.4f true %8.4f meter %9.1f cmd %9.1f  right: target %8.4f "
          "true %8.4f  engine %7.2f gear %d throttle %.2f\n",
          (double)(k + 1) * dt, rig.s[0].out.core.sample.target_speed_rad_s,
          po->truth[0].load_speed_rad_s, rig.s[0].out.core.sample.torque_meas_nm,
          rig.s[0].out.core.sample.torque_cmd_nm, rig.s[1].out.core.sample.target_speed_rad_s,
          po->truth[1].load_speed_rad_s, po->engine_speed_rad_s, po->gear, po->throttle);
    }
    for (int i = 0; i < 2; i++)
      prev[i] = tb_bsim_outputs(rig.sim)->truth[i];
  }
  fig->alarms = rig.alarms;
  fig->speed_rms_pct = fig->limit_share_pct = fig->chatter_nm = fig->cmd_rms_nm = 0.0;
  fig->mean_speed_rad_s = 0.0;
  for (int i = 0; i < 2; i++) {
    double mean_w = n_judged ? sw[i] / (double)n_judged : 0.0;
    double rms = n_judged ? sqrt(se2[i] / (double)n_judged) : 0.0;
    double pct = mean_w > 0 ? 100.0 * rms / mean_w : INFINITY;
    fig->speed_rms_pct = fmax(fig->speed_rms_pct, pct);
    fig->mean_speed_rad_s = fmax(fig->mean_speed_rad_s, mean_w);
    fig->limit_share_pct =
        fmax(fig->limit_share_pct, n_judged ? 100.0 * (double)at_limit[i] / (double)n_judged : 0);
    tb_an_lowpass_zero_phase(cmd[i], lp, n, 20.0, dt);
    double c2 = 0, u2 = 0, um = 0;
    for (size_t k = skip; k < n; k++) {
      double d = cmd[i][k] - lp[k];
      c2 += d * d;
      u2 += cmd[i][k] * cmd[i][k];
      um += cmd[i][k];
    }
    double nn = n > skip ? (double)(n - skip) : 1.0;
    fig->chatter_nm = fmax(fig->chatter_nm, sqrt(c2 / nn));
    fig->cmd_rms_nm = fmax(fig->cmd_rms_nm, sqrt(u2 / nn));
    if (i == 0)
      fig->cmd_mean_nm = um / nn;
  }
  ret = TB_OK;
free_series:
  free(cmd[0]);
  free(cmd[1]);
  free(lp);
out:
  for (int i = 0; i < 2; i++)
    tb_stc_vehicle_release(&rig.s[i].veh);
  tb_bsim_destroy(&rig.sim);
  return ret;
}

static void alarm_names(uint32_t mask, char *out, size_t len)
{
  out[0] = '\0';
  size_t used = 0;
  for (int a = 1; a < TB_ALARM_COUNT; a++)
    if (mask & (1u << a)) {
      int k = snprintf(out + used, len - used, "%s%s", used ? ", " : "",
                       tb_safety_alarm_name((enum tb_safety_alarm)a));
      if (k < 0 || (size_t)k >= len - used)
        break;
      used += (size_t)k;
    }
  if (!used)
    snprintf(out, len, "none");
}

static void usage(FILE *f)
{
  fprintf(f, "Usage: " PROG " --matrix FILE --station FILE (--case NAME | --list)\n"
             "          [--scenario NAME] [--write-benches DIR]\n"
             "Runs one case of the robustness matrix on short lock-step variants of the paper\n"
             "scenarios in this process (both station cycles and the bench simulator's core on\n"
             "an in-memory bus) and judges each against the matrix's goals: no alarm, the\n"
             "stations running to the end, speed tracking RMS (against the true sprocket speed),\n"
             "command at its limit, command chatter. Exit 0 when every scenario meets them, or\n"
             "the case's known: figures (a known shortfall), or the case is marked expect_fail;\n"
             "1 when one does not, 2 on bad input.\n"
             "  --write-benches DIR  also write each scenario's variant bench file there\n"
             "  --list               print the case names\n");
}

int main(int argc, char **argv)
{
  const char *matrix_path = NULL, *station_path = NULL, *case_name = NULL, *only = NULL,
             *bench_dir = NULL;
  bool list = false;
  static const struct option opts[] = {{"matrix", required_argument, 0, 'm'},
                                       {"station", required_argument, 0, 's'},
                                       {"case", required_argument, 0, 'c'},
                                       {"scenario", required_argument, 0, 'n'},
                                       {"write-benches", required_argument, 0, 'w'},
                                       {"list", no_argument, 0, 'l'},
                                       {"help", no_argument, 0, 'h'},
                                       {"version", no_argument, 0, 'V'},
                                       {0, 0, 0, 0}};
  int o;
  while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    switch (o) {
    case 'm': matrix_path = optarg; break;
    case 's': station_path = optarg; break;
    case 'c': case_name = optarg; break;
    case 'n': only = optarg; break;
    case 'w': bench_dir = optarg; break;
    case 'l': list = true; break;
    case 'h': usage(stdout); return 0;
    case 'V': printf(PROG " (trackbench tests)\n"); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (optind < argc || !matrix_path || (!list && (!station_path || !case_name))) {
    usage(stderr);
    return 2;
  }
  static struct matrix m;
  if (load_matrix(matrix_path, &m) != TB_OK)
    return 2;
  if (list) {
    for (size_t i = 0; i < m.n_cases; i++)
      printf("%s\n", m.cases[i].name);
    return 0;
  }
  const struct mcase *mc = NULL;
  for (size_t i = 0; i < m.n_cases; i++)
    if (strcmp(m.cases[i].name, case_name) == 0)
      mc = &m.cases[i];
  if (!mc) {
    fprintf(stderr, PROG ": --case: '%s' is not in %s\n", case_name, matrix_path);
    return 2;
  }
  struct tb_stc_settings set;
  tb_stc_settings_default(&set);
  double rate_hz = 1000.0;
  char err[600] = "";
  if (tb_stc_settings_load(station_path, &set, &rate_hz, err, sizeof err) != TB_OK) {
    fprintf(stderr, PROG ": %s\n", err);
    return 2;
  }
  const struct goals *g = &m.goals;
  printf("case %s (station file %s), goals: speed RMS <= %.2f %%, at limit <= %.2f %%, chatter "
         "<= %.0f N·m, no alarm, after the first %.1f s\n",
         mc->name, station_path, g->speed_rms_pct, g->limit_share_pct, g->chatter_nm, g->skip_s);
  bool all_ok = true, all_known = true;
  const struct goals *k = mc->has_known ? &mc->known : g;
  if (mc->has_known)
    printf("known shortfall (%s): speed RMS <= %.2f %%, at limit <= %.2f %%, chatter <= %.0f N·m\n",
           mc->known_why, k->speed_rms_pct, k->limit_share_pct, k->chatter_nm);
  for (size_t i = 0; i < m.n_scn; i++) {
    if (only && strcmp(only, m.scn[i].name) != 0)
      continue;
    struct figures f = {0};
    int ret = run_scenario(&m, &m.scn[i], mc, &set, rate_hz, bench_dir, &f);
    if (ret == TB_EIO || ret == TB_EPARSE || ret == TB_ERANGE) {
      fprintf(stderr, PROG ": %s: cannot run: %s\n", m.scn[i].name, tb_strerror(ret));
      return 2;
    }
    char alarms[256];
    alarm_names(f.alarms, alarms, sizeof alarms);
    bool ok = ret == TB_OK && f.alarms == 0 && f.stayed_running &&
              f.speed_rms_pct <= g->speed_rms_pct && f.limit_share_pct <= g->limit_share_pct &&
              f.chatter_nm <= g->chatter_nm;
    bool known_ok = ret == TB_OK && f.alarms == 0 && f.stayed_running &&
                    f.speed_rms_pct <= k->speed_rms_pct &&
                    f.limit_share_pct <= k->limit_share_pct && f.chatter_nm <= k->chatter_nm;
    printf("  %-10s %-16s speed RMS %7.3f %% (mean %5.2f rad/s)  at limit %6.2f %%  chatter %8.1f "
           "N·m  command RMS %8.1f N·m  alarms: %s%s  %s\n",
           m.scn[i].name, mc->name, f.speed_rms_pct, f.mean_speed_rad_s, f.limit_share_pct,
           f.chatter_nm, f.cmd_rms_nm, alarms, f.stayed_running ? "" : " (stopped)",
           ret != TB_OK ? tb_strerror(ret)
           : ok         ? "ok"
           : known_ok   ? "short of the goals, within the known figures"
                        : "FAIL");
    all_ok = all_ok && ok;
    all_known = all_known && known_ok;
  }
  if (mc->expect_fail[0]) {
    printf("%s: expected to fail (%s): %s\n", mc->name, mc->expect_fail,
           all_ok ? "XPASS, it passes now: remove the mark" : "XFAIL");
    return 0;
  }
  if (mc->has_known && !all_ok) {
    printf("%s: %s\n", mc->name,
           all_known ? "short of the goals, as known (passes)" : "FAILED (worse than known)");
    return all_known ? 0 : 1;
  }
  printf("%s: %s\n", mc->name,
         all_ok ? (mc->has_known ? "passed (meets the goals: remove its known: figures)" : "passed")
                : "FAILED");
  return all_ok ? 0 : 1;
}
