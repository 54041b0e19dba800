/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of the station file's core settings: the built-in defaults are the values written in
 * deploy/stations/station.yaml, they reach tb_stc_cfg, and bad values name file, line, field. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "tb/station_file.h"

static void write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(text, f);
  assert_int_equal(fclose(f), 0);
}

/* deploy/stations/station.yaml says what the defaults are: loading it changes nothing. */
static void test_defaults_are_the_deploy_file(void **state)
{
  (void)state;
  const char *src = getenv("TB_SOURCE_DIR");
  assert_non_null(src);
  char path[512], err[320] = "";
  snprintf(path, sizeof path, "%s/deploy/stations/station.yaml", src);
  struct tb_stc_settings def, file;
  tb_stc_settings_default(&def);
  memset(&file, 0, sizeof file);
  file.torque_ff = false;
  double rate = 0;
  /* start from zeros so that every key the file sets is seen */
  int ret = tb_stc_settings_load(path, &file, &rate, err, sizeof err);
  if (ret != TB_OK)
    fail_msg("%s", err);
  assert_true(rate == 1000.0);
  assert_true(file.rated_speed_rad_s == def.rated_speed_rad_s);
  assert_true(file.q_tau_s == def.q_tau_s);
  assert_true(file.kp == def.kp && file.ki == def.ki);
  assert_true(file.nominal_inertia_kgm2 == def.nominal_inertia_kgm2);
  assert_true(file.rate_limit_nm_s == def.rate_limit_nm_s);
  assert_true(file.drive_lag_a2_s2 == def.drive_lag_a2_s2);
  assert_true(file.drive_lag_a1_s == def.drive_lag_a1_s);
  assert_true(file.drive_comp_tau_s == def.drive_comp_tau_s);
  assert_true(file.torque_ff == def.torque_ff);
  assert_true(file.torque_ff_lead_s == def.torque_ff_lead_s);
  assert_true(file.torque_ff_lead_pole_s == def.torque_ff_lead_pole_s);
  assert_true(file.road_torque_ff_lead_s == def.road_torque_ff_lead_s);
  assert_true(file.command_torque_nm == def.command_torque_nm);
  assert_true(file.torque_limit_nm == def.torque_limit_nm);
  assert_true(file.tracking_limit_rad_s == def.tracking_limit_rad_s);
  assert_true(file.overrun_stop_count == def.overrun_stop_count);
  assert_true(file.overrun_window_s == def.overrun_window_s);
  /* and they reach the core's configuration */
  struct tb_stc_cfg cfg;
  tb_stc_settings_apply(&def, 1e-3, &cfg);
  assert_true(cfg.ctl.kp == 8000.0 && cfg.ctl.dob.model.inertia_kgm2 == 1000.0);
  assert_true(cfg.drive_comp.tau_s == 0.003 && cfg.ctl.torque_ff == 1);
  assert_true(cfg.limits.trip_torque_nm == 1.25 * 45000.0);
  struct tb_stc core;
  char msg[160];
  assert_int_equal(tb_stc_init(&core, &cfg, msg, sizeof msg), TB_OK);
}

static void bad(const char *text, const char *expect)
{
  char path[] = "/tmp/tb-station-file-XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  close(fd);
  write_file(path, text);
  struct tb_stc_settings s;
  tb_stc_settings_default(&s);
  char err[320] = "";
  int ret = tb_stc_settings_load(path, &s, NULL, err, sizeof err);
  unlink(path);
  assert_int_not_equal(ret, TB_OK);
  if (!strstr(err, expect))
    fail_msg("expected '%s' in '%s'", expect, err);
}

static void test_bad_values_name_line_and_field(void **state)
{
  (void)state;
  bad("control:\n  drive_comp_tau_s: 0.0001\n", ":2: control.drive_comp_tau_s");
  bad("control_rate_hz: 5000\ncontrol:\n  drive_comp_tau_s: 0.00005\n", "half the control period");
  bad("control:\n  torque_ff: maybe\n", ":2: control.torque_ff");
  bad("control:\n  drive_lag: {a2_s2: -1}\n", ":2: control.drive_lag.a2_s2");
  bad("control:\n  torque_ff_lead_s: 0.5\n", "control.torque_ff_lead_s");
  bad("control:\n  kp_typo: 1\n", "kp_typo");
  bad("control:\n  torque_ff_lead_s: 0.002\n  torque_ff_lead_pole_s: 0.004\n",
      ":3: control.torque_ff_lead_pole_s");
  bad("limits:\n  torque_nm: 0\n", "limits.torque_nm");
  bad("limits:\n  overrun_stop_count: 65\n", ":2: limits.overrun_stop_count");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_are_the_deploy_file),
      cmocka_unit_test(test_bad_values_name_line_and_field),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
