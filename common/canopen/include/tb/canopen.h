/* SPDX-License-Identifier: Apache-2.0 */
/* CANopen subset (CiA 301 + CiA 402) for the bench: codecs, master, drive and sensor nodes. */
#ifndef TB_CANOPEN_H
#define TB_CANOPEN_H

/*
 * The library does no I/O. Received frames come in with a time stamp
 * (tb_co_*_process_rx), frames to send go out of tb_co_*_tick into a caller-provided
 * array, and time is always an argument in nanoseconds on any monotonic clock, so that
 * tests run on simulated time. No function allocates; every function except the
 * *_init and *_fini functions is cycle-safe (bounded time, no locks, no system calls).
 * Objects are owned by the caller and are not thread-safe: use one from one thread.
 *
 * The object map, COB-IDs, PDO mappings, scaling and timing are in docs/can.md.
 * Structure fields are shown so that the caller can own the memory; read them only
 * through the functions unless a field is documented as readable.
 */

#include <linux/can.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------
 * CiA 301 identifiers and constants
 * --------------------------------------------------------------------------------- */

/** COB-ID function codes (CiA 301 pre-defined connection set); add the node id. */
#define TB_CO_COB_NMT     0x000u
#define TB_CO_COB_SYNC    0x080u
#define TB_CO_COB_EMCY    0x080u /**< + node id 1..127 */
#define TB_CO_COB_TPDO1   0x180u
#define TB_CO_COB_RPDO1   0x200u
#define TB_CO_COB_TPDO2   0x280u
#define TB_CO_COB_RPDO2   0x300u
#define TB_CO_COB_TPDO3   0x380u
#define TB_CO_COB_RPDO3   0x400u
#define TB_CO_COB_TPDO4   0x480u
#define TB_CO_COB_RPDO4   0x500u
#define TB_CO_COB_SDO_TX  0x580u /**< server -> client (response) */
#define TB_CO_COB_SDO_RX  0x600u /**< client -> server (request) */
#define TB_CO_COB_HB      0x700u
#define TB_CO_NODE_ID_MAX 127u

/** NMT command specifiers (byte 0 of an NMT frame). */
enum tb_co_nmt_cmd {
  TB_CO_NMT_START = 0x01,
  TB_CO_NMT_STOP = 0x02,
  TB_CO_NMT_ENTER_PREOP = 0x80,
  TB_CO_NMT_RESET_NODE = 0x81,
  TB_CO_NMT_RESET_COMM = 0x82,
};

/** NMT states as carried by the heartbeat (byte 0 of a 0x700+id frame). */
enum tb_co_nmt_state {
  TB_CO_NMT_BOOTUP = 0x00,
  TB_CO_NMT_STOPPED = 0x04,
  TB_CO_NMT_OPERATIONAL = 0x05,
  TB_CO_NMT_PREOP = 0x7F,
};

/** SDO abort codes used here (CiA 301). */
#define TB_CO_SDO_ABORT_TOGGLE     0x05030000u /**< toggle bit not alternated */
#define TB_CO_SDO_ABORT_TIMEOUT    0x05040000u /**< SDO protocol timed out */
#define TB_CO_SDO_ABORT_CS         0x05040001u /**< command specifier not valid or unknown */
#define TB_CO_SDO_ABORT_ACCESS     0x06010000u /**< unsupported access to an object */
#define TB_CO_SDO_ABORT_WRITE_ONLY 0x06010001u /**< attempt to read a write-only object */
#define TB_CO_SDO_ABORT_READ_ONLY  0x06010002u /**< attempt to write a read-only object */
#define TB_CO_SDO_ABORT_NO_OBJECT  0x06020000u /**< object does not exist */
#define TB_CO_SDO_ABORT_LENGTH     0x06070010u /**< data type does not match, length */
#define TB_CO_SDO_ABORT_NO_SUB     0x06090011u /**< sub-index does not exist */
#define TB_CO_SDO_ABORT_RANGE      0x06090030u /**< value range of parameter exceeded */
#define TB_CO_SDO_ABORT_GENERAL    0x08000000u /**< general error */
#define TB_CO_SDO_ABORT_STATE      0x08000022u /**< not possible in the present device state */

/** EMCY error codes used here (CiA 301 / CiA 402). */
#define TB_CO_EMCY_NO_ERROR  0x0000u /**< error reset or no error */
#define TB_CO_EMCY_GENERIC   0x1000u
#define TB_CO_EMCY_CURRENT   0x2300u /**< current, device output side */
#define TB_CO_EMCY_VOLTAGE   0x3200u /**< voltage inside the device (DC link) */
#define TB_CO_EMCY_TEMP      0x4200u /**< device temperature */
#define TB_CO_EMCY_HEARTBEAT 0x8130u /**< life guard or heartbeat error */
#define TB_CO_EMCY_RPDO_LEN  0x8210u /**< PDO not processed due to length error */
#define TB_CO_EMCY_SENSOR    0x5030u /**< device hardware, sensor */

/** Error register bits (object 0x1001, byte 2 of EMCY). */
#define TB_CO_ERR_REG_GENERIC 0x01u
#define TB_CO_ERR_REG_CURRENT 0x02u
#define TB_CO_ERR_REG_VOLTAGE 0x04u
#define TB_CO_ERR_REG_TEMP    0x08u
#define TB_CO_ERR_REG_COMM    0x10u

/* ---------------------------------------------------------------------------------
 * Codecs. Encoders fill a struct can_frame (standard 11-bit identifier, can_dlc set,
 * unused data bytes zero) and return 0 or TB_EINVAL (NULL, node id out of 1..127,
 * value out of range). Decoders check the identifier, DLC and contents and return 0,
 * TB_ENOENT (the identifier is not this kind of frame) or TB_EPARSE (right identifier,
 * wrong DLC or contents). None allocates; all are cycle-safe.
 * --------------------------------------------------------------------------------- */

/** An NMT command: to node_id (1..127) or to all nodes (0). DLC 2. */
TB_MUST_CHECK int tb_co_nmt_encode(struct can_frame *f, enum tb_co_nmt_cmd cmd, uint8_t node_id);
TB_MUST_CHECK int tb_co_nmt_decode(const struct can_frame *f, enum tb_co_nmt_cmd *cmd,
                                   uint8_t *node_id);

/** SYNC without counter (DLC 0). The decoder also accepts the 1-byte counter form. */
TB_MUST_CHECK int tb_co_sync_encode(struct can_frame *f);
TB_MUST_CHECK int tb_co_sync_decode(const struct can_frame *f);

/** Heartbeat (and boot-up, state 0x00) of node_id. DLC 1. */
TB_MUST_CHECK int tb_co_hb_encode(struct can_frame *f, uint8_t node_id, enum tb_co_nmt_state st);
TB_MUST_CHECK int tb_co_hb_decode(const struct can_frame *f, uint8_t *node_id,
                                  enum tb_co_nmt_state *st);

/** Emergency message: error code, error register, 5 manufacturer bytes. DLC 8. */
struct tb_co_emcy {
  uint16_t code;
  uint8_t reg;
  uint8_t mfr[5];
};
TB_MUST_CHECK int tb_co_emcy_encode(struct can_frame *f, uint8_t node_id,
                                    const struct tb_co_emcy *e);
TB_MUST_CHECK int tb_co_emcy_decode(const struct can_frame *f, uint8_t *node_id,
                                    struct tb_co_emcy *e);

/** Expedited SDO message kinds (segmented and block transfers are not supported). */
enum tb_co_sdo_kind {
  TB_CO_SDO_DOWNLOAD_REQ = 1, /**< client writes value (size 1..4 bytes) */
  TB_CO_SDO_DOWNLOAD_RSP,     /**< server confirms a write */
  TB_CO_SDO_UPLOAD_REQ,       /**< client asks for a value */
  TB_CO_SDO_UPLOAD_RSP,       /**< server returns value (size 1..4 bytes) */
  TB_CO_SDO_ABORT,            /**< either side aborts; abort_code set */
};

/** One expedited SDO message. value holds the data little-endian-decoded. */
struct tb_co_sdo {
  enum tb_co_sdo_kind kind;
  uint16_t index;
  uint8_t sub;
  uint8_t size;        /**< bytes of value: 1..4 for DOWNLOAD_REQ/UPLOAD_RSP, else 0 */
  uint32_t value;      /**< data for DOWNLOAD_REQ/UPLOAD_RSP */
  uint32_t abort_code; /**< for ABORT */
};

/**
 * Encode an SDO message. A request (DOWNLOAD_REQ, UPLOAD_REQ, or ABORT sent by the
 * client) goes to 0x600+node_id, a response (DOWNLOAD_RSP, UPLOAD_RSP, or ABORT from the
 * server) to 0x580+node_id: from_server selects the direction for ABORT. DLC 8.
 */
TB_MUST_CHECK int tb_co_sdo_encode(struct can_frame *f, uint8_t node_id, bool from_server,
                                   const struct tb_co_sdo *s);
/**
 * Decode an SDO frame (0x580+id or 0x600+id). *from_server tells which. Returns
 * TB_EPARSE for DLC != 8 or a command specifier that is not an expedited initiate or an
 * abort (segment requests, block transfers, non-expedited initiates); in that case
 * s->index and s->sub are still filled when the frame has them, so that a server can
 * abort with TB_CO_SDO_ABORT_CS.
 */
TB_MUST_CHECK int tb_co_sdo_decode(const struct can_frame *f, uint8_t *node_id, bool *from_server,
                                   struct tb_co_sdo *s);

/* PDO mappings of this bench (fixed; docs/can.md). All little-endian, DLC 8. */

/** RPDO1 to the drive (0x200+id): 0x6040 controlword, 0x6071 target torque, 0x60FF. */
struct tb_co_drive_rpdo {
  uint16_t controlword;
  int16_t target_torque_pm; /**< per mille of rated torque 0x6076 */
  int32_t target_velocity;  /**< 1e-4 rad/s (TB_CO_VEL_UNIT_RAD_S), used in CSV */
};
/** TPDO1 from the drive (0x180+id): 0x6041 statusword, 0x6077 torque, 0x606C velocity. */
struct tb_co_drive_tpdo {
  uint16_t statusword;
  int16_t torque_actual_pm; /**< per mille of rated torque */
  int32_t velocity_actual;  /**< 1e-4 rad/s, motor shaft */
};
/** TPDO1 from the torque meter/encoder (0x180+id): 0x2010 torque, 0x2011 speed. */
struct tb_co_sensor_tpdo {
  int32_t shaft_torque; /**< 1e-3 N*m (TB_CO_TORQUE_UNIT_NM), sprocket-side shaft */
  int32_t shaft_speed;  /**< 1e-4 rad/s, sprocket-side shaft */
};

TB_MUST_CHECK int tb_co_drive_rpdo_encode(struct can_frame *f, uint8_t node_id,
                                          const struct tb_co_drive_rpdo *p);
TB_MUST_CHECK int tb_co_drive_rpdo_decode(const struct can_frame *f, uint8_t node_id,
                                          struct tb_co_drive_rpdo *p);
TB_MUST_CHECK int tb_co_drive_tpdo_encode(struct can_frame *f, uint8_t node_id,
                                          const struct tb_co_drive_tpdo *p);
TB_MUST_CHECK int tb_co_drive_tpdo_decode(const struct can_frame *f, uint8_t node_id,
                                          struct tb_co_drive_tpdo *p);
TB_MUST_CHECK int tb_co_sensor_tpdo_encode(struct can_frame *f, uint8_t node_id,
                                           const struct tb_co_sensor_tpdo *p);
TB_MUST_CHECK int tb_co_sensor_tpdo_decode(const struct can_frame *f, uint8_t node_id,
                                           struct tb_co_sensor_tpdo *p);

/* ---------------------------------------------------------------------------------
 * Scaling (docs/can.md). Conversions saturate to the integer range and round to the
 * nearest step. Cycle-safe, no allocation.
 * --------------------------------------------------------------------------------- */

#define TB_CO_VEL_UNIT_RAD_S 1e-4 /**< one count of 0x606C / 0x60FF / sensor speed */
#define TB_CO_TORQUE_UNIT_NM 1e-3 /**< one count of the sensor shaft torque */

/**
 * Sprocket-side torque [N*m] to drive per mille of rated torque: motor torque is
 * torque_nm / gear_ratio (reducer ratio, motor turns per sprocket turn), then
 * 1000 * motor / rated. Resolution at the sprocket: gear_ratio * rated_torque_nm / 1000.
 * @return 0; TB_ERANGE when the result was clamped to +-32767 (still written);
 *         TB_EINVAL for NULL, non-finite input, gear_ratio <= 0 or rated_torque_nm <= 0.
 */
TB_MUST_CHECK int tb_co_torque_nm_to_pm(double torque_nm, double gear_ratio, double rated_torque_nm,
                                        int16_t *pm);
/** Inverse of tb_co_torque_nm_to_pm: per mille to sprocket-side N*m (0 on bad args). */
double tb_co_torque_pm_to_nm(int16_t pm, double gear_ratio, double rated_torque_nm);
/** rad/s to 1e-4 rad/s counts. 0 or TB_ERANGE (clamped) or TB_EINVAL (NULL, NaN). */
TB_MUST_CHECK int tb_co_velocity_from_rad_s(double speed_rad_s, int32_t *counts);
double tb_co_velocity_to_rad_s(int32_t counts);
/** N*m to 1e-3 N*m counts (sensor torque). 0, TB_ERANGE (clamped) or TB_EINVAL. */
TB_MUST_CHECK int tb_co_shaft_torque_from_nm(double torque_nm, int32_t *counts);
double tb_co_shaft_torque_to_nm(int32_t counts);

/* ---------------------------------------------------------------------------------
 * Bus load
 * --------------------------------------------------------------------------------- */

/**
 * Worst-case bits on the wire of a standard-identifier data frame with dlc data bytes,
 * including worst-case stuff bits and the 3-bit interframe space:
 * 47 + 8*dlc + floor((34 + 8*dlc - 1) / 4) (Davis, Burns, Bril, Lukkien 2007). dlc > 8
 * is treated as 8.
 */
unsigned tb_co_frame_bits_worst(unsigned dlc);

/**
 * Bus load [0..) of the bench's fixed cyclic traffic on one bus (docs/can.md): per SYNC
 * one SYNC (DLC 0), the drive RPDO1, the drive TPDO1 and the sensor TPDO1 (DLC 8 each);
 * plus 3 heartbeats (master, drive, sensor; DLC 1) every heartbeat_period_s
 * (0: none). SDO and EMCY are sporadic and not counted.
 * @param sync_rate_hz control (SYNC) rate, > 0
 * @param bitrate_bps bus bit rate, > 0
 * @param heartbeat_period_s heartbeat producer period, >= 0
 * @param load out: fraction of the bit rate (0.46 means 46 %)
 * @return 0 or TB_EINVAL. Cycle-safe.
 */
TB_MUST_CHECK int tb_co_bus_load(double sync_rate_hz, double bitrate_bps, double heartbeat_period_s,
                                 double *load);
/** The bench refuses configurations whose tb_co_bus_load exceeds this fraction. */
#define TB_CO_BUS_LOAD_MAX 0.60

/* ---------------------------------------------------------------------------------
 * CiA 402 power state machine
 * --------------------------------------------------------------------------------- */

enum tb_co402_state {
  TB_CO402_NOT_READY = 0, /**< not ready to switch on */
  TB_CO402_SWITCH_ON_DISABLED,
  TB_CO402_READY_TO_SWITCH_ON,
  TB_CO402_SWITCHED_ON,
  TB_CO402_OPERATION_ENABLED,
  TB_CO402_QUICK_STOP_ACTIVE,
  TB_CO402_FAULT_REACTION_ACTIVE,
  TB_CO402_FAULT,
  TB_CO402_UNKNOWN, /**< statusword matches no pattern (decode only) */
};

/** Controlword commands (CiA 402 device control commands), as decoded from bits 0-3, 7. */
enum tb_co402_cmd {
  TB_CO402_CMD_NONE = 0,         /**< bit pattern that is no command */
  TB_CO402_CMD_SHUTDOWN,         /**< 0xxx x110 */
  TB_CO402_CMD_SWITCH_ON,        /**< 0xxx 0111 (also "disable operation") */
  TB_CO402_CMD_ENABLE_OPERATION, /**< 0xxx 1111 (also "switch on + enable operation") */
  TB_CO402_CMD_DISABLE_VOLTAGE,  /**< 0xxx xx0x */
  TB_CO402_CMD_QUICK_STOP,       /**< 0xxx x01x */
  TB_CO402_CMD_FAULT_RESET,      /**< 1xxx xxxx */
};

/** Controlword bits and values the master sends. */
#define TB_CO402_CW_SHUTDOWN     0x0006u
#define TB_CO402_CW_SWITCH_ON    0x0007u
#define TB_CO402_CW_ENABLE_OP    0x000Fu
#define TB_CO402_CW_DISABLE_VOLT 0x0000u
#define TB_CO402_CW_QUICK_STOP   0x0002u
#define TB_CO402_CW_FAULT_RESET  0x0080u

/** Statusword bits besides the state pattern. */
#define TB_CO402_SW_VOLTAGE_ENABLED 0x0010u
#define TB_CO402_SW_WARNING         0x0080u
#define TB_CO402_SW_REMOTE          0x0200u
#define TB_CO402_SW_TARGET_REACHED  0x0400u
#define TB_CO402_SW_FOLLOWING       0x1000u /**< CST/CSV: drive follows the command value */

/** Modes of operation (0x6060 / 0x6061). */
enum tb_co402_mode {
  TB_CO402_MODE_CSV = 9,  /**< cyclic synchronous velocity */
  TB_CO402_MODE_CST = 10, /**< cyclic synchronous torque */
};

/** Decode the command in a controlword (fault reset takes precedence: bit 7 set). */
enum tb_co402_cmd tb_co402_cmd_decode(uint16_t controlword);
/** State from a statusword (CiA 402 table of statusword patterns). */
enum tb_co402_state tb_co402_state_decode(uint16_t statusword);
/** State pattern bits (0-3, 5, 6) of a statusword for state (0 for UNKNOWN). */
uint16_t tb_co402_state_bits(enum tb_co402_state state);
/** Name of a state, e.g. "operation enabled"; static, never NULL. */
const char *tb_co402_state_name(enum tb_co402_state state);

/**
 * The transition a controlword causes from state, for a drive whose quick stop option
 * code is 2 (slow down on quick stop ramp, then switch on disabled) as on this bench.
 * Returns the next state; *transition gets the CiA 402 transition number (2..12, 15, or
 * 3+4 reported as 34 for switch on + enable operation from ready to switch on), 0 if the
 * command is not allowed in this state and is ignored (the state is returned
 * unchanged). Fault reset is a rising edge of bit 7: prev_controlword is the previous
 * controlword the drive received. Automatic transitions (0, 1, 12 ramp done, 13 fault,
 * 14) are not caused by controlwords and are made by the drive node.
 */
enum tb_co402_state tb_co402_next(enum tb_co402_state state, uint16_t controlword,
                                  uint16_t prev_controlword, int *transition);

/* ---------------------------------------------------------------------------------
 * Shared node parts (internal; shown for caller-owned storage)
 * --------------------------------------------------------------------------------- */

#define TB_CO_TXQ_LEN 16

/** Fixed-capacity queue of frames to send; full -> frame dropped and counted. */
struct tb_co_txq {
  struct can_frame f[TB_CO_TXQ_LEN];
  unsigned head, count;
  uint64_t dropped;
};

/** Receive statistics of a node or master (readable). */
struct tb_co_rx_stats {
  uint64_t frames;    /**< every frame handed to process_rx */
  uint64_t handled;   /**< frames that were decoded and acted on */
  uint64_t malformed; /**< known COB-ID but wrong DLC / contents (ignored) */
  uint64_t unknown;   /**< COB-ID not for this node (ignored) */
  uint64_t rtr_err;   /**< RTR, error or extended-identifier frames (ignored) */
  /* The last malformed frame, for the log (tb_co_rx_describe). */
  const char *last_bad_why; /**< static text, NULL if none yet */
  uint32_t last_bad_id;
  uint8_t last_bad_dlc;
  int64_t last_bad_t_ns;
};

/**
 * Describe the last malformed frame of s into buf, e.g.
 * "COB-ID 0x182 DLC 7 at t=1.234567890 s: PDO DLC is not 8". Returns the length as
 * snprintf does, or 0 with buf = "" if there was none. Does not allocate; cycle-safe, but
 * meant for the logging thread (copy the stats out first).
 */
int tb_co_rx_describe(const struct tb_co_rx_stats *s, char *buf, size_t len);

/** CiA 301 slave part shared by the drive and the sensor node (internal). */
struct tb_co_slave {
  uint8_t node_id;
  enum tb_co_nmt_state nmt;
  bool booted; /**< boot-up sent */
  uint16_t hb_producer_ms;
  int64_t hb_next_ns;
  uint32_t hb_consumer; /**< 0x1016:01: node id << 16 | time in ms; 0 disabled */
  bool hb_cons_active;  /**< first heartbeat of the consumed node seen */
  bool hb_cons_lost;
  int64_t hb_cons_last_ns;
  uint8_t err_reg;              /**< 0x1001 */
  uint8_t err_reg_app;          /**< bits held by the device application (drive fault) */
  uint16_t hb_producer_default; /**< restored by NMT reset communication */
  uint32_t hb_consumer_default;
  struct tb_co_txq txq;
  struct tb_co_rx_stats rx;
};

/* ---------------------------------------------------------------------------------
 * Drive node (device side, bench simulator)
 * --------------------------------------------------------------------------------- */

struct tb_co_drive_cfg {
  uint8_t node_id;            /**< 1..127 */
  double rated_torque_nm;     /**< initial 0x6076 (stored in mN*m), > 0 */
  uint16_t hb_producer_ms;    /**< initial 0x1017; 0 none */
  uint32_t hb_consumer;       /**< initial 0x1016:01 (id << 16 | ms); 0 none */
  int64_t quick_stop_ramp_ns; /**< quick stop / fault reaction: torque ramp to zero, >= 0 */
};

/** What the drive asks of the simulated motor (readable). */
struct tb_co_drive_output {
  bool torque_on;          /**< power stage enabled (operation enabled or ramping) */
  enum tb_co402_mode mode; /**< 0x6061 */
  double torque_nm;        /**< commanded motor torque (motor side) in CST/ramps */
  double velocity_rad_s;   /**< commanded velocity in CSV (motor side) */
};

struct tb_co_drive {
  struct tb_co_slave s;
  enum tb_co402_state state;
  uint16_t controlword, prev_controlword; /**< last applied controlword and its predecessor */
  int8_t mode;                            /**< 0x6060 */
  int8_t mode_display;                    /**< 0x6061 */
  int16_t target_torque_pm;               /**< 0x6071 */
  int32_t target_velocity;                /**< 0x60FF */
  uint32_t rated_torque_mnm;              /**< 0x6076 */
  int16_t torque_actual_pm;               /**< 0x6077 */
  int32_t velocity_actual;                /**< 0x606C */
  bool rpdo_pending;                      /**< RPDO received, applied at the next SYNC */
  struct tb_co_drive_rpdo rpdo;
  uint32_t rated_torque_default_mnm;
  int64_t quick_stop_ramp_ns;
  int64_t ramp_start_ns; /**< start of the quick stop / fault reaction ramp */
  int16_t ramp_from_pm;  /**< torque at the ramp start */
  int32_t ramp_from_vel; /**< velocity command at the ramp start */
  int64_t now_ns;        /**< time of the frame being processed */
  uint16_t fault_code;   /**< EMCY code of the active fault (0x603F), 0 none */
  int last_transition;   /**< CiA 402 transition number of the last state change */
  uint64_t transitions;  /**< state changes so far */
};

/** Initialise a drive in NMT boot-up / CiA 402 switch on disabled (after transitions 0,
 *  1). Boot-up is sent by the first tick. 0 or TB_EINVAL (NULL, node id outside 1..127,
 *  rated torque outside (0, 4e6] N*m, negative ramp, bad consumer entry); the caller
 *  validates and reports its own config. Does not allocate. */
TB_MUST_CHECK int tb_co_drive_init(struct tb_co_drive *d, const struct tb_co_drive_cfg *cfg);
void tb_co_drive_fini(struct tb_co_drive *d);
/** Hand one received frame (time t_ns) to the drive. Frames that are not for it, or
 *  malformed ones, are counted in s.rx and ignored. Returns 0, or TB_EINVAL for NULL. */
TB_MUST_CHECK int tb_co_drive_process_rx(struct tb_co_drive *d, const struct can_frame *f,
                                         int64_t t_ns);
/** Advance to t_ns (heartbeat producer/consumer, quick stop ramp) and take up to max
 *  frames to send into out; *n gets the count. Frames left over stay queued for the next
 *  call. 0 or TB_EINVAL. */
TB_MUST_CHECK int tb_co_drive_tick(struct tb_co_drive *d, int64_t t_ns, struct can_frame *out,
                                   size_t max, size_t *n);
/** Actual values from the simulator (motor side), sampled into TPDO1 at each SYNC.
 *  0, TB_ERANGE (clamped to the object range, still stored) or TB_EINVAL. */
TB_MUST_CHECK int tb_co_drive_set_actual(struct tb_co_drive *d, double torque_nm,
                                         double velocity_rad_s);
/** Raise a drive fault with an EMCY code (!= 0): fault reaction (torque ramp), then fault;
 *  an EMCY is sent. 0, TB_EINVAL. */
TB_MUST_CHECK int tb_co_drive_raise_fault(struct tb_co_drive *d, uint16_t emcy_code,
                                          uint8_t err_reg_bits, int64_t t_ns);
/** The command for the simulated motor at t_ns. */
void tb_co_drive_output(const struct tb_co_drive *d, int64_t t_ns, struct tb_co_drive_output *o);
/** Current CiA 402 state. */
enum tb_co402_state tb_co_drive_state(const struct tb_co_drive *d);
/** Statusword as it would be sent now. */
uint16_t tb_co_drive_statusword(const struct tb_co_drive *d);

/* ---------------------------------------------------------------------------------
 * Torque meter / encoder node (device side)
 * --------------------------------------------------------------------------------- */

struct tb_co_sensor_cfg {
  uint8_t node_id;         /**< 1..127 */
  uint16_t hb_producer_ms; /**< initial 0x1017; 0 none */
};

struct tb_co_sensor {
  struct tb_co_slave s;
  int32_t shaft_torque; /**< 0x2010, 1e-3 N*m */
  int32_t shaft_speed;  /**< 0x2011, 1e-4 rad/s */
};

/** Initialise a sensor node (NMT boot-up; the boot-up frame goes out with the first tick;
 *  no heartbeat consumer). 0 or TB_EINVAL (NULL, node id outside 1..127). Does not
 *  allocate. */
TB_MUST_CHECK int tb_co_sensor_init(struct tb_co_sensor *s, const struct tb_co_sensor_cfg *cfg);
void tb_co_sensor_fini(struct tb_co_sensor *s);
/** Hand one received frame (time t_ns) to the sensor: NMT, SYNC (queues TPDO1 while
 *  operational), SDO requests. Other frames are counted in s.rx and ignored. 0 or
 *  TB_EINVAL. Cycle-safe. */
TB_MUST_CHECK int tb_co_sensor_process_rx(struct tb_co_sensor *s, const struct can_frame *f,
                                          int64_t t_ns);
/** Advance to t_ns (boot-up, heartbeat producer) and take up to max queued frames into
 *  out (*n set); the rest stays queued. 0 or TB_EINVAL. Cycle-safe. */
TB_MUST_CHECK int tb_co_sensor_tick(struct tb_co_sensor *s, int64_t t_ns, struct can_frame *out,
                                    size_t max, size_t *n);
/** Shaft torque [N*m] and speed [rad/s] (sprocket side) from the simulator. 0, TB_ERANGE
 *  (clamped), TB_EINVAL. */
TB_MUST_CHECK int tb_co_sensor_set_actual(struct tb_co_sensor *s, double torque_nm,
                                          double speed_rad_s);
/** Report a sensor fault (EMCY code != 0) or its end (code 0: EMCY "no error"); the
 *  EMCY is queued and 0x1001 updated. 0 or TB_EINVAL. Cycle-safe. */
TB_MUST_CHECK int tb_co_sensor_report(struct tb_co_sensor *s, uint16_t emcy_code);

/* ---------------------------------------------------------------------------------
 * Master (load station)
 * --------------------------------------------------------------------------------- */

struct tb_co_master_cfg {
  uint8_t master_node_id;           /**< node id of the master's own heartbeat, 1..127 */
  uint8_t drive_node_id;            /**< 1..127 */
  uint8_t sensor_node_id;           /**< 1..127, != drive */
  int64_t sync_period_ns;           /**< SYNC / control period, > 0 */
  uint16_t master_hb_ms;            /**< master heartbeat producer period, 1..65535 */
  uint16_t drive_hb_ms;             /**< drive 0x1017 written at start-up, 1..65535 */
  uint16_t sensor_hb_ms;            /**< sensor 0x1017 written at start-up, 1..65535 */
  uint16_t drive_hb_timeout_ms;     /**< master's consumer time for the drive, > drive_hb_ms */
  uint16_t sensor_hb_timeout_ms;    /**< master's consumer time for the sensor, > sensor_hb_ms */
  uint16_t drive_master_timeout_ms; /**< drive's 0x1016 consumer time for the master,
                                         > master_hb_ms */
  int64_t sdo_timeout_ns;           /**< per SDO request, > 0 */
  unsigned sdo_retries;             /**< retries after a timeout, before start-up fails */
  int64_t boot_timeout_ns;          /**< wait for boot-up after NMT reset, > 0 */
  double rated_torque_nm;           /**< motor rated torque, written to 0x6076, > 0 */
  double gear_ratio;                /**< reducer ratio motor:sprocket, > 0 */
  enum tb_co402_mode mode;          /**< CST or CSV, written to 0x6060 */
  double bitrate_bps;               /**< bus bit rate; > 0: refuse configurations whose
                                         tb_co_bus_load exceeds TB_CO_BUS_LOAD_MAX; 0: no check */
};

/** Start-up and run phases of the master. */
enum tb_co_master_phase {
  TB_CO_MASTER_RESET = 0, /**< NMT reset communication sent, waiting for boot-ups */
  TB_CO_MASTER_CONFIG,    /**< SDO configuration of the nodes */
  TB_CO_MASTER_RUNNING,   /**< NMT start sent; SYNC and PDOs */
  TB_CO_MASTER_FAILED,    /**< start-up failed (SDO abort/timeout, boot timeout) */
  TB_CO_MASTER_STOPPED,   /**< tb_co_master_stop: NMT stop sent, no SYNC, heartbeat goes on */
};

/** What the station asks of the drive. */
enum tb_co_master_request {
  TB_CO_REQ_DISABLE = 0, /**< ready to switch on, no torque (the initial request) */
  TB_CO_REQ_ENABLE,      /**< operation enabled in the configured mode */
  TB_CO_REQ_QUICK_STOP,  /**< quick stop, the drive then stays switch on disabled */
};

/** Fault flags (tb_co_master_status.faults). */
#define TB_CO_FAULT_DRIVE_HB    0x0001u /**< drive heartbeat timed out */
#define TB_CO_FAULT_SENSOR_HB   0x0002u /**< sensor heartbeat timed out */
#define TB_CO_FAULT_DRIVE_EMCY  0x0004u /**< drive sent an EMCY with code != 0 */
#define TB_CO_FAULT_SENSOR_EMCY 0x0008u /**< sensor sent an EMCY with code != 0 */
#define TB_CO_FAULT_DRIVE_STATE 0x0010u /**< drive statusword says fault / fault reaction */
#define TB_CO_FAULT_STARTUP     0x0020u /**< start-up failed; see startup_error */
#define TB_CO_FAULT_NMT         0x0040u /**< a node left operational while running */

/** Snapshot for the station (readable). Torques sprocket side, N*m. */
struct tb_co_master_status {
  enum tb_co_master_phase phase;
  enum tb_co402_state drive_state;
  uint16_t statusword;
  uint32_t faults;          /**< TB_CO_FAULT_* bits, sticky until fault reset */
  uint16_t drive_emcy_code; /**< last EMCY code of the drive (0 none / reset) */
  uint16_t sensor_emcy_code;
  int startup_error;           /**< TB_E* of a failed start-up, else 0 */
  uint32_t startup_abort_code; /**< SDO abort code of a failed start-up, else 0 */
  uint16_t startup_index;      /**< object of the failed SDO */
  uint8_t startup_sub;
  enum tb_co_nmt_state drive_nmt, sensor_nmt;
  double drive_torque_nm;      /**< 0x6077 converted to the sprocket side */
  double drive_velocity_rad_s; /**< 0x606C, motor side */
  double shaft_torque_nm;      /**< sensor */
  double shaft_speed_rad_s;    /**< sensor */
  int64_t drive_pdo_t_ns;      /**< receive time of the last drive TPDO (-1 none) */
  int64_t sensor_pdo_t_ns;
  uint64_t syncs;            /**< SYNC frames produced */
  uint64_t sync_late;        /**< ticks more than half a period late (a SYNC was skipped) */
  uint64_t drive_pdo_missed; /**< SYNCs after which no drive TPDO came before the next */
  uint64_t sensor_pdo_missed;
  uint64_t sdo_aborts, sdo_timeouts, sdo_unexpected;
  uint64_t hb_timeouts;
  uint64_t drive_dropouts; /**< the drive left operation enabled by itself; the request
                              was set to DISABLE (the station must enable again) */
  uint64_t cmd_clamped;    /**< RPDOs whose command was clamped to the object range */
  uint64_t txq_dropped;
  struct tb_co_rx_stats rx;
};

/** One step of the start-up SDO sequence (internal). */
struct tb_co_sdo_step {
  uint8_t node_id;
  bool write;
  uint16_t index;
  uint8_t sub;
  uint8_t size;
  uint32_t value; /**< to write, or expected on read */
};

#define TB_CO_MASTER_MAX_STEPS 12

struct tb_co_master {
  struct tb_co_master_cfg cfg;
  struct tb_co_master_status st;
  struct tb_co_sdo_step steps[TB_CO_MASTER_MAX_STEPS];
  unsigned n_steps, step;
  bool sdo_in_flight;
  int64_t sdo_deadline_ns;
  unsigned sdo_tries;
  bool started;
  int64_t phase_deadline_ns;
  bool drive_booted, sensor_booted;
  int64_t next_sync_ns, next_hb_ns;
  int64_t drive_hb_last_ns, sensor_hb_last_ns;
  bool drive_hb_lost, sensor_hb_lost;
  int64_t run_start_ns; /**< time NMT start was sent */
  bool drive_pdo_since_sync, sensor_pdo_since_sync;
  enum tb_co_master_request req;
  bool fault_reset_req;
  uint16_t last_cw;
  double torque_cmd_nm; /**< sprocket side */
  double velocity_cmd_rad_s;
  struct tb_co_txq txq;
};

/**
 * Check cfg and initialise m. Does not allocate. On bad input returns TB_EINVAL and, if
 * err/err_len are given, writes "field: value is ... (allowed ...)" into err.
 */
TB_MUST_CHECK int tb_co_master_init(struct tb_co_master *m, const struct tb_co_master_cfg *cfg,
                                    char *err, size_t err_len);
void tb_co_master_fini(struct tb_co_master *m);
/** Hand one received frame to the master: heartbeats, EMCY, drive/sensor TPDOs, SDO
 *  responses. Others are counted and ignored. 0 or TB_EINVAL (NULL). */
TB_MUST_CHECK int tb_co_master_process_rx(struct tb_co_master *m, const struct can_frame *f,
                                          int64_t t_ns);
/**
 * Advance to t_ns: start-up (NMT reset, SDO configuration, NMT start), heartbeat
 * production and timeout detection, and when running and t_ns has reached the next
 * SYNC time, the drive RPDO1 with the current command followed by the SYNC. Up to max
 * frames go into out (*n set); the rest stays queued. Call it once per SYNC period; a
 * call up to half a period before the SYNC time sends that SYNC, so wake-up jitter below
 * half a period gives exactly one SYNC per call. 0 or TB_EINVAL.
 */
TB_MUST_CHECK int tb_co_master_tick(struct tb_co_master *m, int64_t t_ns, struct can_frame *out,
                                    size_t max, size_t *n);
/** Set the drive request (enable / disable / quick stop). When the drive leaves operation
 *  enabled by itself (fault reaction, lost master heartbeat, NMT), the master turns an
 *  enable request into DISABLE and counts drive_dropouts: it never re-enables a drive
 *  without a new request. 0 or TB_EINVAL. */
TB_MUST_CHECK int tb_co_master_request(struct tb_co_master *m, enum tb_co_master_request req);
/** Ask for a fault reset: the master sends the bit-7 edge while the drive is in fault and
 *  clears its sticky fault flags; the request becomes DISABLE. */
TB_MUST_CHECK int tb_co_master_fault_reset(struct tb_co_master *m);
/** Torque command, sprocket side [N*m] (CST), and velocity command, motor side [rad/s]
 *  (CSV); sent in the next RPDO while operation is enabled, otherwise 0 is sent.
 *  TB_EINVAL for non-finite values. */
TB_MUST_CHECK int tb_co_master_set_command(struct tb_co_master *m, double torque_nm,
                                           double velocity_rad_s);
/** Stop the bus: quick stop request, then NMT stop to all nodes with the next tick; no
 *  more SYNC or PDOs. The drive, losing its PDOs, quick-stops by itself. 0 or TB_EINVAL. */
TB_MUST_CHECK int tb_co_master_stop(struct tb_co_master *m);
/** Run the start-up again (NMT reset communication, SDO configuration, NMT start), e.g.
 *  after FAILED or STOPPED. Counters are kept, fault flags and the request are cleared.
 *  0 or TB_EINVAL. */
TB_MUST_CHECK int tb_co_master_restart(struct tb_co_master *m);
/** Copy the current status. */
void tb_co_master_status(const struct tb_co_master *m, struct tb_co_master_status *st);

#ifdef __cplusplus
}
#endif
#endif
