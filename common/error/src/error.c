/* SPDX-License-Identifier: Apache-2.0 */
/* Text for trackbench return codes. */
#include "tb/error.h"

const char *tb_strerror(int ret)
{
  switch (ret) {
  case TB_OK: return "success";
  case TB_EINVAL: return "invalid argument";
  case TB_ENOMEM: return "out of memory";
  case TB_EIO: return "input/output error";
  case TB_ETIMEDOUT: return "timed out";
  case TB_EAGAIN: return "try again";
  case TB_ENOENT: return "no such entity";
  case TB_ERANGE: return "value out of range";
  case TB_ESTATE: return "not allowed in this state";
  case TB_EPARSE: return "parse error";
  case TB_ENOSPC: return "no space left";
  case TB_ESOLVER: return "numerical solver failed";
  case TB_EFAULT: return "device fault";
  case TB_ENOTSUP: return "not supported";
  case TB_EBUSOFF: return "CAN bus-off";
  case TB_EPROTO: return "protocol error";
  default: return "unknown error";
  }
}
