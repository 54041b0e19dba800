/* SPDX-License-Identifier: Apache-2.0 */
/* tb-vehicle: print a vehicle's equivalent inertia, or simulate it over a slope profile. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tb/cli.h"
#include "tb/svc.h"
#include "tb/vehicle.h"
#include "tb/vehicle_file.h"

#define EXIT_USAGE 2 /* bad command line or bad input file */

static const char usage_text[] =
    "Usage:\n"
    "  tb-vehicle inertia [--json] [--slip RATIO] VEHICLE.yaml\n"
    "  tb-vehicle simulate --vehicle VEHICLE.yaml --profile PROFILE.yaml\n"
    "                      (--torque TORQUE.yaml | --torque-nm NM) [options]\n"
    "  tb-vehicle steer --vehicle HULL.yaml --profile PROFILE.yaml\n"
    "                   (--torque TORQUE.yaml | --torque-nm NM) [--split-nm D] [options]\n"
    "  tb-vehicle --help | -h | --version\n"
    "\n"
    "Tracked-vehicle physics of trackbench (Lv et al. 2019, corrected; docs/vehicle.md).\n"
    "\n"
    "inertia: prints the equivalent inertia J_e at the drive sprockets and its parts\n"
    "  (hull, four track runs, road wheels, idlers, support rollers, drive wheels).\n"
    "  --slip RATIO   slip ratio 0..0.99 (default: the file's slip_ratio)\n"
    "  --json         one JSON object; equivalent_inertia_kgm2 is J_e\n"
    "\n"
    "simulate: integrates J_e dw/dt = T_e - T_s - T_f - T_w along the profile and writes\n"
    "  CSV rows: time_s, distance_m, grade_rad, gamma_rad, omega_rad_s, speed_m_s,\n"
    "  alpha_rad_s2, torque_nm, slope_nm, rolling_nm, air_nm, road_torque_nm, at_rest.\n"
    "  --vehicle FILE      vehicle YAML (deploy/vehicles/)\n"
    "  --profile FILE      slope profile YAML (deploy/profiles/)\n"
    "  --torque FILE       driving torque at the sprockets against time, YAML\n"
    "                      \"points: [{t_s: 0, torque_nm: 6000}, ...]\", linear in between\n"
    "  --torque-nm NM      a constant driving torque instead\n"
    "  --duration-s S      simulated time, default 60 (0 < S <= 1e6)\n"
    "  --dt-s S            step (control period), default 0.001 (1e-5..1)\n"
    "  --every N           write every N-th step, default 10\n"
    "  --speed0-kmh V      initial body speed, default 0 (-100..200)\n"
    "  --distance0-m S     initial position on the profile, default 0\n"
    "  --until-end         stop once the profile's end is passed\n"
    "  --output FILE       CSV to FILE (default stdout, none with --json)\n"
    "  --json              print a JSON summary instead of CSV on stdout\n"
    "\n"
    "steer: the coupled hull of a `model: hull` vehicle file (tb_hull): the torque (whole\n"
    "  vehicle) split as T_L = T/2 - D/2, T_R = T/2 + D/2 (D > 0 turns left). CSV rows:\n"
    "  time_s, distance_m, x_m, y_m, heading_rad, speed_m_s, yaw_rate_rad_s, pitch_rad,\n"
    "  omega_left_rad_s, omega_right_rad_s, slip_left, slip_right, torque_left_nm,\n"
    "  torque_right_nm. The options of simulate, and\n"
    "  --split-nm D        right minus left sprocket torque, default 0 (-1e6..1e6)\n"
    "  --json summary: the path's end, heading, yaw rate and turn radius v/r.\n"
    "\n"
    "Exit status: 0 success, 1 simulation failure, 2 bad arguments or input files.\n"
    "Errors in files name FILE:LINE: field and the allowed range.\n";

static void usage(FILE *f)
{
  fputs(usage_text, f);
}

static int parse_double(const char *opt, const char *s, double lo, double hi, double *out)
{
  return tb_cli_double("tb-vehicle", opt, s, lo, hi, out) == TB_OK ? 0 : -1;
}

static int cmd_inertia(int argc, char **argv)
{
  static const struct option opts[] = {{"json", no_argument, NULL, 'j'},
                                       {"slip", required_argument, NULL, 's'},
                                       {"help", no_argument, NULL, 'h'},
                                       {NULL, 0, NULL, 0}};
  int json = 0, c;
  double slip = -1.0;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
    case 'j': json = 1; break;
    case 's':
      if (parse_double("--slip", optarg, 0, 0.99, &slip) < 0)
        return EXIT_USAGE;
      break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return EXIT_USAGE;
    }
  }
  if (optind + 1 != argc) {
    fprintf(stderr, "tb-vehicle inertia: expected one VEHICLE.yaml\n");
    usage(stderr);
    return EXIT_USAGE;
  }
  static struct tb_veh_file vf;
  char err[512];
  if (tb_veh_file_load_vehicle(argv[optind], &vf, err, sizeof(err)) < 0) {
    fprintf(stderr, "tb-vehicle: %s\n", err);
    return EXIT_USAGE;
  }
  if (slip < 0)
    slip = vf.params.slip_ratio;
  struct tb_veh_inertia in;
  if (tb_veh_equivalent_inertia(&vf.build, slip, &in) < 0) {
    fprintf(stderr, "tb-vehicle: cannot compute the inertia at slip %g\n", slip);
    return EXIT_USAGE;
  }
  const struct {
    const char *name;
    double v;
  } parts[] = {{"body", in.body_kgm2},
               {"track_upper", in.track_upper_kgm2},
               {"track_lower", in.track_lower_kgm2},
               {"track_front", in.track_front_kgm2},
               {"track_rear", in.track_rear_kgm2},
               {"road_wheels", in.road_wheels_kgm2},
               {"idlers", in.idlers_kgm2},
               {"support_rollers", in.support_rollers_kgm2},
               {"drive_wheels", in.drive_wheels_kgm2}};
  size_t np = sizeof(parts) / sizeof(parts[0]);
  if (json) {
    printf("{\"vehicle\": ");
    tb_svc_json_str(stdout, vf.name);
    printf(", \"file\": ");
    tb_svc_json_str(stdout, argv[optind]);
    printf(", \"mass_kg\": %.17g, \"sprocket_radius_m\": %.17g, \"slip_ratio\": %.17g, "
           "\"parts_kgm2\": {",
           vf.build.mass_kg, vf.build.sprocket_radius_m, slip);
    for (size_t i = 0; i < np; i++)
      printf("%s\"%s\": %.17g", i ? ", " : "", parts[i].name, parts[i].v);
    printf("}, \"equivalent_inertia_kgm2\": %.17g}\n", in.total_kgm2);
  } else {
    printf("vehicle %s (%s), m = %g kg, R = %g m, slip %g\n", vf.name, argv[optind],
           vf.build.mass_kg, vf.build.sprocket_radius_m, slip);
    printf("equivalent inertia at the drive sprockets, kg m^2:\n");
    for (size_t i = 0; i < np; i++)
      printf("  %-18s %12.3f  %5.1f %%\n", parts[i].name, parts[i].v,
             100.0 * parts[i].v / in.total_kgm2);
    printf("  %-18s %12.3f\n", "J_e", in.total_kgm2);
  }
  return 0;
}

struct sim_opts {
  const char *vehicle, *profile, *torque, *output;
  double torque_nm, duration_s, dt_s, speed0_kmh, distance0_m, split_nm;
  long every;
  int has_torque_nm, json, until_end;
};

static int sim_parse(int argc, char **argv, struct sim_opts *o)
{
  static const struct option opts[] = {{"vehicle", required_argument, NULL, 'v'},
                                       {"profile", required_argument, NULL, 'p'},
                                       {"torque", required_argument, NULL, 't'},
                                       {"torque-nm", required_argument, NULL, 'T'},
                                       {"duration-s", required_argument, NULL, 'd'},
                                       {"dt-s", required_argument, NULL, 'D'},
                                       {"every", required_argument, NULL, 'e'},
                                       {"speed0-kmh", required_argument, NULL, 's'},
                                       {"distance0-m", required_argument, NULL, 'S'},
                                       {"until-end", no_argument, NULL, 'u'},
                                       {"output", required_argument, NULL, 'o'},
                                       {"json", no_argument, NULL, 'j'},
                                       {"split-nm", required_argument, NULL, 'x'},
                                       {"help", no_argument, NULL, 'h'},
                                       {NULL, 0, NULL, 0}};
  double every = 10;
  int c;
  *o = (struct sim_opts){.duration_s = 60, .dt_s = 1e-3};
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    int bad = 0;
    switch (c) {
    case 'v': o->vehicle = optarg; break;
    case 'p': o->profile = optarg; break;
    case 't': o->torque = optarg; break;
    case 'T':
      bad = parse_double("--torque-nm", optarg, -1e6, 1e6, &o->torque_nm);
      o->has_torque_nm = 1;
      break;
    case 'd': bad = parse_double("--duration-s", optarg, 1e-6, 1e6, &o->duration_s); break;
    case 'D': bad = parse_double("--dt-s", optarg, 1e-5, 1, &o->dt_s); break;
    case 'e': bad = parse_double("--every", optarg, 1, 1e9, &every); break;
    case 's': bad = parse_double("--speed0-kmh", optarg, -100, 200, &o->speed0_kmh); break;
    case 'S': bad = parse_double("--distance0-m", optarg, -1e6, 1e7, &o->distance0_m); break;
    case 'u': o->until_end = 1; break;
    case 'o': o->output = optarg; break;
    case 'j': o->json = 1; break;
    case 'x': bad = parse_double("--split-nm", optarg, -1e6, 1e6, &o->split_nm); break;
    case 'h': usage(stdout); exit(0);
    default: usage(stderr); return -1;
    }
    if (bad)
      return -1;
  }
  o->every = (long)every;
  const char *missing = !o->vehicle ? "--vehicle" : !o->profile ? "--profile" : NULL;
  if (missing) {
    fprintf(stderr, "tb-vehicle simulate: %s is required\n", missing);
    return -1;
  }
  if (!o->torque == !o->has_torque_nm) {
    fprintf(stderr, "tb-vehicle simulate: give exactly one of --torque FILE or --torque-nm\n");
    return -1;
  }
  if (optind != argc) {
    fprintf(stderr, "tb-vehicle simulate: unexpected argument '%s'\n", argv[optind]);
    return -1;
  }
  return 0;
}

static int cmd_simulate(int argc, char **argv)
{
  static struct tb_veh_file vf;
  static struct tb_veh_profile prof;
  static struct tb_veh_torque_profile tq;
  struct sim_opts o;
  char err[512], prof_name[TB_VEH_NAME_MAX + 1] = "";
  int status = EXIT_USAGE;

  if (sim_parse(argc, argv, &o) < 0)
    return EXIT_USAGE;
  if (tb_veh_file_load_vehicle(o.vehicle, &vf, err, sizeof(err)) < 0 ||
      tb_veh_file_load_profile(o.profile, &prof, prof_name, sizeof(prof_name), err, sizeof(err)) <
          0 ||
      (o.torque && tb_veh_file_load_torque(o.torque, &tq, err, sizeof(err)) < 0)) {
    fprintf(stderr, "tb-vehicle: %s\n", err);
    return EXIT_USAGE;
  }
  if (!o.torque)
    tb_veh_torque_constant(&tq, o.torque_nm);

  struct tb_veh_model m;
  double omega0 = o.speed0_kmh / 3.6 / (vf.params.sprocket_radius_m * (1 - vf.params.slip_ratio));
  int ret = tb_veh_model_init(&m, &vf.params, &prof, 1.0, o.distance0_m, omega0, err, sizeof(err));
  if (ret < 0) {
    fprintf(stderr, "tb-vehicle: %s with %s: %s\n", o.profile, o.vehicle, err);
    return ret == TB_ERANGE ? EXIT_USAGE : 1;
  }

  FILE *csv = NULL;
  if (o.output) {
    csv = fopen(o.output, "w");
    if (!csv) {
      fprintf(stderr, "tb-vehicle: %s: cannot create: %s\n", o.output, strerror(errno));
      goto fail_model;
    }
  } else if (!o.json) {
    csv = stdout;
  }
  if (csv)
    fprintf(csv, "time_s,distance_m,grade_rad,gamma_rad,omega_rad_s,speed_m_s,alpha_rad_s2,"
                 "torque_nm,slope_nm,rolling_nm,air_nm,road_torque_nm,at_rest\n");

  double end_m = prof.start_m[prof.n - 1] + prof.seg[prof.n - 1].length_m;
  long steps = (long)ceil(o.duration_s / o.dt_s - 1e-9);
  size_t hint = 0;
  struct tb_veh_out out;
  double road_sum = 0, gmin = INFINITY, gmax = -INFINITY, vmax = 0, torque = 0;
  long k, tips = 0;
  double g_prev = NAN;
  status = 1;
  for (k = 0; k < steps; k++) {
    double t0 = (double)k * o.dt_s;
    torque = tb_veh_torque_at(&tq, t0, &hint);
    ret = tb_veh_model_step(&m, o.dt_s, torque, &out);
    if (ret < 0) {
      fprintf(stderr, "tb-vehicle: step %ld at t = %g s failed: %s\n", k, t0, tb_strerror(ret));
      goto fail_csv;
    }
    road_sum += out.road_nm;
    gmin = fmin(gmin, out.gamma_rad);
    gmax = fmax(gmax, out.gamma_rad);
    vmax = fmax(vmax, fabs(out.speed_m_s));
    if (!isnan(g_prev) && fabs(out.gamma_rad - g_prev) > 0.01)
      tips++;
    g_prev = out.gamma_rad;
    if (csv && ((k + 1) % o.every == 0 || k + 1 == steps))
      fprintf(csv, "%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.3f,%.3f,%.3f,%.3f,%.3f,%d\n", out.t_s,
              out.distance_m, out.grade_rad, out.gamma_rad, out.omega_rad_s, out.speed_m_s,
              out.alpha_rad_s2, torque, out.slope_nm, out.rolling_nm, out.air_nm, out.road_nm,
              out.at_rest);
    if (o.until_end && out.distance_m >= end_m) {
      k++;
      break;
    }
  }
  if (csv && (ferror(csv) || (csv != stdout && fclose(csv) != 0))) {
    fprintf(stderr, "tb-vehicle: writing the CSV failed\n");
    csv = NULL;
    goto fail_model;
  }
  if (csv == stdout)
    fflush(stdout);
  csv = NULL;
  if (o.json) {
    printf("{\"vehicle\": ");
    tb_svc_json_str(stdout, vf.name);
    printf(", \"profile\": ");
    tb_svc_json_str(stdout, prof_name);
    printf(", \"equivalent_inertia_kgm2\": %.17g, \"dt_s\": %.17g, \"steps\": %ld, "
           "\"time_s\": %.17g, \"distance_m\": %.17g, \"profile_length_m\": %.17g, "
           "\"omega_rad_s\": %.17g, \"speed_m_s\": %.17g, \"max_speed_m_s\": %.17g, "
           "\"gamma_min_rad\": %.17g, \"gamma_max_rad\": %.17g, \"tips\": %ld, "
           "\"mean_road_torque_nm\": %.17g, \"final_road_torque_nm\": %.17g, "
           "\"final_torque_nm\": %.17g, \"at_rest\": %s",
           vf.params.equivalent_inertia_kgm2, o.dt_s, k, out.t_s, out.distance_m, end_m,
           out.omega_rad_s, out.speed_m_s, vmax, gmin, gmax, tips, road_sum / (double)k,
           out.road_nm, torque, out.at_rest ? "true" : "false");
    if (o.output) {
      printf(", \"csv\": ");
      tb_svc_json_str(stdout, o.output);
    }
    printf("}\n");
  }
  status = 0;
fail_csv:
  if (csv && csv != stdout)
    fclose(csv);
fail_model:
  tb_veh_model_fini(&m);
  return status;
}

/* The coupled hull along the profile with the torque split between the sprockets. */
static int cmd_steer(int argc, char **argv)
{
  static struct tb_veh_file vf;
  static struct tb_veh_profile prof;
  static struct tb_veh_torque_profile tq;
  struct sim_opts o;
  char err[512];
  if (sim_parse(argc, argv, &o) < 0)
    return EXIT_USAGE;
  if (tb_veh_file_load_vehicle(o.vehicle, &vf, err, sizeof(err)) < 0 ||
      tb_veh_file_load_profile(o.profile, &prof, NULL, 0, err, sizeof(err)) < 0 ||
      (o.torque && tb_veh_file_load_torque(o.torque, &tq, err, sizeof(err)) < 0)) {
    fprintf(stderr, "tb-vehicle: %s\n", err);
    return EXIT_USAGE;
  }
  if (vf.model != TB_VEH_HULL) {
    fprintf(stderr, "tb-vehicle steer: %s: model is per_side; steer needs model: hull\n",
            o.vehicle);
    return EXIT_USAGE;
  }
  if (!o.torque)
    tb_veh_torque_constant(&tq, o.torque_nm);
  struct tb_hull h;
  int ret = tb_hull_init(&h, &vf.hull, &prof, o.distance0_m, o.speed0_kmh / 3.6, err, sizeof err);
  if (ret < 0) {
    fprintf(stderr, "tb-vehicle: %s with %s: %s\n", o.profile, o.vehicle, err);
    return ret == TB_ERANGE ? EXIT_USAGE : 1;
  }
  int status = 1;
  FILE *csv = o.output ? fopen(o.output, "w") : o.json ? NULL : stdout;
  if (o.output && !csv) {
    fprintf(stderr, "tb-vehicle: %s: cannot create: %s\n", o.output, strerror(errno));
    goto fail_hull;
  }
  if (csv)
    fprintf(csv, "time_s,distance_m,x_m,y_m,heading_rad,speed_m_s,yaw_rate_rad_s,pitch_rad,"
                 "omega_left_rad_s,omega_right_rad_s,slip_left,slip_right,torque_left_nm,"
                 "torque_right_nm\n");
  long steps = (long)ceil(o.duration_s / o.dt_s - 1e-9);
  size_t hint = 0;
  struct tb_hull_out out;
  tb_hull_peek(&h, &out);
  double tl = 0, tr = 0;
  for (long k = 0; k < steps; k++) {
    double t = tb_veh_torque_at(&tq, (double)k * o.dt_s, &hint);
    tl = 0.5 * (t - o.split_nm);
    tr = 0.5 * (t + o.split_nm);
    ret = tb_hull_step(&h, o.dt_s, tl, tr, &out);
    if (ret < 0) {
      fprintf(stderr, "tb-vehicle: step %ld failed: %s\n", k, tb_strerror(ret));
      goto fail_csv;
    }
    if (csv && ((k + 1) % o.every == 0 || k + 1 == steps))
      fprintf(csv, "%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.3f,%.3f\n",
              out.t_s, out.distance_m, out.x_m, out.y_m, out.heading_rad, out.speed_m_s,
              out.yaw_rate_rad_s, out.pitch_rad, out.omega_rad_s[0], out.omega_rad_s[1],
              out.slip[0], out.slip[1], tl, tr);
  }
  if (csv && (ferror(csv) || (csv != stdout && fclose(csv) != 0))) {
    fprintf(stderr, "tb-vehicle: writing the CSV failed\n");
    csv = NULL;
    goto fail_hull;
  }
  csv = NULL;
  if (o.json) {
    printf("{\"vehicle\": ");
    tb_svc_json_str(stdout, vf.name);
    printf(", \"time_s\": %.17g, \"distance_m\": %.17g, \"x_m\": %.17g, \"y_m\": %.17g, "
           "\"heading_rad\": %.17g, \"speed_m_s\": %.17g, \"yaw_rate_rad_s\": %.17g, ",
           out.t_s, out.distance_m, out.x_m, out.y_m, out.heading_rad, out.speed_m_s,
           out.yaw_rate_rad_s);
    if (out.yaw_rate_rad_s != 0.0)
      printf("\"turn_radius_m\": %.17g, ", out.speed_m_s / out.yaw_rate_rad_s);
    else
      printf("\"turn_radius_m\": null, ");
    printf("\"omega_left_rad_s\": %.17g, \"omega_right_rad_s\": %.17g, \"slip_left\": %.17g, "
           "\"slip_right\": %.17g, \"work_in_j\": %.17g, \"dissipated_j\": %.17g}\n",
           out.omega_rad_s[0], out.omega_rad_s[1], out.slip[0], out.slip[1], out.work_in_j,
           out.dissipated_j);
  }
  status = 0;
fail_csv:
  if (csv && csv != stdout)
    fclose(csv);
fail_hull:
  tb_hull_fini(&h);
  return status;
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (strcmp(argv[1], "--version") == 0)
    return tb_svc_print_version("tb-vehicle");
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
      strcmp(argv[1], "help") == 0) {
    usage(stdout);
    return 0;
  }
  if (strcmp(argv[1], "inertia") == 0)
    return cmd_inertia(argc - 1, argv + 1);
  if (strcmp(argv[1], "simulate") == 0)
    return cmd_simulate(argc - 1, argv + 1);
  if (strcmp(argv[1], "steer") == 0)
    return cmd_steer(argc - 1, argv + 1);
  fprintf(stderr, "tb-vehicle: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return EXIT_USAGE;
}
