/* SPDX-License-Identifier: Apache-2.0 */
/* The EDS files of the simulated devices (deploy/canopen/tb-drive.eds, tb-sensor.eds, CiA
 * 306) against the object dictionary the code serves, over SDO as a CANopen tool would use
 * it: every listed entry can be read with its data type's size and its default value, a
 * read-only one refuses a write and a writable one takes one; every object the EDS does not
 * list (0x1000..0x9FFF, and the sub-indices past an array's) is refused as absent; the
 * object lists and the PDO-mappable entries are those of the fixed PDOs. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "tb/canopen.h"

/* ---- a small reader of the EDS's INI form: sections of key=value lines ---------------- */

struct entry { /* one readable entry: an object (VAR) or a sub-index of an array */
  uint16_t index;
  uint8_t sub;
  unsigned data_type;
  char access[8];
  bool has_default, pdo;
  long long default_value;
};

struct eds {
  struct entry e[64];
  size_t n;
  uint16_t lists[3][32]; /* Mandatory, Optional, Manufacturer */
  size_t n_list[3];
  unsigned nr_rx, nr_tx;
};

static unsigned sub_numbers[0x10000]; /* SubNumber of an ARRAY object, 0 for a VAR */
static bool is_listed[0x10000];

static char *trim(char *s)
{
  while (*s == ' ' || *s == '\t')
    s++;
  char *e = s + strlen(s);
  while (e > s && (e[-1] == '\n' || e[-1] == '\r' || e[-1] == ' '))
    *--e = '\0';
  return s;
}

static void load(struct eds *d, const char *name)
{
  memset(d, 0, sizeof *d);
  memset(sub_numbers, 0, sizeof sub_numbers);
  memset(is_listed, 0, sizeof is_listed);
  const char *src = getenv("TB_SOURCE_DIR");
  char path[1024];
  snprintf(path, sizeof path, "%s/deploy/canopen/%s", src ? src : ".", name);
  FILE *f = fopen(path, "r");
  if (!f)
    fail_msg("%s: cannot open", path);
  char line[512], section[64] = "";
  struct entry *cur = NULL;
  int list = -1, lineno = 0;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    char *l = trim(line);
    if (*l == ';' || *l == '\0')
      continue;
    if (*l == '[') {
      snprintf(section, sizeof section, "%s", l + 1);
      char *end = strchr(section, ']');
      if (!end)
        fail_msg("%s:%d: section without ]", path, lineno);
      *end = '\0';
      cur = NULL;
      list = strcmp(section, "MandatoryObjects") == 0      ? 0
             : strcmp(section, "OptionalObjects") == 0     ? 1
             : strcmp(section, "ManufacturerObjects") == 0 ? 2
                                                           : -1;
      unsigned idx = 0, sub = 0;
      int used = 0;
      if (strlen(section) == 4 && sscanf(section, "%4x%n", &idx, &used) == 1 && used == 4) {
        cur = &d->e[d->n++];
        *cur = (struct entry){.index = (uint16_t)idx, .sub = 0};
      } else if (sscanf(section, "%4xsub%x%n", &idx, &sub, &used) == 2 &&
                 used == (int)strlen(section)) {
        cur = &d->e[d->n++];
        *cur = (struct entry){.index = (uint16_t)idx, .sub = (uint8_t)sub};
      }
      assert_true(d->n < sizeof d->e / sizeof d->e[0]);
      continue;
    }
    char *eq = strchr(l, '=');
    if (!eq)
      fail_msg("%s:%d: not key=value: %s", path, lineno, l);
    *eq = '\0';
    char *key = trim(l), *val = trim(eq + 1);
    if (list >= 0 && strcmp(key, "SupportedObjects") != 0) {
      d->lists[list][d->n_list[list]++] = (uint16_t)strtoul(val, NULL, 0);
      is_listed[strtoul(val, NULL, 0)] = true;
    } else if (strcmp(section, "DeviceInfo") == 0 && strcmp(key, "NrOfRXPDO") == 0) {
      d->nr_rx = (unsigned)strtoul(val, NULL, 0);
    } else if (strcmp(section, "DeviceInfo") == 0 && strcmp(key, "NrOfTXPDO") == 0) {
      d->nr_tx = (unsigned)strtoul(val, NULL, 0);
    } else if (cur) {
      if (strcmp(key, "DataType") == 0)
        cur->data_type = (unsigned)strtoul(val, NULL, 0);
      else if (strcmp(key, "AccessType") == 0)
        snprintf(cur->access, sizeof cur->access, "%s", val);
      else if (strcmp(key, "DefaultValue") == 0) {
        cur->has_default = true;
        cur->default_value = strtoll(val, NULL, 0);
      } else if (strcmp(key, "PDOMapping") == 0)
        cur->pdo = strtoul(val, NULL, 0) != 0;
      else if (strcmp(key, "SubNumber") == 0)
        sub_numbers[cur->index] = (unsigned)strtoul(val, NULL, 0);
    }
  }
  fclose(f);
  /* An array's own section is not an entry: its sub-indices are. */
  size_t k = 0;
  for (size_t i = 0; i < d->n; i++) {
    bool array_head = sub_numbers[d->e[i].index] > 0 && d->e[i].data_type == 0;
    if (!array_head)
      d->e[k++] = d->e[i];
  }
  d->n = k;
}

static const struct entry *find(const struct eds *d, uint16_t index, uint8_t sub)
{
  for (size_t i = 0; i < d->n; i++)
    if (d->e[i].index == index && d->e[i].sub == sub)
      return &d->e[i];
  return NULL;
}

static uint8_t type_size(unsigned t)
{
  switch (t) {
  case 0x2:           /* INTEGER8 */
  case 0x5: return 1; /* UNSIGNED8 */
  case 0x3:
  case 0x6: return 2;
  case 0x4:
  case 0x7: return 4;
  default: fail_msg("data type 0x%04X not used by these devices", t);
  }
  return 0;
}

/* ---- SDO to a simulated device ------------------------------------------------------- */

enum dev { DRIVE, SENSOR };
static struct tb_co_drive drive;
static struct tb_co_sensor sensor;
static const uint8_t node = 5;
static int64_t now_ns;

static void start(enum dev which)
{
  now_ns = 0;
  if (which == DRIVE) {
    struct tb_co_drive_cfg c = {.node_id = node,
                                .rated_torque_nm = 1000.0,
                                .hb_producer_ms = 100,
                                .hb_consumer = (1u << 16) | 300u,
                                .quick_stop_ramp_ns = 100000000};
    assert_int_equal(tb_co_drive_init(&drive, &c), 0);
  } else {
    struct tb_co_sensor_cfg c = {.node_id = node, .hb_producer_ms = 100};
    assert_int_equal(tb_co_sensor_init(&sensor, &c), 0);
  }
  struct can_frame out[16];
  size_t n = 0;
  assert_int_equal(which == DRIVE ? tb_co_drive_tick(&drive, now_ns, out, 16, &n)
                                  : tb_co_sensor_tick(&sensor, now_ns, out, 16, &n),
                   0); /* the boot-up */
}

/* One request, its response (an upload or download response, or an abort). */
static struct tb_co_sdo sdo(enum dev which, const struct tb_co_sdo *req)
{
  struct can_frame f, out[16];
  assert_int_equal(tb_co_sdo_encode(&f, node, false, req), 0);
  now_ns += 1000000;
  assert_int_equal(which == DRIVE ? tb_co_drive_process_rx(&drive, &f, now_ns)
                                  : tb_co_sensor_process_rx(&sensor, &f, now_ns),
                   0);
  size_t n = 0;
  assert_int_equal(which == DRIVE ? tb_co_drive_tick(&drive, now_ns, out, 16, &n)
                                  : tb_co_sensor_tick(&sensor, now_ns, out, 16, &n),
                   0);
  for (size_t i = 0; i < n; i++) {
    uint8_t id;
    bool from_server;
    struct tb_co_sdo rsp;
    if ((out[i].can_id & CAN_SFF_MASK) == TB_CO_COB_SDO_TX + node &&
        tb_co_sdo_decode(&out[i], &id, &from_server, &rsp) == 0 && from_server)
      return rsp;
  }
  fail_msg("no SDO response to 0x%04X:%02X", req->index, req->sub);
  return (struct tb_co_sdo){0};
}

static struct tb_co_sdo upload(enum dev which, uint16_t index, uint8_t sub)
{
  struct tb_co_sdo req = {.kind = TB_CO_SDO_UPLOAD_REQ, .index = index, .sub = sub};
  return sdo(which, &req);
}

static struct tb_co_sdo download(enum dev which, uint16_t index, uint8_t sub, uint32_t v,
                                 uint8_t size)
{
  struct tb_co_sdo req = {
      .kind = TB_CO_SDO_DOWNLOAD_REQ, .index = index, .sub = sub, .size = size, .value = v};
  return sdo(which, &req);
}

/* Sign-extend a value of size bytes when the EDS type is signed. */
static long long as_type(uint32_t v, unsigned t)
{
  switch (t) {
  case 0x2: return (int8_t)v;
  case 0x3: return (int16_t)v;
  case 0x4: return (int32_t)v;
  default: return v;
  }
}

static void check_device(enum dev which, const char *file, const uint16_t *pdo_objects,
                         size_t n_pdo, unsigned nr_rx, unsigned nr_tx)
{
  static struct eds d;
  load(&d, file);
  assert_true(d.n >= 6);
  assert_int_equal(d.nr_rx, nr_rx);
  assert_int_equal(d.nr_tx, nr_tx);
  start(which);

  /* Every listed entry: readable with its type's size and default value. */
  for (size_t i = 0; i < d.n; i++) {
    const struct entry *e = &d.e[i];
    struct tb_co_sdo r = upload(which, e->index, e->sub);
    if (r.kind != TB_CO_SDO_UPLOAD_RSP)
      fail_msg("%s: 0x%04X:%02X is listed but aborts 0x%08X", file, e->index, e->sub, r.abort_code);
    if (r.size != type_size(e->data_type))
      fail_msg("%s: 0x%04X:%02X has %u bytes, its type 0x%04X %u", file, e->index, e->sub, r.size,
               e->data_type, type_size(e->data_type));
    if (e->has_default && as_type(r.value, e->data_type) != e->default_value)
      fail_msg("%s: 0x%04X:%02X is %lld after reset, DefaultValue %lld", file, e->index, e->sub,
               as_type(r.value, e->data_type), e->default_value);
  }
  /* Then the writes (after every default was read: 0x6060 sets 0x6061). */
  for (size_t i = 0; i < d.n; i++) {
    const struct entry *e = &d.e[i];
    struct tb_co_sdo r = upload(which, e->index, e->sub);
    bool writable = strcasecmp(e->access, "rw") == 0 || strcasecmp(e->access, "wo") == 0 ||
                    strcasecmp(e->access, "rww") == 0 || strcasecmp(e->access, "rwr") == 0;
    if (!writable && strcasecmp(e->access, "ro") != 0 && strcasecmp(e->access, "const") != 0)
      fail_msg("%s: 0x%04X:%02X: AccessType %s", file, e->index, e->sub, e->access);
    /* Write back what was read; 0x6060 resets to 0 (no mode), which it does not take as a
     * command: CST (10) is. */
    uint32_t v = e->index == 0x6060 ? 10u : r.value;
    struct tb_co_sdo w = download(which, e->index, e->sub, v, r.size);
    if (writable && w.kind != TB_CO_SDO_DOWNLOAD_RSP)
      fail_msg("%s: 0x%04X:%02X is %s but refuses a write: 0x%08X", file, e->index, e->sub,
               e->access, w.abort_code);
    if (!writable && (w.kind != TB_CO_SDO_ABORT || w.abort_code != TB_CO_SDO_ABORT_READ_ONLY))
      fail_msg("%s: 0x%04X:%02X is %s but a write gave kind %d code 0x%08X", file, e->index, e->sub,
               e->access, w.kind, w.abort_code);
    /* Every listed object is in one of the object lists. */
    if (!is_listed[e->index])
      fail_msg("%s: 0x%04X is in no object list", file, e->index);
  }
  /* Everything the EDS does not list is absent (object) or past the array (sub-index). */
  unsigned served = 0;
  for (unsigned index = 0x1000; index <= 0x9FFF; index++) {
    if (sub_numbers[index] > 0) {
      struct tb_co_sdo r = upload(which, (uint16_t)index, (uint8_t)sub_numbers[index]);
      if (r.kind != TB_CO_SDO_ABORT || r.abort_code != TB_CO_SDO_ABORT_NO_SUB)
        fail_msg("%s: 0x%04X:%02X, past SubNumber, is served", file, index, sub_numbers[index]);
      continue;
    }
    if (find(&d, (uint16_t)index, 0)) {
      served++;
      continue;
    }
    struct tb_co_sdo r = upload(which, (uint16_t)index, 0);
    if (r.kind != TB_CO_SDO_ABORT || r.abort_code != TB_CO_SDO_ABORT_NO_OBJECT)
      fail_msg("%s: 0x%04X is served (kind %d, 0x%08X) but not in the EDS", file, index, r.kind,
               r.abort_code);
  }
  assert_true(served >= 5);
  /* The object lists: 0x1000 and 0x1001 mandatory (0x1018 is absent: the EDS says so),
   * 0x2000..0x5FFF manufacturer objects, the rest optional; each listed object exists. */
  assert_int_equal(d.n_list[0], 2);
  assert_int_equal(d.lists[0][0], 0x1000);
  assert_int_equal(d.lists[0][1], 0x1001);
  for (int l = 0; l < 3; l++)
    for (size_t i = 0; i < d.n_list[l]; i++) {
      uint16_t idx = d.lists[l][i];
      bool manuf = idx >= 0x2000 && idx <= 0x5FFF;
      assert_true(l == 0 || (l == 2) == manuf);
      assert_true(find(&d, idx, 0) || sub_numbers[idx] > 0);
    }
  /* The PDO-mappable entries are exactly the fixed PDOs' objects. */
  size_t n_mappable = 0;
  for (size_t i = 0; i < d.n; i++) {
    bool want = false;
    for (size_t k = 0; k < n_pdo; k++)
      want |= d.e[i].index == pdo_objects[k] && d.e[i].sub == 0;
    if (d.e[i].pdo != want)
      fail_msg("%s: 0x%04X:%02X PDOMapping=%d, the fixed PDOs say %d", file, d.e[i].index,
               d.e[i].sub, d.e[i].pdo, want);
    n_mappable += d.e[i].pdo;
  }
  assert_int_equal(n_mappable, n_pdo);
}

static void test_drive_eds(void **state)
{
  (void)state;
  /* RPDO1 (0x6040, 0x6071, 0x60FF) and TPDO1 (0x6041, 0x6077, 0x606C), docs/can.md. */
  static const uint16_t pdo[] = {0x6040, 0x6071, 0x60FF, 0x6041, 0x6077, 0x606C};
  check_device(DRIVE, "tb-drive.eds", pdo, 6, 1, 1);
  /* The device type the code reports is the EDS's CiA 402 servo drive. */
  struct tb_co_sdo r = upload(DRIVE, 0x1000, 0);
  assert_int_equal(r.value, 0x00020192);
}

static void test_sensor_eds(void **state)
{
  (void)state;
  static const uint16_t pdo[] = {0x2010, 0x2011}; /* TPDO1 */
  check_device(SENSOR, "tb-sensor.eds", pdo, 2, 0, 1);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_drive_eds),
      cmocka_unit_test(test_sensor_eds),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
