/* SPDX-License-Identifier: Apache-2.0 */
/* tb_topics: the DDS topic names, types and QoS of trackbench, in one place. */
#ifndef TB_TOPICS_H
#define TB_TOPICS_H

#include <stdbool.h>

#include <dds/dds.h>

#include "tb.h" /* generated from idl/tb.idl */
#include "tb/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Every topic of the system. docs/topics.md is the table of these; keep both true. */
enum tb_topic {
  TB_TOPIC_VEHICLE_PARAMS,  /**< tb::VehicleParams, key vehicle_id, durable */
  TB_TOPIC_SLOPE_PROFILE,   /**< tb::SlopeProfile, key profile_id, durable */
  TB_TOPIC_RUN_CONTROL,     /**< tb::RunControl, no key (latest command), durable */
  TB_TOPIC_STATION_SAMPLES, /**< tb::StationSampleBatch, key side, durable history window */
  TB_TOPIC_STATION_STATUS,  /**< tb::StationStatus, key side, deadline + liveliness */
  TB_TOPIC_BENCH_TRUTH,     /**< tb::BenchTruth, key bench_id, the simulator's true state */
  TB_TOPIC_RECORDER_STATUS, /**< tb::RecorderStatus, key recorder_id, per commit */
  TB_TOPIC_LOCKSTEP_GRANT,  /**< tb::LockstepGrant, no key, tb-master's lock-step time grant */
  TB_TOPIC_ESTOP,           /**< tb::EStop, no key, every sample kept: never dropped */
  TB_TOPIC_MASTER_CLAIM,    /**< tb::MasterClaim, key holder: one scenario master at a time */
  TB_TOPIC_COUNT
};

/** Default DDS partition of a bench; tests use their own. */
#define TB_DEFAULT_PARTITION "trackbench"

/** Station status period and the deadline / liveliness lease that readers hold it to. */
#define TB_STATUS_PERIOD_NS    DDS_MSECS(100)
#define TB_STATUS_DEADLINE_NS  DDS_MSECS(500)
#define TB_LIVELINESS_LEASE_NS DDS_MSECS(3000)

/** Durable sample history kept by each station's writer: at least this long. */
#define TB_SAMPLE_HISTORY_S 10
/** Batches per second a station publishes (each batch holds rate/100 samples). */
#define TB_SAMPLE_BATCHES_PER_S 100

/** Topic name, e.g. "tb_vehicle_params"; NULL for an unknown id. Cycle-safe. */
const char *tb_topic_name(enum tb_topic topic);

/** Type descriptor of the topic's type; NULL for an unknown id. Cycle-safe. */
const dds_topic_descriptor_t *tb_topic_descriptor(enum tb_topic topic);

/**
 * The QoS of a topic, for topic, reader and writer alike: reliability, durability,
 * history, deadline, liveliness, destination order and XCDR1 data representation, as in
 * docs/topics.md. Allocates; free with dds_delete_qos(). Not cycle-safe.
 * @return NULL for an unknown id or out of memory.
 */
dds_qos_t *tb_topic_qos(enum tb_topic topic);

/**
 * Set a QoS's history (DDS_HISTORY_KEEP_LAST with depth, or KEEP_ALL) and, where the QoS is
 * transient-local, its durability service's history to the same: that, not the history,
 * is what a late-joining or restarted reader gets of a writer (its default is KEEP_LAST 1).
 * Use it instead of dds_qset_history on a writer's QoS. Does not allocate; not cycle-safe.
 */
void tb_topic_qos_set_history(dds_qos_t *qos, dds_history_kind_t kind, int32_t depth);

/**
 * Create (or find) the topic on a participant with its QoS.
 * @return the topic entity (> 0) or a negative DDS return code.
 */
dds_entity_t tb_topic_create(dds_entity_t participant, enum tb_topic topic);

/**
 * Create a publisher or subscriber in a partition (NULL: TB_DEFAULT_PARTITION).
 * @return the entity (> 0) or a negative DDS return code.
 */
dds_entity_t tb_topic_publisher(dds_entity_t participant, const char *partition);
dds_entity_t tb_topic_subscriber(dds_entity_t participant, const char *partition);

/* ---- participants: DDS Security on by default (docs/security.md) ------------------------
 *
 * Every program makes its participant with tb_topic_participant(). Unless the insecure
 * mode was asked for, the participant is secured by Cyclone's builtin plugins (PKI-DH
 * authentication, permissions access control, AES-GCM-GMAC cryptography) with the files
 * tb-security makes, found through the environment:
 *   TB_SECURITY_DIR       the bench's folder (default /etc/trackbench/security): ca/,
 *                         governance.p7s, identities/NAME/{cert.pem,key.pem,permissions.p7s}
 *   TB_SECURITY_IDENTITY  the identity NAME to use instead of the program's own
 *   TB_DDS_SECURITY_LIBDIR where libdds_security_{auth,ac,crypto}.so are (default: found
 *                         at build time beside Cyclone DDS)
 *   TB_INSECURE=1         (or --insecure, tb_topic_set_insecure) a plain participant
 * The settings go in as participant QoS properties, which take precedence over any
 * <Security> of CYCLONEDDS_URI; the network settings stay in CYCLONEDDS_URI.
 */

/** getopt_long's value for the shared --insecure option (beside TB_SVC_OPT_VERSION). */
#define TB_TOPIC_OPT_INSECURE 0x10001
#define TB_TOPIC_OPTION_INSECURE                                                                   \
  {                                                                                                \
    "insecure", no_argument, NULL, TB_TOPIC_OPT_INSECURE                                           \
  }

/** Ask for the insecure mode (the --insecure option). No allocation. */
void tb_topic_set_insecure(void);

/** Whether participants are made insecure: --insecure or TB_INSECURE set and not "0". */
bool tb_topic_insecure(void);

/** The security folder: TB_SECURITY_DIR or the default. Static or environment string. */
const char *tb_topic_security_dir(void);

/** The identity a program uses: TB_SECURITY_IDENTITY, or identity when that is unset. */
const char *tb_topic_identity(const char *identity);

/**
 * Create the program's participant on domain as identity (e.g. "master", "station-left",
 * "recorder", "operator"; TB_SECURITY_IDENTITY overrides it). Secured unless insecure mode:
 * then stderr gets a WARNING line and the participant is plain. A missing file or a
 * participant that DDS Security refuses (expired, another CA, bad signature) is reported on
 * stderr, naming the file or identity. Allocates; call at start-up, not in the cycle.
 * @return the participant (> 0) or a negative DDS return code
 *         (DDS_RETCODE_PRECONDITION_NOT_MET: a security file is missing).
 */
dds_entity_t tb_topic_participant(dds_domainid_t domain, const char *identity);

#ifdef __cplusplus
}
#endif
#endif
