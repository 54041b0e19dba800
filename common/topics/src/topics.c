/* SPDX-License-Identifier: Apache-2.0 */
/* Topic names, types and QoS of trackbench (docs/topics.md is the same table in prose). */
#include "tb/topics.h"

#include <stdbool.h>

struct topic_row {
  const char *name;
  const dds_topic_descriptor_t *desc;
};

static const struct topic_row topics[TB_TOPIC_COUNT] = {
    [TB_TOPIC_VEHICLE_PARAMS] = {"tb_vehicle_params", &tb_VehicleParams_desc},
    [TB_TOPIC_SLOPE_PROFILE] = {"tb_slope_profile", &tb_SlopeProfile_desc},
    [TB_TOPIC_RUN_CONTROL] = {"tb_run_control", &tb_RunControl_desc},
    [TB_TOPIC_STATION_SAMPLES] = {"tb_station_samples", &tb_StationSampleBatch_desc},
    [TB_TOPIC_STATION_STATUS] = {"tb_station_status", &tb_StationStatus_desc},
    [TB_TOPIC_BENCH_TRUTH] = {"tb_bench_truth", &tb_BenchTruth_desc},
    [TB_TOPIC_RECORDER_STATUS] = {"tb_recorder_status", &tb_RecorderStatus_desc},
    [TB_TOPIC_LOCKSTEP_GRANT] = {"tb_lockstep_grant", &tb_LockstepGrant_desc},
    [TB_TOPIC_ESTOP] = {"tb_estop", &tb_EStop_desc},
    [TB_TOPIC_MASTER_CLAIM] = {"tb_master_claim", &tb_MasterClaim_desc},
};

const char *tb_topic_name(enum tb_topic topic)
{
  return (unsigned)topic < TB_TOPIC_COUNT ? topics[topic].name : NULL;
}

const dds_topic_descriptor_t *tb_topic_descriptor(enum tb_topic topic)
{
  return (unsigned)topic < TB_TOPIC_COUNT ? topics[topic].desc : NULL;
}

dds_qos_t *tb_topic_qos(enum tb_topic topic)
{
  if ((unsigned)topic >= TB_TOPIC_COUNT)
    return NULL;
  dds_qos_t *qos = dds_create_qos();
  if (!qos)
    return NULL;
  /* XCDR1 only: every type is @final, so other vendors' DDS can read every topic. */
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  /* Reception order: a reader that asks for it matches every writer, including those of
   * vendors without by-source-timestamp (Fast DDS 2.9 offers reception order only). Each
   * instance of every topic has one writer, whose samples arrive in its order anyway; run
   * control (master and tbctl) is told apart by command_seq, the last one received wins
   * (docs/topics.md, "Destination order"). */
  dds_qset_destination_order(qos, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  switch (topic) {
  case TB_TOPIC_VEHICLE_PARAMS:
  case TB_TOPIC_SLOPE_PROFILE:
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    break;
  case TB_TOPIC_RUN_CONTROL:
    /* The master's liveliness is how a running station notices that the master is gone. */
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_STATION_SAMPLES:
    /* Every sample is kept: the writer holds the last TB_SAMPLE_HISTORY_S seconds of
     * batches for late or restarting recorders, and blocks rather than drop. */
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, TB_SAMPLE_HISTORY_S * TB_SAMPLE_BATCHES_PER_S);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_STATION_STATUS:
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_deadline(qos, TB_STATUS_DEADLINE_NS);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_BENCH_TRUTH:
    /* For tests and supervision: reliable, not durable, a short history. */
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 100);
    break;
  case TB_TOPIC_RECORDER_STATUS:
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_LOCKSTEP_GRANT:
    /* The latest grant for late joiners; the master's liveliness frees held stations. */
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_ESTOP:
    /* Every e-stop reaches every station (keep all, reliable), however many come at once
     * and whatever the run-control instance says; volatile: a station started after an
     * e-stop is not stopped by it (it starts idle anyway). */
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    break;
  case TB_TOPIC_MASTER_CLAIM:
    /* Every live master's claim for newcomers; gone with its writer's liveliness. */
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, TB_LIVELINESS_LEASE_NS);
    break;
  case TB_TOPIC_COUNT: break;
  }
  /* The durability service's history follows the history (tb_topic_qos_set_history). */
  dds_history_kind_t hist;
  int32_t depth = 1;
  if (dds_qget_history(qos, &hist, &depth))
    tb_topic_qos_set_history(qos, hist, depth);
  return qos;
}

dds_entity_t tb_topic_create(dds_entity_t participant, enum tb_topic topic)
{
  if ((unsigned)topic >= TB_TOPIC_COUNT)
    return DDS_RETCODE_BAD_PARAMETER;
  dds_qos_t *qos = tb_topic_qos(topic);
  if (!qos)
    return DDS_RETCODE_OUT_OF_RESOURCES;
  dds_entity_t t = dds_create_topic(participant, topics[topic].desc, topics[topic].name, qos, NULL);
  dds_delete_qos(qos);
  return t;
}

/* A publisher or subscriber whose QoS names the bench's partition. */
static dds_entity_t in_partition(dds_entity_t participant, const char *partition, bool publisher)
{
  dds_qos_t *qos = dds_create_qos();
  if (!qos)
    return DDS_RETCODE_OUT_OF_RESOURCES;
  dds_qset_partition1(qos, partition ? partition : TB_DEFAULT_PARTITION);
  dds_entity_t e = publisher ? dds_create_publisher(participant, qos, NULL)
                             : dds_create_subscriber(participant, qos, NULL);
  dds_delete_qos(qos);
  return e;
}

dds_entity_t tb_topic_publisher(dds_entity_t participant, const char *partition)
{
  return in_partition(participant, partition, true);
}

dds_entity_t tb_topic_subscriber(dds_entity_t participant, const char *partition)
{
  return in_partition(participant, partition, false);
}

void tb_topic_qos_set_history(dds_qos_t *qos, dds_history_kind_t kind, int32_t depth)
{
  if (!qos)
    return;
  dds_qset_history(qos, kind, depth);
  /* What a late-joining or restarted reader gets of a transient-local writer is the
   * durability service's history, not the writer's history: its default, KEEP_LAST 1, left
   * a restarted recorder one sample batch of the stations' 10 s history (DDS 1.4 2.2.3.5;
   * Cyclone's writer history cache keeps durability_service.history for late joiners). */
  dds_durability_kind_t dur;
  if (dds_qget_durability(qos, &dur) && dur == DDS_DURABILITY_TRANSIENT_LOCAL)
    dds_qset_durability_service(qos, 0, kind, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
}
