/* SPDX-License-Identifier: Apache-2.0 */
/* A stand-in load station for tb-master and tbctl tests: follows docs/run-protocol.md
 * (status at 10 Hz, samples in 100 batches/s, one action per command_seq) without CAN or
 * a vehicle model, and can be told to fail in the ways the master must handle. */
#include <getopt.h>
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <dds/dds.h>

#include "tb/topics.h"
#include "tb/wire.h"

#define MS 1000000LL

struct opts {
  dds_domainid_t domain;
  const char *partition;
  tb_Side side;
  int rate_hz;
  double fault_after_s; /* running: raise a drive fault (controlled stop, then FAULT) */
  double die_after_s;   /* running: _exit(3) without a goodbye (loss) */
  double warn_after_s;  /* running: raise a warning alarm */
  double speed_error;   /* measured = target - this */
  double lifetime_s;    /* exit after this long (0: until SIGTERM) */
  int reject;           /* reject every configure */
  int auto_ready;       /* start READY, as if configured (for tbctl start) */
};

static const char *const state_names[] = {"idle",     "configured", "ready", "running",
                                          "stopping", "fault",      "estop"};

static volatile sig_atomic_t stop_signal;

static void on_signal(int signo)
{
  stop_signal = signo; /* only a flag: the loop ends and prints its final state */
}

static int64_t mono_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int64_t real_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static dds_entity_t reader(dds_entity_t pp, dds_entity_t sub, enum tb_topic t)
{
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t r = dds_create_reader(sub, tb_topic_create(pp, t), q, NULL);
  dds_delete_qos(q);
  return r;
}

static dds_entity_t writer(dds_entity_t pp, dds_entity_t pub, enum tb_topic t)
{
  dds_qos_t *q = tb_topic_qos(t);
  dds_entity_t w = dds_create_writer(pub, tb_topic_create(pp, t), q, NULL);
  dds_delete_qos(q);
  return w;
}

struct station {
  struct opts o;
  tb_StationState state;
  tb_StationMode mode;
  uint32_t command_seq;
  char run_id[33];
  char message[128];
  tb_Alarm alarms[4];
  uint32_t n_alarms;
  int64_t t_state;
  int enabling, pending_configure;
  int64_t configure_deadline;
  char vehicle_id[33], profile_id[33];
  uint64_t seq, cycles, published;
  double distance_m, speed;
  dds_entity_t r_vehicle, r_profile, r_control, w_status, w_samples;
};

static void set_state(struct station *s, tb_StationState st, const char *why)
{
  if (st != s->state)
    printf("%s -> %s%s%s\n", state_names[s->state], state_names[st], why ? ": " : "",
           why ? why : "");
  fflush(stdout);
  s->state = st;
  s->t_state = mono_ns();
}

static void raise_alarm(struct station *s, tb_AlarmCode code, tb_Severity sev, const char *text)
{
  if (s->n_alarms >= 4)
    return;
  tb_Alarm *a = &s->alarms[s->n_alarms++];
  a->code = code;
  a->severity = sev;
  a->t_real_ns = real_ns();
  snprintf(a->text, sizeof a->text, "%s", text);
}

/* Look the vehicle and profile up among the durable samples; 1 found and valid, 0 not yet
 * there, -1 rejected (message set). */
static int lookup(struct station *s)
{
  void *buf[16] = {NULL};
  dds_sample_info_t info[16];
  int found_v = 0, found_p = 0, ok = 1;
  double contact = 0;
  int n = dds_read(s->r_vehicle, buf, info, 16, 16);
  for (int i = 0; i < n; i++) {
    const tb_VehicleParams *v = buf[i];
    if (!info[i].valid_data || strcmp(v->vehicle_id, s->vehicle_id) != 0)
      continue;
    struct tb_veh_params p;
    double share;
    found_v = 1;
    contact = v->contact_length_m;
    if (tb_wire_vehicle_from_dds(v, &p, &share, s->message, sizeof s->message) != TB_OK)
      ok = 0;
  }
  if (n > 0)
    dds_return_loan(s->r_vehicle, buf, n);
  static struct tb_veh_profile prof;
  n = dds_read(s->r_profile, buf, info, 16, 16);
  for (int i = 0; i < n && ok; i++) {
    const tb_SlopeProfile *p = buf[i];
    if (!info[i].valid_data || strcmp(p->profile_id, s->profile_id) != 0)
      continue;
    found_p = 1;
    if (tb_wire_profile_from_dds(p, contact, &prof, s->message, sizeof s->message) != TB_OK)
      ok = 0;
  }
  if (n > 0)
    dds_return_loan(s->r_profile, buf, n);
  if (!ok)
    return -1;
  return found_v && found_p;
}

static void command(struct station *s, const tb_RunControl *rc)
{
  if (rc->command_seq == s->command_seq)
    return;
  s->command_seq = rc->command_seq;
  printf("command %u %d\n", rc->command_seq, (int)rc->command);
  switch (rc->command) {
  case tb_CMD_CONFIGURE:
    if (s->state == tb_STATE_IDLE || s->state == tb_STATE_CONFIGURED ||
        s->state == tb_STATE_READY) {
      snprintf(s->vehicle_id, sizeof s->vehicle_id, "%s", rc->vehicle_id);
      snprintf(s->profile_id, sizeof s->profile_id, "%s", rc->profile_id);
      s->pending_configure = 1;
      s->configure_deadline = mono_ns() + 1000 * MS;
    }
    break;
  case tb_CMD_START:
    if (s->state == tb_STATE_READY) {
      s->mode = rc->side[s->o.side].mode;
      snprintf(s->run_id, sizeof s->run_id, "%s", rc->run_id);
      s->seq = 0;
      s->distance_m = s->speed = 0;
      set_state(s, tb_STATE_RUNNING, rc->run_id);
    }
    break;
  case tb_CMD_STOP:
    if (s->state == tb_STATE_RUNNING)
      set_state(s, tb_STATE_STOPPING, "stop command");
    else if (s->state == tb_STATE_READY)
      set_state(s, tb_STATE_CONFIGURED, "stop command");
    break;
  case tb_CMD_ESTOP: set_state(s, tb_STATE_ESTOP, "e-stop command"); break;
  case tb_CMD_RESET:
    if (s->state == tb_STATE_FAULT || s->state == tb_STATE_ESTOP) {
      s->n_alarms = 0;
      s->message[0] = '\0';
      set_state(s, tb_STATE_IDLE, "reset");
    }
    break;
  case tb_CMD_IDLE: break;
  }
}

static void publish_status(struct station *s)
{
  tb_StationStatus st;
  memset(&st, 0, sizeof st);
  st.side = s->o.side;
  st.state = s->state;
  st.mode = s->mode;
  snprintf(st.run_id, sizeof st.run_id, "%s", s->run_id);
  st.command_seq = s->command_seq;
  snprintf(st.message, sizeof st.message, "%s", s->message);
  st.alarms._buffer = s->alarms;
  st.alarms._length = s->n_alarms;
  st.alarms._maximum = 4;
  st.control_rate_hz = s->o.rate_hz;
  st.cycles = s->cycles;
  st.samples_published = s->published;
  st.wakeup_latency_p99_ns = 12000;
  st.wakeup_latency_max_ns = 40000;
  st.cycle_time_max_ns = 90000;
  st.can_rx_frames = s->cycles * 2;
  st.can_tx_frames = s->cycles;
  st.can_bus_load = 0.31;
  (void)dds_write(s->w_status, &st);
}

static void publish_batch(struct station *s, int64_t t_run_ns)
{
  static tb_StationSample buf[128];
  int per = s->o.rate_hz / TB_SAMPLE_BATCHES_PER_S;
  double dt = 1.0 / s->o.rate_hz;
  for (int i = 0; i < per; i++, s->seq++) {
    double t = (double)s->seq * dt;
    double target = s->state == tb_STATE_RUNNING ? fmin(2.0 * t, 10.0) : s->speed * 0.9;
    s->speed = target;
    s->distance_m += target * 0.2857 * dt;
    buf[i] = (tb_StationSample){.seq = s->seq,
                                .t_mono_ns = t_run_ns + (int64_t)(t * 1e9),
                                .t_real_ns = real_ns(),
                                .speed_meas_rad_s = target - s->o.speed_error,
                                .target_speed_rad_s = target,
                                .torque_meas_nm = 2964.0,
                                .distance_m = s->distance_m};
  }
  tb_StationSampleBatch b = {.side = s->o.side};
  snprintf(b.run_id, sizeof b.run_id, "%s", s->run_id);
  b.samples._buffer = buf;
  b.samples._length = b.samples._maximum = (uint32_t)per;
  if (dds_write(s->w_samples, &b) == DDS_RETCODE_OK)
    s->published += (uint64_t)per;
}

int main(int argc, char **argv)
{
  static const struct option lo[] = {
      {"domain", 1, NULL, 'D'},     {"partition", 1, NULL, 'p'},   {"side", 1, NULL, 's'},
      {"rate", 1, NULL, 'r'},       {"fault-after", 1, NULL, 'f'}, {"die-after", 1, NULL, 'd'},
      {"warn-after", 1, NULL, 'w'}, {"speed-error", 1, NULL, 'e'}, {"lifetime", 1, NULL, 'l'},
      {"reject", 0, NULL, 'j'},     {"auto-ready", 0, NULL, 'a'},  {NULL, 0, NULL, 0}};
  struct station s;
  memset(&s, 0, sizeof s);
  s.o.partition = TB_DEFAULT_PARTITION;
  s.o.rate_hz = 1000;
  int c;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'D': s.o.domain = (dds_domainid_t)atoi(optarg); break;
    case 'p': s.o.partition = optarg; break;
    case 's': s.o.side = strcmp(optarg, "right") == 0 ? tb_SIDE_RIGHT : tb_SIDE_LEFT; break;
    case 'r': s.o.rate_hz = atoi(optarg); break;
    case 'f': s.o.fault_after_s = atof(optarg); break;
    case 'd': s.o.die_after_s = atof(optarg); break;
    case 'w': s.o.warn_after_s = atof(optarg); break;
    case 'e': s.o.speed_error = atof(optarg); break;
    case 'l': s.o.lifetime_s = atof(optarg); break;
    case 'j': s.o.reject = 1; break;
    case 'a': s.o.auto_ready = 1; break;
    default:
      fprintf(stderr, "usage: standin_station --domain N --partition P --side left|right "
                      "[--rate HZ] [--fault-after S] [--die-after S] [--warn-after S] "
                      "[--speed-error RAD_S] [--lifetime S] [--reject] [--auto-ready]\n");
      return 2;
    }
  }
  if (s.o.rate_hz < 100 || s.o.rate_hz > 12800 || s.o.rate_hz % 100) {
    fprintf(stderr, "standin_station: --rate must be a multiple of 100 in 100..12800\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IOLBF, 0);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  dds_entity_t pp =
      tb_topic_participant(s.o.domain, s.o.side == tb_SIDE_LEFT ? "station-left" : "station-right");
  if (pp < 0) {
    fprintf(stderr, "standin_station: participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t pub = tb_topic_publisher(pp, s.o.partition);
  dds_entity_t sub = tb_topic_subscriber(pp, s.o.partition);
  s.r_vehicle = reader(pp, sub, TB_TOPIC_VEHICLE_PARAMS);
  s.r_profile = reader(pp, sub, TB_TOPIC_SLOPE_PROFILE);
  s.r_control = reader(pp, sub, TB_TOPIC_RUN_CONTROL);
  s.w_status = writer(pp, pub, TB_TOPIC_STATION_STATUS);
  s.w_samples = writer(pp, pub, TB_TOPIC_STATION_SAMPLES);
  if (s.r_vehicle < 0 || s.r_profile < 0 || s.r_control < 0 || s.w_status < 0 || s.w_samples < 0) {
    fprintf(stderr, "standin_station: cannot create readers/writers\n");
    return 1;
  }
  if (s.o.auto_ready)
    set_state(&s, tb_STATE_READY, "--auto-ready");
  int64_t t0 = mono_ns(), next = t0, next_status = t0, t_run = 0;
  int master_alive = 0;
  for (;;) {
    next += 10 * MS; /* 100 batches per second */
    struct timespec ts = {(time_t)(next / 1000000000), (long)(next % 1000000000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    int64_t now = mono_ns();
    if (stop_signal || (s.o.lifetime_s > 0 && now - t0 > (int64_t)(s.o.lifetime_s * 1e9)))
      break;
    void *buf[4] = {NULL};
    dds_sample_info_t info[4];
    int n = dds_take(s.r_control, buf, info, 4, 4);
    for (int i = 0; i < n; i++) {
      if (info[i].valid_data) {
        master_alive = 1;
        command(&s, buf[i]);
      } else if (info[i].instance_state != DDS_IST_ALIVE) {
        master_alive = 0;
        if (s.state == tb_STATE_RUNNING) {
          raise_alarm(&s, tb_ALARM_MASTER_LOST, tb_SEV_CONTROLLED_STOP, "master liveliness lost");
          set_state(&s, tb_STATE_STOPPING, "master lost");
        }
      }
    }
    if (n > 0)
      dds_return_loan(s.r_control, buf, n);
    (void)master_alive;
    if (s.pending_configure) {
      int r = s.o.reject ? -1 : lookup(&s);
      if (s.o.reject)
        snprintf(s.message, sizeof s.message,
                 "vehicle_params.mass_kg: rejected by the stand-in (--reject)");
      if (r == 0 && now > s.configure_deadline) {
        snprintf(s.message, sizeof s.message, "vehicle %s or profile %s not found", s.vehicle_id,
                 s.profile_id);
        r = -1;
      }
      if (r != 0) {
        s.pending_configure = 0;
        if (r > 0) {
          s.message[0] = '\0';
          s.n_alarms = 0;
          set_state(&s, tb_STATE_CONFIGURED, s.profile_id);
          s.enabling = 1;
        } else {
          raise_alarm(&s, tb_ALARM_PARAM_REJECTED, tb_SEV_WARN, s.message);
          set_state(&s, tb_STATE_IDLE, s.message);
        }
      }
    }
    if (s.state == tb_STATE_CONFIGURED && s.enabling && now - s.t_state > 200 * MS) {
      s.enabling = 0;
      set_state(&s, tb_STATE_READY, "drive enabled");
    }
    if (s.state == tb_STATE_RUNNING) {
      if (t_run == 0)
        t_run = now;
      double run_s = (double)(now - s.t_state) * 1e-9;
      if (s.o.die_after_s > 0 && run_s >= s.o.die_after_s) {
        printf("dying\n");
        _exit(3);
      }
      if (s.o.warn_after_s > 0 && run_s >= s.o.warn_after_s && s.n_alarms == 0)
        raise_alarm(&s, tb_ALARM_TRACKING_ERROR, tb_SEV_WARN, "tracking error above warn level");
      if (s.o.fault_after_s > 0 && run_s >= s.o.fault_after_s) {
        raise_alarm(&s, tb_ALARM_DRIVE_FAULT, tb_SEV_CONTROLLED_STOP, "drive fault (stand-in)");
        set_state(&s, tb_STATE_STOPPING, "drive fault");
        s.o.fault_after_s = 0; /* the alarm stays active: the stop ends in FAULT */
      }
    }
    if (s.state == tb_STATE_RUNNING || s.state == tb_STATE_STOPPING) {
      s.cycles += (uint64_t)(s.o.rate_hz / TB_SAMPLE_BATCHES_PER_S);
      publish_batch(&s, t_run);
    } else {
      t_run = 0;
    }
    if (s.state == tb_STATE_STOPPING && now - s.t_state > 300 * MS) {
      int fault = 0;
      for (uint32_t i = 0; i < s.n_alarms; i++)
        fault |= s.alarms[i].severity >= tb_SEV_CONTROLLED_STOP;
      set_state(&s, fault ? tb_STATE_FAULT : tb_STATE_CONFIGURED, "stop ramp done");
    }
    if (now >= next_status) {
      next_status += 100 * MS;
      publish_status(&s);
    }
  }
  printf("final %s\n", state_names[s.state]);
  dds_delete(pp);
  return 0;
}
