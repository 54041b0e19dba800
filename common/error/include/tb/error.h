/* SPDX-License-Identifier: Apache-2.0 */
/* trackbench return codes: 0 is success, negative TB_E* values are failures. */
#ifndef TB_ERROR_H
#define TB_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

/** Mark a function whose tb_ret result must be checked. */
#define TB_MUST_CHECK __attribute__((warn_unused_result))

/** Return codes. Functions return 0 or one of these (negative). */
enum tb_ret {
  TB_OK = 0,
  TB_EINVAL = -1,    /**< an argument is out of range or malformed */
  TB_ENOMEM = -2,    /**< allocation failed */
  TB_EIO = -3,       /**< an I/O operation failed (errno is kept where set) */
  TB_ETIMEDOUT = -4, /**< a deadline passed */
  TB_EAGAIN = -5,    /**< nothing available now; try again */
  TB_ENOENT = -6,    /**< a named thing does not exist */
  TB_ERANGE = -7,    /**< a value is outside its allowed range */
  TB_ESTATE = -8,    /**< the object is not in a state that allows the call */
  TB_EPARSE = -9,    /**< input (file, frame, sample) could not be parsed */
  TB_ENOSPC = -10,   /**< a buffer or table is full */
  TB_ESOLVER = -11,  /**< the numerical solver failed */
  TB_EFAULT = -12,   /**< a device reported a fault */
  TB_ENOTSUP = -13,  /**< not supported on this system or build */
  TB_EBUSOFF = -14,  /**< the CAN controller is bus-off */
  TB_EPROTO = -15,   /**< a protocol rule was broken by a peer */
};

/**
 * Text for a return code.
 * @param ret a tb_ret value (0 or negative)
 * @return a static string, never NULL. Does not allocate; cycle-safe.
 */
const char *tb_strerror(int ret);

#ifdef __cplusplus
}
#endif
#endif
