// SPDX-License-Identifier: Apache-2.0
// Another vendor's writer for test_fastdds.sh (issue 17): a Fast DDS 2.9 participant with
// the types fastddsgen made from idl/tb.idl publishes a run command (tb_run_control) and a
// station status (tb_station_status) on the bench's domain and partition, with the
// participant, publisher and writer profiles of deploy/fastdds/trackbench.xml (the QoS of
// docs/topics.md but Fast DDS's only destination order, by reception), and exits 0 once
// every bench reader it matched has acknowledged them.
// Usage: fastdds_writer PROFILES.xml DOMAIN PARTITION RUN_ID
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "tbPubSubTypes.h"

using namespace eprosima::fastdds::dds;

/* The profile's QoS with the one thing XML cannot say in 2.9: XCDR1, the bench's only one. */
static DataWriterQos writer_qos(Publisher *pub, const char *profile)
{
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  if (pub->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    std::fprintf(stderr, "fastdds_writer: no data_writer profile %s\n", profile);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

static bool wait_matched(DataWriter *w, const char *what)
{
  for (int i = 0; i < 300; i++) { // 30 s: discovery, not a judged time
    PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    if (st.current_count > 0) {
      std::printf("fastdds_writer: %s matched %d bench reader(s) after %.1f s\n", what,
                  st.current_count, i * 0.1);
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::fprintf(stderr, "fastdds_writer: %s matched no bench reader in 30 s\n", what);
  return false;
}

int main(int argc, char **argv)
{
  if (argc != 5) {
    std::fprintf(stderr, "usage: fastdds_writer PROFILES.xml DOMAIN PARTITION RUN_ID\n");
    return 2;
  }
  std::string profiles = argv[1];
  int domain = std::atoi(argv[2]);
  std::string partition = argv[3], run_id = argv[4];

  // The bench on one PC: deploy/fastdds/trackbench.xml, as a user would load it.
  DomainParticipantFactory *f = DomainParticipantFactory::get_instance();
  if (f->load_XML_profiles_file(profiles) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "fastdds_writer: %s: not loaded\n", profiles.c_str());
    return 1;
  }
  DomainParticipant *p = f->create_participant_with_profile(domain, "trackbench_loopback");
  if (!p) {
    std::fprintf(stderr, "fastdds_writer: no participant on domain %d\n", domain);
    return 1;
  }
  TypeSupport rc_type(new tb::RunControlPubSubType());
  TypeSupport st_type(new tb::StationStatusPubSubType());
  rc_type.register_type(p);
  st_type.register_type(p);
  PublisherQos pubq = PUBLISHER_QOS_DEFAULT;
  p->get_publisher_qos_from_profile("trackbench", pubq);
  pubq.partition().clear(); // this test's own partition instead of "trackbench"
  pubq.partition().push_back(partition.c_str());
  Publisher *pub = p->create_publisher(pubq);
  Topic *rc_topic = p->create_topic("tb_run_control", rc_type.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *st_topic =
      p->create_topic("tb_station_status", st_type.get_type_name(), TOPIC_QOS_DEFAULT);
  DataWriter *rc_w = pub && rc_topic
                         ? pub->create_datawriter(rc_topic, writer_qos(pub, "tb_run_control"))
                         : nullptr;
  DataWriter *st_w = pub && st_topic
                         ? pub->create_datawriter(st_topic, writer_qos(pub, "tb_station_status"))
                         : nullptr;
  if (!rc_w || !st_w) {
    std::fprintf(stderr, "fastdds_writer: creating the writers failed\n");
    return 1;
  }
  std::printf("fastdds_writer: types %s, %s on partition %s\n", rc_type.get_type_name().c_str(),
              st_type.get_type_name().c_str(), partition.c_str());
  if (!wait_matched(rc_w, "tb_run_control") || !wait_matched(st_w, "tb_station_status"))
    return 1;

  tb::RunControl rc;
  rc.run_id(run_id);
  rc.scenario("fastdds-interop");
  rc.command_seq(41);
  rc.command(2); // CMD_START
  rc.vehicle_id("fastdds-vehicle");
  rc.profile_id("flat");
  rc.side()[0].mode(1); // MODE_ROAD_LOAD
  rc.side()[1].mode(2); // MODE_TORQUE
  rc.side()[1].torque_setpoint_nm(1234.5);
  rc.issued_realtime_ns(1700000000123456789LL);
  rc_w->write(&rc);

  tb::StationStatus st;
  st.side(tb::SIDE_LEFT);
  st.state(tb::STATE_RUNNING);
  st.mode(tb::MODE_ROAD_LOAD);
  st.run_id(run_id);
  st.command_seq(41);
  st.message("written by Fast DDS");
  st.control_rate_hz(1000.0);
  for (int k = 0; k < 10; k++) { // 10 Hz, as a station: 10 rows
    st.cycles(100ull * static_cast<unsigned long long>(k));
    st_w->write(&st);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  bool acked = rc_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)) ==
                   ReturnCode_t::RETCODE_OK &&
               st_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)) ==
                   ReturnCode_t::RETCODE_OK;
  std::printf("fastdds_writer: 1 run command, 10 status samples written; %s\n",
              acked ? "acknowledged" : "NOT acknowledged");
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return acked ? 0 : 1;
}
