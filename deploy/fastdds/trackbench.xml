<?xml version="1.0" encoding="UTF-8"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Fast DDS 2.9 profiles for joining a trackbench bench on one PC (deploy/cyclonedds/
     loopback.xml: lo only, no multicast, participant indices 0..60), docs/topics.md "How
     another vendor joins". Load with FASTRTPS_DEFAULT_PROFILES_FILE=this file (the
     participant profile is the default) or load_XML_profiles_file(). The writer profiles
     carry the QoS a bench reader asks for; set the partition (default "trackbench") on the
     publisher or subscriber. Tested by tests/interop (tests/interop/fastdds_writer.cpp). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>trackbench_lo</transport_id>
        <type>UDPv4</type>
        <!-- Announce 127.0.0.1 only: the bench listens on lo. -->
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- An initial peer without a port reaches participant ids 0..60 of the domain. -->
        <maxInitialPeersRange>61</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="trackbench_loopback" is_default_profile="true">
      <rtps>
        <name>trackbench-guest</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>trackbench_lo</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <publisher profile_name="trackbench">
      <qos>
        <partition>
          <names>
            <name>trackbench</name>
          </names>
        </partition>
      </qos>
    </publisher>

    <!-- tb_run_control: reliable, transient-local, keep last 1, automatic liveliness with a
         lease the bench's 3 s covers (announced more often than the lease runs out). -->
    <data_writer profile_name="tb_run_control">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
      </qos>
    </data_writer>

    <!-- tb_station_status: as run control, and a deadline within the bench's 500 ms. -->
    <data_writer profile_name="tb_station_status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </period>
        </deadline>
      </qos>
    </data_writer>
  </profiles>
</dds>
