<?xml version="1.0" encoding="UTF-8"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Cyclone DDS for a bench of several PCs on one dedicated bench network: multicast
     discovery, so no peer list is needed. Set the interface to the bench network card,
     e.g. TB_BENCH_IF=eth1 CYCLONEDDS_URI=file:///usr/share/trackbench/cyclonedds/multi-pc.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${TB_BENCH_IF:-eth0}" multicast="true"/>
      </Interfaces>
      <AllowMulticast>spdp,asm</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
