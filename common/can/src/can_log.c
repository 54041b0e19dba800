/* SPDX-License-Identifier: Apache-2.0 */
/* CAN frames as lines of can-utils' log format (tb/can_log.h). */
#include "tb/can_log.h"

#include <ctype.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>

int tb_can_log_line(char *buf, size_t len, int64_t time_ns, const char *ifname,
                    const struct can_frame *f)
{
  if (!buf || !ifname || !f || time_ns < 0 || f->len > CAN_MAX_DLEN)
    return TB_EINVAL;
  size_t n_if = strlen(ifname);
  if (n_if == 0 || n_if >= IFNAMSIZ)
    return TB_EINVAL;
  for (size_t i = 0; i < n_if; i++)
    if (isspace((unsigned char)ifname[i]) || ifname[i] == '#')
      return TB_EINVAL;
  char id[16];
  if (f->can_id & CAN_ERR_FLAG)
    snprintf(id, sizeof id, "%08X", (unsigned)(f->can_id & (CAN_ERR_MASK | CAN_ERR_FLAG)));
  else if (f->can_id & CAN_EFF_FLAG)
    snprintf(id, sizeof id, "%08X", (unsigned)(f->can_id & CAN_EFF_MASK));
  else
    snprintf(id, sizeof id, "%03X", (unsigned)(f->can_id & CAN_SFF_MASK));
  char data[2 * CAN_MAX_DLEN + 2];
  size_t k = 0;
  if ((f->can_id & CAN_RTR_FLAG) && !(f->can_id & CAN_ERR_FLAG)) {
    data[k++] = 'R';
    if (f->len > 0)
      data[k++] = (char)('0' + f->len);
  } else {
    static const char hex[] = "0123456789ABCDEF";
    for (uint8_t i = 0; i < f->len; i++) {
      data[k++] = hex[f->data[i] >> 4];
      data[k++] = hex[f->data[i] & 0xF];
    }
  }
  data[k] = '\0';
  int n = snprintf(buf, len, "(%010lld.%06lld) %s %s#%s\n", (long long)(time_ns / 1000000000),
                   (long long)(time_ns % 1000000000 / 1000), ifname, id, data);
  if (n < 0 || (size_t)n >= len)
    return TB_ENOSPC;
  return n;
}
