/* SPDX-License-Identifier: Apache-2.0 */
/* tb-benchsim's truth topic: ring hand-off from the stepping loop, DDS writer thread. */
#include "truth.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <errno.h>
#include <sys/eventfd.h>

static void wake(struct tb_bsim_truth *tp)
{
  uint64_t one = 1;
  if (tp->wake_fd >= 0)
    (void)!write(tp->wake_fd, &one, sizeof one);
}

/* The newest run-control command: a start begins the run, a stop or e-stop ends it. */
static void follow_run_control(struct tb_bsim_truth *tp)
{
  tb_RunControl rc;
  void *samples[1] = {&rc};
  dds_sample_info_t info;
  while (dds_take(tp->run_reader, samples, &info, 1, 1) == 1) {
    if (!info.valid_data || (tp->have_seq && rc.command_seq == tp->last_seq))
      continue;
    tp->have_seq = true;
    tp->last_seq = rc.command_seq;
    if (rc.command == tb_CMD_START)
      atomic_store(&tp->run_state, 1);
    else if (rc.command == tb_CMD_STOP || rc.command == tb_CMD_ESTOP ||
             rc.command == tb_CMD_CONFIGURE)
      atomic_store(&tp->run_state, 0);
    atomic_store(&tp->cmd_seq, rc.command_seq);
    atomic_store(&tp->cmd_seen, true);
    wake(tp);
  }
}

static void follow_grant(struct tb_bsim_truth *tp)
{
  tb_LockstepGrant g;
  void *samples[1] = {&g};
  dds_sample_info_t info;
  while (dds_take(tp->grant_reader, samples, &info, 1, 1) == 1) {
    if (!info.valid_data)
      continue;
    atomic_store(&tp->grant_seq, g.command_seq);
    atomic_store(&tp->grant_until, g.until_cycle);
    atomic_store(&tp->grant_seen, true);
    atomic_store(&tp->grant_alive, true); /* a grant is its writer's proof of life */
    wake(tp);
  }
  /* The master gone (its liveliness lost, after it was alive): the stations run their stop
   * freely, and so does this simulator. Only a loss counts: before the liveliness status has
   * caught up with a grant's writer its alive count is still 0, and taking that for a loss
   * opened the gate at the run's start under load (the driver started a step late). */
  dds_liveliness_changed_status_t lc;
  if (dds_get_liveliness_changed_status(tp->grant_reader, &lc) == DDS_RETCODE_OK &&
      lc.alive_count == 0 && (lc.alive_count_change < 0 || lc.not_alive_count > 0) &&
      atomic_load(&tp->grant_alive)) {
    atomic_store(&tp->grant_alive, false);
    wake(tp);
  } else if (lc.alive_count > 0 && !atomic_load(&tp->grant_alive) && atomic_load(&tp->grant_seen)) {
    atomic_store(&tp->grant_alive, true); /* a new master */
    wake(tp);
  }
}

bool tb_bsim_truth_gate_open(struct tb_bsim_truth *tp, uint64_t steps)
{
  if (!tp || !atomic_load(&tp->grant_seen) || !atomic_load(&tp->grant_alive))
    return true;
  if (steps >= atomic_load(&tp->grant_until))
    return false;
  uint32_t need = atomic_load(&tp->grant_seq);
  return need == 0 ||
         (atomic_load(&tp->cmd_seen) && (int32_t)(atomic_load(&tp->cmd_seq) - need) >= 0);
}

static void *truth_thread(void *arg)
{
  struct tb_bsim_truth *tp = arg;
  tb_BenchTruth rec;
  for (;;) {
    bool stopping = atomic_load(&tp->stop);
    follow_run_control(tp);
    follow_grant(tp);
    while (tb_ring_pop(&tp->ring, &rec) == TB_OK) {
      if (dds_write(tp->writer, &rec) < 0)
        tp->write_errors++;
      else
        tp->written++;
    }
    if (stopping)
      break;
    dds_attach_t trig[2];
    (void)dds_waitset_wait(tp->waitset, trig, 2, DDS_MSECS(2));
  }
  return NULL;
}

int tb_bsim_truth_start(struct tb_bsim_truth *tp, int domain, const char *partition)
{
  if (!tp || !partition ||
      tb_ring_init(&tp->ring, tp->storage, TB_BSIM_TRUTH_RING, sizeof tp->storage[0]))
    return TB_EINVAL;
  tp->wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (tp->wake_fd < 0) {
    fprintf(stderr, "tb-benchsim: eventfd: %s\n", strerror(errno));
    return TB_EIO;
  }
  tp->participant = tb_topic_participant((dds_domainid_t)domain, "simulator");
  if (tp->participant < 0) {
    fprintf(stderr, "tb-benchsim: cannot create DDS participant on domain %d: %s\n", domain,
            dds_strretcode(tp->participant));
    return TB_EIO;
  }
  dds_entity_t topic = tb_topic_create(tp->participant, TB_TOPIC_BENCH_TRUTH);
  dds_entity_t pub = tb_topic_publisher(tp->participant, partition);
  dds_qos_t *qos = tb_topic_qos(TB_TOPIC_BENCH_TRUTH);
  /* Every sample reaches the recorder (its simulator_truth table): a slow reader blocks this
   * thread, not the stepping loop, which counts ring overflows instead. */
  if (qos)
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  if (topic < 0 || pub < 0 || !qos) {
    fprintf(stderr, "tb-benchsim: cannot create the tb_bench_truth topic\n");
    dds_delete_qos(qos);
    goto err_dds;
  }
  tp->writer = dds_create_writer(pub, topic, qos, NULL);
  dds_delete_qos(qos);
  dds_entity_t rc_topic = tb_topic_create(tp->participant, TB_TOPIC_RUN_CONTROL);
  dds_entity_t sub = tb_topic_subscriber(tp->participant, partition);
  dds_qos_t *rc_qos = tb_topic_qos(TB_TOPIC_RUN_CONTROL);
  tp->run_reader =
      rc_topic > 0 && sub > 0 && rc_qos ? dds_create_reader(sub, rc_topic, rc_qos, NULL) : -1;
  dds_delete_qos(rc_qos);
  if (tp->run_reader < 0) {
    fprintf(stderr, "tb-benchsim: cannot create the run-control reader\n");
    goto err_dds;
  }
  dds_qos_t *g_qos = tb_topic_qos(TB_TOPIC_LOCKSTEP_GRANT);
  tp->grant_reader = dds_create_reader(
      sub, tb_topic_create(tp->participant, TB_TOPIC_LOCKSTEP_GRANT), g_qos, NULL);
  dds_delete_qos(g_qos);
  tp->waitset = dds_create_waitset(tp->participant);
  if (tp->grant_reader < 0 || tp->waitset < 0 ||
      dds_waitset_attach(tp->waitset, dds_create_readcondition(tp->run_reader, DDS_ANY_STATE), 1) <
          0 ||
      dds_waitset_attach(tp->waitset, dds_create_readcondition(tp->grant_reader, DDS_ANY_STATE),
                         2) < 0) {
    fprintf(stderr, "tb-benchsim: cannot create the lock-step grant reader\n");
    goto err_dds;
  }
  if (tp->writer < 0) {
    fprintf(stderr, "tb-benchsim: cannot create the truth writer: %s\n",
            dds_strretcode(tp->writer));
    goto err_dds;
  }
  atomic_store(&tp->stop, false);
  int perr = pthread_create(&tp->thread, NULL, truth_thread, tp);
  if (perr) {
    fprintf(stderr, "tb-benchsim: pthread_create: %s\n", strerror(perr));
    goto err_dds;
  }
  return TB_OK;
err_dds:
  dds_delete(tp->participant);
  tp->participant = 0;
  close(tp->wake_fd);
  tp->wake_fd = -1;
  return TB_EIO;
}

void tb_bsim_truth_stop(struct tb_bsim_truth *tp)
{
  if (tp->participant <= 0)
    return;
  atomic_store(&tp->stop, true);
  pthread_join(tp->thread, NULL);
  dds_delete(tp->participant);
  tp->participant = 0;
  close(tp->wake_fd);
  tp->wake_fd = -1;
}

void tb_bsim_truth_accumulate(struct tb_bsim_truth *tp, const tb_bsim *sim)
{
  const struct tb_plant_outputs *out = tb_bsim_outputs(sim);
  const struct tb_plant_cfg *pc = &tb_bsim_config(sim)->plant;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    const struct tb_plant_truth *tr = &out->truth[i];
    tp->sum_shaft_nm[i] += tr->shaft_torque_nm;
    tp->sum_motor_nm[i] += tr->motor_torque_nm * pc->station[i].reducer_ratio;
    tp->sum_drive_nm[i] += tr->drive_torque_nm;
  }
  tp->sum_n++;
}

void tb_bsim_truth_fill(struct tb_bsim_truth *tp, const tb_bsim *sim, const char *bench_id,
                        tb_BenchTruth *t)
{
  const struct tb_plant_outputs *out = tb_bsim_outputs(sim);
  const struct tb_plant_inputs *in = tb_bsim_inputs(sim);
  struct tb_bsim_stats st;
  tb_bsim_stats(sim, &st);
  memset(t, 0, sizeof *t);
  snprintf(t->bench_id, sizeof t->bench_id, "%s", bench_id);
  t->sim_time_s = out->t_s;
  t->steps = st.steps;
  if (tp->sum_n == 0)
    tb_bsim_truth_accumulate(tp, sim);
  const double inv_n = 1.0 / (double)tp->sum_n;
  for (int i = 0; i < TB_PLANT_SIDES; i++) {
    const struct tb_plant_truth *tr = &out->truth[i];
    tb_BenchSide *b = &t->side[i];
    /* The speed at the sample's instant; the torques as means over the periods since the
     * last sample (so that a mean over whole samples is the mean over every period). */
    b->speed_rad_s = tr->load_speed_rad_s;
    b->shaft_torque_nm = tp->sum_shaft_nm[i] * inv_n;
    b->motor_torque_nm = tp->sum_motor_nm[i] * inv_n;
    b->vehicle_torque_nm = tp->sum_drive_nm[i] * inv_n;
    b->temperature_c = tr->temperature_c;
    b->drive_enabled = in->drive_enabled[i];
    tp->sum_shaft_nm[i] = tp->sum_motor_nm[i] = tp->sum_drive_nm[i] = 0.0;
  }
  tp->sum_n = 0;
  t->engine_speed_rad_s = out->engine_speed_rad_s;
  t->gear = out->gear;
  t->energy_in_j = out->energy_in_j;
  t->energy_stored_j = out->energy_stored_j;
  t->energy_lost_j = out->energy_dissipated_j;
}
