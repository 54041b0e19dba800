/* SPDX-License-Identifier: Apache-2.0 */
/* tb_topics: the DDS topic names, types and QoS of trackbench, in one place. */
#ifndef TB_TOPICS_H
#define TB_TOPICS_H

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
  TB_TOPIC_RECORDER_STATUS, /**< tb::RecorderStatus, key recorder_id, 1 Hz */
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

#ifdef __cplusplus
}
#endif
#endif
