/* SPDX-License-Identifier: Apache-2.0 */
/* JSON strings through jansson, with bytes that are not UTF-8 replaced by U+FFFD. */
#include "tb/svc.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

/* Length of the valid UTF-8 sequence at p (RFC 3629: no overlong forms, no surrogates,
 * nothing above U+10FFFF), or 0 when p does not start one. p is NUL-terminated. */
static size_t utf8_len(const unsigned char *p)
{
  unsigned c = p[0];
  size_t n;
  uint32_t cp, min;
  if (c < 0x80)
    return 1;
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2, cp = c & 0x1fu, min = 0x80;
  } else if ((c & 0xf0u) == 0xe0) {
    n = 3, cp = c & 0x0fu, min = 0x800;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4, cp = c & 0x07u, min = 0x10000;
  } else {
    return 0;
  }
  for (size_t i = 1; i < n; i++) {
    if ((p[i] & 0xc0u) != 0x80) /* also stops at the NUL */
      return 0;
    cp = cp << 6 | (p[i] & 0x3fu);
  }
  if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
    return 0;
  return n;
}

/* A copy of text with every byte outside a valid sequence replaced by U+FFFD (EF BF BD).
 * NULL when text is valid as it is (*valid true) or when allocation fails (*valid false). */
static char *replace_invalid(const char *text, bool *valid)
{
  size_t bad = 0, len = 0;
  for (const unsigned char *p = (const unsigned char *)text; *p;) {
    size_t n = utf8_len(p);
    bad += n == 0;
    p += n ? n : 1;
    len += n ? n : 1;
  }
  *valid = bad == 0;
  if (*valid)
    return NULL;
  char *out = malloc(len + 2 * bad + 1);
  if (!out)
    return NULL;
  char *o = out;
  for (const unsigned char *p = (const unsigned char *)text; *p;) {
    size_t n = utf8_len(p);
    if (n) {
      memcpy(o, p, n);
      o += n, p += n;
    } else {
      memcpy(o, "\xef\xbf\xbd", 3);
      o += 3, p++;
    }
  }
  *o = '\0';
  return out;
}

int tb_svc_json_str(FILE *out, const char *text)
{
  if (!out)
    return TB_EINVAL;
  bool valid = true;
  char *fixed = text ? replace_invalid(text, &valid) : NULL;
  if (!valid && !fixed)
    return TB_ENOMEM;
  json_t *j = json_string(fixed ? fixed : text ? text : "");
  free(fixed);
  if (!j)
    return TB_ENOMEM;
  int rc = json_dumpf(j, out, JSON_ENCODE_ANY);
  json_decref(j);
  return rc == 0 && !ferror(out) ? TB_OK : TB_EIO;
}
