/* SPDX-License-Identifier: Apache-2.0 */
/* Tests of tb_svc: JSON strings against jansson's own output, the name tables against the
 * IDL values, the stop-signal thread and signalfd with SIGTERM/SIGINT raised to ourselves,
 * --version and the error-message helper. */
#include <poll.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <cmocka.h>

#include <jansson.h>

#include "tb.h"
#include "tb/svc.h"

/* What tb_svc_json_str wrote for text, as a malloc'd string. */
static char *svc_json(const char *text)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  assert_int_equal(tb_svc_json_str(f, text), TB_OK);
  assert_int_equal(fclose(f), 0);
  return buf;
}

/* What jansson itself writes for text (valid UTF-8). */
static char *jansson_json(const char *text)
{
  json_t *j = json_string(text);
  assert_non_null(j);
  char *s = json_dumps(j, JSON_ENCODE_ANY);
  json_decref(j);
  assert_non_null(s);
  return s;
}

static void test_json_as_jansson(void **state)
{
  (void)state;
  static const char *const texts[] = {
      "",
      "plain text",
      "quote \" backslash \\ slash /",
      "\x01\x02\x07\x08\x09\x0a\x0b\x0c\x0d\x1b\x1f\x7f",
      "line 1\nline 2\r\n\ttabbed",
      "UTF-8: \xc3\xa4\xc3\xb6 \xe2\x82\xac \xf0\x9d\x84\x9e kg\xc2\xb7m\xc2\xb2",
      "tbctl-20240101T000000Z",
  };
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    char *ours = svc_json(texts[i]), *theirs = jansson_json(texts[i]);
    assert_string_equal(ours, theirs);
    free(ours);
    free(theirs);
  }
  /* Spelled out, so that a change of jansson's escaping shows here too. */
  char *s = svc_json("a\"b\\c\nd\x01");
  assert_string_equal(s, "\"a\\\"b\\\\c\\nd\\u0001\"");
  free(s);
  s = svc_json(NULL);
  assert_string_equal(s, "\"\"");
  free(s);
}

static void test_json_invalid_utf8(void **state)
{
  (void)state;
  static const struct {
    const char *in, *out;
  } cases[] = {
      {"a\xff"
       "b",
       "a\xef\xbf\xbd"
       "b"},                                                    /* never a UTF-8 byte */
      {"\xc0\xaf", "\xef\xbf\xbd\xef\xbf\xbd"},                 /* overlong '/' */
      {"x\xe2\x82", "x\xef\xbf\xbd\xef\xbf\xbd"},               /* sequence cut short */
      {"\xed\xa0\x80", "\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd"}, /* a surrogate */
      {"\xf4\x90\x80\x80", "\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd"}, /* > U+10FFFF */
      {"\x80\xc3\xa4", "\xef\xbf\xbd\xc3\xa4"}, /* a lone continuation, then a valid one */
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    json_error_t e;
    assert_null(json_loads(cases[i].in, JSON_DECODE_ANY, &e)); /* jansson refuses the input */
    char *ours = svc_json(cases[i].in), *theirs = jansson_json(cases[i].out);
    assert_string_equal(ours, theirs);
    free(ours);
    free(theirs);
  }
}

static void test_names_against_idl(void **state)
{
  (void)state;
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_SIDE), tb_SIDE_RIGHT + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_STATE), tb_STATE_ESTOP + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_MODE), tb_MODE_INERTIA + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_SEVERITY), tb_SEV_ESTOP + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_ALARM), tb_ALARM_RECORD_LOST + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_COMMAND), tb_CMD_RESET + 1);
  assert_int_equal(tb_svc_name_count(TB_SVC_NAMES_COUNT), 0);

  /* The names the programs print and tests and scripts read (docs/run-protocol.md). */
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_SIDE, tb_SIDE_RIGHT), "right");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_STATE, tb_STATE_IDLE), "idle");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_STATE, tb_STATE_STOPPING), "stopping");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_STATE, tb_STATE_ESTOP), "estop");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_MODE, tb_MODE_ROAD_LOAD), "road_load");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_MODE, tb_MODE_INERTIA), "inertia");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_SEVERITY, tb_SEV_CONTROLLED_STOP),
                      "controlled_stop");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_ALARM, tb_ALARM_NONE), "NONE");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_ALARM, tb_ALARM_SENSOR_IMPLAUSIBLE),
                      "SENSOR_IMPLAUSIBLE");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_ALARM, tb_ALARM_STOP_TIMEOUT), "STOP_TIMEOUT");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_COMMAND, tb_CMD_CONFIGURE), "configure");
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_COMMAND, tb_CMD_RESET), "reset");

  /* Every slot is named, names are unique in their table and found again. */
  for (int t = 0; t < TB_SVC_NAMES_COUNT; t++) {
    int n = tb_svc_name_count((enum tb_svc_names)t);
    for (int v = 0; v < n; v++) {
      const char *name = tb_svc_name((enum tb_svc_names)t, v);
      assert_string_not_equal(name, "?");
      int back = -1;
      assert_int_equal(tb_svc_name_find((enum tb_svc_names)t, name, &back), TB_OK);
      assert_int_equal(back, v);
    }
    assert_string_equal(tb_svc_name((enum tb_svc_names)t, n), "?");
    assert_string_equal(tb_svc_name((enum tb_svc_names)t, -1), "?");
  }
  int v = 7;
  assert_int_equal(tb_svc_name_find(TB_SVC_NAMES_MODE, "Torque", &v), TB_ENOENT);
  assert_int_equal(tb_svc_name_find(TB_SVC_NAMES_MODE, NULL, &v), TB_EINVAL);
  assert_int_equal(v, 7);
  assert_string_equal(tb_svc_name(TB_SVC_NAMES_COUNT, 0), "?");
}

/* ---- stop signals ---------------------------------------------------------------------- */

static atomic_int notified;

/* In the signal thread: no cmocka assertion here (they longjmp in the test's thread). */
static void on_signal(void *arg, int signo)
{
  atomic_store((atomic_int *)arg, signo);
}

/* Wait up to 5 s for the signal thread to record something (a loaded machine is slow). */
static int wait_signo(struct tb_svc_sig *s)
{
  for (int i = 0; i < 500 && tb_svc_sig_signo(s) == 0; i++)
    nanosleep(&(struct timespec){.tv_nsec = 10000000}, NULL);
  return tb_svc_sig_signo(s);
}

static void test_signal_thread_sigterm(void **state)
{
  (void)state;
  struct tb_svc_sig s;
  int err = -1;
  assert_int_equal(tb_svc_sig_block(&s, &err), TB_OK);
  assert_int_equal(err, 0);
  atomic_store(&notified, 0);
  assert_int_equal(tb_svc_sig_start(&s, on_signal, &notified, &err), TB_OK);
  assert_int_equal(tb_svc_sig_start(&s, on_signal, &notified, &err), TB_EINVAL);
  assert_int_equal(tb_svc_sig_exit_code(&s, 0), 0);
  assert_int_equal(kill(getpid(), SIGTERM), 0); /* blocked here too: only the thread takes it */
  assert_int_equal(wait_signo(&s), SIGTERM);
  tb_svc_sig_stop(&s);
  assert_int_equal(atomic_load(&notified), SIGTERM); /* the thread has ended: notify ran */
  assert_int_equal(tb_svc_sig_exit_code(&s, 0), 128 + SIGTERM); /* 143, as a shell says */
  assert_int_equal(tb_svc_sig_exit_code(&s, 1), 1);             /* a failure stays a failure */
  assert_int_equal(tb_svc_sig_take(&s), SIGTERM);
  assert_int_equal(tb_svc_sig_signo(&s), 0);
  assert_int_equal(tb_svc_sig_exit_code(&s, 0), 0);
  tb_svc_sig_stop(&s); /* twice: nothing to do */
}

static void test_signal_thread_stop_is_no_signal(void **state)
{
  (void)state;
  struct tb_svc_sig s;
  assert_int_equal(tb_svc_sig_block(&s, NULL), TB_OK);
  tb_svc_sig_stop(&s); /* never started */
  atomic_store(&notified, 0);
  assert_int_equal(tb_svc_sig_start(&s, on_signal, &notified, NULL), TB_OK);
  tb_svc_sig_stop(&s); /* the thread's own wake-up SIGTERM does not count */
  assert_int_equal(tb_svc_sig_signo(&s), 0);
  assert_int_equal(atomic_load(&notified), 0);
  assert_int_equal(tb_svc_sig_exit_code(&s, 0), 0);
  assert_int_equal(tb_svc_sig_block(NULL, NULL), TB_EINVAL);
  assert_int_equal(tb_svc_sig_start(NULL, NULL, NULL, NULL), TB_EINVAL);
}

static void test_signalfd_sigint(void **state)
{
  (void)state;
  struct tb_svc_sig s;
  int fd = -1, err = -1;
  assert_int_equal(tb_svc_sig_block(&s, NULL), TB_OK);
  assert_int_equal(tb_svc_sig_fd(&s, &fd, &err), TB_OK);
  assert_true(fd >= 0);
  assert_int_equal(tb_svc_sig_fd_read(&s, fd), 0); /* nothing yet: non-blocking */
  assert_int_equal(kill(getpid(), SIGINT), 0);
  struct pollfd p = {.fd = fd, .events = POLLIN};
  assert_int_equal(poll(&p, 1, 5000), 1);
  assert_int_equal(tb_svc_sig_fd_read(&s, fd), SIGINT);
  assert_int_equal(tb_svc_sig_exit_code(&s, 0), 128 + SIGINT);
  close(fd);
}

static void test_version_and_fail(void **state)
{
  (void)state;
  const char *v = tb_svc_version();
  int major = -1, minor = -1, patch = -1, end = 0;
  assert_int_equal(sscanf(v, "%d.%d.%d%n", &major, &minor, &patch, &end), 3);
  assert_int_equal((size_t)end, strlen(v));

  char err[8] = "x";
  assert_int_equal(tb_svc_fail(err, sizeof err, TB_EPARSE, "%s:%d", "file.yaml", 14), TB_EPARSE);
  assert_string_equal(err, "file.ya"); /* truncated, terminated */
  assert_int_equal(tb_svc_fail(NULL, 0, -1, "%d", 1), -1);
  assert_int_equal(tb_svc_fail(err, 0, TB_EINVAL, "ignored"), TB_EINVAL);
  assert_string_equal(err, "file.ya");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_json_as_jansson),
      cmocka_unit_test(test_json_invalid_utf8),
      cmocka_unit_test(test_names_against_idl),
      cmocka_unit_test(test_signal_thread_sigterm),
      cmocka_unit_test(test_signal_thread_stop_is_no_signal),
      cmocka_unit_test(test_signalfd_sigint),
      cmocka_unit_test(test_version_and_fail),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
